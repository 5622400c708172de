"""Reading experiment configurations: YAML with line-numbered syntax errors, dotted
``KEY=VALUE`` overrides, and pydantic validation errors turned into one clear line
(the dotted path of the key, the closest valid key, the allowed values)."""

from __future__ import annotations

import copy
import dataclasses
import difflib
import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

__all__ = ["ConfigError", "apply_overrides", "read_yaml", "set_dotted", "validate"]


class ConfigError(ValueError):
    """A configuration problem, in one line that names the file, key or value."""


def read_yaml(path: Path) -> dict:
    """The mapping in YAML file ``path``; syntax errors name the file, line and column."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such configuration file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{where}: YAML syntax error: {problem}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: the configuration must be a mapping of sections, got {type(data).__name__}")
    return data


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """Set ``KEY=VALUE`` pairs into a copy of ``data``; KEY is a dotted path (list items
    by index, ``strategies.0.params.solver``), VALUE is read as YAML (typed)."""
    for item in overrides:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE with a dotted KEY")
        try:
            value = yaml.safe_load(raw) if raw.strip() else ""
        except yaml.YAMLError:
            value = raw
        data = set_dotted(data, key.strip(), value)
    return data


def set_dotted(data: dict, key: str, value) -> dict:
    """A copy of ``data`` with the dotted ``key`` set to ``value`` (missing sections are
    created; list items are addressed by index)."""
    data = copy.deepcopy(data)
    parts = key.split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        node = _child(node, part, ".".join(parts[: i + 1]))
    last = parts[-1]
    if isinstance(node, list):
        node[_index(node, last, key)] = value
    else:
        node[last] = value
    return data


def _index(node: list, part: str, path: str) -> int:
    try:
        i = int(part)
        node[i]
        return i
    except (ValueError, IndexError):
        raise ConfigError(f"--set {path}: {part!r} is not an index of a list of {len(node)} items") from None


def _child(node, part: str, path: str):
    if isinstance(node, list):
        return node[_index(node, part, path)]
    if not isinstance(node, dict):
        raise ConfigError(f"--set {path}: {path.rsplit('.', 1)[0]} is not a section")
    if node.get(part) is None:
        node[part] = {}
    return node[part]


def validate(model: type[BaseModel], data: dict, source: str) -> BaseModel:
    """``model.model_validate(data)``, errors rewritten as one :class:`ConfigError` line."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_describe(model, exc, source)) from None


def _describe(model: type[BaseModel], exc: ValidationError, source: str) -> str:
    # errors of a union's "literal" branch (e.g. strategies: all) are the least telling
    errors = sorted(exc.errors(), key=lambda e: (any(str(p).startswith("literal[") for p in e["loc"]),
                                                 e["type"] == "missing"))
    messages = []
    for err in errors:
        valid, shown_loc = _walk(model, err["loc"][:-1]) if err["loc"] else ([], [])
        dotted = ".".join(shown_loc + ([str(err["loc"][-1])] if err["loc"] else [])) or "(top level)"
        if err["type"] in ("extra_forbidden", "unexpected_keyword_argument"):
            close = difflib.get_close_matches(str(err["loc"][-1]), valid, n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            messages.append(f"unknown key {dotted!r}{hint} (valid keys here: {', '.join(valid)})")
        elif err["type"] == "missing":
            messages.append(f"missing key {dotted!r}")
        else:
            got = err.get("input")
            shown = "" if isinstance(got, (dict, list)) else f" (got {got!r})"
            messages.append(f"{dotted}: {err['msg']}{shown}")
    more = f" (+{len(messages) - 1} more)" if len(messages) > 1 else ""
    return f"{source}: {messages[0]}{more}"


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


def _walk(model: type[BaseModel], loc: tuple) -> tuple[list[str], list[str]]:
    """Valid keys of the (sub)model reached by ``loc``, and ``loc`` as the user wrote it
    (union tags such as a motion ``source`` and pydantic's branch labels dropped)."""
    candidates = [model]
    shown: list[str] = []
    for part in loc:
        if isinstance(part, int):
            shown.append(str(part))
            continue
        tagged = [m for m in candidates if _tag_of(m) == part]
        if tagged:
            candidates = tagged
            continue
        deeper = [sub for m in candidates for name, ann in _field_types(m).items() if name == part
                  for sub in _nodes_in(ann)]
        if part.startswith(("literal[", "list[", "dict[", "function-")):
            continue
        shown.append(part)
        candidates = deeper or [None]
    fields: list[str] = []
    for m in candidates:
        fields.extend(f for f in _field_types(m) if f not in fields)
    return fields, shown


def _tag_of(node) -> Any:
    args = typing.get_args(_field_types(node).get("source"))
    return args[0] if len(args) == 1 else None
