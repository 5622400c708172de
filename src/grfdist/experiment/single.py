"""One run of a generated motion: a validated config -> a Problem -> every configured
strategy -> the summary and per-sample tables (and, when writing, the result folder).

Strategies are isolated: one that raises is recorded as failed (its summary row has
``status`` ``failed`` and the exception in ``error``; the others' rows say ``solved``)
and the others are still solved and reported."""

from __future__ import annotations

import logging
import time
from ..metrics import summary_table
from ..problem import Problem
from ..comparison import Solved, StrategyEntry, solve_each, strategy_entries
from .config import ExperimentConfig
from .guards import check_memory, demand_warnings
from .output import check_target
from .run_writer import write_run
from .results import Result, RunError, RunFailure, progress_bar
from .tables import samples_table, summary_with_failures

__all__ = ["Solved", "config_entries", "run_single", "solve_all"]

log = logging.getLogger("grfdist")


def run_single(cfg: ExperimentConfig, *, out_dir=None, write=True, progress=False) -> Result:
    """One run of a config without a sweep section."""
    start = time.perf_counter()
    timings: dict[str, float] = {}
    if cfg.data is not None:
        raise RunError("run_single needs a 'motion' section; recorded data go through run_validation")
    if write:  # refuse a target it may not write, and a motion too large, before any work
        out_dir = check_target(out_dir if out_dir is not None else cfg.output_dir(), "run")
    check_memory(cfg, table_in_memory=not write)  # a written run streams its samples table
    try:
        problem = cfg.motion.build(cfg.robot, cfg.contacts)
    except (ValueError, ImportError, RuntimeError) as exc:  # RuntimeError: e.g. IK that diverges
        raise RunError(f"motion ({cfg.motion.source}): {exc}") from None
    timings["motion"] = time.perf_counter() - start
    if write and cfg.output.opensim:  # before any solving, not after all of it
        missing = [name for name in problem.names if name not in cfg.output.opensim_bodies]
        if missing:
            raise RunError(f"output.opensim_bodies has no body for contact(s) {missing} of the "
                           f"motion (its contacts: {list(problem.names)}); add them, e.g. "
                           f"--set output.opensim_bodies.{missing[0]}=<body>")
    log.info("%s: %d samples, %d contacts from the %s source", cfg.name, problem.n_samples,
             problem.n_contacts, cfg.motion.source)
    plan = getattr(cfg.motion, "plan", None)  # a motion source need not have a footstep plan
    notes = demand_warnings(problem, getattr(plan, "step_length", None), cfg.robot.com_height)
    for note in notes:
        log.warning("%s: %s", cfg.name, note)

    solved = solve_all(cfg, problem, progress=progress)
    solutions = solved.solutions
    timings["strategies"] = time.perf_counter() - start - timings["motion"]
    tol, load_share = cfg.metrics.tolerance(), cfg.metrics.load_share
    summary = summary_with_failures(summary_table(problem, solutions, tol, load_share), solved.failed)
    # the long table: streamed into the result folder when writing (Result.samples then
    # reads it back on demand), else built in memory
    samples = (samples_table(problem, solutions, tol, load_share)
               if cfg.output.samples and solutions and not write else None)
    result = Result(cfg, summary, samples, problem, solutions, solved.skipped, solved.failed,
                    timings=timings, warnings=notes)
    if write:
        result.out_dir = out_dir
        write_run(result, start)
        if cfg.output.samples and solutions:
            result.samples_file = result.out_dir / "samples.parquet"
    timings["total"] = time.perf_counter() - start
    return result


def config_entries(cfg: ExperimentConfig) -> list[StrategyEntry]:
    """The config's strategies as :class:`~grfdist.comparison.StrategyEntry` (``all``: every
    registered strategy), labels as the tables show them."""
    if cfg.strategies == "all":
        return strategy_entries("all")
    return [StrategyEntry(e.display_name, e.name, dict(e.params)) for e in cfg.strategies]


def solve_all(cfg: ExperimentConfig, problem: Problem, progress: bool = False) -> Solved:
    """Solve ``problem`` with each configured strategy (:func:`grfdist.comparison.solve_each`:
    skips and failures isolated). A RunError only when no strategy handles the problem at
    all, or every one that does failed."""
    bar = progress_bar(config_entries(cfg), progress, "strategies")  # advances as it is read
    solved = solve_each(problem, bar, on_entry=getattr(bar, "set_postfix_str", None))
    for solution in solved.solutions:
        log.info("%s: %.2f us per sample, %s", solution.strategy, solution.us_per_sample,
                 {k: v for k, v in solution.status_counts().items() if v})
    if not solved.solutions:
        if solved.failed:
            raise RunFailure("every strategy failed: " + "; ".join(
                f"{k!r}: {v}" for k, v in solved.failed.items()))
        raise RunError(f"no configured strategy handles {problem.n_contacts} contacts")
    return solved
