"""Parameter classes of the motion generators: a bad value is one line that names the
class, the field and the value, in the error class callers catch; a cross-field
violation keeps its own message; configs name the dotted key."""

import dataclasses

import numpy as np
import pytest

from grfdist.experiment.config import load_config
from grfdist.experiment.loading import ConfigError
from grfdist.motion.biped_model import BipedParameters, build_biped
from grfdist.motion.footsteps import FootstepPlan, PlanError
from grfdist.motion.lipm import SMALL_BIPED, PointMassBiped
from grfdist.motion.quadruped import QUADRUPED, Quadruped
from grfdist.motion.robot import RobotModel, RobotModelError
from grfdist.motion.springs import FootSpring

BODY = dict(mass=4.0, com_height=0.25, sole_half_length=0.05, sole_half_width=0.03, friction=0.6,
            ankle_height=0.04, zmp_travel=0.03)
QUAD = dict(mass=12.0, com_height=0.3, stance_length=0.4, foot_half_size=0.02, friction=0.7)


def one_line(err) -> str:
    text = str(err.value)
    assert "\n" not in text and "pydantic" not in text
    return text


@pytest.mark.parametrize("cls, base, error, field, value, words", [
    (FootstepPlan, {}, PlanError, "step_width", -0.1, "must be positive, got -0.1"),
    (FootstepPlan, {}, PlanError, "single_support", float("inf"), "finite"),
    (FootstepPlan, {}, PlanError, "n_steps", True, "integer"),
    (FootstepPlan, {}, PlanError, "step_length", "0.1", "must be a number"),
    (FootstepPlan, {}, PlanError, "final_standing", -1.0, ">= 0"),
    (FootSpring, {}, ValueError, "stiffness", -300.0, "must be positive, got -300.0"),
    (FootSpring, {}, ValueError, "h_min", float("nan"), "finite"),
    (FootSpring, {}, ValueError, "min_support_force", 0.0, "must be positive"),
    (PointMassBiped, BODY, PlanError, "mass", -4.0, "must be positive, got -4.0"),
    (PointMassBiped, BODY, PlanError, "ankle_height", float("nan"), "finite"),
    (PointMassBiped, BODY, PlanError, "zmp_travel", -0.01, ">= 0"),
    (Quadruped, QUAD, PlanError, "friction", 0.0, "must be positive, got 0.0"),
    (Quadruped, QUAD, PlanError, "com_height", float("inf"), "finite"),
    (BipedParameters, {}, RobotModelError, "thigh_mass", -0.35, "must be positive, got -0.35"),
    (BipedParameters, {}, RobotModelError, "trunk_com_height", float("nan"), "finite"),
    (BipedParameters, {}, RobotModelError, "hip_size", (0.05, 0.04), "3 lengths"),
])
def test_a_bad_value_names_class_field_and_value(cls, base, error, field, value, words):
    with pytest.raises(error) as err:
        cls(**{**base, field: value})
    text = one_line(err)
    assert text.startswith(f"{cls.__name__}.{field} ") and words in text


@pytest.mark.parametrize("make, error, words", [
    (lambda: FootSpring(h_min=0.05), ValueError, "FootSpring.h_max (0.049 m) must exceed h_min (0.05 m)"),
    (lambda: FootSpring(min_support_force=4.0), ValueError, "must be in (0, 3.0"),
    (lambda: PointMassBiped(**{**BODY, "zmp_travel": 0.1}), PlanError,
     "PointMassBiped.zmp_travel must be in [0, sole length = 0.1) m, got 0.1"),
    (lambda: BipedParameters(knee_bend=np.pi), RobotModelError, "BipedParameters.knee_bend"),
    (lambda: BipedParameters(trunk_size=(0.1, -0.2, 0.2)), RobotModelError, "trunk_size.1 must be positive"),
])
def test_a_cross_field_or_bounded_violation_keeps_its_message(make, error, words):
    with pytest.raises(error) as err:
        make()
    assert words in one_line(err)


def test_replace_validates_and_the_classes_stay_frozen_dataclasses():
    with pytest.raises(PlanError, match=r"PointMassBiped.mass must be positive, got -1.0"):
        dataclasses.replace(SMALL_BIPED, mass=-1.0)
    with pytest.raises(PlanError, match="FootstepPlan.turn"):
        dataclasses.replace(FootstepPlan(), turn=1.0)
    assert dataclasses.replace(QUADRUPED, mass=20.0).mass == 20.0
    for value in (FootstepPlan(), FootSpring(), SMALL_BIPED, QUADRUPED, BipedParameters()):
        assert dataclasses.is_dataclass(value)
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(value, dataclasses.fields(value)[0].name, 1.0)
    assert FootstepPlan(n_steps=np.int64(3)) == FootstepPlan(n_steps=3)
    assert BipedParameters(trunk_size=[0.1, 0.2, 0.3]).trunk_size == (0.1, 0.2, 0.3)


def test_a_wrong_call_is_a_type_error():
    with pytest.raises(TypeError, match="n_step"):
        FootstepPlan(n_step=3)
    with pytest.raises(TypeError, match="friction"):
        Quadruped(mass=1.0, com_height=0.3, stance_length=0.4, foot_half_size=0.02)


@pytest.mark.parametrize("overrides, message", [
    (["motion.plan.single_support=-0.5"], r"motion.plan.single_support: Input should be greater than 0"),
    (["motion.plan.step_height=.inf"], r"motion.plan.step_height: Input should be a finite number"),
    (["motion.support_from=springs", "motion.spring={stiffness: -1}"],
     r"motion.spring.stiffness: Input should be greater than 0 \(got -1\)"),
    (["motion.support_from=springs", "motion.spring={h_max: 0.03}"],
     r"motion.spring: Value error, FootSpring.h_max \(0.03 m\) must exceed h_min"),
])
def test_config_errors_name_the_dotted_key(overrides, message):
    with pytest.raises(ConfigError, match=message) as err:
        load_config({"name": "t", "motion": {"source": "generator"}}, overrides)
    one_line(err)


def test_biped_config_errors_name_the_dotted_key():
    with pytest.raises(ConfigError, match=r"motion.biped.foot_mass: Input should be greater than 0"):
        load_config({"name": "t", "motion": {"source": "multibody", "biped": {"foot_mass": -1}}})


def test_robot_model_checks_frames_names_and_reference():
    robot = build_biped()
    parts = dict(model=robot.model, foot_frames=list(robot.foot_frames), names=["L", "R"],
                 trunk_frame="trunk", q_reference=list(robot.q_reference))
    again = RobotModel(**parts)
    assert again.names == ("L", "R") and isinstance(again.q_reference, np.ndarray)
    assert not again.q_reference.flags.writeable
    for change, words in [
        (dict(trunk_frame="torso"), "no frame named 'torso'"),
        (dict(names=["L", "L"]), "must be distinct"),
        (dict(q_reference=robot.q_reference[:-1]), f"{robot.model.nq} finite numbers"),
        (dict(q_reference=np.full(robot.model.nq, np.nan)), "finite numbers"),
        (dict(model="biped.urdf"), "model must be a pinocchio.Model"),
    ]:
        with pytest.raises(RobotModelError) as err:
            RobotModel(**{**parts, **change})
        assert words in one_line(err)
