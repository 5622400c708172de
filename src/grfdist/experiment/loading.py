"""Reading experiment configurations: YAML with line-numbered syntax errors, dotted
``KEY=VALUE`` overrides (:mod:`.config_errors` turns validation errors into one line).

The YAML reader is strict: a binary or non-UTF-8 file, a duplicate key, nesting deeper
than :data:`MAX_DEPTH` levels, more than :data:`MAX_NODES` values once aliases are
expanded, or a file above :data:`MAX_BYTES` is refused, and a YAML boolean where a
number is expected (pydantic would read ``true`` as 1) is an error. A number in
exponent form without a dot (``5e-3``) is a float, as in YAML 1.2 (YAML 1.1 reads it as
text)."""

from __future__ import annotations

import copy
import re
import reprlib
from pathlib import Path

import yaml

from ..errors import GrfdistError

__all__ = ["ConfigError", "RawConfig", "apply_overrides", "read_yaml", "read_yaml_lines", "set_dotted"]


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

    def construct_yaml_int(self, node):
        """Digits with a leading zero (``007``, ``02014001``) are identifiers, kept as
        written (YAML 1.1 would read them as octal or drop the zeros)."""
        text = str(node.value)
        if re.fullmatch(r"0[0-9_]+", text):
            return text
        return super().construct_yaml_int(node)


_StrictLoader.add_constructor("tag:yaml.org,2002:int", _StrictLoader.construct_yaml_int)
# ``5e-3``, ``1E9``: floats in YAML 1.2 and in every configuration writer's habit, but
# text to YAML 1.1 (which wants a dot), which some fields coerce and others refuse
_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"),
                                    list("-+0123456789"))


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
            if path.exists():  # a pipe, a socket, a device: reading it could block
                raise ConfigError(f"{path}: is not a regular file, not a configuration file")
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
