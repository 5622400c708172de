"""Walks on a slope and on stairs, and the hand-on-wall scenario."""

import dataclasses

import numpy as np
import pytest

import grfdist
from grfdist import Status
from grfdist.experiment.config import load_config
from grfdist.motion.multicontact import hand_on_wall
from grfdist.motion.terrain import slope_walk, stairs_walk

CONFIGS = "configs/{}.yaml"


def test_slope_walk_puts_the_zmp_on_the_slope_at_its_reference():
    theta = np.radians(10.0)
    gait = slope_walk(slope=theta)
    problem = gait.to_problem(**gait.info["contact"])
    n = np.array([-np.sin(theta), 0.0, np.cos(theta)])  # slope normal, plane through 0
    x = np.array([np.cos(theta), 0.0, np.sin(theta)])
    # soles lie on the slope, their frames have its normal
    support = problem.support
    assert np.abs(problem.contact_positions[support] @ n).max() < 1e-12
    np.testing.assert_allclose(problem.contact_normals[support], np.broadcast_to(n, (support.sum(), 3)),
                               atol=1e-15)
    # the CoM stays at com_height above the slope
    np.testing.assert_allclose(gait.com @ n, 0.25, atol=1e-12)
    # ZMP on the slope from the world demand alone: p on the plane n.p = 0 where the
    # moment of the demand is along n, p = (n x M_O) / (n . F)
    zmp = np.cross(n, problem.moment) / (problem.force @ n)[:, None]
    error = np.abs(zmp - gait.zmp_ref).max()
    assert error < gait.info["zmp_tracking_error"] + 1e-9  # the generator's own tracking error
    # without the uphill CoM shift the ZMP would sit h tan(theta) = 4.4 mm downhill
    assert error < 0.25 * np.tan(theta) / 2
    assert (gait.com @ x - gait.zmp_ref @ x).mean() > 0.25 * np.tan(theta) / 2


def test_stairs_walk_stands_each_foot_on_its_tread():
    gait = stairs_walk(rise=0.02)
    feet, support = gait.feet, gait.support
    step = gait.info["plan"].step_length
    treads = np.round(feet[..., 0] / step)
    np.testing.assert_allclose(feet[..., 2][support], 0.02 * treads[support], atol=1e-12)
    assert treads.max() >= 4
    # the CoM acceleration is the second derivative of the CoM path
    dt = gait.time[1] - gait.time[0]
    fd = (gait.com[2:, 2] - 2 * gait.com[1:-1, 2] + gait.com[:-2, 2]) / dt ** 2
    assert np.abs(fd - gait.com_acc[1:-1, 2]).max() < 0.05 * np.abs(gait.com_acc[:, 2]).max() + 1e-9


def test_hand_on_wall_is_feasible_only_with_the_hand():
    gait = hand_on_wall(mass=60.0, com_height=0.9)
    kw = dict(half_length=[0.11, 0.11, 0.05], half_width=[0.05, 0.05, 0.05], friction=[0.8, 0.8, 0.6])
    with_hand = gait.to_problem(**kw)
    assert not with_hand.horizontal_soles
    sol = grfdist.solve(with_hand, "min_norm")
    assert (sol.status == Status.OK).all()
    ahead = gait.com[:, 0] > 0.11 + 0.01  # CoM clearly ahead of the toes
    push = -sol.forces[:, 2, 0]  # the wall pushes the hand back (normal -x)
    assert (push[ahead] > 0).all()
    # quasi-static moment about the toe line: the hand must push about m g d / height
    d = gait.com[-1, 0] - 0.11
    assert push[-1] >= 0.9 * 60.0 * 9.81 * d / 1.2
    feet_only = dataclasses.replace(gait, support=np.tile([True, True, False], (gait.time.size, 1)))
    alone = grfdist.solve(feet_only.to_problem(**kw), "min_norm")
    assert (alone.status[ahead] == Status.INFEASIBLE).all()
    assert (alone.status[gait.com[:, 0] < 0.1] == Status.OK).all()


@pytest.mark.parametrize("name, marked", [("slope_walk", True), ("stairs_walk", False),
                                          ("hand_on_wall", False)])
def test_terrain_configs_build_and_say_which_rules_were_marked(name, marked, tmp_path):
    from grfdist.experiment.runner import run_experiment
    result = run_experiment(CONFIGS.format(name), overrides=["output.figures=false"],
                            out_dir=tmp_path / name, progress=False)
    assert not result.failed
    report = (tmp_path / name / "report.md").read_text()
    assert "## Contact frames" in report
    assert ("marked samples `fallback`" in report) == marked
    if name == "hand_on_wall":
        assert set(result.skipped) == {"cop_in_foot", "kajita_ratio", "rocker_lever", "rocker_anchored",
                                       "smooth_transition", "zielinska_trojnacki"}
