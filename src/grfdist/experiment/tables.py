"""Tables of a run: the long per-sample table and Markdown rendering of summaries."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..metrics import DEFAULT_LOAD_SHARE, contact_metrics
from ..problem import Problem
from ..sole import AdmissibilityTolerance
from ..solution import Solution

__all__ = ["RUN_COLUMNS", "markdown_table", "samples_table", "summary_with_failures"]

#: columns a run adds to the metrics' summary (:func:`summary_with_failures`), with their meaning
RUN_COLUMNS = {"status": "solved / failed", "error": "why the strategy failed"}

#: columns of samples.parquet beyond the per-contact metrics, with units
DEMAND_COLUMNS = {
    "demand_fx": "N", "demand_fy": "N", "demand_fz": "N",
    "demand_mx": "N m (about the world origin)", "demand_my": "N m", "demand_mz": "N m",
}


def samples_table(problem: Problem, solutions: list[Solution],
                  tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                  load_share: float = DEFAULT_LOAD_SHARE) -> pd.DataFrame:
    """Long table: one row per (time sample, strategy, contact) with the contact
    wrench (``fx..fz`` N, CoP ``px..pz`` m, free moment ``tau_x..tau_z`` N m), the
    metrics of :func:`grfdist.metrics.contact_metrics`, the status, and the sample's
    demand (``demand_fx..demand_mz``, moment about the world origin), so residuals can
    be recomputed from the file alone."""
    n = problem.n_contacts
    demand = np.repeat(np.hstack([problem.force, problem.moment]), n, axis=0)
    frames = []
    for solution in solutions:
        frame = contact_metrics(problem, solution, tol, load_share)
        frame.insert(2, "strategy", solution.strategy)
        for j, name in enumerate(DEMAND_COLUMNS):
            frame[name] = demand[:, j]
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True)
    table["strategy"] = table["strategy"].astype("category")
    table["contact"] = table["contact"].astype("category")
    table["status"] = table["status"].astype("category")
    return table


def summary_with_failures(summary: pd.DataFrame, failed: dict[str, str]) -> pd.DataFrame:
    """``summary`` (one row per solved strategy) with the :data:`RUN_COLUMNS`: ``status``
    ``solved`` and an empty ``error`` on its rows, and one row per failed strategy with
    ``status`` ``failed``, its ``error`` and no metrics."""
    out = summary.copy()
    out.insert(1, "status", "solved")
    out["error"] = ""
    if failed:
        rows = pd.DataFrame({"strategy": list(failed), "status": "failed", "error": list(failed.values())})
        out = pd.concat([out, rows], ignore_index=True)[out.columns]
    return out


def _cell(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if math.isnan(value):
            return "n/a"
        if value != 0 and (abs(value) < 1e-3 or abs(value) >= 1e5):
            return f"{value:.3e}"
        return f"{value:.4g}"
    return str(value).replace("|", "\\|")


def markdown_table(frame: pd.DataFrame, units: dict[str, str] | None = None) -> str:
    """A GitHub-flavoured Markdown table of ``frame``; ``units`` adds a unit row."""
    columns = list(frame.columns)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    if units:
        lines.append("| " + " | ".join(f"*{units.get(c, '')}*" if units.get(c) else "" for c in columns) + " |")
    for row in frame.itertuples(index=False):
        lines.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(lines) + "\n"
