"""One run of a generated motion: a validated config -> a Problem -> every configured
strategy -> the summary and per-sample tables (and, when writing, the result folder)."""

from __future__ import annotations

import logging
import time

from ..metrics import summary_table
from ..problem import Problem
from ..registry import available_strategies, get_strategy, strategy_class
from .config import ExperimentConfig
from .guards import check_memory, demand_warnings
from .output import check_target
from .report import write_run
from .results import Result, RunError, progress_bar
from .tables import samples_table

__all__ = ["run_single", "solve_all"]

log = logging.getLogger("grfdist")


def run_single(cfg: ExperimentConfig, *, out_dir=None, write=True, progress=False) -> Result:
    """One run of a config without a sweep section."""
    start = time.perf_counter()
    timings: dict[str, float] = {}
    if cfg.data is not None:
        raise RunError("run_single needs a 'motion' section; recorded data go through run_validation")
    if write:  # refuse a target it may not write, and a motion too large, before any work
        out_dir = check_target(out_dir if out_dir is not None else cfg.output_dir(), "run")
    check_memory(cfg)
    try:
        problem = cfg.motion.build(cfg.robot, cfg.contacts)
    except (ValueError, ImportError, RuntimeError) as exc:  # RuntimeError: e.g. IK that diverges
        raise RunError(f"motion ({cfg.motion.source}): {exc}") from None
    timings["motion"] = time.perf_counter() - start
    log.info("%s: %d samples, %d contacts from the %s source", cfg.name, problem.n_samples,
             problem.n_contacts, cfg.motion.source)
    notes = demand_warnings(problem, cfg.motion.plan.step_length, cfg.robot.com_height)
    for note in notes:
        log.warning("%s: %s", cfg.name, note)

    solutions, skipped = solve_all(cfg, problem, progress=progress)
    timings["strategies"] = time.perf_counter() - start - timings["motion"]
    tol = cfg.metrics.tolerance()
    summary = summary_table(problem, solutions, tol)
    samples = samples_table(problem, solutions) if cfg.output.samples else None
    result = Result(cfg, summary, samples, problem, solutions, skipped, timings=timings, warnings=notes)
    if write:
        result.out_dir = out_dir
        write_run(result, start)
    timings["total"] = time.perf_counter() - start
    return result


def solve_all(cfg: ExperimentConfig, problem: Problem, progress: bool = False):
    """Solve ``problem`` with each configured strategy; strategies that cannot handle
    the problem's number of contacts are skipped with a message. Returns
    ``(solutions, skipped)`` with ``skipped`` mapping labels to the reason."""
    if cfg.strategies == "all":
        entries = [(name, name, {}) for name in available_strategies()]
    else:
        entries = [(e.display_name, e.name, e.params) for e in cfg.strategies]
    solutions, skipped = [], {}
    bar = progress_bar(entries, progress, "strategies")
    for label, name, params in bar:
        cls = strategy_class(name)
        if not cls.supports(problem.n_contacts):
            skipped[label] = (f"handles at most {cls.max_contacts} contacts, the problem has "
                              f"{problem.n_contacts}")
            log.warning("skipping %s: %s", label, skipped[label])
            continue
        if hasattr(bar, "set_postfix_str"):
            bar.set_postfix_str(label)
        try:
            solution = get_strategy(name, **params).solve(problem)
        except Exception as exc:
            raise RunError(f"strategy {label!r} failed: {type(exc).__name__}: {exc}") from exc
        solution.strategy = label
        solutions.append(solution)
        log.info("%s: %.2f us per sample, %s", label, solution.us_per_sample,
                 {k: v for k, v in solution.status_counts().items() if v})
    if not solutions:
        raise RunError(f"no configured strategy handles {problem.n_contacts} contacts")
    return solutions, skipped
