"""One registry of named plug-ins, the same for strategies, solver backends and motion
sources.

A :class:`Registry` keeps a table of objects by name for one *kind* of plug-in. It

- refuses a name already taken by another object (:meth:`Registry.register`);
- answers an unknown name with an error that lists the known names and, when one is
  close, asks "did you mean ...?" (:meth:`Registry.lookup`); each registry raises its
  own error class (``StrategyError``, ``UnknownSolverError``, ``ConfigError``);
- resolves old names (:meth:`Registry.alias`) with a ``FutureWarning`` the first time
  each is used;
- loads the entry-point group of its kind on first use: each entry point names an
  object, handed to the registry's ``on_load`` (which registers it), or a module that
  registers its objects when imported. A third-party plug-in that fails to load is
  skipped with a warning, so it cannot break grfdist; a built-in one (an entry point
  into ``grfdist.`` itself) that fails is a broken installation and raises.
"""

from __future__ import annotations

import warnings
from importlib import metadata
from typing import Any, Callable, Generic, Iterable, TypeVar

from .errors import GrfdistError

__all__ = ["Registry", "RegistryError"]

T = TypeVar("T")


class RegistryError(GrfdistError, ValueError):
    """A name a registry does not know, or one it has already given to another object."""


def _describe(obj: Any) -> str:
    """Where ``obj`` comes from: ``module.Name`` of a class or function, else its type."""
    module, name = getattr(obj, "__module__", None), getattr(obj, "__qualname__", None)
    if isinstance(module, str) and isinstance(name, str):
        return f"{module}.{name}"
    return f"another {type(obj).__name__}"


def _built_in(ep: metadata.EntryPoint) -> bool:
    """Whether ``ep`` points into grfdist itself."""
    return ep.value.startswith("grfdist.")


class Registry(Generic[T]):
    """Objects of one kind of plug-in by name.

    ``kind``: what the entries are, in messages (``"strategy"``); ``plural``: its plural
    (default: ``kind`` + "s", "y" -> "ies"); ``group``: the entry-point group loaded on
    first use (None: none); ``on_load(obj)``: registers an object an entry point named
    (None: entry points name modules that register on import); ``error``: the class of
    the errors of unknown names; ``duplicate_error``: of a name taken twice (default:
    ``error``); ``usable(obj)``: whether an entry can be used here (an uninstalled
    solver cannot: it is neither listed nor found); ``missing`` / ``listed``: the
    words of the unknown-name message (``"unknown or uninstalled solver 'x'; installed
    solvers: ..."``); ``sort``: list names sorted (else in registration order);
    ``entries``: the table itself when a module publishes it (a dict, or a function
    returning the module's current dict, so that replacing the module's table is seen).
    """

    def __init__(self, kind: str, *, plural: str | None = None, group: str | None = None,
                 on_load: Callable[[Any], None] | None = None,
                 error: type[Exception] = RegistryError, duplicate_error: type[Exception] | None = None,
                 usable: Callable[[T], bool] | None = None, missing: str = "unknown",
                 listed: str = "known", sort: bool = False,
                 entries: dict[str, T] | Callable[[], dict[str, T]] | None = None):
        self.kind = kind
        self.plural = plural or (kind[:-1] + "ies" if kind.endswith("y") else kind + "s")
        self.group = group
        self.on_load = on_load
        self.error = error
        self.duplicate_error = duplicate_error or error
        self.usable = usable
        self.missing = missing
        self.listed = listed
        self.sort = sort
        self._table = entries if callable(entries) else None
        self._entries: dict[str, T] = {} if entries is None or callable(entries) else entries
        #: old name -> registered name
        self.aliases: dict[str, str] = {}
        #: old names already warned about (once each)
        self.warned_aliases: set[str] = set()
        self.loaded = group is None

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}, group={self.group!r}, {len(self.entries)} entries)"

    @property
    def entries(self) -> dict[str, T]:
        """The table, name -> object (without loading the entry points)."""
        return self._table() if self._table is not None else self._entries

    # -- filling ---------------------------------------------------------------------

    def register(self, name: str, obj: T) -> T:
        """Add ``obj`` under ``name``; the same object twice is fine, another object
        under a taken name is a ``duplicate_error``."""
        known = self.entries.get(name)
        if known is not None and known is not obj:
            raise self.duplicate_error(f"{self.kind} name {name!r} is already taken by {_describe(known)}")
        self.entries[name] = obj
        return obj

    def alias(self, old: str, new: str) -> None:
        """Let ``old`` resolve to ``new`` (a registered name), warning once."""
        self.aliases[old] = new

    def entry_points(self) -> Iterable[metadata.EntryPoint]:
        """The entry points of :attr:`group` (the hook the loader reads them from)."""
        return metadata.entry_points(group=self.group)

    def load_entry_points(self) -> None:
        """Load every entry point of :attr:`group` now (again, if it was loaded)."""
        self.loaded = True
        if self.group is None:
            return
        # the built-ins first: a plug-in taking a built-in's name is then the one refused
        for ep in sorted(self.entry_points(), key=lambda ep: not _built_in(ep)):
            try:
                obj = ep.load()
                if self.on_load is not None:
                    self.on_load(obj)
            except Exception as exc:
                if _built_in(ep):  # a broken install: say so
                    raise
                warnings.warn(f"could not load {self.kind} plug-in {ep.name!r} ({ep.value}): {exc}",
                              stacklevel=3)

    def _load(self) -> None:
        if not self.loaded:
            self.load_entry_points()

    # -- reading ---------------------------------------------------------------------

    def names(self, usable_only: bool = False) -> list[str]:
        """Registered names (only the usable ones with ``usable_only``)."""
        self._load()
        names = [name for name, obj in self.entries.items()
                 if not usable_only or self.usable is None or self.usable(obj)]
        return sorted(names) if self.sort else names

    def __contains__(self, name: object) -> bool:
        self._load()
        return name in self.entries

    def get(self, name: str, default: T | None = None) -> T | None:
        """The entry of ``name`` (registered or an alias, which warns once), else ``default``."""
        self._load()
        return self.entries.get(self._resolve(name, 1), default)

    def lookup(self, name: str, *, stacklevel: int = 1) -> T:
        """The usable entry of ``name``; an unknown name raises :meth:`unknown`. An alias
        warns once, attributed as ``warnings.warn(stacklevel=...)`` would from the caller."""
        self._load()
        if not isinstance(name, str):
            raise self.error(f"a {self.kind} name must be a string, got {type(name).__name__} {name!r}; "
                             f"{self._listing()}")
        obj = self.entries.get(self._resolve(name, stacklevel))
        if obj is None or (self.usable is not None and not self.usable(obj)):
            raise self.unknown(name)
        return obj

    def unknown(self, name: object, hint: bool = True) -> Exception:
        """The error of an unknown ``name``: what it is not, the usable names, and the
        closest of them with ``hint``."""
        import difflib

        close = difflib.get_close_matches(str(name), self.names(usable_only=True), n=1) if hint else []
        guess = f" (did you mean {close[0]!r}?)" if close else ""
        return self.error(f"{self.missing} {self.kind} {name!r}{guess}; {self._listing()}")

    def _listing(self) -> str:
        return f"{self.listed} {self.plural}: {', '.join(self.names(usable_only=True)) or 'none'}"

    def _resolve(self, name: str, stacklevel: int) -> str:
        """``name``, or the registered name of an alias (warning the first time;
        ``stacklevel`` counted from the caller of :meth:`lookup` or :meth:`get`)."""
        if name in self.aliases and name not in self.entries:
            new = self.aliases[name]
            if name not in self.warned_aliases:
                self.warned_aliases.add(name)
                warnings.warn(f"{self.kind} name {name!r} is deprecated, use {new!r}",
                              FutureWarning, stacklevel=stacklevel + 2)
            return new
        return name
