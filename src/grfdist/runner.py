"""The experiment runner: a validated config -> a Problem -> every strategy -> tables,
figures, a report and a manifest in one result folder (written atomically)."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import yaml

from .config import ExperimentConfig, load_config
from .config_loading import ConfigError
from .metrics import SUMMARY_COLUMNS, summary_table
from .problem import Problem
from .registry import available_strategies, get_strategy, strategy_class
from .solution import Solution
from .tables import samples_table

__all__ = ["Result", "RunError", "run_experiment", "solve_all"]

log = logging.getLogger("grfdist")


class RunError(RuntimeError):
    """An experiment could not run (one line that says which part failed and why)."""


@dataclass
class Result:
    """What a run produced: the summary (one row per strategy, or per strategy and sweep
    point), the long per-sample table (None for sweeps or when not kept), the solved
    problem and solutions (single runs), where it was written, and timings [s]."""

    config: ExperimentConfig
    summary: pd.DataFrame
    samples: pd.DataFrame | None = None
    problem: Problem | None = None
    solutions: list[Solution] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    out_dir: Path | None = None
    timings: dict[str, float] = field(default_factory=dict)


def run_experiment(config=None, *, overrides=(), out_dir: str | Path | None = None,
                   write: bool = True, progress: bool = False) -> Result:
    """Run an experiment. ``config``: a YAML path (None: ``configs/default.yaml``), a
    mapping or an :class:`ExperimentConfig`; ``overrides``: ``KEY=VALUE`` strings;
    ``out_dir`` replaces ``output.dir``; ``write=False`` keeps everything in memory."""
    cfg, raw = load_config(config, overrides)
    if cfg.sweep is not None:
        from .sweep import run_sweep
        return run_sweep(cfg, raw, out_dir=out_dir, write=write, progress=progress)
    if cfg.data is not None:
        return run_validation(cfg, out_dir=out_dir, write=write)
    return run_single(cfg, out_dir=out_dir, write=write, progress=progress)


def run_validation(cfg: ExperimentConfig, *, out_dir=None, write=True) -> Result:
    """Score the configured strategies against recorded trials (``cfg.data``): writes
    ``validation.csv``, ``validation_summary.csv`` / ``.md``, a figure per trial,
    ``config.yaml`` and ``manifest.json``."""
    from .human.validation import CITATION, validate, write_validation
    from .output import atomic_folder, environment_versions, git_commit, write_json
    start = time.perf_counter()
    data = cfg.data
    strategies = None if cfg.strategies == "all" else [(e.name, e.params) for e in cfg.strategies]
    try:
        folder = data.folder()
        trials = None if data.trials is None else [folder / t for t in data.trials]
        outcome = validate(folder, strategies, oracle=data.oracle, settings=data.lab_settings(),
                           threshold=data.threshold, trials=trials, margin=data.margin)
    except (ValueError, OSError) as exc:
        raise RunError(f"data: {exc}") from None
    for note in outcome.notes:
        log.warning("%s", note)
    result = Result(cfg, outcome.summary, samples=outcome.validation,
                    timings={"validation": time.perf_counter() - start})
    if write:
        result.out_dir = Path(out_dir) if out_dir is not None else cfg.output_dir()
        with atomic_folder(result.out_dir) as staging:
            write_validation(outcome, staging, figures=cfg.output.figures)
            (staging / "config.yaml").write_text(config_yaml(cfg))
            result.timings["total"] = time.perf_counter() - start
            write_json(staging / "manifest.json", {
                "experiment": cfg.name, "config": cfg.model_dump(mode="json"),
                "data": str(folder), "citation": CITATION, "notes": outcome.notes,
                "versions": environment_versions(), "git_commit": git_commit(),
                "timings_s": result.timings})
    return result


def run_single(cfg: ExperimentConfig, *, out_dir=None, write=True, progress=False) -> Result:
    """One run of a config without a sweep section."""
    start = time.perf_counter()
    timings: dict[str, float] = {}
    if cfg.data is not None:
        raise RunError("run_single needs a 'motion' section; recorded data go through run_validation")
    try:
        problem = cfg.motion.build(cfg.robot, cfg.contacts)
    except (ValueError, ImportError) as exc:
        raise RunError(f"motion ({cfg.motion.source}): {exc}") from None
    timings["motion"] = time.perf_counter() - start
    log.info("%s: %d samples, %d contacts from the %s source", cfg.name, problem.n_samples,
             problem.n_contacts, cfg.motion.source)

    solutions, skipped = solve_all(cfg, problem, progress=progress)
    timings["strategies"] = time.perf_counter() - start - timings["motion"]
    tol = cfg.metrics.tolerance()
    summary = summary_table(problem, solutions, tol)
    samples = samples_table(problem, solutions) if cfg.output.samples else None
    result = Result(cfg, summary, samples, problem, solutions, skipped, timings=timings)
    if write:
        result.out_dir = Path(out_dir) if out_dir is not None else cfg.output_dir()
        from .report import write_run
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


def progress_bar(items, enabled: bool, unit: str):
    """``items`` wrapped in a tqdm progress bar when ``enabled``."""
    if not enabled:
        return items
    from tqdm.auto import tqdm
    return tqdm(items, unit=unit[:-1] if unit.endswith("s") else unit, leave=False)


def config_yaml(cfg: ExperimentConfig) -> str:
    """The resolved configuration as YAML."""
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)


__all__ += ["ConfigError", "SUMMARY_COLUMNS", "config_yaml"]
