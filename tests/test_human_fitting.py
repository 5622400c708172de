"""rocker_lever's fit and the support-mask studies on synthetic trials whose measured
per-foot split is rocker_lever's own with known parameters (no recorded data)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from grfdist import get_strategy
from grfdist.human.body.events import GaitEvent
from grfdist.human.body.feet import FootGeometry
from grfdist.studies.fitting import (IN_SAMPLE, fit_phase_prior, fit_rocker, loso, loso_phase_prior,
                                   phase_grid)
from grfdist.studies.event_studies import shift_events, shift_sensitivity, whole_window
from grfdist.human.validation.trial import MeasuredFeet, Trial
from grfdist.human.validation import PreparedTrial, evaluate

import grfdist.studies.fitting as fitting

DT = 0.005  # s
HALF_LENGTH = 0.13  # m
HEEL_STRIKE_L, TOE_OFF_R = 0.3025, 0.7025  # s, between samples
DEFAULTS = dict(trailing_cop=0.68, leading_cop_start=0.15, leading_cop_gain=0.11, pivot_height=2.9,
                shear_exchange=0.21, exchange_ap_weight=-2.09)
TRUE_A = dict(trailing_cop=0.62, leading_cop_start=0.20, leading_cop_gain=0.06, pivot_height=1.2,
              shear_exchange=0.1, exchange_ap_weight=-1.0)
TRUE_B = dict(trailing_cop=0.75, leading_cop_start=0.12, leading_cop_gain=0.20, pivot_height=0.8,
              shear_exchange=0.3, exchange_ap_weight=-3.0)
def assert_shear_recovered(params: dict, true: dict, label=None) -> None:
    """The antero-posterior fit: ``pivot_height`` to 0.03 m, ``shear_exchange`` to 0.015
    and ``exchange_ap_weight`` to 0.05 (search tolerance and rounding to 0.01)."""
    for name, tolerance in (("pivot_height", 0.03), ("shear_exchange", 0.015), ("exchange_ap_weight", 0.05)):
        assert params[name] == pytest.approx(true[name], abs=tolerance), (label, name)


def synthetic_trial(params: dict, subject: str = "A", name: str | None = None,
                    heel_strike: float = HEEL_STRIKE_L) -> PreparedTrial:
    """One step along +x at 200 Hz: right foot (trailing, centre x = 0) in stance
    until its toe off at 0.7025 s, left foot (leading, x = 0.6 m) from its
    ``heel_strike``; total vertical force 700 N, the ZMP moving forwards from under
    the right forefoot (at 0.3025 s) to under the left one (at the toe off). The
    plates measure rocker_lever's split with ``params`` on the kinematic Problem."""
    time = np.arange(0.0, 1.0, DT)
    t = time.size
    zmp_x = np.clip((time - HEEL_STRIKE_L) / (TOE_OFF_R - HEEL_STRIKE_L) * 0.58, -0.1, 0.7)
    zmp = np.column_stack([zmp_x, -0.1 + 0.2 * zmp_x / 0.6, np.zeros(t)])
    force = np.column_stack([40.0 - 80.0 * time, np.zeros(t), np.full(t, 700.0)])
    moment = np.cross(zmp, force) + np.column_stack([np.zeros((t, 2)), np.full(t, 0.5)])

    def foot(x, y):
        centre = np.tile([x, y, 0.0], (t, 1))
        return FootGeometry(centre=centre, yaw=np.zeros(t), half_length=HALF_LENGTH, half_width=0.05,
                            ankle_offset=np.array([-0.06, 0.0, 0.08]),
                            heel=centre - [HALF_LENGTH, 0.0, 0.0], forefoot=centre + [0.07, 0.0, 0.0])

    empty = MeasuredFeet(np.zeros((t, 2, 3)), np.full((t, 2, 3), np.nan), np.full((t, 2), np.nan))
    trial = Trial(name=name or f"{subject}_1", subject=subject, time=time, force=force, moment=moment,
                  measured=empty, geometry={"L": foot(0.6, 0.1), "R": foot(0.0, -0.1)},
                  events=[GaitEvent("L", "heel_strike", heel_strike), GaitEvent("R", "toe_off", TOE_OFF_R)],
                  mass=700.0 / 9.81, feet=("L", "R"))
    problem, idx = trial.problem("kinematic")
    split = get_strategy("rocker_lever", **params).solve(problem)
    forces = np.zeros((t, 2, 3))
    forces[idx] = split.forces
    cops, free = np.full((t, 2, 3), np.nan), np.full((t, 2), np.nan)
    cops[idx], free[idx] = split.cops, split.moments[..., 2]
    unloaded = forces[..., 2] <= 1.0  # N: no CoP on an empty plate
    cops[unloaded], free[unloaded] = np.nan, np.nan
    trial = dataclasses.replace(trial, measured=MeasuredFeet(forces, cops, free))
    return PreparedTrial(trial, problem, idx, "kinematic")


def vertical_rmse(prepared, params) -> float:
    result = evaluate(prepared, [("rocker_lever", params)])
    return float(result.validation.query("component == 'vertical'")["value"].mean())


def test_the_synthetic_trial_has_a_scored_double_support():
    item = synthetic_trial(TRUE_A)
    window = item.trial.measured_double_support
    assert 50 <= window.sum() <= 80  # of the 80 kinematic double-support samples
    assert vertical_rmse([item], TRUE_A) < 1e-9
    assert vertical_rmse([item], DEFAULTS) > 0.5  # % BW: the defaults do not fit it


def test_fit_recovers_the_parameters_that_produced_the_split():
    """Tolerance: 0.003 of sole length (0.8 mm; the search tolerance 0.002 plus the
    rounding to 0.001) for the CoP priors; the rest as :func:`assert_shear_recovered`, and
    the fitted rule reproduces the antero-posterior force."""
    params = fit_rocker([synthetic_trial(TRUE_A)])
    for name in ("trailing_cop", "leading_cop_start", "leading_cop_gain"):
        assert params[name] == pytest.approx(TRUE_A[name], abs=0.003), name
    assert_shear_recovered(params, TRUE_A)
    assert fitting.mean_score([synthetic_trial(TRUE_A)], params, "ap") < 0.02  # % BW


def test_loso_folds_fit_only_on_the_other_subject():
    """Subject A's plates follow TRUE_A, B's TRUE_B: the fold that holds out A must
    find B's parameters (and vice versa), fit its training trial exactly and miss the
    held-out one; the in-sample fold scores both."""
    prepared = [synthetic_trial(TRUE_A, "A"), synthetic_trial(TRUE_B, "B")]
    scores, folds = loso(prepared)
    assert list(folds.held_out) == ["A", "B", IN_SAMPLE]
    for held_out, other in (("A", TRUE_B), ("B", TRUE_A)):
        fold = folds.set_index("held_out").loc[held_out]
        for name in ("trailing_cop", "leading_cop_start", "leading_cop_gain"):
            assert fold[name] == pytest.approx(other[name], abs=0.003), (held_out, name)
        assert_shear_recovered(fold, other, held_out)
        assert fold.train_vertical < 0.05  # % BW
        rows = scores[scores.held_out == held_out]
        assert list(rows.trial) == [f"{held_out}_1"]
        assert rows.vertical.iloc[0] > 1.0  # % BW: the other subject's parameters miss it
    assert sorted(scores[scores.held_out == IN_SAMPLE].trial) == ["A_1", "B_1"]


def test_loso_never_passes_the_held_out_subject_to_the_fit(monkeypatch):
    prepared = [synthetic_trial(DEFAULTS, s, f"{s}_{k}") for s in "PQR" for k in (1, 2)]
    seen = []
    monkeypatch.setattr(fitting, "fit_rocker",
                        lambda train: seen.append(sorted(p.trial.name for p in train)) or dict(DEFAULTS))
    scores, folds = loso(prepared)
    assert seen == [["Q_1", "Q_2", "R_1", "R_2"], ["P_1", "P_2", "R_1", "R_2"],
                    ["P_1", "P_2", "Q_1", "Q_2"], sorted(p.trial.name for p in prepared)]
    for subject in "PQR":
        assert sorted(scores[scores.held_out == subject].trial) == [f"{subject}_1", f"{subject}_2"]


def test_loso_needs_two_subjects():
    with pytest.raises(ValueError, match="two subjects"):
        loso([synthetic_trial(DEFAULTS, "A")])


PHASE_A = dict(DEFAULTS, phase_weight=0.5, phase_start=0.2, phase_end=0.8)
PHASE_B = dict(DEFAULTS, phase_weight=0.75, phase_start=0.1, phase_end=0.9)
SMALL_GRID = {"phase_weight": [0.25, 0.5, 0.75], "phase_start": [0.1, 0.2, 0.3],
              "phase_end": [0.7, 0.8, 0.9]}


def test_the_phase_grid_tries_no_prior_once_and_only_ordered_ramps():
    points = phase_grid({"phase_weight": [0.5], "phase_start": [0.2, 0.8], "phase_end": [0.5, 0.9]})
    assert points == [{"phase_weight": 0.0},
                      {"phase_weight": 0.5, "phase_start": 0.2, "phase_end": 0.5},
                      {"phase_weight": 0.5, "phase_start": 0.2, "phase_end": 0.9},
                      {"phase_weight": 0.5, "phase_start": 0.8, "phase_end": 0.9}]


@pytest.mark.parametrize("truth,expected", [
    (PHASE_A, {"phase_weight": 0.5, "phase_start": 0.2, "phase_end": 0.8}),
    (DEFAULTS, {"phase_weight": 0.0})])
def test_phase_fit_finds_the_prior_that_produced_the_split(truth, expected):
    """The plates measure rocker_lever with (or without) a phase prior: the fit returns
    the grid point that made them (phase_weight 0 when there was none)."""
    assert fit_phase_prior([synthetic_trial(truth)], grid=SMALL_GRID) == expected


def test_phase_fit_refuses_a_trial_given_twice():
    item = synthetic_trial(PHASE_A)
    with pytest.raises(ValueError, match="A_1 window 0 is given more than once"):
        fit_phase_prior([item, item], grid=SMALL_GRID)
    with pytest.raises(ValueError, match="no trials"):
        fit_phase_prior([], grid=SMALL_GRID)


def test_phase_loso_scores_each_subject_with_the_other_subjects_prior():
    prepared = [synthetic_trial(PHASE_A, "A"), synthetic_trial(PHASE_B, "B")]
    scores, folds = loso_phase_prior(prepared, grid=SMALL_GRID)
    folds = folds.set_index("held_out")
    for held_out, other in (("A", PHASE_B), ("B", PHASE_A)):
        for name in ("phase_weight", "phase_start", "phase_end"):
            assert folds.loc[held_out, name] == other[name], (held_out, name)
        assert folds.loc[held_out, "train_vertical"] < 1e-9
        held = scores[scores.held_out == held_out]
        assert list(held.trial) == [f"{held_out}_1"] and held.vertical.iloc[0] > 0.5
    assert sorted(scores[scores.held_out == IN_SAMPLE].trial) == ["A_1", "B_1"]


def first_and_last(support: np.ndarray) -> tuple[int, int]:
    on = np.flatnonzero(support)
    return int(on[0]), int(on[-1])


@pytest.mark.parametrize("kind,shift,foot,edge", [("heel_strike", 0.02, 0, 0), ("heel_strike", -0.03, 0, 0),
                                                  ("toe_off", -0.02, 1, 1), ("toe_off", 0.045, 1, 1)])
def test_shifted_events_move_the_support_edge_by_the_shift(kind, shift, foot, edge):
    item = synthetic_trial(DEFAULTS)
    moved = shift_events(item, kind, shift)
    before, after = item.trial.kinematic_support(), moved.trial.kinematic_support()
    steps = round(shift / DT)
    assert first_and_last(after[:, foot])[edge] - first_and_last(before[:, foot])[edge] == steps
    assert first_and_last(after[:, foot])[1 - edge] == first_and_last(before[:, foot])[1 - edge]
    np.testing.assert_array_equal(after[:, 1 - foot], before[:, 1 - foot])
    # the Problem is rebuilt from the moved events
    np.testing.assert_array_equal(moved.problem.support, after[moved.index])
    # the plates are untouched
    np.testing.assert_array_equal(moved.trial.measured.forces, item.trial.measured.forces)


def test_shift_sensitivity_costs_only_once_the_mask_cuts_the_measured_double_support():
    """The plates' double support starts about 0.03 s after the kinematic heel strike
    and ends as long before the toe off: shifts up to 0.02 s leave every scored
    sample's split unchanged, 0.06 s forces a loaded foot's share onto the other."""
    item = synthetic_trial(DEFAULTS)
    table = shift_sensitivity([item], strategies=("rocker_lever",), shifts=(0.0, 0.01, 0.02, 0.06))
    assert list(table.event) == ["heel_strike"] * 4 + ["toe_off"] * 4
    assert list(table.shift_ms) == [0, 10, 20, 60, 0, -10, -20, -60]
    by = table.set_index(["event", "shift_ms"]).rocker_lever
    for event, sign in (("heel_strike", 1), ("toe_off", -1)):
        assert by[(event, 0)] < 1e-9
        assert by[(event, sign * 10)] < 1e-9 and by[(event, sign * 20)] < 1e-9
        assert by[(event, sign * 60)] > 0.5  # % BW


def test_shifting_events_of_a_plate_mask_is_refused():
    item = synthetic_trial(DEFAULTS)
    oracle = PreparedTrial(item.trial, *item.trial.problem("plates"), "plates")
    with pytest.raises(ValueError, match="kinematic"):
        shift_events(oracle, "heel_strike", 0.01)
    with pytest.raises(ValueError, match="heel_strike"):
        shift_events(item, "midstance", 0.01)


def test_whole_window_scores_every_sample_and_finds_phantom_loads():
    """Plates that follow the mask give no error anywhere; a mask whose heel strike
    comes 60 ms before the plates' gives the landing foot load while its plate reads
    nothing, outside the measured double support."""
    threshold_bw = 100.0 * 20.0 / 700.0  # a plate below 20 N is unloaded
    exact = whole_window([synthetic_trial(DEFAULTS)]).iloc[0]
    assert exact.vertical_all < 1e-9 and exact.vertical_outside < 1e-9
    assert exact.phantom_max <= threshold_bw  # the shares below 20 N at the edges
    late_plates = synthetic_trial(DEFAULTS, heel_strike=HEEL_STRIKE_L + 0.06)
    early_mask = shift_events(late_plates, "heel_strike", -0.06)
    wide = whole_window([early_mask]).iloc[0]
    assert wide.phantom_max > 2 * threshold_bw
    assert wide.vertical_outside > 0.5  # % BW (0 when the mask follows the plates)
    assert whole_window([late_plates]).iloc[0].vertical_all < 1e-9
