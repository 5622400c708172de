"""Scores on synthetic cases with known answers, and on a recorded trial: every
strategy's feet add up to the measured total (Schreiber & Moissenet 2019 data)."""

from __future__ import annotations

import numpy as np
import pytest

import grfdist
from grfdist.human import load_trial, pearson_r, rmse, score_split
from grfdist.human.validation import default_data_dir, evaluate, summarise, prepare

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
G = 9.81


def test_rmse_and_pearson_known_values():
    assert rmse([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]) == 0.0
    assert rmse([0.0, 0.0], [3.0, 4.0]) == pytest.approx(np.sqrt(12.5))
    assert pearson_r([1.0, 2.0, 3.0], [2.0, 4.0, 6.5]) > 0.99
    assert pearson_r([1.0, 2.0, 3.0], [3.0, 2.0, 1.0]) == pytest.approx(-1.0)
    assert np.isnan(pearson_r([1.0, 1.0, 1.0], [1.0, 2.0, 3.0]))
    assert np.isnan(rmse([], []))


def test_score_split_on_a_case_with_known_answer():
    """Walking along +y (heading pi/2): AP is world y, ML is world -x. Foot 0 is
    predicted 35 N too high vertically and 7 N too far forward; its CoP 3 mm off
    sideways and 4 mm forward (5 mm); free moment off by 2 N m."""
    s, weight = 50, 700.0
    t = np.linspace(0.0, 1.0, s)
    meas = np.zeros((s, 2, 3))
    meas[:, 0, 2] = 700.0 * t
    meas[:, 1, 2] = 700.0 * (1 - t)
    meas[:, 0, 1] = 50.0 * t
    pred = meas.copy()
    pred[:, 0, 2] += 35.0
    pred[:, 0, 1] += 7.0
    pred[:, 1, 0] += 14.0  # foot 1: 14 N towards +x = 14 N to the right (ML = -14)
    meas_cops = np.zeros((s, 2, 3))
    pred_cops = meas_cops.copy()
    pred_cops[:, 0, 0] += 0.003
    pred_cops[:, 0, 1] += 0.004
    meas_free = np.zeros((s, 2))
    pred_free = meas_free + np.array([2.0, 0.0])
    scores = score_split(pred, pred_cops, pred_free, meas, meas_cops, meas_free,
                         np.full(s, np.pi / 2), weight)
    assert scores[0].rmse_bw["vertical"] == pytest.approx(5.0)  # 35 / 700 = 5 % BW
    assert scores[0].rmse_bw["ap"] == pytest.approx(1.0)  # 7 / 700
    assert scores[0].rmse_bw["ml"] == pytest.approx(0.0, abs=1e-12)
    assert scores[1].rmse_bw["ml"] == pytest.approx(2.0)  # 14 / 700
    assert scores[1].rmse_bw["vertical"] == pytest.approx(0.0, abs=1e-12)
    assert scores[0].r["vertical"] == pytest.approx(1.0)  # an offset keeps r = 1
    assert scores[0].cop_error_mm == pytest.approx(5.0)
    assert scores[1].cop_error_mm == pytest.approx(0.0)
    assert scores[0].free_moment_rmse == pytest.approx(2.0)
    assert scores[0].samples == s


def test_score_split_rejects_a_missing_body_weight():
    z = np.zeros((3, 2, 3))
    with pytest.raises(ValueError, match="weight"):
        score_split(z, z, z[..., 0], z, z, z[..., 0], np.zeros(3), 0.0)


@needs_data
def test_every_strategy_splits_the_measured_total_in_double_support():
    trial = load_trial(DATA / "schreiber2019/2014050/2014050_C5_05.trc", mass=61.9)
    problem, idx = trial.problem()
    window = trial.measured_double_support[idx]
    ds = problem.select(window)
    measured_total = trial.measured.forces[idx][window].sum(axis=1)
    mg = 61.9 * G
    for name in grfdist.available_strategies():
        solution = grfdist.solve(ds, name)
        np.testing.assert_allclose(solution.forces.sum(axis=1), measured_total, atol=1e-6,
                                   err_msg=name)
        residual = grfdist.equilibrium_residual(ds, solution)
        assert np.abs(residual[:, :3]).max() <= 1e-9 * mg, name
        if name != "zielinska_trojnacki":  # documented: it leaves the yaw residual
            assert np.abs(residual[:, 3:]).max() <= 1e-9 * mg, name


@needs_data
def test_validate_tables_have_the_promised_columns(tmp_path):
    from grfdist.experiment.recorded import write_validation
    from grfdist.human.validation import SUMMARY_COLUMNS
    prepared = prepare(DATA, trials=[DATA / "schreiber2019/2014050/2014050_C5_05.trc"])
    result = evaluate(prepared, ["rocker_lever", "kajita_ratio"])
    assert list(result.summary.columns[:len(SUMMARY_COLUMNS)]) == SUMMARY_COLUMNS
    assert len(result.validation) == 2 * 5  # strategies x components
    assert set(result.validation.component) == {"vertical", "ap", "ml", "cop", "free_moment"}
    assert (result.summary.trials == 1).all()
    # the summary is the mean over trials of the per-trial rows
    vertical = result.validation[result.validation.component == "vertical"]
    summary = summarise(result.validation).set_index("strategy")
    for _, row in vertical.iterrows():
        assert summary.loc[row.strategy, "vertical_rmse_bw_mean"] == pytest.approx(row.value)
    # no citation unless the data gives one
    assert "Schreiber" not in write_validation(result, tmp_path / "plain", figures=False).joinpath(
        "validation_summary.md").read_text()
    result.citation = "Schreiber C. & Moissenet F. (2019)."
    out = write_validation(result, tmp_path)
    for name in ("validation.csv", "validation_summary.csv", "validation_summary.md",
                 "2014050_C5_05_vertical.png"):
        assert (out / name).stat().st_size > 0
    assert "Data: Schreiber C. & Moissenet F. (2019)." in (out / "validation_summary.md").read_text()


@needs_data
def test_a_failing_strategy_is_reported_not_raised():
    prepared = prepare(DATA, trials=[DATA / "schreiber2019/2014050/2014050_C5_05.trc"])
    result = evaluate(prepared, [("rocker_lever", {"pivot_height": -1.0})])
    assert result.validation["value"].isna().all()
    assert "pivot_height" in result.validation["error"].iloc[0]
    assert result.summary["failed_trials"].iloc[0] == 1


def test_cop_error_skips_samples_where_the_predicted_foot_carries_a_vanishing_share():
    """Foot 1 predicted with 1 % of the load and its CoP 2 m away on the first 10
    samples (the 1/share offset of a rule near a vanishing share): those samples leave
    the CoP error (counted in cop_samples) but stay in the force error."""
    s, weight = 40, 700.0
    meas = np.zeros((s, 2, 3))
    meas[:, :, 2] = 350.0
    pred = meas.copy()
    pred[:10, 1, 2], pred[:10, 0, 2] = 7.0, 693.0
    cops = np.zeros((s, 2, 3))
    pred_cops = cops.copy()
    pred_cops[:10, 1, 0] = 2.0
    pred_cops[10:, 1, 0] = 0.004
    scores = score_split(pred, pred_cops, np.zeros((s, 2)), meas, cops, np.zeros((s, 2)),
                         np.zeros(s), weight)
    assert scores[1].cop_samples == 30 and scores[0].cop_samples == 40
    assert scores[1].cop_error_mm == pytest.approx(4.0)
    assert scores[0].cop_error_mm == pytest.approx(0.0)
    assert scores[1].rmse_bw["vertical"] == pytest.approx(100 * np.sqrt(10 / 40) * 343 / 700)
    none = score_split(pred, pred_cops, np.zeros((s, 2)), meas, cops, np.zeros((s, 2)),
                       np.zeros(s), weight, load_share=0.999)
    assert none[1].cop_samples == 0 and np.isnan(none[1].cop_error_mm)
