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
    """Class decorator: add a Strategy subclass to the registry under ``cls.name``.

    Parameters
    ----------
    cls : type[Strategy]
        The strategy class; its ``name`` is the registry name, its ``aliases`` old names.

    Returns
    -------
    type[Strategy]
        ``cls`` itself, so the decorator leaves the class unchanged.

    Raises
    ------
    TypeError
        ``cls`` is not a Strategy subclass or has no ``name``.
    StrategyError
        The name is taken by another class.
    """
    if not (inspect.isclass(cls) and issubclass(cls, Strategy)):
        raise TypeError(f"only Strategy subclasses can be registered, got {cls!r}")
    if not cls.name:
        raise TypeError(f"{cls.__name__} has no registry name")
    STRATEGIES.register(cls.name, cls)
    for alias in getattr(cls, "aliases", ()):
        STRATEGIES.alias(alias, cls.name)
    return cls


def available_strategies() -> list[str]:
    """Names of all registered strategies, sorted.

    Returns
    -------
    list[str]
        The built-in strategies and the plug-ins of the ``grfdist.strategies``
        entry-point group.
    """
    return STRATEGIES.names()


def strategy_class(name: str) -> type[Strategy]:
    """The registered class of ``name`` (an old name in a class's ``aliases`` warns once).

    Parameters
    ----------
    name : str
        A registry name, e.g. ``"min_norm"``.

    Returns
    -------
    type[Strategy]

    Raises
    ------
    StrategyError
        An unknown name; the message suggests the closest and lists the known ones.
    """
    return STRATEGIES.lookup(name, stacklevel=3)


def get_strategy(name: str, **params) -> Strategy:
    """An instance of strategy ``name`` with ``params``.

    Parameters
    ----------
    name : str
        A registry name (see :func:`available_strategies`).
    **params
        The strategy's keyword parameters (``grfdist strategies`` lists them with their
        defaults), checked against their annotations.

    Returns
    -------
    Strategy

    Raises
    ------
    StrategyError
        An unknown name, an unknown parameter (the message lists the strategy's
        parameters) or a value the strategy rejects.
    """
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
    """Solve ``problem`` with ``strategy``.

    Parameters
    ----------
    problem : Problem
        The trajectory (:meth:`Problem.from_arrays`, :meth:`Problem.from_wrench`).
    strategy : str or Strategy
        A registered name, or an instance (then no ``params``).
    **params
        Parameters of a strategy given by name.

    Returns
    -------
    Solution
        Forces, CoPs and free moments (T, N, 3), per-sample status, timing.

    Raises
    ------
    ProblemError
        ``problem`` is not a Problem.
    StrategyError
        An unknown strategy or parameter, or parameters given with an instance.
    """
    if not isinstance(problem, Problem):
        raise ProblemError(f"solve() needs a grfdist Problem (Problem.from_arrays or "
                           f"Problem.from_wrench), got {type(problem).__name__}")
    if isinstance(strategy, Strategy):
        if params:
            raise StrategyError("pass parameters either to the strategy instance or to solve(), not both")
        return strategy.solve(problem)
    return get_strategy(strategy, **params).solve(problem)
