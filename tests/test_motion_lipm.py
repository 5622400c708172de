"""LIPM walking generator: ZMP tracking, ZMP inside the support polygon, schedule,
standing ends, swing feet, turning, the spring-based support mask, strategies on it."""

import dataclasses

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from grfdist import equilibrium_residual, solve
from grfdist.motion.footsteps import PlanError
from grfdist.motion.lipm import HUMAN, HUMAN_PLAN, SMALL_BIPED, SMALL_BIPED_PLAN, human_walk, lipm_walk
from grfdist.motion.springs import FootSpring

G = 9.81


@pytest.fixture(scope="module")
def small():
    return lipm_walk()


@pytest.fixture(scope="module")
def human():
    return human_walk()


def cart_table_zmp(gait):
    """p = c - z_c c'' / g, from the gait's arrays (flat ground z = 0, c''_z = 0)."""
    return gait.com[:, :2] - gait.com[:, 2:3] * gait.com_acc[:, :2] / G


def support_polygon_margin(problem, points):
    """(T,) signed distance-like margin of ``points`` (T, 2) inside the convex hull of
    the supporting soles' corners (positive inside), from the hull's facet equations."""
    signs = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]])
    margins = np.empty(problem.n_samples)
    for t in range(problem.n_samples):
        corners = []
        for k in np.flatnonzero(problem.support[t]):
            c, s = np.cos(problem.contact_yaw[t, k]), np.sin(problem.contact_yaw[t, k])
            local = signs * [problem.half_length[k], problem.half_width[k]]
            world = local @ np.array([[c, s], [-s, c]])
            corners.append(problem.contact_positions[t, k, :2] + world)
        hull = ConvexHull(np.vstack(corners))
        margins[t] = -(hull.equations @ np.r_[points[t], 1.0]).max()
    return margins


def double_support_runs(support):
    both = support.all(axis=1).astype(int)
    return int((np.diff(np.r_[0, both]) == 1).sum())


# ---------------------------------------------------------------- ZMP tracking
@pytest.mark.parametrize("which, bound", [("small", 2.0e-3), ("human", 7.5e-3)])
def test_cart_table_zmp_tracks_the_reference(which, bound, request):
    gait = request.getfixturevalue(which)
    error = np.abs(cart_table_zmp(gait) - gait.zmp_ref[:, :2]).max()
    # measured: 1.93 mm (small biped, 5 ms), 7.0 mm (human, 10 ms)
    assert error < bound
    assert gait.info["zmp_tracking_error"] == pytest.approx(error, abs=1e-12)


@pytest.mark.parametrize("which", ["small", "human"])
def test_problem_zmp_is_the_cart_table_zmp_and_inside_the_support_polygon(which, request):
    gait = request.getfixturevalue(which)
    problem = gait.to_problem(**gait.info["contact"])
    np.testing.assert_allclose(problem.zmp[:, :2], cart_table_zmp(gait), atol=1e-12)
    margin = support_polygon_margin(problem, problem.zmp[:, :2])
    assert margin.min() > 0.02  # measured 2.8 cm (small), 4.6 cm (human)
    # the reference itself stays inside the stance sole during single support
    single = problem.n_support == 1
    assert support_polygon_margin(problem.select(single), gait.zmp_ref[single, :2]).min() > 0.01


# ---------------------------------------------------------------- schedule and ends
@pytest.mark.parametrize("n_steps", [1, 3, 8])
def test_schedule_has_one_double_support_phase_more_than_steps(n_steps):
    plan = dataclasses.replace(SMALL_BIPED_PLAN, n_steps=n_steps)
    gait = lipm_walk(plan)
    assert double_support_runs(gait.support) == n_steps + 1
    single = gait.support.sum(axis=1) == 1
    assert int((np.diff(np.r_[0, single.astype(int)]) == 1).sum()) == n_steps
    assert gait.support.any(axis=1).all()


def test_starts_and_ends_standing_with_the_com_between_the_feet(small):
    assert small.support[0].all() and small.support[-1].all()
    for k in (0, -1):
        middle = small.feet[k, :, :2].mean(axis=0)
        assert np.abs(small.com[k, :2] - middle).max() < 1e-3
    np.testing.assert_allclose(small.com[0, :2], [0.0, 0.0], atol=0)
    assert np.abs(small.info["com_vel"][0]).max() == 0
    assert np.abs(small.info["com_vel"][-1]).max() < 1e-3  # measured 1.3e-4 m/s
    # walked (n - 1) step lengths straight ahead
    assert small.feet[-1, :, 0] == pytest.approx([0.35, 0.35])
    assert small.com[:, 2] == pytest.approx(np.full(small.time.size, SMALL_BIPED.com_height))
    assert np.all(small.com_acc[:, 2] == 0)


def test_com_acceleration_is_consistent_with_the_com(small):
    # central differences approach the model's c'' to O(dt * jerk changes)
    dt = small.time[1] - small.time[0]
    fd = (small.com[2:, :2] - 2 * small.com[1:-1, :2] + small.com[:-2, :2]) / dt**2
    jerk = small.info["com_jerk"][:, :2]
    bound = dt * np.abs(np.diff(jerk, axis=0)).max() / 6 + 1e-9
    assert np.abs(fd - small.com_acc[1:-1, :2]).max() <= bound


# ---------------------------------------------------------------- feet
def test_swing_feet_lift_smoothly_and_supporting_feet_stay_put(small):
    dt = small.time[1] - small.time[0]
    z = small.feet[..., 2]
    assert z.max() == pytest.approx(SMALL_BIPED_PLAN.step_height, rel=1e-3)
    assert np.all(z[small.support] == 0)
    velocity = np.diff(small.feet, axis=0) / dt
    # a foot that supports at both ends of an interval does not slide
    planted = small.support[1:] & small.support[:-1]
    assert np.abs(velocity[planted]).max() == 0
    # lift-off / touch-down: the first and last swing intervals move slowly (zero velocity
    # at the ends, O(dt^2) over one sample) compared with the mid-swing speed
    swing = small.info["swinging"]
    edges = (swing[1:] & ~swing[:-1]) | (~swing[1:] & swing[:-1])
    peak = np.abs(velocity).max()
    assert np.abs(velocity[edges]).max() < 1e-3 * peak


def test_turning_feet_follow_the_heading():
    turn = 0.15
    plan = dataclasses.replace(SMALL_BIPED_PLAN, n_steps=6, turn=turn)
    gait = lipm_walk(plan)
    final = (plan.n_steps - 1) * turn
    np.testing.assert_allclose(gait.foot_yaw[-1], [final, final])
    np.testing.assert_allclose(gait.foot_yaw[0], [0.0, 0.0])
    # the heading changes monotonically, by `turn` per step, only while a foot swings
    assert np.all(np.diff(gait.foot_yaw, axis=0) >= 0)
    # final feet side by side across the final heading: L - R = step_width * lateral axis
    lateral = np.array([-np.sin(final), np.cos(final)])
    np.testing.assert_allclose(gait.feet[-1, 0, :2] - gait.feet[-1, 1, :2],
                               plan.step_width * lateral, atol=1e-12)
    # the ZMP stays in the (turned) support polygon
    problem = gait.to_problem(**gait.info["contact"])
    assert support_polygon_margin(problem, problem.zmp[:, :2]).min() > 0.02


# ---------------------------------------------------------------- springs
def test_spring_support_mask_matches_timing_but_at_lift_off(small):
    gait = lipm_walk(support_from="springs")
    timing = small.support
    differ = gait.support != timing
    # only the lift-off samples (sole still at z = 0) count as support from the springs
    lift_off = small.info["swinging"][1:] & ~small.info["swinging"][:-1]
    lift_off = np.vstack([np.zeros((1, 2), bool), lift_off])
    np.testing.assert_array_equal(differ, lift_off)
    assert differ.sum() == SMALL_BIPED_PLAN.n_steps


def test_softer_support_threshold_lengthens_double_support(small):
    spring = FootSpring(min_support_force=1.5)  # support while the lift is <= 5 mm
    gait = lipm_walk(support_from="springs", spring=spring)
    lift = small.feet[..., 2]
    np.testing.assert_array_equal(gait.support, lift <= 0.005 + 1e-12)
    assert gait.support.sum() > small.support.sum()
    assert np.all(gait.feet[..., 2][gait.support] == 0)  # lower foot on the ground
    problem = gait.to_problem(**gait.info["contact"])
    assert support_polygon_margin(problem, problem.zmp[:, :2]).min() > 0.02


# ---------------------------------------------------------------- strategies on the gait
@pytest.mark.parametrize("strategy", ["zielinska_trojnacki", "pseudo_inverse"])
def test_strategies_balance_the_generated_demand(small, strategy):
    problem = small.to_problem(**small.info["contact"])
    solution = solve(problem, strategy)
    residual = equilibrium_residual(problem, solution)
    mg = problem.weight
    assert np.abs(residual[:, :3]).max() <= 1e-9 * mg
    assert np.abs(residual[:, 3:]).max() <= 1e-9 * mg * 1.0


# ---------------------------------------------------------------- bad input
def test_bad_generator_input():
    with pytest.raises(PlanError, match="support_from"):
        lipm_walk(support_from="plates")
    with pytest.raises(PlanError, match="spring"):
        lipm_walk(spring=FootSpring())
    with pytest.raises(PlanError, match="shorter than dt"):
        lipm_walk(dataclasses.replace(SMALL_BIPED_PLAN, double_support=0.002))
    with pytest.raises(PlanError, match="dt"):
        lipm_walk(dt=0.0)
    with pytest.raises(PlanError, match="zmp_travel"):
        dataclasses.replace(SMALL_BIPED, zmp_travel=0.2)
    with pytest.raises(PlanError, match="mass"):
        dataclasses.replace(HUMAN, mass=-1.0)


def test_human_parameters_make_a_human_sized_gait(human):
    assert human.mass == HUMAN.mass and human.com[0, 2] == HUMAN.com_height
    assert human.feet[-1, 0, 0] == pytest.approx((HUMAN_PLAN.n_steps - 1) * HUMAN_PLAN.step_length)
    speed = np.linalg.norm(human.info["com_vel"][:, :2], axis=1).max()
    assert 0.5 < speed < 1.5  # m/s
