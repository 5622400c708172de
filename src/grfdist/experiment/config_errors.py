"""Pydantic validation errors of a configuration as one clear line: ``file:line``, the
dotted path of the key, the closest valid key and the allowed values; and a YAML boolean
where a number is expected (pydantic would read ``true`` as 1) refused."""

from __future__ import annotations

import collections.abc
import dataclasses
import difflib
import types
import typing
from typing import Any

from pydantic import BaseModel, ValidationError

from .loading import MAX_DEPTH, ConfigError

__all__ = ["line_of", "validate"]


def validate(model: type[BaseModel], data: dict, source: str, lines: dict[str, int] | None = None,
             context: str = "") -> BaseModel:
    """``model.model_validate(data)``, errors rewritten as one :class:`ConfigError` line:
    ``source[:LINE]: [context: ]message`` (LINE when ``lines`` maps the offending dotted
    key to its line)."""
    where = _bool_as_number(model, data)
    if where is not None:
        line = line_of(where, lines or {})
        place = f"{source}:{line}" if line else source
        raise ConfigError(f"{place}: {context + ': ' if context else ''}{where}: expected a number, "
                          "got a YAML boolean (true/false/yes/no)")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_describe(model, exc, source, lines or {}, context)) from None
    except RecursionError:
        raise ConfigError(f"{source}: nesting too deep to validate") from None


def line_of(dotted: str, lines: dict[str, int]) -> int | None:
    """Line of ``dotted`` or of its closest enclosing key in ``lines``."""
    parts = dotted.split(".")
    for end in range(len(parts), 0, -1):
        line = lines.get(".".join(parts[:end]))
        if line is not None:
            return line
    return None


def _describe(model: type[BaseModel], exc: ValidationError, source: str, lines: dict[str, int],
              context: str = "") -> str:
    # errors of a union's "literal" branch (e.g. strategies: all) are the least telling
    errors = sorted(_chosen_branches(exc.errors(), _model_names(model)),
                    key=lambda e: (any(str(p).startswith("literal[") for p in e["loc"]),
                                   e["type"] == "missing"))
    messages, places = [], []
    for err in errors:
        valid, shown_loc = _walk(model, err["loc"][:-1]) if err["loc"] else ([], [])
        last = [str(err["loc"][-1])] if err["loc"] and not _is_branch_label(err["loc"][-1]) else []
        dotted = ".".join(shown_loc + last) or "(top level)"
        places.append(line_of(".".join(shown_loc) if err["type"] == "missing" else dotted, lines))
        if err["type"] in ("extra_forbidden", "unexpected_keyword_argument"):
            close = difflib.get_close_matches(str(err["loc"][-1]), valid, n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            messages.append(f"unknown key {dotted!r}{hint} (valid keys here: {', '.join(valid)})")
        elif err["type"] == "missing":
            messages.append(f"missing key {dotted!r}")
        elif err["type"] == "union_tag_not_found":  # a section without its discriminating key
            ctx = err.get("ctx") or {}
            key = ctx.get("discriminator", "").strip("'")
            messages.append(f"missing key '{dotted}.{key}'" if key else f"{dotted}: {err['msg']}")
        else:
            got = err.get("input")
            shown = "" if isinstance(got, (dict, list)) else f" (got {got!r})"
            messages.append(f"{dotted}: {err['msg']}{shown}")
    more = f" (+{len(messages) - 1} more)" if len(messages) > 1 else ""
    where = f"{source}:{places[0]}" if places[0] else source
    return f"{where}: {context + ': ' if context else ''}{messages[0]}{more}"


_SCALAR_BRANCHES = {"str", "int", "float", "bool", "none"}


def _chosen_branches(errors: list[dict], names: set[str]) -> list[dict]:
    """The errors of a union of a scalar and a model (e.g. a trial given as a path or a
    mapping) reduced to the branch the input meant: a mapping's errors are its model's,
    not "Input should be a valid string", a scalar's the scalar's; the branch's name is
    dropped from the location."""
    def split(loc):
        for k, part in enumerate(loc):
            if isinstance(part, str) and (part in names or part in _SCALAR_BRANCHES):
                return tuple(loc[:k]), part
        return None, None
    branches: dict[tuple, set[str]] = {}
    for err in errors:
        prefix, branch = split(err["loc"])
        if prefix is not None:
            branches.setdefault(prefix, set()).add(branch)
    kept = []
    for err in errors:
        prefix, branch = split(err["loc"])
        if prefix is None or len(branches[prefix]) < 2 or not branches[prefix] & names:
            kept.append(err)
            continue
        if (branch in names) != _mapping_given(errors, prefix):
            continue  # the branch the input did not mean
        kept.append({**err, "loc": prefix + tuple(err["loc"][len(prefix) + 1:])})
    return kept or errors


def _mapping_given(errors: list[dict], prefix: tuple) -> bool:
    """Whether the input at ``prefix`` was a mapping (read off its scalar branch's error)."""
    for err in errors:
        loc = tuple(err["loc"])
        if loc[:len(prefix)] == prefix and len(loc) == len(prefix) + 1 and loc[-1] in _SCALAR_BRANCHES:
            return isinstance(err.get("input"), dict)
    return True


def _model_names(model, seen: set | None = None) -> set[str]:
    """Names of the models reachable from ``model`` (pydantic's union branch labels)."""
    seen = set() if seen is None else seen
    for annotation in _field_types(model).values():
        for node in _nodes_in(annotation):
            if node.__name__ not in seen:
                seen.add(node.__name__)
                _model_names(node, seen)
    return seen


def _is_branch_label(part) -> bool:
    """pydantic's names of union branches and validators in an error location."""
    return isinstance(part, str) and part.startswith(("literal[", "list[", "dict[", "tuple[", "function-"))


def _field_types(node) -> dict[str, Any]:
    """Field name -> annotation of a pydantic model or a dataclass."""
    if isinstance(node, type) and issubclass(node, BaseModel):
        return {name: f.annotation for name, f in node.model_fields.items()}
    if dataclasses.is_dataclass(node):
        hints = typing.get_type_hints(node)
        return {f.name: hints.get(f.name, Any) for f in dataclasses.fields(node)}
    return {}


def _nodes_in(annotation) -> list:
    """Models and dataclasses an annotation can hold (through unions, lists, dicts)."""
    if isinstance(annotation, type) and (issubclass(annotation, BaseModel)
                                         or dataclasses.is_dataclass(annotation)):
        return [annotation]
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) is typing.Annotated:
        args = args[:1]
    return [node for arg in args for node in _nodes_in(arg)]


def _is_mapping(annotation) -> bool:
    """Whether ``annotation`` is a dict / Mapping (through Annotated / Optional)."""
    origin = typing.get_origin(annotation)
    if origin in (dict, collections.abc.Mapping):
        return True
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        return _is_mapping(args[0])
    if origin in (typing.Union, types.UnionType):
        return any(_is_mapping(a) for a in args)
    return False


def _is_number_type(annotation) -> bool:
    """Whether ``annotation`` is int or float (through Annotated / Optional)."""
    if annotation in (int, float):
        return True
    args = typing.get_args(annotation)
    if typing.get_origin(annotation) is typing.Annotated:
        return _is_number_type(args[0])
    if typing.get_origin(annotation) in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        kinds = [a for a in args if a is not type(None)]
        return bool(kinds) and all(_is_number_type(a) for a in kinds)
    return False


def _bool_as_number(node, data, prefix: str = "", depth: int = 0) -> str | None:
    """Dotted key of the first boolean given where ``node`` (a model or dataclass) wants
    a number (pydantic would read ``true`` as 1), or None."""
    if not isinstance(data, dict) or depth > MAX_DEPTH:
        return None
    fields = _field_types(node)
    for key, value in data.items():
        annotation = fields.get(key)
        if annotation is None:
            continue
        dotted = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, bool) and _is_number_type(annotation):
            return dotted
        subs = _nodes_in(annotation)
        if isinstance(value, dict) and "source" in value:  # a tagged union: its branch
            subs = [m for m in subs if _tag_of(m) == value["source"]]
        if len(subs) != 1:
            continue
        items = list(enumerate(value)) if isinstance(value, list) else [(None, value)]
        for index, item in items:
            found = _bool_as_number(subs[0], item, dotted if index is None else f"{dotted}.{index}", depth + 1)
            if found:
                return found
    return None


def _walk(model: type[BaseModel], loc: tuple) -> tuple[list[str], list[str]]:
    """Valid keys of the (sub)model reached by ``loc``, and ``loc`` as the user wrote it
    (union tags such as a motion ``source`` and pydantic's branch labels dropped)."""
    candidates = [model]
    shown: list[str] = []
    keyed = False  # the previous part was a mapping field: this part is one of its keys
    for part in loc:
        if isinstance(part, int):
            shown.append(str(part))
            continue
        if keyed and not _is_branch_label(part):
            shown.append(str(part))
            keyed = False
            continue
        tagged = [m for m in candidates if _tag_of(m) == part]
        if tagged:
            candidates = tagged
            continue
        annotations = [ann for m in candidates for name, ann in _field_types(m).items() if name == part]
        deeper = [sub for ann in annotations for sub in _nodes_in(ann)]
        if _is_branch_label(part):
            continue
        shown.append(part)
        keyed = any(_is_mapping(ann) for ann in annotations)
        candidates = deeper or [None]
    fields: list[str] = []
    for m in candidates:
        fields.extend(f for f in _field_types(m) if f not in fields)
    return fields, shown


def _tag_of(node) -> Any:
    args = typing.get_args(_field_types(node).get("source"))
    return args[0] if len(args) == 1 else None
