"""Footstep plan, centre line, footholds, phase schedule, swing profiles."""

import numpy as np
import pytest

from grfdist.motion.footsteps import FootstepPlan, PlanError, centre_line, footholds, phases
from grfdist.motion.swing import blend, foot_trajectories, lift_profile

BIPED_OFFSETS = [[0.0, 0.1], [0.0, -0.1]]  # L, R for a 0.2 m step width
RIGHT_FIRST = ((1,), (0,))


def test_straight_footholds_by_hand():
    plan = FootstepPlan(n_steps=4, step_length=0.1, step_width=0.2)
    poses = footholds(plan, BIPED_OFFSETS, RIGHT_FIRST)
    expected = [
        [[0.0, 0.1, 0], [0.0, -0.1, 0]],
        [[0.0, 0.1, 0], [0.1, -0.1, 0]],  # R steps half a stride
        [[0.2, 0.1, 0], [0.1, -0.1, 0]],
        [[0.2, 0.1, 0], [0.3, -0.1, 0]],
        [[0.3, 0.1, 0], [0.3, -0.1, 0]],  # closing step: L lands beside R
    ]
    np.testing.assert_allclose(poses, expected, atol=1e-15)


def test_turning_centre_line():
    plan = FootstepPlan(n_steps=5, step_length=0.1, turn=0.2)
    centres, headings = centre_line(plan)
    np.testing.assert_allclose(headings, [0, 0.2, 0.4, 0.6, 0.8, 0.8])
    np.testing.assert_allclose(np.linalg.norm(np.diff(centres[:5], axis=0), axis=1), 0.1)
    # each chord points along the mean of the headings at its ends
    d = np.diff(centres[:5], axis=0)
    np.testing.assert_allclose(np.arctan2(d[:, 1], d[:, 0]), [0.1, 0.3, 0.5, 0.7])
    np.testing.assert_allclose(centres[5], centres[4])


def test_turning_footholds_follow_the_heading():
    plan = FootstepPlan(n_steps=4, step_length=0.1, step_width=0.2, turn=0.3)
    poses = footholds(plan, BIPED_OFFSETS, RIGHT_FIRST)
    centres, headings = centre_line(plan)
    for i, foot, side in ((1, 1, -1), (2, 0, 1), (3, 1, -1), (4, 0, 1)):
        lateral = np.array([-np.sin(headings[i]), np.cos(headings[i])])
        np.testing.assert_allclose(poses[i, foot, :2], centres[i] + side * 0.1 * lateral)
        assert poses[i, foot, 2] == pytest.approx(headings[i])


def test_phase_schedule():
    plan = FootstepPlan(n_steps=3, single_support=0.5, double_support=0.1,
                        initial_standing=0.4, final_standing=0.7)
    sched = phases(plan)
    assert [p.kind for p in sched] == ["stand", "transfer", "swing", "transfer", "swing",
                                       "transfer", "swing", "transfer", "stand"]
    assert [p.step for p in sched] == [0, 0, 1, 1, 2, 2, 3, 3, 3]
    assert sched[-1].end == pytest.approx(plan.duration) == pytest.approx(0.4 + 0.1 + 3 * 0.6 + 0.7)
    assert all(a.end == b.start for a, b in zip(sched, sched[1:]))
    # no standing phases when their durations are zero
    assert phases(FootstepPlan(n_steps=1, initial_standing=0, final_standing=0))[0].kind == "transfer"


@pytest.mark.parametrize("field, value", [
    ("n_steps", 0), ("n_steps", 2.5), ("step_width", 0.0), ("single_support", -1.0),
    ("double_support", 0.0), ("step_height", 0.0), ("turn", 1.0), ("first_swing", "X"),
    ("initial_standing", -0.1), ("step_length", float("nan")),
])
def test_bad_plan_names_the_field(field, value):
    with pytest.raises(PlanError, match=field):
        FootstepPlan(**{field: value})


def test_groups_must_split_the_feet():
    with pytest.raises(PlanError, match="groups"):
        footholds(FootstepPlan(), BIPED_OFFSETS, ((0,), (0,)))


def test_swing_profiles_are_smooth_at_both_ends():
    tau = np.array([0.0, 1e-4, 0.5, 1 - 1e-4, 1.0])
    b, h = blend(tau), lift_profile(tau)
    assert b[0] == 0 and b[-1] == 1 and b[2] == pytest.approx(0.5)
    assert h[0] == 0 and h[-1] == 0 and h[2] == pytest.approx(1.0)
    # zero slope at the ends: values within O(eps^3) of the endpoints
    assert b[1] < 1e-10 and 1 - b[3] < 1e-10 and h[1] < 1e-10 and h[3] < 1e-10
    # apex of the lift profile at 1/2
    fine = np.linspace(0, 1, 10001)
    assert fine[np.argmax(lift_profile(fine))] == pytest.approx(0.5)


def test_foot_trajectories_of_one_step():
    plan = FootstepPlan(n_steps=2, step_length=0.1, step_width=0.2, single_support=1.0,
                        double_support=0.5, step_height=0.04, initial_standing=0.0,
                        final_standing=0.0)
    poses = footholds(plan, BIPED_OFFSETS, RIGHT_FIRST)
    sched = phases(plan)
    # transfer, R lift-off, R mid swing, R touch-down, L lift-off
    t = np.array([0.25, 0.5, 1.0, 1.5, 2.0])
    feet = foot_trajectories(t, sched, poses, RIGHT_FIRST, plan.step_height)
    np.testing.assert_array_equal(feet.swinging, [[0, 0], [0, 1], [0, 1], [0, 0], [1, 0]])
    np.testing.assert_allclose(feet.positions[2, 1], [0.05, -0.1, 0.04])  # R at mid swing
    np.testing.assert_allclose(feet.positions[3, 1], [0.1, -0.1, 0.0])  # landed
    np.testing.assert_allclose(feet.positions[:, 0], [[0, 0.1, 0]] * 5)  # L stands, then lifts off
