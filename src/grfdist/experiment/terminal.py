"""The tables ``grfdist run`` prints when it ends: a few columns of the summary that a
person reads first, in at most :data:`WIDTH` characters a line. The full tables, every
column with its unit, stay in the result folder (``summary.md``, ``summary.csv``,
``validation_summary.md``); nothing here changes what is written.

- a run (one row per strategy): status, admissible fraction, peak and 99th-percentile
  friction demand over loaded contacts, least CoP margin [mm], peak ankle torque [N m]
  and the time per sample [us] (:data:`RUN_TABLE`);
- a sweep: the same, fewer columns, after the swept values of each point
  (:func:`sweep_columns`);
- a validation on recorded data: trials and windows scored, vertical RMSE mean and max,
  antero-posterior and medio-lateral RMSE means [% body weight], CoP error [mm] and the
  samples whose split was not ok, when the summary has them (:data:`VALIDATION_TABLE`).

Numbers have three significant digits (no exponent), fractions three decimals and
lengths in mm one decimal; NaN or missing is ``-``; a label
too long for its column keeps its start and end around ``..``. When the columns do not
fit, the last ones are left out (never the strategy). Only the standard library here:
the rows are read from any table with ``columns`` and ``to_dict("records")``, or a list
of dicts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

__all__ = ["Column", "RUN_TABLE", "VALIDATION_TABLE", "WIDTH", "format_number", "result_table",
           "run_table", "sweep_columns", "sweep_table", "table", "validation_table"]

#: the most characters of a printed line
WIDTH = 100
#: the fewest characters a label column is cut to before columns are left out
MIN_LABEL = 12
GAP = "  "


def format_number(value: Any, digits: int = 3) -> str:
    """``value`` to ``digits`` significant digits without exponent (integers as they are,
    numbers of more integer digits rounded to a whole number); ``-`` for None or NaN."""
    if value is None or isinstance(value, str):
        return "-" if value in (None, "") else value
    if isinstance(value, bool):
        return str(value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(x):
        return "-"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if float(x).is_integer() and abs(x) < 1e15 and _is_integral(value):
        return str(int(x))
    if x == 0.0:
        return "0"
    decimals = digits - 1 - math.floor(math.log10(abs(x)))
    if decimals > 9:  # below a nano-unit: an exponent says more than zeros
        return f"{x:.{digits - 1}e}"
    text = f"{x:.{max(decimals, 0)}f}"
    return "0" if float(text) == 0.0 else text  # no "-0" or "-0.00"


def _missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _is_integral(value) -> bool:
    kind = type(value).__name__
    return isinstance(value, int) or kind.startswith(("int", "uint"))


@dataclass(frozen=True)
class Column:
    """One printed column: the summary's ``key``, the two header lines ``name`` and
    ``unit``, ``scale`` applied to the value (e.g. 1000 for m -> mm), ``text`` for a
    left-aligned label column (may be cut to fit), ``count`` for whole numbers,
    ``decimals`` for a fixed number of decimals, ``exact`` for the value as Python writes
    it (a swept value as configured); else three significant digits."""

    key: str
    name: str
    unit: str = ""
    scale: float = 1.0
    text: bool = False
    count: bool = False
    decimals: int | None = None
    exact: bool = False

    def cell(self, row: dict) -> str:
        value = row.get(self.key)
        if self.text or self.exact:
            return "-" if _missing(value) else str(value)
        if self.scale != 1.0 and value is not None and not isinstance(value, str):
            try:
                value = float(value) * self.scale
            except (TypeError, ValueError):
                pass
        if self.count and isinstance(value, (int, float)) and math.isfinite(value):
            return str(int(round(value)))
        if self.decimals is not None and isinstance(value, (int, float)) and math.isfinite(value):
            text = f"{value:.{self.decimals}f}"
            return text[1:] if text.startswith("-") and float(text) == 0.0 else text
        return format_number(value)


#: the columns printed after a run, in the order they are left out last to first
RUN_TABLE = (
    Column("strategy", "strategy", text=True),
    Column("status", "status", text=True),
    Column("admissible_fraction", "admissible", "fraction", decimals=3),
    Column("peak_mu", "peak mu", "loaded"),
    Column("mu_p99", "p99 mu", "loaded"),
    Column("min_cop_margin", "CoP margin", "min [mm]", scale=1000.0, decimals=1),
    Column("peak_ankle_torque", "ankle torque", "peak [N m]"),
    Column("us_per_sample", "time", "[us/sample]"),
)

#: the columns printed after a validation on recorded data
VALIDATION_TABLE = (
    Column("strategy", "strategy", text=True),
    Column("trials_windows", "trials/", "windows", exact=True),  # "trials/windows" scored
    Column("vertical_rmse_bw_mean", "vert. RMSE", "mean [%BW]"),
    Column("vertical_rmse_bw_max", "vert. RMSE", "max [%BW]"),
    Column("ap_rmse_bw_mean", "a-p RMSE", "mean [%BW]"),
    Column("ml_rmse_bw_mean", "m-l RMSE", "mean [%BW]"),
    Column("cop_error_mm_mean", "CoP error", "mean [mm]", decimals=1),
    Column("non_ok_samples", "not ok", "samples", count=True),
)


def _records(summary) -> tuple[list[str], list[dict]]:
    if hasattr(summary, "to_dict") and hasattr(summary, "columns"):
        return [str(c) for c in summary.columns], summary.to_dict("records")
    rows = [dict(r) for r in summary]
    keys = list(dict.fromkeys(k for r in rows for k in r))
    return keys, rows


def _cut(text: str, width: int) -> str:
    """``text`` in ``width`` characters: its start and end around ``..`` when longer."""
    if len(text) <= width:
        return text
    if width <= 4:
        return text[:width]
    head = (width - 2 + 1) // 2
    return text[:head] + ".." + text[len(text) - (width - 2 - head):]


def table(rows: Iterable[dict], columns: Iterable[Column], width: int = WIDTH) -> str:
    """``rows`` under ``columns`` (those whose key some row has; all when there is no
    row, only the headers then), two header lines (name,
    unit) and one line per row, none longer than ``width``: text columns are cut to
    their share first (to :data:`MIN_LABEL`), then the last columns left out."""
    rows = list(rows)
    columns = [c for c in columns if not rows or any(c.key in r for r in rows)]
    cells = {c: [c.cell(r) for r in rows] for c in columns}

    def natural(c: Column) -> int:
        return max(len(c.name), len(c.unit), *(len(v) for v in cells[c]), 1)

    while True:
        widths = {c: natural(c) for c in columns}
        excess = sum(widths.values()) + len(GAP) * (len(columns) - 1) - width
        for c in [c for c in columns if c.text][::-1]:  # cut the labels, the last one first
            if excess <= 0:
                break
            floor = max(MIN_LABEL, len(c.name), len(c.unit))
            cut = min(excess, widths[c] - floor)
            if cut > 0:
                widths[c] -= cut
                excess -= cut
        droppable = [c for c in columns if not c.text]
        if excess <= 0 or not droppable:
            break
        columns.remove(droppable[-1])

    def line(values: list[str]) -> str:
        parts = [(_cut(v, widths[c]).ljust(widths[c]) if c.text else v.rjust(widths[c]))
                 for c, v in zip(columns, values)]
        return GAP.join(parts).rstrip()[:width]

    out = [line([c.name for c in columns]), line([c.unit for c in columns])]
    out += [line([cells[c][i] for c in columns]) for i in range(len(rows))]
    return "\n".join(out)


def run_table(summary, width: int = WIDTH) -> str:
    """The table of a run's ``summary`` (one row per strategy; :data:`RUN_TABLE`)."""
    _, rows = _records(summary)
    return table(rows, RUN_TABLE, width)


def sweep_columns(keys: list[str], rows: list[dict] = ()) -> list[Column]:
    """The columns of a sweep's summary: the swept values (the summary's columns before
    ``point``, headed by the last part of their dotted key; text when a row's value is a
    string), then :data:`RUN_TABLE`."""
    swept = keys[:keys.index("point")] if "point" in keys else []
    return [*(Column(k, k.rsplit(".", 1)[-1], text=any(isinstance(r.get(k), str) for r in rows),
                     exact=True) for k in swept), *RUN_TABLE]


def sweep_table(summary, width: int = WIDTH) -> str:
    """The table of a sweep's ``summary`` (one row per point and strategy)."""
    keys, rows = _records(summary)
    return table(rows, sweep_columns(keys, rows), width)


def validation_table(summary, width: int = WIDTH) -> str:
    """The table of a validation's ``summary`` (one row per strategy; :data:`VALIDATION_TABLE`;
    the trials and windows scored in one column, ``12/12``)."""
    _, rows = _records(summary)
    for row in rows:
        if "trials" in row:
            row["trials_windows"] = "/".join(Column(k, k, count=True).cell(row)
                                             for k in ("trials", "windows") if k in row)
    return table(rows, VALIDATION_TABLE, width)


def result_table(result, width: int = WIDTH) -> str:
    """The table that fits ``result`` (a :class:`~grfdist.experiment.Result`): a
    validation's, a sweep's or a run's."""
    summary = result.summary
    if getattr(result.config, "data", None):
        return validation_table(summary, width)
    if getattr(result.config, "sweep", None):
        return sweep_table(summary, width)
    return run_table(summary, width)

