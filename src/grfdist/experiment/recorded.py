"""A run over recorded trials, on the path every run takes: the cases (each scored
window of each trial: a Problem with the plates' truth, :func:`grfdist.human.validation.load_cases`)
-> one solve over the strategies (:func:`grfdist.comparison.solve_each`, through
:func:`grfdist.human.validation.evaluate`) -> the metrics every run gets
(:func:`grfdist.metrics.summary_table` per window, pooled by
:func:`grfdist.metrics.combine_summaries`; ``metrics.*`` settings apply) and the scores
against the plates -> one writer (:mod:`.run_writer`'s summary, provenance and samples).

Files: ``summary.csv`` / ``.md`` (the metrics, as for a generated motion),
``summary_windows.csv`` (the metrics per window), ``samples.parquet`` (the generated run's
columns, plus ``trial``, ``subject``, ``window``, the measured per-foot wrench
``measured_fx .. measured_fz`` [N], ``measured_px .. measured_pz`` [m],
``measured_tau_z`` [N m], ``scored`` (the sample is in the scored double support),
``body_weight`` [N] and ``heading`` [rad], so every score can be recomputed from the file
alone), ``validation.csv``, ``validation_summary.csv`` / ``.md`` (the scores, with the
metrics' columns of :data:`METRIC_COLUMNS`), ``validation_excluded.csv``, a figure per
scored window, ``report.md``, with ``output.opensim`` an ``opensim/`` folder,
``config.yaml`` and ``manifest.json`` (with the data's citation, the notes and the
exclusions), written atomically."""

from __future__ import annotations

import dataclasses
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..human.validation import TOTAL_SUMMARY_COLUMNS, SUMMARY_COLUMNS, ValidationResult, evaluate, \
    load_cases
from ..metrics import combine_summaries, summary_table
from .config import ExperimentConfig, config_yaml
from .output import atomic_folder, check_target, environment_versions
from .results import Result, RunError
from .run_writer import loaded_text, write_provenance, write_summary
from .single import config_entries
from .tables import markdown_table, sample_blocks, summary_with_failures, write_blocks

__all__ = ["METRIC_COLUMNS", "run_validation", "trial_figure", "write_validation"]

log = logging.getLogger("grfdist")

#: the metrics' summary columns the validation summary carries beside the scores
METRIC_COLUMNS = ["admissible_fraction", "non_ok_fraction", "fallback_fraction", "peak_mu", "mu_p99",
                  "mean_mu_double_support", "min_cop_margin", "light_contact_samples",
                  "peak_ankle_torque", "us_per_sample"]

#: measured per-foot columns of a recorded run's samples.parquet
MEASURED_COLUMNS = ("measured_fx", "measured_fy", "measured_fz", "measured_px", "measured_py",
                    "measured_pz", "measured_tau_z")


def _cases(cfg: ExperimentConfig):
    """The cases of the config's data section (:func:`~grfdist.human.validation.load_cases`)."""
    data = cfg.data
    try:
        folder = data.folder()
        prepared = load_cases(folder, data.oracle, settings=data.lab_settings(),
                              masses=data.subject_masses(folder), threshold=data.threshold,
                              trials=data.trial_specs(folder), margin=data.margin,
                              windows=data.windows, forces=data.forces, mass=data.mass,
                              demand=data.demand, named_masses=data.masses,
                              subject_pattern=data.subject_pattern,
                              sexes=data.subject_sexes(folder) if data.demand == "markers" else None)
    except (ValueError, OSError) as exc:
        raise RunError(f"data: {exc}") from None
    if not prepared.cases:
        raise RunError("data: no trial scored: " + "; ".join(e.message() for e in prepared.excluded))
    return folder, prepared


def window_metrics(outcome: ValidationResult, tol, load_share: float) -> pd.DataFrame:
    """The metrics' summary row (:func:`grfdist.metrics.summary_table`) of every strategy on
    every scored window, with the window's ``case`` key, ``trial`` and ``window`` number."""
    frames = []
    for case, key, solutions in outcome.case_solutions():
        if solutions:
            frame = summary_table(case.problem, list(solutions.values()), tol, load_share)
            frame.insert(0, "window", case.window)
            frame.insert(0, "trial", case.trial.name)
            frame.insert(0, "case", key)
            frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def _case_extra(case) -> dict:
    """The columns samples.parquet adds for a recorded case (see the module docstring)."""
    trial, idx = case.trial, case.index
    meas = trial.measured
    return {"trial": trial.name, "subject": str(trial.subject), "window": int(case.window),
            **{name: meas.forces[idx][..., j] for j, name in enumerate(MEASURED_COLUMNS[:3])},
            **{name: meas.cops[idx][..., j] for j, name in enumerate(MEASURED_COLUMNS[3:6])},
            "measured_tau_z": meas.free_moments[idx], "scored": case.scored_mask,
            "body_weight": float(trial.mass * trial.gravity), "heading": case.problem.heading_yaw}


def recorded_sample_blocks(outcome: ValidationResult, tol, load_share: float):
    """The rows of a recorded run's samples table, window by window (:func:`sample_blocks`
    with the labels of every window, so the blocks share one schema)."""
    labels = sorted({label for _, label in outcome.solutions})
    for case, _, solutions in outcome.case_solutions():
        if solutions:
            yield from sample_blocks(case.problem, list(solutions.values()), tol, load_share, labels=labels,
                                     extra=_case_extra(case))


def _failed_everywhere(outcome: ValidationResult) -> dict[str, str]:
    """Strategies with no solution on any scored window -> the first window's error."""
    solved = {label for _, label in outcome.solutions}
    rows = outcome.validation
    failed = rows[(rows.error != "") & ~rows.error.str.startswith("excluded") & ~rows.strategy.isin(solved)]
    return {label: group.error.iloc[0] for label, group in failed.groupby("strategy", sort=False)}


def run_validation(cfg: ExperimentConfig, *, out_dir=None, write=True) -> Result:
    """Score the configured strategies against recorded trials (``cfg.data``) and judge
    them by the metrics every run gets; writes the files of the module docstring.
    ``result.summary`` is the validation summary (with :data:`METRIC_COLUMNS`),
    ``result.metrics`` the metrics' summary, ``result.validation`` the validation rows,
    ``result.samples`` the per-sample table."""
    start = time.perf_counter()
    if write:  # refuse a target it may not write before scoring
        out_dir = check_target(out_dir if out_dir is not None else cfg.output_dir(), "validation")
    folder, prepared = _cases(cfg)
    if cfg.data.inverse_dynamics is not None:
        _check_inverse_dynamics(cfg, prepared.cases, folder)
    tol, load_share = cfg.metrics.tolerance(), cfg.metrics.load_share
    outcome = evaluate(prepared.cases, config_entries(cfg), prepared.excluded, keep_solutions=True,
                       load_share=load_share)
    outcome.notes = prepared.notes + [e.message() for e in prepared.excluded] + outcome.notes
    outcome.citation, outcome.skipped = cfg.data.citation, prepared.skipped
    for note in outcome.notes:
        log.warning("%s", note)
    log.info("scored %d windows of %d trials; %d trials excluded; %d double supports skipped "
             "(cut by the recording's ends or not on the plates: manifest.json)",
             len(outcome.cases), len({c.trial.name for c in outcome.cases}),
             len({(e.trial, e.file) for e in outcome.excluded if e.window < 0}), len(outcome.skipped))
    for trace in outcome.traces.values():
        trace["citation"] = cfg.data.citation
    per_window = window_metrics(outcome, tol, load_share)
    failed = _failed_everywhere(outcome)
    metrics = summary_with_failures(combine_summaries(per_window), failed)
    summary = outcome.summary.merge(metrics[["strategy"] + METRIC_COLUMNS], on="strategy", how="left")
    samples = None
    if cfg.output.samples and not write:
        samples = pd.concat(list(recorded_sample_blocks(outcome, tol, load_share)), ignore_index=True)
    result = Result(cfg, summary, samples=samples, failed=failed,
                    timings={"validation": time.perf_counter() - start}, warnings=list(outcome.notes),
                    metrics=metrics, windows=per_window, validation=outcome.validation,
                    outcome=outcome)
    if write:
        result.out_dir = Path(out_dir) if out_dir is not None else cfg.output_dir()
        _write(result, folder, start)
        if cfg.output.samples:
            result.samples_file = result.out_dir / "samples.parquet"
    return result


def _write(result: Result, folder: Path, start: float) -> None:
    """The result folder of a recorded run (atomic)."""
    cfg, outcome = result.config, result.outcome
    excluded = pd.DataFrame([dataclasses.asdict(e) for e in outcome.excluded],
                            columns=["trial", "subject", "file", "reason", "window"])
    with atomic_folder(result.out_dir, "validation") as staging:
        write_validation(outcome, staging, figures=cfg.output.figures, summary=result.summary)
        excluded.to_csv(staging / "validation_excluded.csv", index=False)
        metrics_md = write_summary(staging, result.metrics)
        result.windows.to_csv(staging / "summary_windows.csv", index=False)
        if cfg.output.samples:
            t0 = time.perf_counter()
            write_blocks(staging / "samples.parquet", recorded_sample_blocks(
                outcome, cfg.metrics.tolerance(), cfg.metrics.load_share),
                dictionary=("strategy", "contact", "status", "trial", "subject"))
            result.timings["samples"] = time.perf_counter() - t0
        if cfg.output.opensim:
            _write_opensim(cfg, outcome, staging / "opensim")
        if cfg.data.inverse_dynamics is not None:
            _joint_moments(result, folder, staging)
        versions = environment_versions()
        result.timings["total"] = time.perf_counter() - start
        (staging / "report.md").write_text(_report(result, folder, metrics_md, versions))
        write_provenance(staging, "validation", cfg, result.timings, versions, {
            "data": str(folder), "citation": cfg.data.citation, "notes": outcome.notes,
            "excluded": [e.message() for e in outcome.excluded],
            "skipped_windows": outcome.skipped, "failed_strategies": result.failed})


def _report(result: Result, folder: Path, metrics_md: str, versions: dict) -> str:
    """report.md of a recorded run: the data, the scores, the metrics and the notes."""
    cfg, outcome = result.config, result.outcome
    lines = [f"# {cfg.name}", ""]
    if cfg.description:
        lines += [cfg.description.strip(), ""]
    lines += [f"Recorded trials from `{folder}`: {len(outcome.cases)} scored windows of "
              f"{len({c.trial.name for c in outcome.cases})} trials, demand from the "
              f"{cfg.data.demand}.", ""]
    if cfg.data.citation:
        lines += [f"Data: {cfg.data.citation}", ""]
    lines += ["## Scores against the plates", "", _markdown(result.summary, outcome.summary["support"].iloc[0]
              if len(outcome.summary) else "", None),
              "## Metrics (pooled over the windows; per window in `summary_windows.csv`)", "",
              metrics_md, loaded_text(cfg.metrics.load_share), ""]
    if result.joint_moments is not None:
        from .joint_moments import summary_markdown
        lines += [summary_markdown(result.joint_moments).replace("# Joint", "## Joint", 1)]
    for title, items in (("Failed strategies", [f"`{k}`: {v}" for k, v in result.failed.items()]),
                         ("Excluded", [e.message() for e in outcome.excluded]),
                         ("Notes", outcome.notes)):
        if items:
            lines += [f"## {title}", ""] + [f"- {item}" for item in items] + [""]
    lines += ["## Configuration", "", "```yaml", config_yaml(cfg).rstrip(), "```", "", "## Versions", ""]
    lines += [f"- {k}: {v}" for k, v in versions.items()]
    return "\n".join(lines) + "\n"


def _write_opensim(cfg: ExperimentConfig, outcome: ValidationResult, folder: Path) -> None:
    """Each strategy's loads over each whole trial, and the measured ones, as
    ``<trial>_<strategy>.mot`` / ``.xml`` (:func:`.joint_moments.write_trial_loads`), in
    the laboratory frame of the trial's marker file (``settings.frame``, or
    ``settings.c3d_frame`` for a C3D)."""
    from ..human.recordings.specs import is_c3d
    from .joint_moments import write_trial_loads
    settings = cfg.data.lab_settings()
    frames = {case.trial.name: settings.c3d_frame if case.trial.source is not None
              and is_c3d(case.trial.source) else settings.frame for case in outcome.cases}
    _, notes = write_trial_loads(outcome, folder, config_entries(cfg), cfg.output.opensim_bodies,
                                 frames, None, cfg.data.margin)
    outcome.notes += notes


def _check_inverse_dynamics(cfg: ExperimentConfig, cases, folder: Path) -> None:
    """The opensim extra and every trial's model and coordinates, before any scoring."""
    from .joint_moments import check_inputs
    from ..human.recordings.readers import ReaderError
    from .ik_frame import IKFrameError
    from .inverse_dynamics import InverseDynamicsError
    try:
        check_inputs(cfg, cases, folder)
    except (ImportError, OSError, ReaderError, InverseDynamicsError, IKFrameError) as exc:
        raise RunError(f"data.inverse_dynamics: {exc}") from None


def _joint_moments(result: Result, folder: Path, staging: Path) -> None:
    """OpenSim's inverse dynamics of every trial for each demand source compared
    (:mod:`.joint_moments`); ``result.joint_moments`` the summary."""
    from .joint_moments import demand_outcomes, run_joint_moments
    cfg = result.config
    t0 = time.perf_counter()

    def solve(demand: str) -> ValidationResult:
        other = cfg.model_copy(update={"data": cfg.data.model_copy(update={"demand": demand})})
        _, prepared = _cases(other)
        return evaluate(prepared.cases, config_entries(cfg), prepared.excluded, keep_solutions=True,
                        load_share=cfg.metrics.load_share)

    outcomes, skipped = demand_outcomes(cfg, result.outcome, solve)
    for note in skipped:
        log.warning("%s", note)
    _, summary, notes = run_joint_moments(cfg, outcomes, folder, staging, config_entries(cfg),
                                          cfg.output.figures)
    result.joint_moments = summary
    result.outcome.notes += skipped + notes
    result.timings["inverse_dynamics"] = time.perf_counter() - t0


def _markdown(summary: pd.DataFrame, support: str, citation: str | None = None) -> str:
    cols = SUMMARY_COLUMNS + ["vertical_rmse_bw_median", "free_moment_rmse_mean", "failed_trials"]
    cols += [c for c in ("non_ok_samples", "admissible_fraction", "non_ok_fraction", "fallback_fraction",
                         "peak_mu") if c in summary]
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


def write_validation(result: ValidationResult, out_dir, figures: bool = True,
                     summary: pd.DataFrame | None = None) -> Path:
    """Write ``validation.csv``, ``validation_summary.csv`` (``summary``, default the
    result's), ``validation_summary.md`` and (``figures``) ``<trial>_vertical.png`` into
    ``out_dir``; returns ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = result.summary if summary is None else summary
    result.validation.to_csv(out / "validation.csv", index=False)
    summary.to_csv(out / "validation_summary.csv", index=False)
    support = summary["support"].iloc[0] if len(summary) else ""
    (out / "validation_summary.md").write_text(_markdown(summary, support, result.citation))
    if figures:
        for name, trace in result.traces.items():
            _figure(name, trace, out / f"{name}_vertical.png",
                    trace.get("citation", result.citation))
    return out
