"""A validation run over recorded trials: score the configured strategies against the
force plates (:func:`grfdist.human.validation.validate`) and write ``validation.csv``,
``validation_summary.csv`` / ``.md``, a figure per trial, ``config.yaml`` and
``manifest.json`` into one result folder (written atomically)."""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..human.validation import SUMMARY_COLUMNS, ValidationResult, validate
from .config import ExperimentConfig, config_yaml
from .output import atomic_folder, environment_versions, git_commit, write_json
from .results import Result, RunError
from .tables import markdown_table

__all__ = ["run_validation", "write_validation"]

log = logging.getLogger("grfdist")


def run_validation(cfg: ExperimentConfig, *, out_dir=None, write=True) -> Result:
    """Score the configured strategies against recorded trials (``cfg.data``): writes
    ``validation.csv`` (excluded trials as rows with their reason in ``error``),
    ``validation_summary.csv`` / ``.md``, a figure per scored window,
    ``validation_excluded.csv``, ``config.yaml`` and ``manifest.json`` (with the
    data's ``citation``, the notes and the exclusions)."""
    start = time.perf_counter()
    data = cfg.data
    strategies = None if cfg.strategies == "all" else [(e.name, e.params) for e in cfg.strategies]
    try:
        folder = data.folder()
        outcome = validate(folder, strategies, oracle=data.oracle, settings=data.lab_settings(),
                           masses=data.subject_masses(folder), threshold=data.threshold,
                           trials=data.trial_specs(folder), margin=data.margin,
                           windows=data.windows, forces=data.forces, mass=data.mass,
                           citation=data.citation)
    except (ValueError, OSError) as exc:
        raise RunError(f"data: {exc}") from None
    for note in outcome.notes:
        log.warning("%s", note)
    for text in outcome.skipped:
        log.debug("%s", text)
    scored = outcome.summary["windows"].max() if len(outcome.summary) else 0
    log.info("scored %d windows of %d trials; %d trials excluded; %d double supports skipped "
             "(cut by the recording's ends or not on the plates: manifest.json)",
             scored, outcome.summary["trials"].max() if len(outcome.summary) else 0,
             len({(e.trial, e.file) for e in outcome.excluded if e.window < 0}),
             len(outcome.skipped))
    for trace in outcome.traces.values():
        trace["citation"] = data.citation
    result = Result(cfg, outcome.summary, samples=outcome.validation,
                    timings={"validation": time.perf_counter() - start})
    if write:
        result.out_dir = Path(out_dir) if out_dir is not None else cfg.output_dir()
        excluded = pd.DataFrame([dataclasses.asdict(e) for e in outcome.excluded],
                                columns=["trial", "subject", "file", "reason", "window"])
        with atomic_folder(result.out_dir) as staging:
            write_validation(outcome, staging, figures=cfg.output.figures)
            excluded.to_csv(staging / "validation_excluded.csv", index=False)
            (staging / "config.yaml").write_text(config_yaml(cfg))
            result.timings["total"] = time.perf_counter() - start
            write_json(staging / "manifest.json", {
                "experiment": cfg.name, "config": cfg.model_dump(mode="json"),
                "data": str(folder), "citation": data.citation, "notes": outcome.notes,
                "excluded": [e.message() for e in outcome.excluded],
                "skipped_windows": outcome.skipped,
                "versions": environment_versions(), "git_commit": git_commit(),
                "timings_s": result.timings})
    return result


def _markdown(summary: pd.DataFrame, support: str, citation: str | None = None) -> str:
    cols = SUMMARY_COLUMNS + ["vertical_rmse_bw_median", "free_moment_rmse_mean", "failed_trials"]
    return "\n".join([
        f"# Validation against measured double support ({support})", "",
        *([f"Data: {citation}", ""] if citation else []),
        "Errors over the measured double support (both plates > 20 N); RMSE in % body "
        "weight, CoP error in mm, free moment RMSE in N m; mean over trials unless named.",
        "", markdown_table(summary[cols])]) + "\n"


def _figure(name: str, trace: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    feet = trace["feet"]
    fig, axes = plt.subplots(1, len(feet), figsize=(5 * len(feet), 3.6), sharey=True)
    t = trace["time"]
    window = trace["window"]
    bw = trace["weight"]
    for k, (ax, foot) in enumerate(zip(np.atleast_1d(axes), feet)):
        if window.any():
            ax.axvspan(t[window][0], t[window][-1], color="0.9", label="measured double support")
        ax.plot(t, trace["measured"][:, k] / bw, color="k", lw=2.0, label="measured")
        for label, fz in trace["predicted"].items():
            ax.plot(t, fz[:, k] / bw, lw=1.0, label=label)
        if window.any():
            ax.set_xlim(t[window][0] - 0.1, t[window][-1] + 0.1)
        ax.set_title(f"{name}: foot {foot}")
        ax.set_xlabel("time [s]")
        if k == 0:
            ax.set_ylabel("vertical force [body weight]")
    np.atleast_1d(axes)[-1].legend(fontsize=6, loc="best")
    fig.text(0.01, 0.01, "Data: Schreiber & Moissenet 2019, Sci. Data 6:111", fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_validation(result: ValidationResult, out_dir, figures: bool = True) -> Path:
    """Write ``validation.csv``, ``validation_summary.csv``, ``validation_summary.md``
    and (``figures``) ``<trial>_vertical.png`` into ``out_dir``; returns ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result.validation.to_csv(out / "validation.csv", index=False)
    result.summary.to_csv(out / "validation_summary.csv", index=False)
    support = result.summary["support"].iloc[0] if len(result.summary) else ""
    (out / "validation_summary.md").write_text(_markdown(result.summary, support, result.citation))
    if figures:
        for name, trace in result.traces.items():
            _figure(name, trace, out / f"{name}_vertical.png")
    return out
