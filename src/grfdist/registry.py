"""The strategy registry.

Every strategy, built-in or third-party, is published under the entry-point group
``grfdist.strategies`` (each entry point names a :class:`~grfdist.strategy.Strategy`
subclass, or a module that registers its strategies on import); grfdist's own
``pyproject.toml`` lists the built-ins there, so the registry never imports the
strategies package. :func:`register` adds a class in-process (a class decorator). The
table is a :class:`grfdist.plugins.Registry`, :data:`STRATEGIES`.
A class may list old names in ``aliases``: they still resolve, with a warning once.
"""

from __future__ import annotations

import inspect

from .plugins import Registry
from .problem import Problem, ProblemError
from .solution import Solution
from .strategy import Strategy, StrategyError

__all__ = ["available_strategies", "get_strategy", "register", "solve", "strategy_class"]

ENTRY_POINT_GROUP = "grfdist.strategies"


def _register_loaded(obj) -> None:
    if inspect.isclass(obj) and issubclass(obj, Strategy):
        register(obj)  # else a module that registered its strategies on import


#: the registry itself (:class:`grfdist.plugins.Registry`)
STRATEGIES: Registry[type[Strategy]] = Registry(
    "strategy", group=ENTRY_POINT_GROUP, on_load=_register_loaded, error=StrategyError, sort=True)
_REGISTRY = STRATEGIES.entries  # the table, by name
_ALIASES = STRATEGIES.aliases  # old name -> registered name
_warned_aliases = STRATEGIES.warned_aliases


def register(cls: type[Strategy]) -> type[Strategy]:
    """Class decorator: add a Strategy subclass to the registry under ``cls.name``."""
    if not (inspect.isclass(cls) and issubclass(cls, Strategy)):
        raise TypeError(f"only Strategy subclasses can be registered, got {cls!r}")
    if not cls.name:
        raise TypeError(f"{cls.__name__} has no registry name")
    STRATEGIES.register(cls.name, cls)
    for alias in getattr(cls, "aliases", ()):
        STRATEGIES.alias(alias, cls.name)
    return cls


def available_strategies() -> list[str]:
    """Names of all registered strategies, sorted."""
    return STRATEGIES.names()


def strategy_class(name: str) -> type[Strategy]:
    """The registered class of ``name``; an unknown name lists the known ones."""
    return STRATEGIES.lookup(name, stacklevel=3)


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
