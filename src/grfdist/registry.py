"""The strategy registry.

Every strategy, built-in or third-party, is published under the entry-point group
``grfdist.strategies`` (each entry point names a :class:`~grfdist.strategy.Strategy`
subclass, or a module that registers its strategies on import); grfdist's own
``pyproject.toml`` lists the built-ins there, so the registry never imports the
strategies package. :func:`register` adds a class in-process (a class decorator).
A class may list old names in ``aliases``: they still resolve, with a warning once.
"""

from __future__ import annotations

import difflib
import inspect
import warnings
from importlib import metadata

from .problem import Problem, ProblemError
from .solution import Solution
from .strategy import Strategy, StrategyError

__all__ = ["available_strategies", "get_strategy", "register", "solve", "strategy_class"]

ENTRY_POINT_GROUP = "grfdist.strategies"

_REGISTRY: dict[str, type[Strategy]] = {}
_ALIASES: dict[str, str] = {}  # old name -> registered name
_warned_aliases: set[str] = set()
_plugins_loaded = False


def register(cls: type[Strategy]) -> type[Strategy]:
    """Class decorator: add a Strategy subclass to the registry under ``cls.name``."""
    if not (inspect.isclass(cls) and issubclass(cls, Strategy)):
        raise TypeError(f"only Strategy subclasses can be registered, got {cls!r}")
    if not cls.name:
        raise TypeError(f"{cls.__name__} has no registry name")
    known = _REGISTRY.get(cls.name)
    if known is not None and known is not cls:
        raise StrategyError(f"strategy name {cls.name!r} is already taken by "
                            f"{known.__module__}.{known.__qualname__}")
    _REGISTRY[cls.name] = cls
    for alias in getattr(cls, "aliases", ()):
        _ALIASES[alias] = cls.name
    return cls


def _load_plugins() -> None:
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            obj = ep.load()
        except Exception as exc:
            if ep.value.startswith("grfdist."):  # a built-in: a broken install, say so
                raise
            # a broken plug-in must not break grfdist
            warnings.warn(f"could not load strategy plug-in {ep.name!r} ({ep.value}): {exc}",
                          stacklevel=2)
            continue
        if inspect.isclass(obj) and issubclass(obj, Strategy):
            register(obj)


def available_strategies() -> list[str]:
    """Names of all registered strategies, sorted."""
    _load_plugins()
    return sorted(_REGISTRY)


def strategy_class(name: str) -> type[Strategy]:
    """The registered class of ``name``; an unknown name lists the known ones."""
    _load_plugins()
    if not isinstance(name, str):
        raise StrategyError(f"a strategy name must be a string, got {type(name).__name__} {name!r}; "
                            f"known strategies: {', '.join(sorted(_REGISTRY))}")
    if name in _ALIASES and name not in _REGISTRY:
        if name not in _warned_aliases:
            _warned_aliases.add(name)
            warnings.warn(f"strategy name {name!r} is deprecated, use {_ALIASES[name]!r}",
                          FutureWarning, stacklevel=3)
        name = _ALIASES[name]
    try:
        return _REGISTRY[name]
    except KeyError:
        close = difflib.get_close_matches(str(name), _REGISTRY, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise StrategyError(f"unknown strategy {name!r}{hint}; known strategies: "
                            f"{', '.join(sorted(_REGISTRY))}") from None


def get_strategy(name: str, **params) -> Strategy:
    """An instance of strategy ``name`` with ``params``; unknown parameters are an
    error that lists the strategy's parameters."""
    cls = strategy_class(name)
    allowed = cls.parameters()
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        listing = ", ".join(f"{k}={v!r}" for k, v in allowed.items()) or "none"
        raise StrategyError(f"strategy {name!r} has no parameter {', '.join(map(repr, unknown))}; "
                            f"its parameters (with defaults): {listing}")
    try:
        return cls(**params)
    except StrategyError:
        raise
    except (TypeError, ValueError) as exc:  # a constructor that checks its own arguments
        raise StrategyError(f"strategy {name!r}: parameters {params!r} rejected: {exc}") from None


def solve(problem: Problem, strategy: str | Strategy, **params) -> Solution:
    """Solve ``problem`` with ``strategy`` (a registered name, or an instance)."""
    if not isinstance(problem, Problem):
        raise ProblemError(f"solve() needs a grfdist Problem (Problem.from_arrays or "
                           f"Problem.from_wrench), got {type(problem).__name__}")
    if isinstance(strategy, Strategy):
        if params:
            raise StrategyError("pass parameters either to the strategy instance or to solve(), not both")
        return strategy.solve(problem)
    return get_strategy(strategy, **params).solve(problem)
