"""Gait -> inverse kinematics -> multibody demand -> Problem, on the parametric biped
(and Talos when example-robot-data is installed).

IK tracking bound used throughout: every CoM and sole position within 1e-9 m and every
sole and trunk orientation within 1e-9 rad of its target (the solver's tolerance is
1e-10; the bound leaves a margin for the independent forward-kinematics check).
"""

import dataclasses

import numpy as np
import pytest

import grfdist
from grfdist.motion.biped_model import build_biped
from grfdist.motion.gait import Gait
from grfdist.motion.ik import IKError, track
from grfdist.motion.multibody import demand_gap, multibody_gait
from grfdist.motion.robot import load_talos, talos_available

IK_BOUND = 1e-9  # m and rad
BIPED = build_biped()
CONTACT = dict(half_length=0.08, half_width=0.04, friction=0.8)


def sway_and_lift_gait(robot, duration=1.5, dt=0.01, drop=0.01):
    """A gait built by hand: the CoM sways sideways (sinusoid, period ``duration``) and
    forward over the feet of the robot's reference stance, ``drop`` [m] below the
    reference CoM height; during the middle third the right foot lifts (height and
    forward travel a sin^4 bump: zero speed and acceleration at lift-off and touch-down)
    while the left foot supports alone.
    Returns the Gait and its exact CoM acceleration."""
    placements = robot.frame_placements(robot.q_reference)
    feet0 = np.array([placements[f].translation for f in robot.foot_frames])
    feet0[:, 2] = 0.0
    half_width = abs(feet0[0, 1] - feet0[1, 1]) / 2
    c0 = robot.center_of_mass(robot.q_reference)
    t = np.arange(0.0, duration + dt / 2, dt)
    w = 2 * np.pi / duration
    amp_y, amp_x = 0.6 * half_width, 0.01
    com = np.column_stack([c0[0] + amp_x * np.sin(2 * w * t), feet0[:, 1].mean() + amp_y * np.sin(w * t),
                           np.full(t.size, c0[2] - drop)])
    acc = np.column_stack([-amp_x * (2 * w) ** 2 * np.sin(2 * w * t), -amp_y * w**2 * np.sin(w * t),
                           np.zeros(t.size)])
    feet = np.repeat(feet0[None], t.size, axis=0)
    lift = (t > duration / 3) & (t < 2 * duration / 3)
    bump = np.sin(np.pi * (t[lift] - duration / 3) / (duration / 3)) ** 4  # C2 lift-off, touch-down
    feet[lift, 1, 2] = 0.5 * half_width * bump
    feet[lift, 1, 0] += 0.5 * half_width * bump
    support = np.ones((t.size, 2), dtype=bool)
    support[lift, 1] = False
    gait = Gait(time=t, com=com, com_acc=acc, feet=feet, foot_yaw=np.zeros((t.size, 2)), support=support,
                mass=robot.mass, names=("L", "R"))
    return gait, acc


@pytest.fixture(scope="module")
def biped_run():
    gait, acc = sway_and_lift_gait(BIPED)
    return gait, acc, multibody_gait(gait, BIPED)


def test_ik_tracks_the_com_and_the_feet(biped_run):
    gait, _, mb = biped_run
    ik = mb.info["ik"]
    assert ik.converged.all() and ik.within_limits.all()
    assert ik.max_position_error <= IK_BOUND and ik.max_orientation_error <= IK_BOUND
    for t in (0, 40, 75, 110, gait.time.size - 1):  # independent forward kinematics
        placements = BIPED.frame_placements(ik.q[t])
        np.testing.assert_allclose(BIPED.center_of_mass(ik.q[t]), gait.com[t], atol=IK_BOUND)
        for k, frame in enumerate(BIPED.foot_frames):
            np.testing.assert_allclose(placements[frame].translation, gait.feet[t, k], atol=IK_BOUND)
            np.testing.assert_allclose(placements[frame].rotation, np.eye(3), atol=IK_BOUND)
        np.testing.assert_allclose(placements["trunk"].rotation, np.eye(3), atol=IK_BOUND)


def test_ik_follows_turned_feet():
    gait, _ = sway_and_lift_gait(BIPED, duration=0.3)
    yaw = np.full(gait.foot_yaw.shape, 0.2)
    ik = track(BIPED, gait.com, gait.feet, yaw)
    expected = np.array([[np.cos(0.2), -np.sin(0.2), 0], [np.sin(0.2), np.cos(0.2), 0], [0, 0, 1]])
    for t in (0, gait.time.size - 1):
        placements = BIPED.frame_placements(ik.q[t])
        for frame in (*BIPED.foot_frames, BIPED.trunk_frame):
            np.testing.assert_allclose(placements[frame].rotation, expected, atol=IK_BOUND)


def test_multibody_gait_replaces_the_demand_and_keeps_the_schedule(biped_run):
    gait, acc, mb = biped_run
    np.testing.assert_array_equal(mb.support, gait.support)
    np.testing.assert_array_equal(mb.feet, gait.feet)
    assert mb.mass == pytest.approx(3.4) and mb.info["source"] == "multibody"
    # contact frames: the model's sole frames, Rz(yaw) to the IK tolerance on flat ground
    yaw = gait.foot_yaw
    rz = np.zeros(yaw.shape + (3, 3))
    rz[..., 0, 0], rz[..., 0, 1], rz[..., 1, 0], rz[..., 1, 1] = np.cos(yaw), -np.sin(yaw), np.sin(yaw), np.cos(yaw)
    rz[..., 2, 2] = 1.0
    np.testing.assert_allclose(mb.foot_rotation[gait.support], rz[gait.support], atol=1e-8)
    assert mb.to_problem(**CONTACT).horizontal_soles
    np.testing.assert_allclose(mb.com, gait.com, atol=IK_BOUND)
    # c'' by central differences of the IK motion: error ~ dt^2/12 |c''''| <= 5e-4 m/s^2
    # here (|c''''| <= 50 m/s^4); first-order one-sided ends: ~dt |c'''| <= 0.06 m/s^2.
    np.testing.assert_allclose(mb.com_acc[1:-1], acc[1:-1], atol=2e-3)
    np.testing.assert_allclose(mb.com_acc[[0, -1]], acc[[0, -1]], atol=0.1)
    # the legs' motion gives a non-zero Ldot_G, and it is the rate of the model's L_G
    assert np.abs(mb.angmom_rate).max() > 1e-3
    momentum = mb.info["angular_momentum"]
    dt = gait.time[1] - gait.time[0]
    numeric = (momentum[2:] - momentum[:-2]) / (2 * dt)
    scale = np.abs(mb.angmom_rate).max()
    np.testing.assert_allclose(mb.angmom_rate[1:-1], numeric, atol=0.05 * scale)


def test_the_multibody_problem_is_solved_in_equilibrium(biped_run):
    gait, _, mb = biped_run
    problem = mb.to_problem(**CONTACT)
    assert np.abs(problem.angmom_rate).max() > 1e-3
    solution = grfdist.solve(problem, "pseudo_inverse")
    residual = grfdist.equilibrium_residual(problem, solution)
    weight = problem.mass * problem.gravity
    assert np.abs(residual[:, :3]).max() <= 1e-9 * weight
    assert np.abs(residual[:, 3:]).max() <= 1e-9 * weight * 1.0


def test_demand_gap_on_hand_numbers():
    """Reference: CoM at rest at (0.1, 0, 0.5); other: same CoM, Ldot_G = (1, 2, 0) N m and
    c'' = (0.5, 0, 0). Gaps: force m |dc''| = 1 N (m = 2 kg); moment about the reference
    CoM |Ldot_G| = sqrt 5; ZMP shift (-z c''_x/g - Ldot_y/(m g), Ldot_x/(m g))."""
    t, m, g = 3, 2.0, 9.81
    com = np.tile([0.1, 0.0, 0.5], (t, 1))
    feet = np.tile([[0.1, 0.1, 0.0], [0.1, -0.1, 0.0]], (t, 1, 1))
    common = dict(mass=m, com=com, contact_positions=feet, support=np.ones((t, 2), bool), **CONTACT)
    reference = grfdist.Problem.from_arrays(com_acc=np.zeros((t, 3)), **common)
    other = grfdist.Problem.from_arrays(com_acc=np.tile([0.5, 0, 0], (t, 1)),
                                        angmom_rate=np.tile([1.0, 2.0, 0.0], (t, 1)), **common)
    gap = demand_gap(reference, other)
    assert gap.force_max == pytest.approx(1.0) and gap.force_rms == pytest.approx(1.0)
    assert gap.moment_max == pytest.approx(np.sqrt(5.0))
    shift = np.hypot(-0.5 * 0.5 / g - 2.0 / (m * g), 1.0 / (m * g))
    assert gap.zmp_max == pytest.approx(shift) and gap.weight == pytest.approx(m * g)


def test_demand_gap_of_the_biped_is_its_angular_momentum_rate(biped_run):
    gait, _, mb = biped_run
    point_mass = gait.to_problem(**CONTACT)
    gap = demand_gap(point_mass, mb.to_problem(**CONTACT))
    # the CoMs agree to the IK bound, so the moment gap is |Ldot_G| up to |dc| |F| <= 1e-9 * 40 N m
    assert gap.moment_max == pytest.approx(np.linalg.norm(mb.angmom_rate, axis=1).max(), abs=1e-7)
    force = np.linalg.norm(mb.mass * (mb.com_acc - gait.com_acc), axis=1)
    assert gap.force_max == pytest.approx(force.max(), rel=1e-9)
    assert gap.force_rms == pytest.approx(np.sqrt(np.mean(force**2)), rel=1e-9)


def test_mismatches_are_errors():
    gait, _ = sway_and_lift_gait(BIPED, duration=0.3)
    problem = gait.to_problem(**CONTACT)
    heavier = dataclasses.replace(gait, mass=60.0).to_problem(**CONTACT)
    with pytest.raises(ValueError, match="same mass"):
        demand_gap(problem, heavier)
    with pytest.raises(ValueError, match="do not match the feet"):
        multibody_gait(dataclasses.replace(gait, names=("left", "right")), BIPED)
    too_high = dataclasses.replace(gait, com=gait.com + [0.0, 0.0, 0.2])
    with pytest.raises(IKError, match="sample 0"):
        multibody_gait(too_high, BIPED, first_iterations=50)


def test_feet_in_the_gaits_order_are_matched_by_name():
    gait, _ = sway_and_lift_gait(BIPED, duration=0.3)
    swapped = dataclasses.replace(gait, feet=gait.feet[:, ::-1], foot_yaw=gait.foot_yaw[:, ::-1],
                                  support=gait.support[:, ::-1], names=("R", "L"))
    np.testing.assert_allclose(multibody_gait(swapped, BIPED).angmom_rate,
                               multibody_gait(gait, BIPED).angmom_rate, atol=1e-9)


def test_a_lipm_walk_runs_on_the_biped():
    from grfdist.motion.footsteps import FootstepPlan
    from grfdist.motion.lipm import lipm_walk

    plan = FootstepPlan(n_steps=2, initial_standing=0.4, final_standing=0.4)
    gait = lipm_walk(plan, dt=0.01)
    gait = dataclasses.replace(gait, mass=BIPED.mass)
    mb = multibody_gait(gait, BIPED)
    ik = mb.info["ik"]
    assert ik.max_position_error <= IK_BOUND and ik.max_orientation_error <= IK_BOUND
    problem = mb.to_problem(**gait.info["contact"])
    residual = grfdist.equilibrium_residual(problem, grfdist.solve(problem, "pseudo_inverse"))
    assert np.abs(residual).max() <= 1e-9 * problem.mass * problem.gravity


@pytest.mark.skipif(not talos_available(),
                    reason="example-robot-data (optional extra 'robots') is not installed")
def test_talos_tracks_a_gait_and_gives_its_demand():
    robot = load_talos()
    gait, acc = sway_and_lift_gait(robot, duration=1.0, dt=0.01, drop=0.03)
    mb = multibody_gait(gait, robot)
    ik = mb.info["ik"]
    assert ik.converged.all()
    assert ik.max_position_error <= IK_BOUND and ik.max_orientation_error <= IK_BOUND
    np.testing.assert_allclose(robot.center_of_mass(ik.q[30]), gait.com[30], atol=IK_BOUND)
    assert mb.mass == pytest.approx(robot.mass)
    # central differences: dt^2/12 |c''''| ~ 2e-3 m/s^2 (|c''''| <= 250 m/s^4)
    np.testing.assert_allclose(mb.com_acc[1:-1], acc[1:-1], atol=2e-2)
    assert np.abs(mb.angmom_rate).max() > 1e-2
