"""Kajita ratio: closest points of the soles, alpha, CoPs, statuses, residual bound."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import grfdist
from grfdist import Status
from grfdist.strategies.kajita_ratio import closest_points
from states import double_support_states, problem_from_states

MASS, G = 50.0, 10.0
SIDE_BY_SIDE = [[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]  # L, R
STAGGERED = [[0.3, 0.1, 0.0], [0.0, -0.1, 0.0]]  # L ahead, R behind


def _problem(zmp, feet=SIDE_BY_SIDE, force=(0.0, 0.0, 500.0), yaw_moment=0.0, support=None,
             yaw=None, ankle=0.05):
    """Demand with the given ZMP on z = 0: M_O = zmp x F + (0, 0, yaw_moment)."""
    zmp = np.atleast_2d(np.asarray(zmp, float))
    t = len(zmp)
    points = np.column_stack([zmp, np.zeros(t)])
    force = np.broadcast_to(np.asarray(force, float), (t, 3))
    moment = np.cross(points, force) + [0.0, 0.0, yaw_moment]
    return grfdist.Problem.from_wrench(
        force=force, moment=moment, mass=MASS, gravity=G,
        contact_positions=np.broadcast_to(np.asarray(feet, float), (t, 2, 3)),
        support=np.ones((t, 2), bool) if support is None else support, contact_yaw=yaw,
        half_length=0.11, half_width=0.05, friction=0.8, ankle_offset=[[0, 0, ankle]] * 2)


def _assert_balanced(problem, solution):
    residual = grfdist.equilibrium_residual(problem, solution)
    bound = 1e-9 * problem.mass * problem.gravity
    assert np.abs(residual).max() <= bound


# ---------------------------------------------------------------- closest points
def _rectangle(cx, cy, hx, hy, yaw=0.0):
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([cx, cy]) + local @ np.array([[c, s], [-s, c]])


def test_closest_points_of_facing_parallel_edges():
    pa, pb, d = closest_points(_rectangle(0, 0.1, 0.11, 0.05)[None], _rectangle(0, -0.1, 0.11, 0.05)[None])
    assert d[0] == pytest.approx(0.1, abs=1e-15)
    assert pa[0, 1] == pytest.approx(0.05) and pb[0, 1] == pytest.approx(-0.05)
    assert pa[0, 0] == pytest.approx(pb[0, 0])  # a pair straight across
    assert -0.11 <= pa[0, 0] <= 0.11


def test_closest_points_vertex_to_edge_of_a_turned_square():
    # unit square at the origin; square of half side 1 turned 45 deg at (3, 0): its
    # left vertex (3 - sqrt 2, 0) faces the edge x = 1
    pa, pb, d = closest_points(_rectangle(0, 0, 1, 1)[None], _rectangle(3, 0, 1, 1, np.pi / 4)[None])
    assert d[0] == pytest.approx(2 - np.sqrt(2), abs=1e-14)
    np.testing.assert_allclose(pa[0], [1, 0], atol=1e-14)
    np.testing.assert_allclose(pb[0], [3 - np.sqrt(2), 0], atol=1e-14)


def test_closest_points_corner_to_corner_and_overlap_in_one_batch():
    a = np.stack([_rectangle(0, 0, 1, 1), _rectangle(0, 0, 1, 1)])
    b = np.stack([_rectangle(5, 6, 1, 1), _rectangle(1.5, 0.5, 1, 1)])
    pa, pb, d = closest_points(a, b)
    assert d[0] == pytest.approx(5.0)  # corners (1, 1) and (4, 5)
    np.testing.assert_allclose(pa[0], [1, 1], atol=1e-14)
    np.testing.assert_allclose(pb[0], [4, 5], atol=1e-14)
    assert d[1] == 0.0


# ---------------------------------------------------------------- known answers
def test_zmp_at_the_right_foot_gives_alpha_one():
    problem = _problem([0.02, -0.11])  # inside R (contact 1)
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.extras["alpha"][0] == 1.0
    np.testing.assert_allclose(sol.forces[0], [[0, 0, 0], [0, 0, 500]], atol=0)
    np.testing.assert_allclose(sol.cops[0, 1], [0.02, -0.11, 0.0], atol=1e-12)
    assert sol.status[0] == Status.OK
    _assert_balanced(problem, sol)


def test_zmp_at_the_left_foot_gives_alpha_zero():
    problem = _problem([0.25, 0.12], feet=STAGGERED)  # inside L (contact 0)
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.extras["alpha"][0] == 0.0
    np.testing.assert_allclose(sol.forces[0], [[0, 0, 500], [0, 0, 0]], atol=0)
    np.testing.assert_allclose(sol.cops[0, 0], [0.25, 0.12, 0.0], atol=1e-12)


def test_symmetric_stance_gives_one_half_and_cops_at_the_ankles():
    problem = _problem([0.0, 0.0])
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.extras["alpha"][0] == pytest.approx(0.5, abs=1e-15)
    np.testing.assert_allclose(sol.forces[0], [[0, 0, 250], [0, 0, 250]], atol=1e-12)
    np.testing.assert_allclose(sol.cops[0], SIDE_BY_SIDE, atol=1e-12)
    np.testing.assert_allclose(sol.moments[0], 0, atol=1e-12)


def test_hand_computed_lateral_shift():
    # closest points (x, 0.05) on L and (x, -0.05) on R; ZMP y = 0.02:
    # alpha = (0.05 - 0.02) / 0.1 = 0.3 -> f_R = 150 N, f_L = 350 N.
    # weighted ankle a_bar_y = 0.3 (-0.1) + 0.7 (0.1) = 0.04; CoP_k = ZMP + a_k - a_bar:
    # y_L = 0.02 + 0.1 - 0.04 = 0.08, y_R = 0.02 - 0.1 - 0.04 = -0.12.
    problem = _problem([0.01, 0.02])
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.extras["alpha"][0] == pytest.approx(0.3, abs=1e-14)
    np.testing.assert_allclose(sol.forces[0, :, 2], [350, 150], atol=1e-11)
    np.testing.assert_allclose(sol.cops[0], [[0.01, 0.08, 0], [0.01, -0.12, 0]], atol=1e-12)
    assert sol.extras["sole_distance"][0] == pytest.approx(0.1)
    _assert_balanced(problem, sol)


def test_alpha_is_the_projection_on_the_segment_of_the_closest_corners():
    # STAGGERED: closest points are R's front-inner corner (0.11, -0.05) and L's
    # rear-inner corner (0.19, 0.05); u = c_R - c_L = (-0.08, -0.1), |u|^2 = 0.0164.
    # ZMP (0.15, 0.0): alpha = ((-0.04)(-0.08) + (-0.05)(-0.1)) / 0.0164 = 0.0082 / 0.0164
    sol = grfdist.solve(_problem([0.15, 0.0], feet=STAGGERED), "kajita_ratio")
    assert sol.extras["alpha"][0] == pytest.approx(0.5, abs=1e-12)
    sol = grfdist.solve(_problem([0.13, -0.02], feet=STAGGERED), "kajita_ratio")
    assert sol.extras["alpha"][0] == pytest.approx((0.06 * 0.08 + 0.07 * 0.1) / 0.0164, abs=1e-12)


def test_yawed_feet_use_the_turned_rectangles():
    # R turned by 90 deg: its extent along y becomes the half length 0.11, so the
    # closest points are (0, 0.05) and (0, -0.1 + 0.11) = (0, 0.01); ZMP y = 0.03
    # projects half-way
    problem = _problem([0.0, 0.03], yaw=[[0.0, np.pi / 2]])
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.extras["sole_distance"][0] == pytest.approx(0.04, abs=1e-12)
    assert sol.extras["alpha"][0] == pytest.approx(0.5, abs=1e-12)
    _assert_balanced(problem, sol)


def test_ankle_moments_are_split_by_alpha():
    problem = _problem([0.03, 0.02], force=(40.0, -25.0, 500.0), yaw_moment=3.0)
    sol = grfdist.solve(problem, "kajita_ratio")
    alpha = sol.extras["alpha"][0]
    np.testing.assert_allclose(sol.forces[0, 1], alpha * problem.force[0], rtol=1e-14)
    ankle = np.cross(sol.cops[0] - problem.ankle_points[0], sol.forces[0]) + sol.moments[0]
    tau_0 = ankle.sum(axis=0)
    np.testing.assert_allclose(ankle[1], alpha * tau_0, atol=1e-12)
    np.testing.assert_allclose(sol.moments[0, :, :2], 0, atol=0)  # only vertical free moments
    _assert_balanced(problem, sol)


def test_single_support_takes_the_whole_demand_at_the_zmp_with_the_yaw_moment():
    problem = _problem([0.05, -0.12], force=(30.0, 10.0, 500.0), yaw_moment=2.5,
                       support=[[False, True]])
    sol = grfdist.solve(problem, "kajita_ratio")
    np.testing.assert_allclose(sol.forces[0, 1], [30, 10, 500], atol=1e-12)
    np.testing.assert_allclose(sol.cops[0, 1], [0.05, -0.12, 0], atol=1e-12)
    np.testing.assert_allclose(sol.moments[0, 1], [0, 0, 2.5], atol=1e-12)
    assert (sol.forces[0, 0] == 0).all() and sol.extras["alpha"][0] == 1.0
    _assert_balanced(problem, sol)


# ---------------------------------------------------------------- flagged cases
def test_zmp_outside_both_soles_is_inadmissible_but_balanced():
    problem = _problem([0.0, -0.2])  # beyond R's outer edge: alpha clamps to 1
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.extras["alpha"][0] == 1.0
    assert sol.status[0] == Status.INADMISSIBLE
    _assert_balanced(problem, sol)


def test_overlapping_soles_are_singular_and_use_the_centre_segment():
    feet = [[0.0, 0.03, 0.0], [0.0, -0.03, 0.0]]  # soles overlap by 0.04 m
    problem = _problem([0.0, 0.015], feet=feet)
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.status[0] == Status.SINGULAR
    assert sol.extras["sole_distance"][0] == 0.0
    # centres (0, 0.03) [L] and (0, -0.03) [R]: alpha = (0.03 - 0.015) / 0.06
    assert sol.extras["alpha"][0] == pytest.approx(0.25, abs=1e-12)
    _assert_balanced(problem, sol)


def test_friction_excess_is_inadmissible():
    problem = _problem([0.0, 0.0], force=(450.0, 0.0, 500.0))  # mu = 0.9 > 0.8
    sol = grfdist.solve(problem, "kajita_ratio")
    assert sol.status[0] == Status.INADMISSIBLE


def test_more_than_two_contacts_is_an_error():
    problem = grfdist.Problem.from_wrench(
        force=[[0, 0, 500]], moment=[[0, 0, 0]], contact_positions=np.zeros((1, 3, 3)),
        support=[[True, True, True]], half_length=0.1, half_width=0.05, friction=0.8)
    with pytest.raises(grfdist.StrategyError, match="at most 2 contacts"):
        grfdist.solve(problem, "kajita_ratio")


def test_bad_parameter_is_an_error():
    with pytest.raises(grfdist.StrategyError, match="min_separation"):
        grfdist.get_strategy("kajita_ratio", min_separation=-1.0)


# ---------------------------------------------------------------- properties
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(states=st.lists(double_support_states(angular_momentum=True), min_size=1, max_size=8))
def test_residual_bound_and_shares_on_random_double_support(states):
    problem = problem_from_states(states)
    sol = grfdist.solve(problem, "kajita_ratio")
    _assert_balanced(problem, sol)
    alpha = sol.extras["alpha"]
    assert ((alpha >= 0) & (alpha <= 1)).all()
    np.testing.assert_allclose(sol.forces[:, 1], alpha[:, None] * problem.force, rtol=1e-12, atol=1e-9)
    assert (sol.forces[..., 2] >= 0).all()
    regular = sol.status != Status.SINGULAR
    assert (sol.moments[regular][..., :2] == 0).all()  # only vertical free moments


@settings(max_examples=30, deadline=None)
@given(u=st.floats(-1, 1), v=st.floats(-1, 1), foot=st.sampled_from([0, 1]),
       states=st.lists(double_support_states(), min_size=1, max_size=1))
def test_zmp_inside_a_sole_puts_the_whole_load_on_it(u, v, foot, states):
    base = problem_from_states(states)
    centre, psi = base.contact_positions[0, foot], base.contact_yaw[0, foot]
    du, dv = 0.999 * u * base.half_length[foot], 0.999 * v * base.half_width[foot]
    zmp = centre[:2] + [np.cos(psi) * du - np.sin(psi) * dv, np.sin(psi) * du + np.cos(psi) * dv]
    force = base.force
    moment = np.cross(np.append(zmp, 0.0), force[0])[None]
    problem = grfdist.Problem.from_wrench(
        force=force, moment=moment, contact_positions=base.contact_positions,
        contact_yaw=base.contact_yaw, support=base.support, half_length=base.half_length,
        half_width=base.half_width, friction=base.friction, ankle_offset=base.ankle_offset,
        mass=base.mass)
    sol = grfdist.solve(problem, "kajita_ratio")
    if sol.extras["sole_distance"][0] > 1e-6:  # random soles may overlap
        assert sol.extras["alpha"][0] == float(foot)
        np.testing.assert_allclose(sol.cops[0, foot, :2], zmp, atol=1e-12)


def test_batch_equals_sample_by_sample():
    zmps = [[0.0, 0.0], [0.01, 0.02], [0.13, -0.02], [0.25, 0.12], [0.0, -0.2]]
    for feet in (SIDE_BY_SIDE, STAGGERED):
        batch = grfdist.solve(_problem(zmps, feet=feet), "kajita_ratio")
        for i, z in enumerate(zmps):
            one = grfdist.solve(_problem([z], feet=feet), "kajita_ratio")
            np.testing.assert_array_equal(batch.forces[i], one.forces[0])
            np.testing.assert_allclose(batch.cops[i], one.cops[0], atol=1e-15)
            assert batch.status[i] == one.status[0]
