"""Motion sources of experiments: each is a validated config section (selected by its
``source`` key) with a ``build(robot, contacts) -> Problem`` method. The motion
parameters themselves are the generators' own dataclasses (FootstepPlan, FootSpring,
...), so configs and code cannot drift apart."""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, PositiveFloat

from ..motion.biped_model import BipedParameters
from ..motion.footsteps import FootstepPlan
from ..motion.quadruped import TROT_PLAN
from ..motion.springs import FootSpring
from ..problem import Problem

__all__ = ["ContactsConfig", "GeneratorMotion", "MotionConfig", "MultibodyMotion", "QuadrupedMotion",
           "RobotConfig"]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class RobotConfig(Strict):
    """Point-mass body of the generated gaits (defaults: the seed paper's small biped)."""

    mass: PositiveFloat = Field(4.0, description="kg")
    com_height: PositiveFloat = Field(0.25, description="m above the ground")


class ContactsConfig(Strict):
    """Contact geometry of every foot."""

    half_length: PositiveFloat = Field(0.05, description="m, along the sole")
    half_width: PositiveFloat = Field(0.03, description="m, across the sole")
    friction: PositiveFloat = Field(0.6, description="Coulomb coefficient")
    ankle_height: float = Field(0.04, ge=0, description="m, the paper's h_0")

    def problem_kwargs(self, n_feet: int) -> dict:
        """Keyword arguments of :meth:`Gait.to_problem` for ``n_feet`` feet."""
        return dict(half_length=self.half_length, half_width=self.half_width, friction=self.friction,
                    ankle_offset=[[0.0, 0.0, self.ankle_height]] * n_feet)


class GeneratorMotion(Strict):
    """LIPM walking generator (ZMP preview control) of a point-mass biped from a footstep
    plan; ``robot`` gives the mass and CoM height, ``contacts`` the soles."""

    source: Literal["generator"]
    plan: FootstepPlan = FootstepPlan()
    dt: PositiveFloat = Field(0.005, description="s, sampling period")
    preview_time: PositiveFloat = Field(1.6, description="s")
    zmp_travel: float = Field(0.03, ge=0, description="m, ZMP path through a stance sole")
    support_from: Literal["timing", "springs"] = "timing"
    spring: FootSpring | None = None

    def walk(self, robot: RobotConfig, contacts: ContactsConfig, mass: float | None = None):
        """The generator's Gait (``mass`` overrides ``robot.mass``)."""
        from ..motion.lipm import PointMassBiped, lipm_walk
        body = PointMassBiped(mass=robot.mass if mass is None else mass, com_height=robot.com_height,
                     sole_half_length=contacts.half_length, sole_half_width=contacts.half_width,
                     friction=contacts.friction, ankle_height=contacts.ankle_height,
                     zmp_travel=self.zmp_travel)
        return lipm_walk(self.plan, body, dt=self.dt, preview_time=self.preview_time,
                         support_from=self.support_from, spring=self.spring)

    def build(self, robot: RobotConfig, contacts: ContactsConfig) -> Problem:
        gait = self.walk(robot, contacts)
        return gait.to_problem(**contacts.problem_kwargs(gait.feet.shape[1]))


class MultibodyMotion(GeneratorMotion):
    """The generator's walk tracked by a multibody robot (inverse kinematics), the demand
    from pinocchio's centroidal dynamics (c, c'', Ldot_G). The mass is the model's
    (``robot.mass`` is not used); ``robot.com_height`` must be reachable by its legs.
    ``model``: ``parametric_biped`` (dimensions and masses in ``biped``) or ``talos``
    (needs the optional ``robots`` extra, example-robot-data)."""

    source: Literal["multibody"]
    model: Literal["parametric_biped", "talos"] = "parametric_biped"
    biped: BipedParameters = BipedParameters()

    def build(self, robot: RobotConfig, contacts: ContactsConfig) -> Problem:
        from ..motion.biped_model import build_biped
        from ..motion.multibody import multibody_gait
        from ..motion.robot import load_talos
        model = build_biped(self.biped) if self.model == "parametric_biped" else load_talos()
        gait = multibody_gait(self.walk(robot, contacts, mass=model.mass), model)
        return gait.to_problem(**contacts.problem_kwargs(gait.feet.shape[1]))


class QuadrupedMotion(Strict):
    """A trotting quadruped (diagonal pairs in support, preview-controlled CoM); feet are
    square pads of ``contacts.half_length``; ``robot`` gives mass and CoM height."""

    source: Literal["quadruped"]
    plan: FootstepPlan = TROT_PLAN
    stance_length: PositiveFloat = Field(0.40, description="m, hind to front feet")
    dt: PositiveFloat = Field(0.01, description="s, sampling period")
    preview_time: PositiveFloat = Field(1.6, description="s")

    def build(self, robot: RobotConfig, contacts: ContactsConfig) -> Problem:
        from ..motion.quadruped import Quadruped, trot
        body = Quadruped(mass=robot.mass, com_height=robot.com_height, stance_length=self.stance_length,
                         foot_half_size=contacts.half_length, friction=contacts.friction)
        gait = trot(self.plan, body, dt=self.dt, preview_time=self.preview_time)
        return gait.to_problem(**contacts.problem_kwargs(gait.feet.shape[1]))


MotionConfig = Annotated[Union[GeneratorMotion, MultibodyMotion, QuadrupedMotion],
                         Field(discriminator="source")]
