"""Motion sources of experiments: each is a validated config section (selected by its
``source`` key) with a ``build(robot, contacts) -> Problem`` method. The motion
parameters themselves are the generators' own dataclasses (FootstepPlan, FootSpring,
...), so configs and code cannot drift apart.

The set of sources is open: a pydantic model with a field ``source: Literal["<name>"]``
and a ``build`` method (e.g. a :class:`MotionSource` subclass) is added with
:func:`register_motion_source`, or published by another package under the entry-point
group ``grfdist.motion_sources`` (each entry point names such a class, or a module that
registers its sources on import; :func:`load_motion_source_plugins` loads them when
:mod:`grfdist.experiment` is imported). The
config's ``motion`` section is the union of the registered sources told apart by
``source`` (:func:`motion_config_type`); callbacks given to :func:`on_new_source` are
told of every registration, so the config model can be rebuilt with the new member.
The table is kept by a :class:`grfdist.plugins.Registry`, :data:`SOURCES` (its
errors are :class:`~grfdist.experiment.loading.ConfigError`).
"""

from __future__ import annotations

import typing
from importlib import metadata  # noqa: F401 - the module SOURCES reads its entry points from
from typing import Annotated, Callable, ClassVar, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, PositiveFloat

from ..motion.biped_model import BipedParameters
from ..motion.footsteps import FootstepPlan
from ..motion.quadruped import TROT_PLAN
from ..motion.springs import FootSpring
from ..plugins import Registry
from ..problem import Problem
from .loading import ConfigError

__all__ = ["ContactsConfig", "ENTRY_POINT_GROUP", "GeneratorMotion", "HandOnWallMotion", "MotionSource",
           "MultibodyMotion", "QuadrupedMotion", "RobotConfig", "SOURCES", "SlopeMotion", "StairsMotion", "load_motion_source_plugins", "motion_config_type",
           "motion_sources", "on_new_source", "register_motion_source", "source_name"]

ENTRY_POINT_GROUP = "grfdist.motion_sources"

_SOURCES: dict[str, type[BaseModel]] = {}


def _register_loaded(obj) -> None:
    if isinstance(obj, type):  # else a module that registered its sources on import
        register_motion_source(obj)


#: the registry of the sources; its entry points are loaded by
#: :func:`load_motion_source_plugins` (when :mod:`grfdist.experiment` is imported)
SOURCES: Registry[type[BaseModel]] = Registry(
    "motion source", group=ENTRY_POINT_GROUP, on_load=_register_loaded, error=ConfigError,
    entries=_SOURCES)
_listeners: list[Callable[[], None]] = []


def source_name(cls) -> str:
    """The ``source`` tag of a motion-source class (its ``Literal`` of one string)."""
    if not (isinstance(cls, type) and issubclass(cls, BaseModel)):
        raise TypeError(f"a motion source must be a pydantic model class, got {cls!r}")
    field = cls.model_fields.get("source")
    args = typing.get_args(field.annotation) if field is not None else ()
    if field is None or typing.get_origin(field.annotation) is not Literal or len(args) != 1 \
            or not isinstance(args[0], str):
        raise TypeError(f"motion source {cls.__name__} needs a field source: Literal['<name>']")
    return args[0]


def register_motion_source(cls):
    """Class decorator: make ``cls`` a ``motion`` section of experiment configs under its
    ``source`` tag (a tag taken by another class is an error)."""
    name = source_name(cls)
    if not callable(getattr(cls, "build", None)):
        raise TypeError(f"motion source {cls.__name__} has no build(robot, contacts) method")
    if _SOURCES.get(name) is cls:
        return cls
    SOURCES.register(name, cls)
    for callback in _listeners:
        callback()
    return cls


def motion_sources() -> dict[str, type[BaseModel]]:
    """The registered sources by tag, in registration order (built-ins first)."""
    return dict(_SOURCES)


def motion_config_type():
    """The annotation of a config's ``motion`` section: the registered sources,
    told apart by their ``source`` key."""
    return Annotated[Union[tuple(_SOURCES.values())], Field(discriminator="source")]


def on_new_source(callback: Callable[[], None]) -> None:
    """Call ``callback()`` after every later registration."""
    _listeners.append(callback)


def load_motion_source_plugins() -> None:
    """Register the sources published under :data:`ENTRY_POINT_GROUP`; a plug-in that
    fails to load or is not a valid source is skipped with a warning."""
    SOURCES.load_entry_points()


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)  # every number finite


class MotionSource(Strict):
    """Base of motion-source sections (unknown keys are errors): subclasses declare
    ``source: Literal["<name>"]``, their parameters as fields, and :meth:`build`;
    ``n_contacts`` the number of contacts of the motion when the source fixes it (None:
    known once built), so a config whose strategies handle none of them is refused by
    ``grfdist check`` too."""

    n_contacts: ClassVar[int | None] = None

    def build(self, robot: "RobotConfig", contacts: "ContactsConfig") -> Problem:
        """The Problem of this motion for the config's ``robot`` and ``contacts``."""
        raise NotImplementedError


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


@register_motion_source
class GeneratorMotion(MotionSource):
    """LIPM walking generator (ZMP preview control) of a point-mass biped from a footstep
    plan; ``robot`` gives the mass and CoM height, ``contacts`` the soles."""

    n_contacts: ClassVar[int | None] = 2

    source: Literal["generator"]
    plan: FootstepPlan = FootstepPlan()
    dt: PositiveFloat = Field(0.005, description="s, sampling period")
    preview_time: PositiveFloat = Field(1.6, description="s")
    zmp_travel: float = Field(0.03, ge=0, description="m, ZMP path through a stance sole")
    support_from: Literal["timing", "springs"] = "timing"
    spring: FootSpring | None = None

    def body(self, robot: RobotConfig, contacts: ContactsConfig, mass: float | None = None):
        """The generator's PointMassBiped (``mass`` overrides ``robot.mass``)."""
        from ..motion.lipm import PointMassBiped
        return PointMassBiped(mass=robot.mass if mass is None else mass, com_height=robot.com_height,
                              sole_half_length=contacts.half_length, sole_half_width=contacts.half_width,
                              friction=contacts.friction, ankle_height=contacts.ankle_height,
                              zmp_travel=self.zmp_travel)

    def options(self) -> dict:
        """Keyword arguments of :func:`grfdist.motion.lipm.lipm_walk` besides plan and body."""
        return dict(dt=self.dt, preview_time=self.preview_time, support_from=self.support_from,
                    spring=self.spring)

    def walk(self, robot: RobotConfig, contacts: ContactsConfig, mass: float | None = None):
        """The generator's Gait (``mass`` overrides ``robot.mass``)."""
        from ..motion.lipm import lipm_walk
        return lipm_walk(self.plan, self.body(robot, contacts, mass), **self.options())

    def build(self, robot: RobotConfig, contacts: ContactsConfig) -> Problem:
        gait = self.walk(robot, contacts)
        return gait.to_problem(**contacts.problem_kwargs(gait.feet.shape[1]))


@register_motion_source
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


@register_motion_source
class QuadrupedMotion(MotionSource):
    """A trotting quadruped (diagonal pairs in support, preview-controlled CoM); feet are
    square pads of ``contacts.half_length``; ``robot`` gives mass and CoM height."""

    n_contacts: ClassVar[int | None] = 4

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


@register_motion_source
class SlopeMotion(GeneratorMotion):
    """The LIPM generator's walk on a constant slope rising along x by ``slope_deg``
    degrees: CoM plane parallel to the slope, ZMP reference and soles on the slope
    (:func:`grfdist.motion.terrain.slope_walk`)."""

    source: Literal["slope"]
    slope_deg: float = Field(10.0, gt=-60, lt=60, description="degrees, positive: uphill along +x")

    def walk(self, robot: RobotConfig, contacts: ContactsConfig, mass: float | None = None):
        import math
        from ..motion.terrain import slope_walk
        return slope_walk(self.plan, self.body(robot, contacts, mass), slope=math.radians(self.slope_deg),
                          **self.options())


@register_motion_source
class StairsMotion(GeneratorMotion):
    """The LIPM generator's walk up (``rise`` > 0) or down stairs, one horizontal tread
    per step (:func:`grfdist.motion.terrain.stairs_walk`); needs a straight plan."""

    source: Literal["stairs"]
    rise: float = Field(0.02, description="m, tread height per step")

    def walk(self, robot: RobotConfig, contacts: ContactsConfig, mass: float | None = None):
        from ..motion.terrain import stairs_walk
        return stairs_walk(self.plan, self.body(robot, contacts, mass), rise=self.rise, **self.options())


@register_motion_source
class HandOnWallMotion(MotionSource):
    """Quasi-static CoM sweep on both feet with a hand pressing a wall ahead
    (:func:`grfdist.motion.multicontact.hand_on_wall`); ``robot`` gives mass and CoM
    height, ``contacts`` the feet; the hand is a square pad of ``hand_half_size``."""

    n_contacts: ClassVar[int | None] = 3

    source: Literal["hand_on_wall"]
    sweep_start: float = Field(0.0, description="m, CoM x relative to the feet at t = 0")
    sweep_end: float = Field(0.25, description="m, CoM x at the end")
    duration: PositiveFloat = Field(2.0, description="s")
    dt: PositiveFloat = Field(0.01, description="s, sampling period")
    step_width: PositiveFloat = Field(0.2, description="m, between the feet's centres")
    wall_distance: PositiveFloat = Field(0.5, description="m, wall ahead of the feet")
    hand_height: PositiveFloat = Field(1.2, description="m above the ground")
    hand_half_size: PositiveFloat = Field(0.05, description="m, half side of the hand pad")
    hand_friction: PositiveFloat = Field(0.6, description="Coulomb coefficient at the wall")

    def build(self, robot: RobotConfig, contacts: ContactsConfig) -> Problem:
        from ..motion.multicontact import hand_on_wall
        gait = hand_on_wall(mass=robot.mass, com_height=robot.com_height, sweep_start=self.sweep_start,
                            sweep_end=self.sweep_end, duration=self.duration, dt=self.dt,
                            step_width=self.step_width, wall_distance=self.wall_distance,
                            hand_height=self.hand_height)
        hand = self.hand_half_size
        return gait.to_problem(half_length=[contacts.half_length] * 2 + [hand],
                               half_width=[contacts.half_width] * 2 + [hand],
                               friction=[contacts.friction] * 2 + [self.hand_friction],
                               ankle_offset=[[0.0, 0.0, contacts.ankle_height]] * 2 + [[0.0, 0.0, 0.0]])
