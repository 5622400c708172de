"""rocker_lever: known shares and forces, exact equilibrium, statuses, parameters."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist import Problem, Status, StrategyError, equilibrium_residual, get_strategy, solve
from grfdist.demo_problems import double_support_transfer

X = 0.13  # half sole length [m]


def two_feet_problem(zmp_xy, force, tau, heights=(0.0, 0.0), yaw=(0.0, 0.0), lead_x=0.6):
    """Trailing foot (contact 1, 'R') centred at x = 0, leading (0, 'L') at x = lead_x."""
    zmp_xy = np.atleast_2d(zmp_xy)
    t = zmp_xy.shape[0]
    z_g = np.mean(heights)
    q = np.column_stack([zmp_xy, np.full(t, z_g)])
    force = np.broadcast_to(np.asarray(force, float), (t, 3))
    moment = np.cross(q, force) + np.column_stack([np.zeros((t, 2)), np.full(t, tau)])
    centres = np.array([[lead_x, 0.1, heights[0]], [0.0, -0.1, heights[1]]])
    return Problem.from_wrench(
        force=force, moment=moment, contact_positions=np.broadcast_to(centres, (t, 2, 3)),
        support=np.ones((t, 2), bool), half_length=X, half_width=0.05, friction=0.8,
        contact_yaw=np.broadcast_to(np.asarray(yaw, float), (t, 2)), mass=70.0)


def test_known_share_cops_and_forces_on_flat_ground():
    s = 0.3
    strategy = get_strategy("rocker_lever")
    p_t = np.array([-X + strategy.trailing_cop * 2 * X, -0.1])
    p_l = np.array([0.6 - X + (strategy.leading_cop_start + strategy.leading_cop_gain * s) * 2 * X, 0.1])
    lateral = 0.01  # the ZMP 1 cm off the prior segment, to the left
    zmp = s * p_l + (1 - s) * p_t + [0.0, lateral]
    F = np.array([12.0, -5.0, 700.0])
    problem = two_feet_problem(zmp, F, tau=1.5)
    sol = strategy.solve(problem)
    assert sol.status[0] == Status.OK
    np.testing.assert_allclose(sol.forces[0, :, 2], [s * 700.0, (1 - s) * 700.0], atol=1e-9)
    # CoPs: the priors moved by the same lateral shift
    np.testing.assert_allclose(sol.cops[0, 0, :2], p_l + [0.0, lateral], atol=1e-12)
    np.testing.assert_allclose(sol.cops[0, 1, :2], p_t + [0.0, lateral], atol=1e-12)
    # AP forces: towards the pivot h above the ZMP, f_x = s_k (F_x + F_z (q - p)_x / h), plus
    # the exchange x = s_T s_L (beta F_z + gamma s_T F_x) to the trailing foot
    h, beta, gamma = strategy.pivot_height, strategy.shear_exchange, strategy.exchange_ap_weight
    x = (1 - s) * s * (beta * 700.0 + gamma * (1 - s) * 12.0)
    np.testing.assert_allclose(sol.forces[0, 0, 0], s * (12.0 + 700.0 * (zmp[0] - p_l[0]) / h) - x, atol=1e-9)
    np.testing.assert_allclose(sol.forces[0, 1, 0], (1 - s) * (12.0 + 700.0 * (zmp[0] - p_t[0]) / h) + x,
                               atol=1e-9)
    assert sol.forces[0, 0, 0] < 0 < sol.forces[0, 1, 0]  # leading brakes, trailing pushes
    np.testing.assert_allclose(sol.forces[0, :, 1], [s * -5.0, (1 - s) * -5.0], atol=1e-9)
    assert np.abs(equilibrium_residual(problem, sol)).max() <= 1e-9 * 700.0


@pytest.mark.parametrize("heights,yaw", [((0.0, 0.0), (0.0, 0.0)), ((0.03, -0.01), (0.2, -0.15)),
                                         ((0.0, 0.05), (3.0, 3.1))])
def test_equilibrium_holds_exactly_on_uneven_turned_soles(heights, yaw):
    rng = np.random.default_rng(1)
    t = 40
    zmp = np.column_stack([rng.uniform(-0.1, 0.7, t), rng.uniform(-0.1, 0.1, t)])
    force = np.column_stack([rng.normal(0, 60, t), rng.normal(0, 30, t), rng.uniform(300, 900, t)])
    problem = two_feet_problem(zmp, force[0], tau=-2.0, heights=heights, yaw=yaw)
    problem = Problem.from_wrench(force=force, moment=np.cross(np.column_stack([zmp, np.zeros(t)]), force),
                                  contact_positions=problem.contact_positions, support=problem.support,
                                  half_length=X, half_width=0.05, friction=0.8,
                                  contact_yaw=problem.contact_yaw)
    sol = solve(problem, "rocker_lever")
    residual = equilibrium_residual(problem, sol)
    mg = 700.0
    assert np.abs(residual[:, :3]).max() <= 1e-9 * mg
    assert np.abs(residual[:, 3:]).max() <= 1e-9 * mg


def test_equilibrium_on_the_builtin_transfer_with_single_support_samples():
    problem = double_support_transfer()
    support = np.array(problem.support)
    support[:20, 0] = False  # the first samples on the trailing (right) foot only
    problem = Problem.from_arrays(mass=problem.mass, com=problem.com, com_acc=problem.com_acc,
                                  contact_positions=problem.contact_positions, support=support,
                                  half_length=0.11, half_width=0.05, friction=0.7,
                                  ankle_offset=problem.ankle_offset, names=problem.names,
                                  time=problem.time)
    sol = solve(problem, "rocker_lever")
    mg = problem.mass * problem.gravity
    residual = equilibrium_residual(problem, sol)
    assert np.abs(residual[:, :3]).max() <= 1e-9 * mg
    assert np.abs(residual[:, 3:]).max() <= 1e-9 * mg
    assert (sol.forces[:20, 0] == 0).all()
    # the load passes from the trailing to the leading foot
    assert sol.forces[25, 1, 2] > sol.forces[25, 0, 2] and sol.forces[-1, 0, 2] > sol.forces[-1, 1, 2]


def test_zmp_behind_the_trailing_prior_clamps_and_is_flagged():
    problem = two_feet_problem([-0.05, -0.1], [0.0, 0.0, 700.0], tau=0.0)
    sol = solve(problem, "rocker_lever")
    assert sol.status[0] == Status.SINGULAR
    np.testing.assert_allclose(sol.forces[0, :, 2], [0.0, 700.0], atol=1e-9)


def test_priors_that_do_not_separate_give_the_zmp_lever_between_the_sole_centres():
    """A 0.1 m step with 0.26 m soles puts the leading heel prior behind the trailing
    forefoot prior: the share is then the ZMP's projection between the sole centres
    (leading (0.1, 0.1), trailing (0, -0.1)), flagged singular, equilibrium exact."""
    zmp = np.array([[0.03, -0.04], [0.07, 0.05]])
    problem = two_feet_problem(zmp, [10.0, 0.0, 700.0], tau=0.3, lead_x=0.1)
    sol = solve(problem, "rocker_lever")
    axis = np.array([0.1, 0.2])
    expected = (zmp - [0.0, -0.1]) @ axis / (axis @ axis)
    np.testing.assert_allclose(sol.forces[:, 0, 2] / 700.0, expected, atol=1e-12)
    assert (sol.status == Status.SINGULAR).all()
    assert np.abs(equilibrium_residual(problem, sol)).max() <= 1e-9 * 700.0


@pytest.mark.parametrize("params", [{"trailing_cop": 1.2}, {"leading_cop_start": -0.1},
                                    {"leading_cop_start": 0.6, "leading_cop_gain": 0.5},
                                    {"pivot_height": 0.0}, {"shear_exchange": 1.5},
                                    {"shear_exchange": float("nan")}, {"exchange_ap_weight": -6.0},
                                    {"cop_contraction": -0.01}, {"cop_contraction": 0.6}])
def test_bad_parameters_are_named(params):
    with pytest.raises(StrategyError, match=next(iter(params)).split("_")[0]):
        get_strategy("rocker_lever", **params)
    name = next(iter(params))
    if name in ("shear_exchange", "exchange_ap_weight", "cop_contraction"):  # rocker_anchored's too
        with pytest.raises(StrategyError, match=name):
            get_strategy("rocker_anchored", **params)
