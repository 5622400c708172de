"""Tables of a run: the long per-sample table (built, or written to Parquet, in blocks of
samples) and Markdown rendering of summaries."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd

from ..metrics import DEFAULT_LOAD_SHARE, STATUS_NAMES, contact_metrics, peak_demand_normal_force
from ..problem import Problem
from ..sole import AdmissibilityTolerance
from ..solution import Solution

__all__ = ["RUN_COLUMNS", "SAMPLE_BLOCK", "markdown_table", "sample_blocks", "samples_table",
           "summary_with_failures", "write_blocks", "write_samples"]

#: columns a run adds to the metrics' summary (:func:`summary_with_failures`), with their meaning
RUN_COLUMNS = {"status": "solved / failed", "error": "why the strategy failed"}

#: columns of samples.parquet beyond the per-contact metrics, with units
DEMAND_COLUMNS = {
    "demand_fx": "N", "demand_fy": "N", "demand_fz": "N",
    "demand_mx": "N m (about the world origin)", "demand_my": "N m", "demand_mz": "N m",
}


#: columns of samples.parquet stored dictionary-encoded (labels); the numbers are stored
#: plain (a block's distinct floats would otherwise fill a dictionary that saves nothing)
DICTIONARY_COLUMNS = ("strategy", "contact", "status")

#: samples per block of the long table (a row group of samples.parquet holds one block
#: of one strategy: ``SAMPLE_BLOCK * n_contacts`` rows)
SAMPLE_BLOCK = 32768


def sample_blocks(problem: Problem, solutions: list[Solution],
                  tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                  load_share: float = DEFAULT_LOAD_SHARE,
                  block: int = SAMPLE_BLOCK, labels: list[str] | None = None,
                  extra: dict | None = None) -> Iterator[pd.DataFrame]:
    """The rows of :func:`samples_table` in order (strategy by strategy, then by sample),
    ``block`` samples at a time, so a long run never holds the whole table. The columns
    ``strategy``, ``contact`` and ``status`` are categorical with the same categories in
    every block (the sorted strategy labels, or ``labels`` when given, so that the blocks
    of several problems share them; the sorted contact names; every status). ``extra``:
    more columns, each a scalar, a (T,) array (per sample) or a (T, N) array (per sample
    and contact), e.g. the measured wrench of a recorded trial."""
    if block < 1:
        raise ValueError(f"block must be at least one sample, got {block}")
    n, t = problem.n_contacts, problem.n_samples
    peak_fz = peak_demand_normal_force(problem)  # the loaded threshold's floor is per run
    strategies = pd.CategoricalDtype(sorted(labels if labels is not None
                                            else {s.strategy for s in solutions}))
    contacts = pd.CategoricalDtype(sorted(problem.names))
    statuses = pd.CategoricalDtype(sorted(STATUS_NAMES))
    for solution in solutions:
        for first in range(0, t, block):
            rows = slice(first, min(first + block, t))
            part = Solution(solution.strategy, solution.forces[rows], solution.cops[rows],
                            solution.moments[rows], solution.status[rows])
            frame = contact_metrics(problem.select(rows), part, tol, load_share, peak_fz)
            frame["sample"] += first
            code = strategies.categories.get_loc(solution.strategy)
            frame.insert(2, "strategy", pd.Categorical.from_codes(np.full(len(frame), code), dtype=strategies))
            frame["contact"] = frame["contact"].astype(contacts)
            frame["status"] = frame["status"].astype(statuses)
            demand = np.repeat(np.hstack([problem.force[rows], problem.moment[rows]]), n, axis=0)
            for j, name in enumerate(DEMAND_COLUMNS):
                frame[name] = demand[:, j]
            for name, value in (extra or {}).items():
                frame[name] = _per_row(value, rows, n)
            yield frame


def _per_row(value, rows: slice, n: int):
    """``value`` (scalar, (T,) or (T, N)) for the rows (sample, contact) of ``rows``."""
    value = np.asarray(value)
    if value.ndim == 0:
        return value.item()
    part = value[rows]
    return np.repeat(part, n) if part.ndim == 1 else part.reshape(-1)


def samples_table(problem: Problem, solutions: list[Solution],
                  tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                  load_share: float = DEFAULT_LOAD_SHARE) -> pd.DataFrame:
    """Long table: one row per (time sample, strategy, contact) with the contact
    wrench (``fx..fz`` N, CoP ``px..pz`` m, free moment ``tau_x..tau_z`` N m), the
    metrics of :func:`grfdist.metrics.contact_metrics`, the status, and the sample's
    demand (``demand_fx..demand_mz``, moment about the world origin), so residuals can
    be recomputed from the file alone. Held in memory whole (about 0.2 KB per row: per sample,
    strategy and contact): for long runs :func:`write_samples` streams it to a file."""
    table = pd.concat(list(sample_blocks(problem, solutions, tol, load_share)), ignore_index=True)
    for name in ("strategy", "contact", "status"):  # categories: the values present
        table[name] = table[name].cat.remove_unused_categories()
    return table


def write_samples(path: Path, problem: Problem, solutions: list[Solution],
                  tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                  load_share: float = DEFAULT_LOAD_SHARE, block: int = SAMPLE_BLOCK) -> int:
    """:func:`samples_table` written to the Parquet file ``path`` one block at a time
    (one row group per block of :func:`sample_blocks`), never held whole. Returns the
    number of rows."""
    return write_blocks(path, sample_blocks(problem, solutions, tol, load_share, block))


def write_blocks(path: Path, blocks: Iterator[pd.DataFrame],
                 dictionary: tuple[str, ...] = DICTIONARY_COLUMNS) -> int:
    """Write the frames of ``blocks`` (one schema) to the Parquet file ``path``, one row
    group each, the ``dictionary`` columns dictionary-encoded. Returns the number of rows."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    writer, rows = None, 0
    try:
        for frame in blocks:
            table = pa.Table.from_pandas(frame, preserve_index=False)
            if writer is None:
                writer = pq.ParquetWriter(path, table.schema, use_dictionary=[
                    c for c in dictionary if c in frame.columns])
            writer.write_table(table)
            rows += len(frame)
    finally:
        if writer is not None:
            writer.close()
    return rows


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


#: marks of a ranked row whose numbers are not all the strategy's own (DESIGN section 7)
SUBSTITUTED_MARK = "[substituted]"
NON_OK_MARK = "[non-ok]"


def row_marks(frame: pd.DataFrame) -> list[str]:
    """Per row the marks a reader needs where strategies are ranked: ``[substituted]``
    when a substitute split stands for the strategy's rule on more than half its double
    support (``fallback_fraction`` > 0.5), ``[non-ok]`` when some samples are not ok
    (``non_ok_fraction`` > 0 or ``non_ok_samples`` > 0)."""
    marks = []
    for _, row in frame.iterrows():
        mark = []
        if float(row.get("fallback_fraction", 0) or 0) > 0.5:
            mark.append(SUBSTITUTED_MARK)
        if float(row.get("non_ok_fraction", 0) or 0) > 0 or float(row.get("non_ok_samples", 0) or 0) > 0:
            mark.append(NON_OK_MARK)
        marks.append(" ".join(mark))
    return marks


def markdown_table(frame: pd.DataFrame, units: dict[str, str] | None = None) -> str:
    """A GitHub-flavoured Markdown table of ``frame``; ``units`` adds a unit row. A
    ``strategy`` cell carries the marks of :func:`row_marks`, explained below the table."""
    if "strategy" in frame.columns and len(frame):
        marks = row_marks(frame)
        if any(marks):
            frame = frame.copy()
            frame["strategy"] = [f"{name} {mark}".strip() for name, mark in zip(frame["strategy"], marks)]
            legend = []
            if any(SUBSTITUTED_MARK in m for m in marks):
                legend.append(f"{SUBSTITUTED_MARK}: on more than half of its double-support samples the split "
                              "is a substitute (fallback_fraction), not the strategy's own rule.")
            if any(NON_OK_MARK in m for m in marks):
                legend.append(f"{NON_OK_MARK}: some samples are not ok (non_ok_fraction); their numbers "
                              "include splits that break a limit or the strategy's assumptions.")
            return _markdown(frame, units) + "\n" + "\n".join(legend) + "\n"
    return _markdown(frame, units)


def _markdown(frame: pd.DataFrame, units: dict[str, str] | None) -> str:
    columns = list(frame.columns)
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    if units:
        lines.append("| " + " | ".join(f"*{units.get(c, '')}*" if units.get(c) else "" for c in columns) + " |")
    for row in frame.itertuples(index=False):
        lines.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(lines) + "\n"
