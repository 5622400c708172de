"""Writing a run's result folder: summary.csv / summary.md, samples.parquet,
figures/, report.md, config.yaml and manifest.json, all staged in a temporary folder
and renamed into place at the end."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..metrics import SUMMARY_COLUMNS
from .config import config_yaml
from .figures import write_figures
from .output import atomic_folder, environment_versions, git_commit, write_manifest
from .tables import markdown_table

__all__ = ["write_run"]


def write_run(result, start: float) -> Path:
    """Write ``result`` (a :class:`grfdist.experiment.results.Result`) to ``result.out_dir``."""
    cfg, problem = result.config, result.problem
    with atomic_folder(result.out_dir, "run") as folder:
        result.summary.to_csv(folder / "summary.csv", index=False)
        summary_md = markdown_table(result.summary, SUMMARY_COLUMNS)
        (folder / "summary.md").write_text(summary_md)
        if result.samples is not None:
            result.samples.to_parquet(folder / "samples.parquet", index=False)
        figures = []
        if cfg.output.figures:
            t0 = time.perf_counter()
            figures = write_figures(problem, result.solutions, folder / "figures")
            result.timings["figures"] = time.perf_counter() - t0
        (folder / "config.yaml").write_text(config_yaml(cfg))
        versions = environment_versions()
        result.timings["total"] = time.perf_counter() - start
        (folder / "report.md").write_text(_report(result, summary_md, figures, versions))
        write_manifest(folder, "run", {
            "experiment": cfg.name,
            "config": cfg.model_dump(mode="json"),
            "versions": versions,
            "git_commit": git_commit(),
            "timings_s": result.timings,
            "samples": problem.n_samples,
            "contacts": list(problem.names),
            "skipped_strategies": result.skipped,
            "status_counts": {s.strategy: s.status_counts() for s in result.solutions},
            "warnings": list(result.warnings),
        })
    return result.out_dir


def _report(result, summary_md: str, figures: list[Path], versions: dict) -> str:
    cfg, problem = result.config, result.problem
    duration = float(problem.time[-1] - problem.time[0])
    double = int((problem.n_support >= 2).sum())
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
    ]
    if result.warnings:
        lines += ["## Warnings", ""] + [f"- {note}" for note in result.warnings] + [""]
    if result.skipped:
        lines += ["Skipped strategies:", ""]
        lines += [f"- `{name}`: {reason}" for name, reason in result.skipped.items()] + [""]
    lines += ["## Sample statuses", ""]
    for sol in result.solutions:
        counts = ", ".join(f"{k} {v}" for k, v in sol.status_counts().items() if v)
        lines.append(f"- `{sol.strategy}`: {counts}")
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"![{p.stem}](figures/{p.name})" for p in figures]
    lines += ["", "## Configuration", "", "```yaml", config_yaml(cfg).rstrip(), "```", "",
              "## Versions", ""]
    lines += [f"- {k}: {v}" for k, v in versions.items()]
    lines += ["", f"Wall time: {np.round(result.timings.get('total', 0.0), 2)} s."]
    return "\n".join(lines) + "\n"
