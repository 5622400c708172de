"""Known answers and flagged cases of the seed paper's closed form."""

import numpy as np
import pytest

import grfdist
from grfdist import Status


def _problem(com, acc, feet, support=None, yaw=None, mass=50.0, gravity=10.0, ankle=0.05, ldot=None):
    t = len(com)
    return grfdist.Problem.from_arrays(
        mass=mass, gravity=gravity, com=com, com_acc=acc, angmom_rate=ldot,
        contact_positions=np.broadcast_to(np.asarray(feet, float), (t, 2, 3)),
        support=np.ones((t, 2), bool) if support is None else support,
        contact_yaw=yaw, half_length=0.11, half_width=0.05, friction=0.8,
        ankle_offset=[[0, 0, ankle]] * 2)


FEET = [[0.3, 0.1, 0.0], [0.0, -0.1, 0.0]]  # left ahead, right behind


def test_hand_computed_asymmetric_double_support():
    # m = 50 kg, g = 10: F = (0, 0, 500) N, ZMP = CoM projection (0.2, 0.05).
    # (10): s_L = (0.05 + 0.1) / 0.2 = 0.75, s_R = 0.25.
    # x mismatch e = 0.2 - (0.75 * 0.3 + 0.25 * 0) = -0.025 m
    # (14a): dx_L = e / (2 * 0.75) = -1/60 m, dx_R = e / (2 * 0.25) = -0.05 m.
    sol = grfdist.solve(_problem([[0.2, 0.05, 0.8]], [[0, 0, 0]], FEET), "zielinska_trojnacki")
    np.testing.assert_allclose(sol.forces[0], [[0, 0, 375], [0, 0, 125]], atol=1e-12)
    np.testing.assert_allclose(sol.cops[0], [[0.3 - 1 / 60, 0.1, 0], [-0.05, -0.1, 0]], atol=1e-12)
    assert sol.status[0] == Status.OK


def test_symmetric_stance_gives_equal_shares_at_the_ankles():
    sol = grfdist.solve(_problem([[0.0, 0.0, 0.8]], [[0, 0, 0]], [[0, 0.1, 0], [0, -0.1, 0]]),
                        "zielinska_trojnacki")
    np.testing.assert_allclose(sol.forces[0], [[0, 0, 250], [0, 0, 250]], atol=1e-12)
    np.testing.assert_allclose(sol.cops[0], [[0, 0.1, 0], [0, -0.1, 0]], atol=1e-12)


def test_tangential_forces_are_parallel_to_the_resultant():
    sol = grfdist.solve(_problem([[0.15, 0.0, 0.8]], [[0.6, -0.3, 1.0]], FEET), "zielinska_trojnacki")
    f = sol.forces[0]
    np.testing.assert_allclose(f[:, 0] / f[:, 2], 0.6 / 11.0, rtol=1e-12)  # c''_x / (c''_z + g)
    np.testing.assert_allclose(f[:, 1] / f[:, 2], -0.3 / 11.0, rtol=1e-12)


def test_single_support_returns_the_whole_demand_at_the_zmp():
    com, acc = [[0.1, 0.05, 0.8]], [[0.5, -0.2, 1.0]]
    sol = grfdist.solve(_problem(com, acc, FEET, support=[[False, True]]), "zielinska_trojnacki")
    np.testing.assert_allclose(sol.forces[0, 1], 50 * np.array([0.5, -0.2, 11.0]), rtol=1e-12)
    # DESIGN.md: x_zmp = c_x - c_z c''_x / (c''_z + g)
    np.testing.assert_allclose(sol.cops[0, 1], [0.1 - 0.8 * 0.5 / 11, 0.05 + 0.8 * 0.2 / 11, 0], atol=1e-12)
    assert (sol.forces[0, 0] == 0).all()


def test_pulling_foot_is_flagged_inadmissible_but_balanced():
    # ZMP laterally outside both ankles (y = 0.15 > 0.1): the right foot would pull
    problem = _problem([[0.2, 0.15, 0.8]], [[0, 0, 0]], FEET)
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    assert sol.forces[0, 1, 2] < 0
    assert sol.status[0] == Status.INADMISSIBLE
    assert np.abs(grfdist.equilibrium_residual(problem, sol)).max() < 1e-9 * 500


def test_feet_in_line_is_singular_with_a_finite_balanced_substitute():
    feet = [[0.3, 0.0, 0.0], [0.0, 0.0, 0.0]]  # tandem stance: y_F1 = y_F2
    problem = _problem([[0.2, 0.0, 0.8], [0.1, 0.01, 0.8]], [[0, 0, 0]] * 2, feet)
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    assert (sol.status == Status.SINGULAR).all()
    assert np.isfinite(sol.forces).all() and np.isfinite(sol.cops).all()
    # substitute: the ZMP's projection on the segment between the ankles
    np.testing.assert_allclose(sol.forces[0, :, 2], [500 * 2 / 3, 500 / 3], rtol=1e-12)
    assert np.abs(grfdist.equilibrium_residual(problem, sol)).max() < 1e-9 * 500


def test_vanishing_share_at_the_end_of_double_support_is_singular():
    # ZMP exactly on the right ankle's lateral line: s_L = 0, dx_L would be infinite
    problem = _problem([[0.05, -0.1, 0.8]], [[0, 0, 0]], FEET)
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    assert sol.status[0] == Status.SINGULAR
    assert np.isfinite(sol.cops).all()
    np.testing.assert_allclose(sol.cops[0, 1], [0.05, -0.1, 0], atol=1e-12)
    assert np.abs(grfdist.equilibrium_residual(problem, sol)).max() < 1e-9 * 500


def test_nearly_vanishing_share_moves_the_contact_point_off_the_sole():
    problem = _problem([[0.15, -0.0999, 0.8]], [[0, 0, 0]], FEET)
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    assert sol.status[0] == Status.INADMISSIBLE
    assert grfdist.cop_margin(problem, sol.cops)[0, 0] < 0


def test_lever_rule_uses_the_heading_frame():
    # the same stance turned by 90 degrees: feet apart along world x, heading along world y
    turn = np.pi / 2
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    feet = np.array(FEET) @ rot.T
    com = np.array([0.2, 0.05, 0.8]) @ rot.T
    problem = _problem([com], [[0, 0, 0]], feet, yaw=[[turn, turn]])
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    np.testing.assert_allclose(sol.forces[0, :, 2], [375, 125], rtol=1e-12)
    np.testing.assert_allclose(sol.cops[0], np.array([[0.3 - 1 / 60, 0.1, 0], [-0.05, -0.1, 0]]) @ rot.T,
                               atol=1e-12)


def test_uneven_ground_keeps_equilibrium_with_a_lateral_offset():
    feet = [[0.3, 0.1, 0.15], [0.0, -0.1, 0.0]]  # left foot on a step
    problem = _problem([[0.2, 0.05, 0.9]], [[0.8, 0.4, 0.5]], feet)
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    assert np.abs(grfdist.equilibrium_residual(problem, sol)).max() < 1e-9 * 500
    assert not np.allclose(sol.cops[0, :, 1], [0.1, -0.1])  # (14b) is no longer zero
    np.testing.assert_allclose(sol.cops[0, :, 2], [0.15, 0.0])


def test_more_than_two_contacts_is_refused_clearly():
    problem = grfdist.Problem.from_arrays(
        mass=10, com=[[0, 0, 0.3]], com_acc=[[0, 0, 0]],
        contact_positions=[[[0.1, 0.1, 0], [0.1, -0.1, 0], [-0.1, 0.1, 0]]],
        support=[[True, True, True]], half_length=0.02, half_width=0.02, friction=0.6)
    with pytest.raises(grfdist.StrategyError, match="at most 2 contacts"):
        grfdist.solve(problem, "zielinska_trojnacki")


def test_the_yaw_residual_under_angular_momentum_makes_the_sample_unbalanced():
    """DESIGN section 3: with Ldot_G != 0 the yaw equation keeps
    -(Ldot_G . (c'' - g)) / (c''_z + g); here Ldot_G = (0, 0, 2) N m and c'' = 0, so -2 N m,
    far beyond the contract's 1e-6 m g L = 5e-4 N m; 1e-7 N m stays within it."""
    com, acc = [[0.2, 0.05, 0.8]] * 2, [[0, 0, 0]] * 2
    problem = _problem(com, acc, FEET, ldot=[[0, 0, 2.0], [0, 0, 1e-7]])
    sol = grfdist.solve(problem, "zielinska_trojnacki")
    residual = grfdist.equilibrium_residual(problem, sol)
    np.testing.assert_allclose(residual[:, 5], [-2.0, -1e-7], rtol=1e-6)
    np.testing.assert_array_equal(sol.status, [Status.UNBALANCED, Status.OK])
    np.testing.assert_allclose(sol.forces[0], [[0, 0, 375], [0, 0, 125]], atol=1e-12)  # kept
    closed = grfdist.solve(problem, "zielinska_trojnacki", yaw_moment=True)
    np.testing.assert_array_equal(closed.status, [Status.OK, Status.OK])
