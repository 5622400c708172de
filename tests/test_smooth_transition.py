"""Smooth transition assumption: curves, phase clock, heading frame, statuses, residuals."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import grfdist
from grfdist import Status
from grfdist.strategies.smooth_transition import K1, K2, REASONS, anterior_curve, vertical_curve
from states import double_support_states, problem_from_states

FEET = [[0.3, 0.1, 0.0], [0.0, -0.1, 0.0]]  # contact 0 = L ahead, 1 = R behind
FORCE = (30.0, -12.0, 600.0)
ZMP = (0.15, 0.0)


def _gait(pattern, force=FORCE, zmp=ZMP, dt=0.01, feet=FEET, yaw=0.0, ankle=0.05):
    """Problem from a support pattern: 'L' only contact 0, 'R' only contact 1, 'D' both.
    ``force`` (3,) or (T, 3); M_O = zmp x F (ZMP on z = 0); everything turned by ``yaw``
    about the world z axis."""
    t = len(pattern)
    support = np.array([[c in "LD", c in "RD"] for c in pattern])
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    force = np.broadcast_to(np.asarray(force, float), (t, 3)) @ rot.T
    point = np.broadcast_to(np.append(np.asarray(zmp, float), 0.0), (t, 3)) @ rot.T
    positions = np.broadcast_to(np.asarray(feet, float) @ rot.T, (t, 2, 3))
    return grfdist.Problem.from_wrench(
        force=force, moment=np.cross(point, force), contact_positions=positions,
        contact_yaw=np.full((t, 2), yaw), support=support, half_length=0.11, half_width=0.05,
        friction=0.8, ankle_offset=[[0, 0, ankle]] * 2, time=dt * np.arange(t), mass=60.0)


# R single support 0-4, double support 5-14 (L lands at 5, R lifts at 15: 2T = 0.1 s),
# L single support 15-24, double support 25-29 cut by the end (R lands at 25)
WALK = "R" * 5 + "D" * 10 + "L" * 10 + "D" * 5


def _assert_balanced(problem, solution):
    residual = grfdist.equilibrium_residual(problem, solution)
    bound = 1e-9 * problem.mass * problem.gravity
    assert np.abs(residual).max() <= bound


# ---------------------------------------------------------------- curves
def test_constants():
    assert K1 == pytest.approx(math.exp(4 / 9), rel=1e-15)
    assert K2 == pytest.approx(math.exp(-12 / 9) / 2, rel=1e-15)  # (k1 / 2) e^(-16/9)


def test_vertical_curve_at_0_T_2T():
    np.testing.assert_allclose(vertical_curve([0.0, 1.0, 2.0]), [1.0, math.exp(-1), math.exp(-8)],
                               rtol=1e-15)


def test_anterior_curve_endpoints_and_middle():
    assert anterior_curve(0.0) == pytest.approx(1.0, abs=1e-15)
    assert anterior_curve(2.0) == pytest.approx(0.0, abs=1e-15)
    assert anterior_curve(1.0) == pytest.approx(math.exp(1 / 3) - math.exp(-4 / 3) / 2, rel=1e-14)
    # the maximum sits just before Tp = 2T/3 and exceeds 1 (push-off of the trailing foot)
    x = np.linspace(0, 2, 20001)
    assert 1.4 < anterior_curve(x).max() < 1.5


# ---------------------------------------------------------------- known answers
def test_heel_strike_sample_gives_the_trailing_foot_everything():
    problem = _gait(WALK)
    sol = grfdist.solve(problem, "smooth_transition")
    np.testing.assert_allclose(sol.forces[5], [[0, 0, 0], FORCE], atol=1e-12)
    assert sol.extras["x"][5] == 0.0 and sol.extras["trailing"][5] == 1
    _assert_balanced(problem, sol)


def test_forces_at_t_equal_T():
    problem = _gait(WALK)
    sol = grfdist.solve(problem, "smooth_transition")
    assert sol.extras["half_duration"][10] == pytest.approx(0.05)
    assert sol.extras["x"][10] == pytest.approx(1.0, abs=1e-12)
    c_ap = math.exp(1 / 3) - math.exp(-4 / 3) / 2
    trailing = [30 * c_ap, -12 * math.exp(-1), 600 * math.exp(-1)]
    np.testing.assert_allclose(sol.forces[10, 1], trailing, rtol=1e-11)
    np.testing.assert_allclose(sol.forces[10, 0], np.array(FORCE) - trailing, rtol=1e-11)


def test_moments_follow_the_vertical_curve():
    problem = _gait(WALK)
    sol = grfdist.solve(problem, "smooth_transition")
    ankle = np.cross(sol.cops - problem.ankle_points, sol.forces) + sol.moments  # (T, 2, 3)
    tau_0 = ankle.sum(axis=1)
    ds = slice(5, 15)
    c_v = np.exp(-(np.arange(10) / 5.0) ** 3)  # x = t / T, T = 0.05 s, 0.01 s steps
    np.testing.assert_allclose(ankle[ds, 1], c_v[:, None] * tau_0[ds], atol=1e-10)
    np.testing.assert_allclose(sol.moments[..., :2], 0, atol=0)


def test_single_support_takes_the_whole_demand_at_the_zmp():
    problem = _gait(WALK)
    sol = grfdist.solve(problem, "smooth_transition")
    np.testing.assert_allclose(sol.forces[0:5, 1], np.broadcast_to(FORCE, (5, 3)), atol=1e-12)
    np.testing.assert_allclose(sol.cops[0:5, 1], np.broadcast_to([0.15, 0.0, 0.0], (5, 3)), atol=1e-12)
    assert (sol.forces[0:5, 0] == 0).all() and (sol.forces[15:25, 1] == 0).all()


def test_axes_are_the_heading_frame():
    flat = grfdist.solve(_gait(WALK), "smooth_transition")
    psi = 0.6
    problem = _gait(WALK, yaw=psi)
    turned = grfdist.solve(problem, "smooth_transition")
    c, s = np.cos(psi), np.sin(psi)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(turned.forces, flat.forces @ rot.T, atol=1e-10)
    np.testing.assert_allclose(turned.cops, flat.cops @ rot.T, atol=1e-10)
    _assert_balanced(problem, turned)


def test_heel_strike_reference_scales_the_total_at_heel_strike():
    t = len(WALK)
    force = np.column_stack([np.full(t, 30.0), np.full(t, -12.0), 600.0 + 10.0 * np.arange(t)])
    problem = _gait(WALK, force=force)
    sol = grfdist.solve(problem, "smooth_transition", reference="heel_strike")
    # heel strike at sample 5: F_z = 650 N; at sample 10 (x = 1) the trailing foot
    # carries 650 e^-1, the leading one the rest of F_z = 700 N
    assert sol.forces[10, 1, 2] == pytest.approx(650 * math.exp(-1), rel=1e-12)
    assert sol.forces[10, 0, 2] == pytest.approx(700 - 650 * math.exp(-1), rel=1e-12)
    inst = grfdist.solve(problem, "smooth_transition")
    assert inst.forces[10, 1, 2] == pytest.approx(700 * math.exp(-1), rel=1e-12)
    _assert_balanced(problem, sol)


def test_exponential_anterior_option():
    sol = grfdist.solve(_gait(WALK), "smooth_transition", anterior="exponential")
    np.testing.assert_allclose(sol.forces[10, 1], np.array(FORCE) * math.exp(-1), rtol=1e-11)


# ---------------------------------------------------------------- outside transitions
def _lever_share_of_contact_0(problem, samples):
    """Share of contact 0 from the ZMP on the segment between the sole centres,
    written out here: ((z - o_1) . (o_0 - o_1)) / |o_0 - o_1|^2, clamped."""
    o = problem.contact_positions[samples][..., :2]
    z = problem.zmp[samples, :2]
    u = o[:, 0] - o[:, 1]
    return np.clip(((z - o[:, 1]) * u).sum(axis=1) / (u * u).sum(axis=1), 0, 1)


def test_phase_cut_at_the_end_is_not_a_transition():
    problem = _gait(WALK)
    sol = grfdist.solve(problem, "smooth_transition")
    assert (sol.status[25:30] == Status.FALLBACK).all()
    assert (sol.extras["outside_transition"][25:30] == REASONS.index("no_toe_off")).all()
    assert np.isnan(sol.extras["x"][25:30]).all() and (sol.extras["trailing"][25:30] == -1).all()
    share = _lever_share_of_contact_0(problem, np.arange(25, 30))
    np.testing.assert_allclose(sol.forces[25:30, 0], share[:, None] * np.array(FORCE), rtol=1e-12)
    np.testing.assert_allclose(sol.forces[25:30, 1], (1 - share)[:, None] * np.array(FORCE), rtol=1e-12)
    # the complete phase and single support stay what they were
    assert (sol.extras["outside_transition"][5:15] == 0).all()
    assert (sol.extras["outside_transition"][15:25] == -1).all()
    assert (sol.status[5:25] != Status.FALLBACK).all()
    _assert_balanced(problem, sol)


def test_phase_cut_at_the_start_is_not_a_transition():
    problem = _gait("D" * 5 + "L" * 5 + "D" * 10 + "R" * 5)
    sol = grfdist.solve(problem, "smooth_transition")
    assert (sol.status[0:5] == Status.FALLBACK).all()
    assert (sol.extras["outside_transition"][0:5] == REASONS.index("no_heel_strike")).all()
    np.testing.assert_allclose(sol.extras["x"][10:20], np.arange(10) / 5.0, atol=1e-12)
    assert (sol.extras["trailing"][10:20] == 0).all()
    _assert_balanced(problem, sol)


def test_all_double_support_has_no_events():
    problem = _gait("D" * 6)
    sol = grfdist.solve(problem, "smooth_transition")
    assert (sol.status == Status.FALLBACK).all()
    assert (sol.extras["outside_transition"] == REASONS.index("no_events")).all()
    _assert_balanced(problem, sol)


def test_landing_foot_that_lifts_again_is_not_a_transition():
    # L lands at 3 and lifts at 6 while R stays: no toe off of the trailing foot
    problem = _gait("R" * 3 + "D" * 3 + "R" * 3)
    sol = grfdist.solve(problem, "smooth_transition")
    assert (sol.status[3:6] == Status.FALLBACK).all()
    assert (sol.extras["outside_transition"][3:6] == REASONS.index("landing_foot_lifts")).all()
    _assert_balanced(problem, sol)


def test_standing_phases_of_the_default_gait_are_split_at_the_zmp():
    from grfdist.experiment.config import load_config
    cfg, _ = load_config(None)
    problem = cfg.motion.build(cfg.robot, cfg.contacts)
    sol = grfdist.solve(problem, "smooth_transition")
    first, last = problem.time[0], problem.time[-1]
    standing_start = (problem.n_support == 2) & (problem.time < 1.2)  # before the first toe off
    standing_end = (problem.n_support == 2) & (problem.time > last - 1.2)
    assert standing_start.sum() == 240 and standing_end.sum() == 241
    reason = sol.extras["outside_transition"]
    assert (reason[standing_start] == REASONS.index("no_heel_strike")).all()
    assert (reason[standing_end] == REASONS.index("no_toe_off")).all()
    assert (sol.status[standing_start | standing_end] == Status.FALLBACK).all()
    # every other double-support sample is a transition (heel strike to toe off)
    walking = (problem.n_support == 2) & ~standing_start & ~standing_end
    assert walking.sum() == 761 - 481 and (reason[walking] == 0).all()
    # t = 0.3 s: ZMP (about) midway between the feet -> about 50/50 of the weight
    i = int(np.argmin(np.abs(problem.time - (first + 0.3))))
    o = problem.contact_positions[i, :, :2]
    assert np.linalg.norm(problem.zmp[i, :2] - o.mean(axis=0)) < 1e-3
    shares = sol.forces[i, :, 2] / problem.force[i, 2]
    np.testing.assert_allclose(shares, [0.5, 0.5], atol=0.01)
    _assert_balanced(problem, sol)


def test_vanishing_leading_force_is_flagged():
    # heel_strike reference with a falling F_z: right after heel strike the leading
    # foot's normal force is (about) zero or negative while it must carry moments
    t = len(WALK)
    force = np.column_stack([np.full(t, 30.0), np.full(t, -12.0), 600.0 - 5.0 * np.arange(t)])
    problem = _gait(WALK, force=force)
    sol = grfdist.solve(problem, "smooth_transition", reference="heel_strike")
    assert sol.forces[6, 0, 2] < 0  # 570 - 575 exp(-(0.2)^3) < 0: a pulling foot
    assert sol.status[6] in (Status.SINGULAR, Status.INADMISSIBLE)
    _assert_balanced(problem, sol)


# ---------------------------------------------------------------- errors
def test_time_that_does_not_increase_is_an_error():
    problem = _gait(WALK)
    time = np.array(problem.time)
    time[7] = time[6]
    broken = dataclasses.replace(problem, time=time, _cache={})
    with pytest.raises(grfdist.StrategyError, match="increasing time stamps.*sample 7"):
        grfdist.solve(broken, "smooth_transition")
    time[7] = np.nan
    with pytest.raises(grfdist.StrategyError, match="finite.*sample 7"):
        grfdist.solve(dataclasses.replace(problem, time=time, _cache={}), "smooth_transition")


@pytest.mark.parametrize("params, message", [
    ({"reference": "mean"}, "reference"),
    ({"anterior": "linear"}, "anterior"),
    ({"min_normal_share": 1.5}, "min_normal_share"),
])
def test_bad_parameters_are_errors(params, message):
    with pytest.raises(grfdist.StrategyError, match=message):
        grfdist.get_strategy("smooth_transition", **params)


def test_more_than_two_contacts_is_an_error():
    problem = grfdist.Problem.from_wrench(
        force=[[0, 0, 500]], moment=[[0, 0, 0]], contact_positions=np.zeros((1, 3, 3)),
        support=[[True, True, True]], half_length=0.1, half_width=0.05, friction=0.8)
    with pytest.raises(grfdist.StrategyError, match="at most 2 contacts"):
        grfdist.solve(problem, "smooth_transition")


# ---------------------------------------------------------------- properties
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), reference=st.sampled_from(["instantaneous", "heel_strike"]))
def test_residual_bound_on_random_schedules(data, reference):
    states = data.draw(st.lists(double_support_states(angular_momentum=True), min_size=2, max_size=14))
    pattern = data.draw(st.lists(st.sampled_from("LRD"), min_size=len(states), max_size=len(states)))
    base = problem_from_states(states)
    support = np.array([[c in "LD", c in "RD"] for c in pattern])
    problem = grfdist.Problem.from_wrench(
        force=base.force, moment=base.moment, contact_positions=base.contact_positions,
        contact_yaw=base.contact_yaw, support=support, half_length=base.half_length,
        half_width=base.half_width, friction=base.friction, ankle_offset=base.ankle_offset,
        time=base.time, mass=base.mass)
    sol = grfdist.solve(problem, "smooth_transition", reference=reference)
    _assert_balanced(problem, sol)
    assert (sol.forces[~support] == 0).all() and (sol.moments[~support] == 0).all()
    reason = sol.extras["outside_transition"]
    assert ((reason >= 0) == support.all(axis=1)).all()
    x = sol.extras["x"][reason == 0]
    assert ((x >= 0) & (x <= 2 + 1e-12)).all()
    assert np.isnan(sol.extras["x"][reason != 0]).all()
    assert np.isin(sol.status[reason > 0], [Status.FALLBACK, Status.SINGULAR]).all()
    regular = sol.status != Status.SINGULAR
    assert (sol.moments[regular][..., :2] == 0).all()
