"""rocker_lever's phase prior: the leading share blended with a ramp of the time within
double support, from the support mask's own events; equilibrium kept exactly."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist import Problem, Status, StrategyError, equilibrium_residual, get_strategy
from grfdist.sole import admissibility, cop_margin
from grfdist.testing import check_strategy

X = 0.13  # half sole length [m]
DT = 0.01  # s
LAND, LIFT = 10, 30  # samples: the left foot lands, the right foot lifts off


def step_problem(support: np.ndarray, time=None) -> Problem:
    """Right foot (contact 1) at x = 0, left (0) at x = 0.6 m; the ZMP moves forwards
    at constant speed, 700 N vertical with a forward push."""
    t = support.shape[0]
    zmp = np.column_stack([np.linspace(0.05, 0.55, t), np.linspace(-0.08, 0.08, t), np.zeros(t)])
    force = np.column_stack([np.full(t, 30.0), np.full(t, -4.0), np.full(t, 700.0)])
    moment = np.cross(zmp, force) + np.column_stack([np.zeros((t, 2)), np.full(t, 0.8)])
    centres = np.array([[0.6, 0.1, 0.0], [0.0, -0.1, 0.0]])
    return Problem.from_wrench(
        force=force, moment=moment, contact_positions=np.broadcast_to(centres, (t, 2, 3)),
        support=support, half_length=X, half_width=0.05, friction=0.8, mass=70.0,
        time=np.arange(t) * DT if time is None else time)


def walking_support(n: int = 40) -> np.ndarray:
    support = np.zeros((n, 2), bool)
    support[:LIFT, 1] = True
    support[LAND:, 0] = True
    return support


def leading_share(solution) -> np.ndarray:
    fz = solution.forces[..., 2]
    return fz[:, 0] / fz.sum(axis=1)


def test_full_weight_gives_the_ramp_of_the_time_within_double_support():
    problem = step_problem(walking_support())
    sol = get_strategy("rocker_lever", phase_weight=1.0, phase_start=0.25, phase_end=0.75).solve(problem)
    ds = np.arange(LAND, LIFT)
    tau = (problem.time[ds] - problem.time[LAND]) / (problem.time[LIFT] - problem.time[LAND])
    expected = np.clip((tau - 0.25) / 0.5, 0.0, 1.0)
    np.testing.assert_allclose(leading_share(sol)[ds], expected, atol=1e-12)
    np.testing.assert_allclose(sol.extras["phase"][ds], tau, atol=1e-12)
    assert np.isnan(sol.extras["phase"][:LAND]).all() and np.isnan(sol.extras["phase"][LIFT:]).all()
    assert (sol.extras["outside_transition"][ds] == 0).all()
    assert np.abs(equilibrium_residual(problem, sol)).max() <= 1e-9 * 700.0


def test_the_share_is_the_weighted_mean_of_the_zmp_share_and_the_ramp():
    problem = step_problem(walking_support())
    shares = {w: leading_share(get_strategy("rocker_lever", phase_weight=w).solve(problem))
              for w in (0.0, 0.3, 1.0)}
    ds = slice(LAND, LIFT)
    np.testing.assert_allclose(shares[0.3][ds], 0.7 * shares[0.0][ds] + 0.3 * shares[1.0][ds], atol=1e-12)
    assert np.abs(shares[1.0][ds] - shares[0.0][ds]).max() > 0.05  # the two rules differ here
    sol = get_strategy("rocker_lever", phase_weight=0.3).solve(problem)
    assert np.abs(equilibrium_residual(problem, sol)).max() <= 1e-9 * 700.0


def test_no_weight_changes_nothing():
    problem = step_problem(walking_support())
    default = get_strategy("rocker_lever").solve(problem)
    explicit = get_strategy("rocker_lever", phase_weight=0.0, phase_start=0.1, phase_end=0.2).solve(problem)
    np.testing.assert_array_equal(default.forces, explicit.forces)
    assert "phase" not in default.extras


def test_double_support_without_an_observed_heel_strike_keeps_the_zmp_share():
    support = walking_support()[LAND:]  # starts in double support
    problem = step_problem(support)
    zmp_only = get_strategy("rocker_lever").solve(problem)
    blended = get_strategy("rocker_lever", phase_weight=1.0).solve(problem)
    ds = slice(0, LIFT - LAND)
    np.testing.assert_array_equal(leading_share(blended)[ds], leading_share(zmp_only)[ds])
    assert (blended.extras["outside_transition"][ds] == 1).all()  # no heel strike


@pytest.mark.parametrize("params,name", [({"phase_weight": 1.5}, "phase_weight"),
                                         ({"phase_weight": -0.1}, "phase_weight"),
                                         ({"phase_start": 0.6, "phase_end": 0.5}, "phase_start"),
                                         ({"phase_end": 1.2}, "phase_end")])
def test_bad_phase_parameters_are_named(params, name):
    with pytest.raises(StrategyError, match=name):
        get_strategy("rocker_lever", **params)


def test_the_phase_prior_keeps_the_strategy_contract():
    check_strategy(get_strategy("rocker_lever", phase_weight=0.5, phase_start=0.2, phase_end=0.8))


def test_a_cop_the_common_shift_takes_out_of_its_sole_is_brought_back():
    """Half weight on this step gives the leading foot less load early in double support
    than the ZMP asks for, and the common shift would take the trailing CoP past its
    toe; it is clamped to the toe edge and the leading CoP takes up the rest, so every
    CoP stays in its sole while the share-weighted CoP stays at the ZMP (the yaw moment
    a CoP on the edge can carry is judged apart)."""
    problem = step_problem(walking_support())
    sol = get_strategy("rocker_lever", phase_weight=0.5).solve(problem)
    ds = np.arange(LAND, LIFT)
    margin = cop_margin(problem, np.asarray(sol.cops))[ds]
    assert margin.min() >= -1e-12
    # the exact sole (corner cones, yaw included) cannot carry the free moment of a CoP on
    # the toe edge on some samples: those, and only those, are inadmissible
    flags = admissibility(problem, sol.forces, sol.cops, moments=sol.moments)
    bad = sol.status[ds] != Status.OK
    assert (sol.status[ds][bad] == Status.INADMISSIBLE).all()
    assert flags.unilateral[ds].all() and flags.cop_in_sole[ds].all() and flags.friction[ds].all()
    np.testing.assert_array_equal(bad, ~flags.cone[ds].all(axis=1))
    assert bad.sum() <= 3
    shares = sol.forces[ds, :, 2] / sol.forces[ds, :, 2].sum(axis=1, keepdims=True)
    weighted = np.einsum("dk,dkj->dj", shares, sol.cops[ds, :, :2])
    np.testing.assert_allclose(weighted, problem.zmp[ds, :2], atol=1e-12)
    assert np.abs(equilibrium_residual(problem, sol)).max() <= 1e-9 * 700.0
    assert np.isclose(sol.cops[ds, 1, 0], X, atol=1e-12).sum() >= 3  # the trailing toe edge
