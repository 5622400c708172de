"""A validation run over recorded trials: score the configured strategies against the
force plates (:func:`grfdist.human.validation.pipeline.validate`) and write ``validation.csv``,
``validation_summary.csv`` / ``.md``, a figure per trial, ``config.yaml`` and
``manifest.json`` into one result folder (written atomically)."""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..human.validation.pipeline import SUMMARY_COLUMNS, TOTAL_SUMMARY_COLUMNS, ValidationResult, validate
from .config import ExperimentConfig, config_yaml
from .output import atomic_folder, check_target, environment_versions, git_commit, write_manifest
from .results import Result, RunError
from .tables import markdown_table

__all__ = ["run_validation", "trial_figure", "write_validation"]

log = logging.getLogger("grfdist")


def run_validation(cfg: ExperimentConfig, *, out_dir=None, write=True) -> Result:
    """Score the configured strategies against recorded trials (``cfg.data``): writes
    ``validation.csv`` (excluded trials as rows with their reason in ``error``),
    ``validation_summary.csv`` / ``.md``, a figure per scored window,
    ``validation_excluded.csv``, with ``output.opensim`` an ``opensim/`` folder of each
    split (:mod:`.opensim`), ``config.yaml`` and ``manifest.json`` (with the data's
    ``citation``, the notes and the exclusions)."""
    start = time.perf_counter()
    if write:  # refuse a target it may not write before scoring
        out_dir = check_target(out_dir if out_dir is not None else cfg.output_dir(), "validation")
    data = cfg.data
    strategies = None if cfg.strategies == "all" else [(e.name, e.params, e.label)
                                                        for e in cfg.strategies]
    try:
        folder = data.folder()
        settings = data.lab_settings()
        outcome = validate(folder, strategies, oracle=data.oracle, settings=settings,
                           masses=data.subject_masses(folder), threshold=data.threshold,
                           trials=data.trial_specs(folder), margin=data.margin,
                           windows=data.windows, forces=data.forces, mass=data.mass,
                           citation=data.citation, demand=data.demand,
                           sexes=data.subject_sexes(folder) if data.demand == "markers" else None,
                           keep_solutions=cfg.output.opensim)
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
        with atomic_folder(result.out_dir, "validation") as staging:
            write_validation(outcome, staging, figures=cfg.output.figures)
            excluded.to_csv(staging / "validation_excluded.csv", index=False)
            if cfg.output.opensim:
                _write_opensim(outcome, staging / "opensim", cfg.output.opensim_bodies,
                               settings.frame)
            (staging / "config.yaml").write_text(config_yaml(cfg))
            result.timings["total"] = time.perf_counter() - start
            write_manifest(staging, "validation", {
                "experiment": cfg.name, "config": cfg.model_dump(mode="json"),
                "data": str(folder), "citation": data.citation, "notes": outcome.notes,
                "excluded": [e.message() for e in outcome.excluded],
                "skipped_windows": outcome.skipped,
                "versions": environment_versions(), "git_commit": git_commit(),
                "timings_s": result.timings})
    return result


def _write_opensim(outcome: ValidationResult, folder: Path, bodies: dict, frame) -> None:
    """Each (window, strategy) split as ``<trial>_<strategy>.mot`` / ``.xml`` in the
    trial's laboratory frame (:mod:`.opensim`; ``<trial>_ds<k>`` when the trial has
    several windows)."""
    from .opensim import file_stem, write_split
    for (trial, label), (problem, solution) in outcome.solutions.items():
        write_split(folder, file_stem(trial, label), problem, solution, bodies, frame)


def _markdown(summary: pd.DataFrame, support: str, citation: str | None = None) -> str:
    cols = SUMMARY_COLUMNS + ["vertical_rmse_bw_median", "free_moment_rmse_mean", "failed_trials"]
    demand = summary["demand"].iloc[0] if len(summary) and "demand" in summary else "plates"
    totals = ["strategy"] + TOTAL_SUMMARY_COLUMNS
    return "\n".join([
        f"# Validation against measured double support ({support})", "",
        *([f"Data: {citation}", ""] if citation else []),
        f"Demand (total wrench) from the {demand}"
        + (" (body-segment model; the plates give only the scores)." if demand == "markers" else "."),
        "", "Errors over the measured double support (both plates > 20 N); RMSE in % body "
        "weight, CoP error in mm, free moment RMSE in N m; mean over trials unless named.",
        "", markdown_table(summary[cols]), "",
        "Predicted total (sum over the feet) against the plates' sum over the Problem's "
        "window; ZMP error: mean distance [mm] to the plates' combined CoP.", "",
        markdown_table(summary[totals])]) + "\n"


def trial_figure(name: str, trace: dict, citation: str | None = None):
    """Vertical force per foot [body weight] over one trial: measured, and each strategy's
    prediction, the measured double support shaded; the data's ``citation`` (default:
    ``trace["citation"]``; none given: no footer) below. Range: -0.2 to 1.6 body weights
    (widened to 1.1 x the measured peak when higher); predictions beyond it sit on the edge
    and are counted in the legend (samples in the shown time window)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .axes import body_weight_range, plot_in_range

    feet = trace["feet"]
    fig, axes = plt.subplots(1, len(feet), figsize=(5 * len(feet), 4.6), sharey=True)
    t = trace["time"]
    window = trace["window"]
    bw = trace["weight"]
    limits = body_weight_range(1.0, float(np.nanmax(trace["measured"], initial=0.0)) / bw)
    view = (t[window][0] - 0.1, t[window][-1] + 0.1) if window.any() else (t[0], t[-1])
    for k, (ax, foot) in enumerate(zip(np.atleast_1d(axes), feet)):
        if window.any():
            ax.axvspan(t[window][0], t[window][-1], color="0.9", label="measured double support")
        plot_in_range(ax, t, trace["measured"][:, k] / bw, limits, "measured", view, color="k", lw=2.0)
        if "total_plates" in trace:
            plot_in_range(ax, t, trace["total_plates"] / bw, limits, "total, plates", view,
                          color="0.4", lw=1.0, ls="--")
            if trace.get("demand") == "markers":
                plot_in_range(ax, t, trace["total_demand"] / bw, limits, "total, markers (demand)",
                              view, color="0.4", lw=1.0, ls=":")
        for label, fz in trace["predicted"].items():
            plot_in_range(ax, t, fz[:, k] / bw, limits, label, view, lw=1.0)
        ax.set_xlim(*view)
        ax.set_title(f"{name}: foot {foot}")
        ax.set_xlabel("time [s]")
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)
        if k == 0:
            ax.set_ylabel("vertical force [body weight]")
    citation = citation if citation is not None else trace.get("citation")
    if citation:
        fig.text(0.01, 0.01, f"Data: {citation}", fontsize=6, wrap=True)
    fig.tight_layout()
    return fig


def _figure(name: str, trace: dict, path: Path, citation: str | None = None) -> None:
    import matplotlib.pyplot as plt

    fig = trial_figure(name, trace, citation)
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
            _figure(name, trace, out / f"{name}_vertical.png",
                    trace.get("citation", result.citation))
    return out
