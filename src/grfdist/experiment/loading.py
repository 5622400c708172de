"""Reading experiment configurations: YAML with line-numbered syntax errors, dotted
``KEY=VALUE`` overrides, and pydantic validation errors turned into one clear line
(``file:line``, the dotted path of the key, the closest valid key, the allowed values).

The YAML reader is strict: a binary or non-UTF-8 file, a duplicate key, nesting deeper
than :data:`MAX_DEPTH` levels, more than :data:`MAX_NODES` values once aliases are
expanded, or a file above :data:`MAX_BYTES` is refused, and a YAML boolean where a
number is expected (pydantic would read ``true`` as 1) is an error."""

from __future__ import annotations

import collections.abc
import copy
import reprlib
import dataclasses
import difflib
import types
import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from ..errors import GrfdistError

__all__ = ["ConfigError", "RawConfig", "apply_overrides", "read_yaml", "read_yaml_lines", "set_dotted",
           "validate"]


class ConfigError(GrfdistError, ValueError):
    """A configuration problem, in one line that names the file, key or value."""


#: deepest nesting of mappings and lists a configuration may have
MAX_DEPTH = 64
#: most values a configuration may expand to (YAML aliases included)
MAX_NODES = 100_000
#: largest configuration file [bytes]
MAX_BYTES = 4_000_000


class _StrictLoader(yaml.SafeLoader):
    """Safe YAML loader that refuses duplicate keys and nesting deeper than MAX_DEPTH."""

    _depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nesting deeper than {MAX_DEPTH} levels",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:
                    continue  # an unhashable key: the base class says so
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {key!r} (first at line {first + 1})",
                        key_node.start_mark)
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


class RawConfig(dict):
    """A configuration mapping as read, with where it came from: ``source`` (the file,
    or "config") and ``lines`` (dotted key -> line number in the file)."""

    def __init__(self, data=(), source: str = "config", lines: dict | None = None):
        super().__init__(data)
        self.source = source
        self.lines = dict(lines or {})


def read_yaml(path: Path) -> dict:
    """The mapping in YAML file ``path``; syntax errors name the file, line and column."""
    return read_yaml_lines(path)[0]


def read_yaml_lines(path: Path) -> tuple[dict, dict[str, int]]:
    """The mapping in YAML file ``path`` and the line of every dotted key in it.
    Refused with one line: a missing file, a folder, a binary or non-UTF-8 file, YAML
    syntax errors (file:line:column), duplicate keys, nesting deeper than
    :data:`MAX_DEPTH`, more than :data:`MAX_NODES` values (alias bombs)."""
    path = Path(path)
    try:
        if path.is_dir():
            raise ConfigError(f"{path}: is a folder, not a configuration file")
        if not path.is_file():
            raise ConfigError(f"{path}: no such configuration file")
    except OSError as exc:  # e.g. a name too long for the file system
        text = str(path) if len(str(path)) <= 120 else f"{str(path)[:60]}...{str(path)[-40:]}"
        raise ConfigError(f"{text}: {exc.strerror or exc}") from None
    try:
        size = path.stat().st_size
        if size > MAX_BYTES:
            raise ConfigError(f"{path}: {size} bytes, too large for a configuration (at most {MAX_BYTES})")
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if b"\x00" in data:
        raise ConfigError(f"{path}: is a binary file, not a YAML configuration")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ConfigError(f"{path}:{line}: not UTF-8 text (byte 0x{data[exc.start]:02x}); "
                          "save the configuration as UTF-8") from None
    loader = _StrictLoader(text)
    try:
        node = loader.get_single_node()
        _count_values(node, path)
        raw = loader.construct_document(node) if node is not None else None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{where}: YAML syntax error: {problem}") from None
    except RecursionError:
        raise ConfigError(f"{path}: nesting too deep to read") from None
    finally:
        loader.dispose()
    if raw is None:
        raw = {}
    if not isinstance(raw, dict):
        raise ConfigError(f"{path}: the configuration must be a mapping of sections, got {type(raw).__name__}")
    return raw, _key_lines(node)


def _count_values(node, path: Path) -> None:
    """Refuse a document that expands (through aliases) to more than MAX_NODES values."""
    sizes: dict[int, int] = {}

    def size(n) -> int:
        if id(n) in sizes:
            return sizes[id(n)]
        sizes[id(n)] = 1  # a recursive alias counts once
        total = 1
        if isinstance(n, yaml.MappingNode):
            total += sum(size(k) + size(v) for k, v in n.value)
        elif isinstance(n, yaml.SequenceNode):
            total += sum(size(v) for v in n.value)
        if total > MAX_NODES:
            raise ConfigError(f"{path}: expands to more than {MAX_NODES} values (YAML aliases?); "
                              "not a configuration")
        sizes[id(n)] = total
        return total

    if node is not None:
        size(node)


def _key_lines(node, prefix: str = "", out: dict | None = None, depth: int = 0) -> dict[str, int]:
    """Dotted key (list items by index) -> 1-based line of every key under ``node``."""
    out = {} if out is None else out
    if depth > MAX_DEPTH or len(out) > MAX_NODES:
        return out
    if isinstance(node, yaml.MappingNode):
        items = [(k.value if isinstance(k, yaml.ScalarNode) else None, k, v) for k, v in node.value]
    elif isinstance(node, yaml.SequenceNode):
        items = [(str(i), v, v) for i, v in enumerate(node.value)]
    else:
        return out
    for key, key_node, value in items:
        if key is None:
            continue
        dotted = f"{prefix}.{key}" if prefix else str(key)
        out.setdefault(dotted, key_node.start_mark.line + 1)
        _key_lines(value, dotted, out, depth + 1)
    return out


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    """Set ``KEY=VALUE`` pairs into a copy of ``data``; KEY is a dotted path (list items
    by index, ``strategies.0.params.solver``), VALUE is read as YAML (typed)."""
    if isinstance(overrides, (str, bytes)) or not all(isinstance(item, str) for item in overrides):
        raise ConfigError(f"overrides must be a list of 'KEY=VALUE' strings, got {overrides!r}")
    for item in overrides:
        key, sep, raw = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE with a dotted KEY")
        try:
            value = yaml.load(raw, Loader=_StrictLoader) if raw.strip() else ""
        except (yaml.constructor.ConstructorError, yaml.composer.ComposerError) as exc:
            raise ConfigError(f"--set {key.strip()}: {exc.problem}") from None
        except yaml.YAMLError:  # not YAML: the text itself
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
    elif isinstance(node, dict):
        node[last] = value
    else:
        section = key.rsplit(".", 1)[0]
        raise ConfigError(f"--set {key}: {section} is not a section (it holds {reprlib.repr(node)})")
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
        raise ConfigError(f"--set {path}: {path.rsplit('.', 1)[0]} is not a section (it holds {reprlib.repr(node)})")
    if node.get(part) is None:
        node[part] = {}
    return node[part]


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
    errors = sorted(exc.errors(), key=lambda e: (any(str(p).startswith("literal[") for p in e["loc"]),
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
        else:
            got = err.get("input")
            shown = "" if isinstance(got, (dict, list)) else f" (got {got!r})"
            messages.append(f"{dotted}: {err['msg']}{shown}")
    more = f" (+{len(messages) - 1} more)" if len(messages) > 1 else ""
    where = f"{source}:{places[0]}" if places[0] else source
    return f"{where}: {context + ': ' if context else ''}{messages[0]}{more}"


def _is_branch_label(part) -> bool:
    """pydantic's names of union branches and validators in an error location."""
    return isinstance(part, str) and part.startswith(("literal[", "list[", "dict[", "function-"))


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
