"""One problem, several strategies: the solve loop every run shares.

Generated motions and recorded trials alike go through :func:`solve_each`: each
:class:`StrategyEntry` (a label, a registered name and its parameters) is solved on the
same :class:`~grfdist.problem.Problem`; a strategy that cannot handle the problem's
number of contacts is *skipped* with the reason, one that raises (any ``Exception``, and
``SystemExit`` or another ``BaseException`` from a plug-in; not KeyboardInterrupt nor the
command line's SIGTERM) is *failed* with ``"ExceptionType: message"`` on one line,
and the others are still solved. Each solution carries its entry's label in
``solution.strategy``, so two entries of one strategy with different parameters stay
apart in every table.
"""

from __future__ import annotations

import logging
from typing import Callable, Iterable, NamedTuple

from .problem import Problem
from .registry import available_strategies, get_strategy, strategy_class
from .solution import Solution

__all__ = ["Solved", "StrategyEntry", "entry_label", "solve_each", "strategy_entries"]

log = logging.getLogger("grfdist")


class StrategyEntry(NamedTuple):
    """One strategy to run: its ``label`` in the tables, registry ``name`` and ``params``."""

    label: str
    name: str
    params: dict


class Solved(NamedTuple):
    """What :func:`solve_each` returns: the solutions (labelled, in entry order), the
    entries skipped (label -> reason) and those that raised (label -> one line)."""

    solutions: list[Solution]
    skipped: dict[str, str]
    failed: dict[str, str]


def entry_label(name: str, params: dict) -> str:
    """The default label of ``name`` with ``params``: ``name(k1=v1, k2=v2)`` (keys sorted),
    the bare name without parameters."""
    if not params:
        return name
    return name + "(" + ", ".join(f"{k}={v}" for k, v in sorted(params.items())) + ")"


def strategy_entries(spec: Iterable | str | None = None) -> list[StrategyEntry]:
    """The entries of ``spec``: None or ``"all"`` (every registered strategy, by name), or
    items that are a name, a ``(name, params)`` pair, a ``(name, params, label)`` triple
    (an empty label: :func:`entry_label`) or a :class:`StrategyEntry`."""
    if spec is None or (isinstance(spec, str) and spec == "all"):
        return [StrategyEntry(name, name, {}) for name in available_strategies()]
    if isinstance(spec, str):
        raise TypeError(f"strategies must be 'all' or a list of entries, got the string {spec!r}")
    entries = []
    for item in spec:
        if isinstance(item, StrategyEntry):
            entries.append(item)
        elif isinstance(item, str):
            entries.append(StrategyEntry(item, item, {}))
        else:
            name, params, *label = item
            params = dict(params)
            entries.append(StrategyEntry(label[0] if label and label[0] else entry_label(name, params),
                                         name, params))
    return entries


def _interruption(exc: BaseException) -> bool:
    """Ctrl-C, a generator's close, and the SystemExit the command line raises on SIGTERM
    stop the run; any other BaseException of a strategy is its failure."""
    import signal
    return isinstance(exc, (KeyboardInterrupt, GeneratorExit)) or (
        isinstance(exc, SystemExit) and exc.code == 128 + signal.SIGTERM)


def _one_line(exc: BaseException) -> str:
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if str(exc).strip() else f"{type(exc).__name__} (no message)"


def solve_each(problem: Problem, entries: Iterable[StrategyEntry],
               on_entry: Callable[[str], None] | None = None) -> Solved:
    """Solve ``problem`` with every entry (``on_entry(label)`` is called before each, e.g.
    for a progress bar). Skips and failures are returned, never raised: the caller decides
    whether a run with no solution is an error. ``KeyboardInterrupt`` is not caught."""
    solutions, skipped, failed = [], {}, {}
    for label, name, params in entries:
        cls = strategy_class(name)
        if not cls.supports(problem.n_contacts):
            skipped[label] = (f"handles at most {cls.max_contacts} contacts, the problem has "
                              f"{problem.n_contacts}")
            log.warning("skipping %s: %s", label, skipped[label])
            continue
        if on_entry is not None:
            on_entry(label)
        try:
            solution = get_strategy(name, **params).solve(problem)
        except BaseException as exc:  # a failing plug-in must not lose the others
            if _interruption(exc):
                raise
            failed[label] = _one_line(exc)
            log.info("strategy %s failed: %s", label, failed[label])
            continue
        solution.strategy = label
        solutions.append(solution)
        log.debug("%s: %.2f us per sample", label, solution.us_per_sample)
    return Solved(solutions, skipped, failed)
