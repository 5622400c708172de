"""Whole-cycle scores: per-foot RMSE over the window's plate-covered stance, single
support included, beside the double-support scores (Schreiber & Moissenet 2019 data)."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist.human.validation import default_data_dir, evaluate, prepare
from grfdist.human.validation.rows import CYCLE_SUMMARY_COLUMNS
from grfdist.human.validation.scoring import score_cycle

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")


def test_score_cycle_known_values_and_sampling_interval():
    s, weight = 40, 700.0
    meas = np.zeros((s, 2, 3))
    meas[:, 0, 2] = 700.0
    pred = meas.copy()
    pred[:, 0, 2] -= 14.0
    pred[:, 1, 2] += 14.0  # 2 % BW on each foot
    heading = np.zeros(s)
    feet = score_cycle(pred, meas, heading, weight)
    assert [f["vertical"] for f in feet] == pytest.approx([2.0, 2.0])
    assert feet[0]["ap"] == 0.0
    fine = score_cycle(np.repeat(pred, 5, axis=0), np.repeat(meas, 5, axis=0), np.zeros(5 * s), weight)
    assert fine == feet  # a mean over samples: the interval does not change it


@needs_data
def test_cycle_scores_in_rows_and_summary():
    prepared = prepare(DATA, trials=[DATA / "schreiber2019/2014050/2014050_C5_05.trc"])
    result = evaluate(prepared, ["rocker_lever"])
    assert set(CYCLE_SUMMARY_COLUMNS) <= set(result.summary.columns)
    rows = result.validation.set_index("component")
    case = prepared[0]
    stance = case.trial.plate_loaded[case.index].any(axis=1)
    assert rows.loc["vertical", "cycle_samples"] == stance.sum() > case.scored_mask.sum()
    # single support is trivial: the cycle error is below the double-support one
    assert rows.loc["vertical", "cycle_value"] < rows.loc["vertical", "value"]
    assert result.summary.cycle_vertical_rmse_bw_mean.iloc[0] == pytest.approx(
        rows.loc["vertical", "cycle_value"])
    assert np.isnan(rows.loc["cop"].get("cycle_value", np.nan))
