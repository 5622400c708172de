"""The tables ``grfdist run`` prints: every line within 100 characters, the values those
of the summary to the printed precision, long labels cut, a dash for a missing value."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import grfdist
from grfdist.experiment.terminal import (RUN_TABLE, VALIDATION_TABLE, WIDTH, Column, format_number,
                                         run_table, sweep_table, table, validation_table)
from grfdist.human.validation.rows import (EXTRA_SUMMARY_COLUMNS, SUMMARY_COLUMNS,
                                               TOTAL_SUMMARY_COLUMNS)


def rows_of(text: str) -> list[list[str]]:
    """The cells of the rows below the two header lines (labels hold no spaces here)."""
    return [line.split() for line in text.splitlines()[2:]]


def shown_equals(cell: str, value, scale: float = 1.0) -> bool:
    """``cell`` is ``value * scale`` to the precision it is printed with."""
    if cell == "-":
        return value is None or (isinstance(value, float) and math.isnan(value))
    x = float(value) * scale
    if "e" in cell:
        mantissa = cell.split("e")[0]
        decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
        return abs(float(cell) - x) <= 0.5 * 10.0 ** (-decimals) * abs(x) * 10 + 1e-300
    decimals = len(cell.split(".")[1]) if "." in cell else 0
    return abs(float(cell) - x) <= 0.5 * 10.0 ** (-decimals) * (1 + 1e-9)


def check_values(text: str, summary: pd.DataFrame, columns) -> None:
    shown = [c for c in columns if c.key in summary.columns]
    header = text.splitlines()[0]
    for cells, (_, row) in zip(rows_of(text), summary.iterrows(), strict=True):
        assert cells[0] == row["strategy"]
        for column, cell in zip(shown[1:], cells[1:]):
            if column.text:
                assert cell == str(row[column.key])
            else:
                assert shown_equals(cell, row[column.key], column.scale), (column.key, cell, row[column.key])
    assert header.startswith("strategy")


@pytest.fixture(scope="module")
def default_summary() -> pd.DataFrame:
    return grfdist.run_experiment(None, write=False).summary


def test_the_default_experiment_fits_in_100_columns(default_summary):
    text = run_table(default_summary)
    lines = text.splitlines()
    assert len(lines) == 2 + len(default_summary)
    assert max(len(line) for line in lines) <= WIDTH
    for name in ("status", "admissible", "peak mu", "p99 mu", "CoP margin", "ankle torque", "time"):
        assert name in lines[0]
    assert "[mm]" in lines[1] and "[N m]" in lines[1] and "[us/sample]" in lines[1]
    check_values(text, default_summary, RUN_TABLE)


def test_a_failed_strategy_shows_dashes_and_long_labels_are_cut(default_summary):
    summary = default_summary.copy()
    summary.loc[0, "strategy"] = "min_norm_with_a_rather_long_label_for_its_moment_weight_100"
    summary.loc[1, ["admissible_fraction", "peak_mu", "mu_p99", "min_cop_margin",
                    "peak_ankle_torque", "us_per_sample"]] = np.nan
    summary.loc[1, "status"] = "failed"
    text = run_table(summary)
    assert max(len(line) for line in text.splitlines()) <= WIDTH
    first, second = rows_of(text)[:2]
    assert first[0].startswith("min_norm_w") and first[0].endswith("weight_100") and ".." in first[0]
    assert second[1] == "failed" and second[2:] == ["-"] * 6


def synthetic_validation(labels) -> pd.DataFrame:
    rng = np.random.default_rng(3)
    rows = []
    for label in labels:
        row = {c: float(rng.uniform(0.5, 60.0)) for c in
               SUMMARY_COLUMNS + EXTRA_SUMMARY_COLUMNS + TOTAL_SUMMARY_COLUMNS}
        row.update(strategy=label, trials=12, windows=14, support="kinematic", demand="plates",
                   failed_trials=0, non_ok_samples=int(rng.integers(0, 3000)),
                   cop_error_mm_mean=float(rng.uniform(5, 250)), vertical_rmse_bw_max=196.04)
        rows.append(row)
    return pd.DataFrame(rows)[SUMMARY_COLUMNS + EXTRA_SUMMARY_COLUMNS + TOTAL_SUMMARY_COLUMNS]


def test_a_validation_summary_fits_and_shows_its_values():
    summary = synthetic_validation(["rocker_lever", "pseudo_inverse", "zielinska_trojnacki"])
    text = validation_table(summary)
    assert max(len(line) for line in text.splitlines()) <= WIDTH
    header = text.splitlines()[:2]
    assert "trials/" in header[0] and "windows" in header[1] and "[%BW]" in header[1]
    for cells, (_, row) in zip(rows_of(text), summary.iterrows(), strict=True):
        assert cells[0] == row["strategy"] and cells[1] == "12/14"
        values = [row[c.key] for c in VALIDATION_TABLE[2:]]
        assert len(cells) == 2 + len(values)
        for cell, value in zip(cells[2:], values):
            assert shown_equals(cell, value), (cell, value)
    assert rows_of(text)[0][-1] == str(summary["non_ok_samples"].iloc[0])


def test_a_validation_without_non_ok_samples_and_with_long_labels():
    summary = synthetic_validation(["rocker_lever_phase_weight_0.4_pivot_height_1.4", "min_norm"])
    text = validation_table(summary.drop(columns="non_ok_samples"))
    assert max(len(line) for line in text.splitlines()) <= WIDTH
    assert "not ok" not in text and ".." in rows_of(text)[0][0]


def test_a_sweep_table_leads_with_the_swept_values(default_summary):
    points = []
    for step in (0.03, 0.05):
        frame = default_summary.copy()
        frame.insert(0, "motion.plan.step_length", step)
        frame.insert(1, "point", f"p{step}")
        points.append(frame)
    summary = pd.concat(points, ignore_index=True)
    text = sweep_table(summary)
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= WIDTH
    assert lines[0].split()[:2] == ["step_length", "strategy"]
    assert [cells[0] for cells in rows_of(text)] == ["0.03"] * len(default_summary) + \
        ["0.05"] * len(default_summary)


def test_narrow_tables_leave_out_the_last_columns_never_the_label():
    rows = [{"strategy": "zielinska_trojnacki", "a": 1.23456, "b": 2.5, "c": 1e6}]
    columns = [Column("strategy", "strategy", text=True), Column("a", "alpha"), Column("b", "beta"),
               Column("c", "gamma")]
    assert table(rows, columns, width=200).splitlines()[2].split() == ["zielinska_trojnacki", "1.23",
                                                                        "2.50", "1000000"]
    narrow = table(rows, columns, width=30)
    assert max(len(line) for line in narrow.splitlines()) <= 30
    assert narrow.splitlines()[0].split()[0] == "strategy" and "gamma" not in narrow


@pytest.mark.parametrize("value, text", [
    (0.0, "0"), (-0.0, "0"), (1.0, "1.00"), (0.08669, "0.0867"), (-85.344, "-85.3"),
    (40.029, "40.0"), (1721, "1721"), (123456.7, "123457"), (float("nan"), "-"), (None, "-"),
    (-1e-15, "-1.00e-15"), (999.96, "1000"),
])
def test_format_number(value, text):
    assert format_number(value) == text


def test_a_summary_without_rows_prints_the_headers():
    lines = run_table(pd.DataFrame(columns=["strategy", "status"])).splitlines()
    assert len(lines) == 2 and lines[0].startswith("strategy  status")
