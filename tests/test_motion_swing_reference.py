"""Swing-foot trajectories against a sample-by-sample reference written from the formulas
of grfdist.motion.swing's docstring (scalar arithmetic, one phase lookup per sample), for
a turning biped and a trotting quadruped; and the whole walk's feet and support against it."""

import dataclasses

import numpy as np
import pytest

from grfdist.motion import SMALL_BIPED_PLAN, TROT_PLAN, lipm_walk
from grfdist.motion.footsteps import footholds, phases
from grfdist.motion.swing import foot_trajectories


def reference_feet(time, schedule, poses, groups, height):
    """(positions (T, N, 3), yaw (T, N), swinging (T, N)) one sample at a time."""
    n_feet = poses.shape[1]
    positions = np.zeros((len(time), n_feet, 3))
    yaw = np.zeros((len(time), n_feet))
    swinging = np.zeros((len(time), n_feet), bool)
    for i, t in enumerate(time):
        # the phase a sample falls in: the last one starting at or before it (1e-9 s slack)
        phase = [p for p in schedule if p.start <= t + 1e-9][-1] if t + 1e-9 >= schedule[0].start \
            else schedule[0]
        lifted = groups[(phase.step - 1) % 2] if phase.kind == "swing" else ()
        for f in range(n_feet):
            if f in lifted:
                tau = min(max((t - phase.start) / (phase.end - phase.start), 0.0), 1.0)
                b = 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5
                a, z = poses[phase.step - 1, f], poses[phase.step, f]
                positions[i, f] = [a[0] + b * (z[0] - a[0]), a[1] + b * (z[1] - a[1]),
                                   height * 64 * tau ** 3 * (1 - tau) ** 3]
                yaw[i, f] = a[2] + b * (z[2] - a[2])
                swinging[i, f] = True
            else:
                rest = poses[phase.step - 1 if phase.kind == "swing" else phase.step, f]
                positions[i, f] = [rest[0], rest[1], 0.0]
                yaw[i, f] = rest[2]
    return positions, yaw, swinging


CASES = {
    "turning biped": (dataclasses.replace(SMALL_BIPED_PLAN, n_steps=5, turn=0.3, first_swing="L"),
                      [[0.0, 0.04], [0.0, -0.04]], ((0,), (1,)), 0.005),
    "trot": (dataclasses.replace(TROT_PLAN, n_steps=4),
             [[0.2, 0.1], [0.2, -0.1], [-0.2, 0.1], [-0.2, -0.1]], ((1, 2), (0, 3)), 0.01),
}


@pytest.mark.parametrize("case", CASES)
def test_foot_trajectories_match_the_sample_by_sample_reference(case):
    plan, offsets, groups, dt = CASES[case]
    schedule = phases(plan)
    poses = footholds(plan, offsets, groups)
    time = dt * np.arange(int(np.floor(plan.duration / dt + 1e-9)) + 1)
    feet = foot_trajectories(time, schedule, poses, groups, plan.step_height)
    positions, yaw, swinging = reference_feet(time, schedule, poses, groups, plan.step_height)
    assert swinging.any() and (~swinging).any()
    np.testing.assert_array_equal(feet.swinging, swinging)
    np.testing.assert_allclose(feet.positions, positions, rtol=0, atol=1e-14)
    np.testing.assert_allclose(feet.yaw, yaw, rtol=0, atol=1e-14)


def test_foot_trajectories_do_not_need_sorted_time():
    plan, offsets, groups, dt = CASES["turning biped"]
    schedule, poses = phases(plan), footholds(plan, offsets, groups)
    time = np.random.default_rng(3).permutation(dt * np.arange(int(plan.duration / dt) + 1))
    feet = foot_trajectories(time, schedule, poses, groups, plan.step_height)
    positions, yaw, swinging = reference_feet(time, schedule, poses, groups, plan.step_height)
    np.testing.assert_array_equal(feet.swinging, swinging)
    np.testing.assert_allclose(feet.positions, positions, rtol=0, atol=1e-14)


def test_walk_feet_and_support_follow_the_reference():
    plan = dataclasses.replace(SMALL_BIPED_PLAN, n_steps=3)
    gait = lipm_walk(plan)
    groups = ((1,), (0,))  # first swing R
    poses = footholds(plan, [[0.0, plan.step_width / 2], [0.0, -plan.step_width / 2]], groups)
    positions, yaw, swinging = reference_feet(gait.time, phases(plan), poses, groups, plan.step_height)
    np.testing.assert_allclose(gait.feet, positions, rtol=0, atol=1e-14)
    np.testing.assert_allclose(gait.foot_yaw, yaw, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(gait.support, ~swinging)
