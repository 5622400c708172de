"""The parametric biped and the URDF / Talos loader against hand sums of their data."""

import numpy as np
import pinocchio as pin
import pytest
import yaml

from grfdist.motion.biped_model import BipedParameters, build_biped
from grfdist.motion.robot import RobotModelError, RobotUnavailable, load_talos, load_urdf, talos_available

# A non-default biped, written as it would be in a YAML configuration.
CUSTOM_YAML = """
trunk_mass: 2.0
trunk_com_height: 0.12
hip_half_width: 0.05
hip_mass: 0.2
thigh_length: 0.15
thigh_mass: 0.4
shank_length: 0.14
shank_mass: 0.3
ankle_height: 0.04
foot_mass: 0.1
sole_forward_offset: 0.02
knee_bend: 0.8
trunk_size: [0.1, 0.15, 0.22]
"""


def custom_parameters() -> BipedParameters:
    return BipedParameters.from_dict(yaml.safe_load(CUSTOM_YAML))


def test_total_mass_is_the_sum_of_the_dataclass_masses():
    robot = build_biped(custom_parameters())
    hand_sum = 2.0 + 2 * (0.2 + 0.4 + 0.3 + 0.1)
    assert robot.mass == pytest.approx(hand_sum, rel=1e-12)
    assert build_biped().mass == pytest.approx(1.6 + 2 * (0.15 + 0.35 + 0.25 + 0.15), rel=1e-12)


def test_com_with_straight_legs_matches_the_hand_sum():
    robot = build_biped(custom_parameters())
    q = pin.neutral(robot.model)  # all joints 0, pelvis centre at the origin
    w, l1, l2, ha = 0.05, 0.15, 0.14, 0.04
    bodies = [(2.0, (0.0, 0.0, 0.12))]
    for s in (1, -1):
        bodies += [(0.2, (0.0, s * w, 0.0)), (0.4, (0.0, s * w, -l1 / 2)),
                   (0.3, (0.0, s * w, -l1 - l2 / 2)), (0.1, (0.02, s * w, -l1 - l2 - ha / 2))]
    masses = np.array([m for m, _ in bodies])
    expected = (masses[:, None] * np.array([p for _, p in bodies])).sum(axis=0) / masses.sum()
    np.testing.assert_allclose(robot.center_of_mass(q), expected, atol=1e-12)


def test_reference_configuration_bends_the_knees_with_flat_soles_on_the_ground():
    p = custom_parameters()
    robot = build_biped(p)
    b = 0.8
    w, l1, l2, ha = 0.05, 0.15, 0.14, 0.04
    # thigh leans forward by b/2, shank backward by b/2, foot flat
    thigh = np.array([np.sin(b / 2), 0.0, -np.cos(b / 2)])
    shank = np.array([-np.sin(b / 2), 0.0, -np.cos(b / 2)])
    pelvis_height = l1 * np.cos(b / 2) + l2 * np.cos(b / 2) + ha
    placements = robot.frame_placements(robot.q_reference)
    for frame, s in (("left_sole", 1), ("right_sole", -1)):
        sole = np.array([0.0, s * w, pelvis_height]) + l1 * thigh + l2 * shank + [0.02, 0.0, -ha]
        np.testing.assert_allclose(placements[frame].translation, sole, atol=1e-12)
        np.testing.assert_allclose(sole[2], 0.0, atol=1e-12)
        np.testing.assert_allclose(placements[frame].rotation, np.eye(3), atol=1e-12)
    bodies = [(2.0, np.array([0.0, 0.0, pelvis_height + 0.12]))]
    for s in (1, -1):
        hip = np.array([0.0, s * w, pelvis_height])
        knee, ankle = hip + l1 * thigh, hip + l1 * thigh + l2 * shank
        bodies += [(0.2, hip), (0.4, hip + l1 / 2 * thigh), (0.3, knee + l2 / 2 * shank),
                   (0.1, ankle + [0.02, 0.0, -ha / 2])]
    masses = np.array([m for m, _ in bodies])
    expected = sum(m * x for m, x in bodies) / masses.sum()
    np.testing.assert_allclose(robot.center_of_mass(robot.q_reference), expected, atol=1e-12)


def test_structure_is_a_free_flyer_and_two_six_joint_legs():
    robot = build_biped()
    model = robot.model
    assert (model.nq, model.nv) == (19, 18)
    legs = [model.names[i] for i in range(2, model.njoints)]
    order = ["hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"]
    assert legs == [f"left_{j}" for j in order] + [f"right_{j}" for j in order]
    kinds = [model.joints[i].shortname() for i in range(2, 8)]
    assert kinds == ["JointModelRZ", "JointModelRX", "JointModelRY", "JointModelRY",
                     "JointModelRY", "JointModelRX"]
    assert robot.foot_frames == ("left_sole", "right_sole") and robot.names == ("L", "R")


def test_dict_round_trip_and_defaults():
    p = custom_parameters()
    assert BipedParameters.from_dict(p.to_dict()) == p
    assert BipedParameters.from_dict({}) == BipedParameters()
    assert build_biped({"thigh_mass": 1.0}).mass == pytest.approx(3.4 + 2 * 0.65)


@pytest.mark.parametrize("values, words", [
    ({"thigh_mas": 1.0}, ["thigh_mas", "known", "thigh_mass"]),
    ({"shank_mass": -0.1}, ["shank_mass", "positive"]),
    ({"trunk_size": [0.1, 0.2]}, ["trunk_size", "3 lengths"]),
    ({"foot_mass": "heavy"}, ["foot_mass", "numeric"]),
    ({"knee_bend": 4.0}, ["knee_bend"]),
])
def test_bad_parameters_name_the_field(values, words):
    with pytest.raises(RobotModelError) as err:
        build_biped(values)
    for word in words:
        assert word in str(err.value)


def test_urdf_loader_reports_missing_files(tmp_path):
    with pytest.raises(RobotModelError, match="not found"):
        load_urdf(tmp_path / "none.urdf", foot_frames=("a", "b"), trunk_frame="base")


talos_only = pytest.mark.skipif(not talos_available(),
                                reason="example-robot-data (optional extra 'robots') is not installed")


@talos_only
def test_talos_loads_standing_on_its_soles():
    robot = load_talos()
    model = robot.model
    assert model.nv == model.nq - 1 == 38
    inertias = sum(model.inertias[i].mass for i in range(model.njoints))
    assert robot.mass == pytest.approx(inertias, rel=1e-12)
    assert 80.0 < robot.mass < 100.0  # Talos is a 90 kg-class humanoid
    placements = robot.frame_placements(robot.q_reference)
    for frame in robot.foot_frames:
        assert abs(placements[frame].translation[2]) < 1e-12
    assert 0.8 < robot.center_of_mass(robot.q_reference)[2] < 0.95


@talos_only
def test_talos_wrong_frame_lists_the_sole_frames():
    from grfdist.motion import robot as robot_module
    urdf = robot_module._talos_directory() / "robots" / "talos_reduced.urdf"
    with pytest.raises(RobotModelError, match="left_sole_link"):
        load_urdf(urdf, foot_frames=("left_sole", "right_sole"), trunk_frame="base_link")


def test_talos_absent_gives_an_install_hint(monkeypatch):
    from grfdist.motion import robot as robot_module
    monkeypatch.setattr(robot_module, "_talos_directory", lambda: None)
    assert not robot_module.talos_available()
    with pytest.raises(RobotUnavailable, match="example-robot-data"):
        robot_module.load_talos()
