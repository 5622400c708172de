"""Writing a run's result folder: summary.csv / summary.md, samples.parquet,
figures/, report.md, config.yaml and manifest.json, all staged in a temporary folder
and renamed into place at the end."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..equilibrium import equilibrium_tolerance, trajectory_size
from ..metrics import NEAR_ZERO, SUMMARY_COLUMNS
from .config import config_yaml
from .figures import write_figures
from .output import atomic_folder, environment_versions, git_commit, write_manifest
from .tables import RUN_COLUMNS, markdown_table, write_samples

__all__ = ["loaded_text", "write_provenance", "write_run", "write_summary"]


def write_summary(folder: Path, summary) -> str:
    """``summary.csv`` and ``summary.md`` (with the unit row) of the metrics summary, the
    same columns for every run; returns the Markdown table."""
    summary.to_csv(folder / "summary.csv", index=False)
    summary_md = markdown_table(summary, {**SUMMARY_COLUMNS, **RUN_COLUMNS})
    (folder / "summary.md").write_text(summary_md)
    return summary_md


def write_provenance(folder: Path, kind: str, cfg, timings: dict, versions: dict, data: dict) -> None:
    """``config.yaml`` and ``manifest.json`` (the experiment, its validated config, the
    metrics' settings, versions, commit, timings [s] and ``data``), the last files written."""
    (folder / "config.yaml").write_text(config_yaml(cfg))
    write_manifest(folder, kind, {
        "experiment": cfg.name,
        "config": cfg.model_dump(mode="json"),
        "metrics": cfg.metrics.model_dump(mode="json"),  # load_share and tolerances
        "versions": versions,
        "git_commit": git_commit(),
        "timings_s": timings,
        **data,
    })


def write_run(result, start: float) -> Path:
    """Write ``result`` (a :class:`grfdist.experiment.results.Result`) to ``result.out_dir``."""
    cfg, problem = result.config, result.problem
    with atomic_folder(result.out_dir, "run") as folder:
        summary_md = write_summary(folder, result.summary)
        if result.samples is not None:
            result.samples.to_parquet(folder / "samples.parquet", index=False)
        elif cfg.output.samples and result.solutions:
            t0 = time.perf_counter()
            write_samples(folder / "samples.parquet", problem, result.solutions,
                          cfg.metrics.tolerance(), cfg.metrics.load_share)
            result.timings["samples"] = time.perf_counter() - t0
        figures = []
        if cfg.output.figures:
            t0 = time.perf_counter()
            figures = write_figures(problem, result.solutions, folder / "figures",
                                    cfg.metrics.load_share)
            result.timings["figures"] = time.perf_counter() - t0
        if cfg.output.opensim:
            _write_opensim(result, folder / "opensim")
        versions = environment_versions()
        result.timings["total"] = time.perf_counter() - start
        (folder / "report.md").write_text(_report(result, summary_md, figures, versions))
        write_provenance(folder, "run", cfg, result.timings, versions, {
            "samples": problem.n_samples,
            "contacts": list(problem.names),
            "skipped_strategies": result.skipped,
            "failed_strategies": result.failed,
            "status_counts": {s.strategy: s.status_counts() for s in result.solutions},
            "warnings": list(result.warnings),
        })
    return result.out_dir


def _write_opensim(result, folder: Path) -> None:
    """Each strategy's split as ``<strategy>.mot`` / ``.xml`` in OpenSim's ground frame."""
    from .opensim import file_stem, write_split
    for solution in result.solutions:
        write_split(folder, file_stem(solution.strategy), result.problem, solution,
                    result.config.output.opensim_bodies)


def _report(result, summary_md: str, figures: list[Path], versions: dict) -> str:
    cfg, problem = result.config, result.problem
    duration = float(problem.time[-1] - problem.time[0])
    double = int((problem.n_support >= 2).sum())
    tol = equilibrium_tolerance(problem)
    lines = [f"# {cfg.name}", ""]
    if cfg.description:
        lines += [cfg.description.strip(), ""]
    lines += [
        f"Motion source: `{cfg.motion.source}`, {problem.n_samples} samples over {duration:.3g} s, "
        f"contacts {', '.join(problem.names)}, {double} samples with two or more supporting contacts.",
        f"Mass {problem.mass:g} kg, peak demand normal force {float(problem.force[:, 2].max()):.4g} N.",
        "", "## Summary", "", summary_md,
        "Residuals are the largest absolute component of sum f - F [N] and sum (p x f + tau) - M_O "
        "[N m], computed independently of the strategies. `admissible_fraction` counts samples whose "
        "every supporting contact pushes, keeps its CoP on the sole and stays within friction.", "",
        loaded_text(cfg.metrics.load_share), "",
        f"Every strategy is held to one contract: a sample whose residual about the CoM exceeds "
        f"{tol.force:.3g} N or {tol.moment:.3g} N m (1e-6 m g and 1e-6 m g L, trajectory size "
        f"L = {trajectory_size(problem):.3g} m) is `unbalanced` whatever its strategy reported; "
        "moments of pressing soles in their sole planes are moved into their CoPs.", "",
    ]
    if result.warnings:
        lines += ["## Warnings", ""] + [f"- {note}" for note in result.warnings] + [""]
    if result.failed:
        lines += ["Failed strategies (no results; the others are complete):", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in result.failed.items()] + [""]
    if result.skipped:
        lines += ["Skipped strategies:", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in result.skipped.items()] + [""]
    lines += ["## Sample statuses", ""]
    for sol in result.solutions:
        counts = ", ".join(f"{k} {v}" for k, v in sol.status_counts().items() if v)
        lines.append(f"- `{sol.strategy}`: {counts}")
    lines += ["", "## Contact frames", "", *_frames_text(result)]
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"![{p.stem}](figures/{p.name})" for p in figures]
    lines += ["", "## Configuration", "", "```yaml", config_yaml(cfg).rstrip(), "```", "",
              "## Versions", ""]
    lines += [f"- {k}: {v}" for k, v in versions.items()]
    lines += ["", f"Wall time: {np.round(result.timings.get('total', 0.0), 2)} s."]
    return "\n".join(lines) + "\n"


def loaded_text(load_share: float) -> str:
    """The report's definition of loaded contacts and of the statistics taken over them."""
    return (
        f"A supporting contact is *loaded* when its normal force is at least {load_share:.3g} "
        f"(`metrics.load_share`) of the sample's total normal force, and more than "
        f"{NEAR_ZERO:g} of the run's peak demand normal force (rounding noise is never loaded). "
        "`peak_mu`, `mu_p99`, `mean_mu_double_support` (the mean over double support of each "
        "sample's largest mu) and `min_cop_margin` are taken over loaded contacts: as a foot's "
        "share goes to zero, its friction demand and CoP are ratios of vanishing numbers whose "
        "extremes grow without bound as the sampling interval shrinks. Where a contact's share "
        "crosses the threshold between two samples, its wrench is interpolated linearly to the "
        "crossing and judged there too (for `peak_mu` and `min_cop_margin`). "
        "`light_contact_samples` counts the supporting contact-samples below the threshold; "
        "`admissible_fraction` still judges them. The per-contact `loaded` flag is in "
        "`samples.parquet`.")


def _frames_text(result) -> list[str]:
    """Lines saying whether the soles are horizontal and, per strategy built on flat
    coplanar ground, how many samples it marked as outside that assumption and why."""
    from ..registry import strategy_class
    from ..least_norm import ASSUMPTION_REASONS
    problem = result.problem
    heights = problem.contact_positions[..., 2][problem.support]
    if problem.horizontal_soles:
        lines = ["Every sole is horizontal" + (
            f" (sole heights {heights.min():.3g} to {heights.max():.3g} m)." if heights.size else ".")]
    else:
        tilt = np.degrees(np.arccos(np.clip(problem.contact_normals[..., 2][problem.support], -1, 1)))
        lines = [f"Tilted contacts: the supporting soles' normals are up to {tilt.max():.3g} degrees "
                 "from world z; cones, CoPs and friction demand are judged in each sole's frame."]
    lines.append("")
    for sol in result.solutions:
        try:
            flat_rule = strategy_class(sol.strategy).assumes_flat_coplanar
        except Exception:  # noqa: BLE001 - a strategy no longer registered
            flat_rule = False
        reasons = sol.extras.get("outside_assumption")
        if not flat_rule:
            continue
        if reasons is None or not np.any(reasons):
            lines.append(f"- `{sol.strategy}` (rule of flat coplanar ground): no sample outside "
                         "its assumption.")
            continue
        codes, counts = np.unique(reasons[reasons > 0], return_counts=True)
        why = "; ".join(f"{n} samples: {ASSUMPTION_REASONS.get(int(c), f'code {c}')}"
                        for c, n in zip(codes, counts))
        lines.append(f"- `{sol.strategy}` (rule of flat coplanar ground) marked samples `fallback` "
                     f"with the least-norm split: {why}.")
    return lines
