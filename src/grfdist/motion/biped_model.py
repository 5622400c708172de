"""A parametric 12-DoF biped built with pinocchio's model API.

Structure (the seed paper's robot class): a trunk on a free-flyer and two legs of
six revolute joints each, in this order from the pelvis,

    hip yaw (z) -> hip roll (x) -> hip pitch (y) -> knee (y) -> ankle pitch (y) -> ankle roll (x).

All axes are those of the world when every joint angle is zero and the trunk is
level; the leg then hangs straight down. Positive hip pitch swings the leg backward,
positive knee angle flexes the knee (shank backward), and the foot is flat when
hip pitch + knee + ankle pitch = 0 and hip roll + ankle roll = 0.

Geometry (``s = +1`` left, ``-1`` right; the root frame is the pelvis centre, midway
between the hip joints):

- hip joints (three coincident axes) at ``(0, s hip_half_width, 0)``;
- knee at ``thigh_length`` below the hip, ankle joints (two coincident axes) at
  ``shank_length`` below the knee, the sole centre at ``ankle_height`` below the ankle
  and ``sole_forward_offset`` ahead of it.

Each body is a homogeneous box (``pin.Inertia.FromBox``): the trunk (centre
``trunk_com_height`` above the pelvis centre), a hip housing carrying the three hip
actuators (centred on the hip joint), the thigh and the shank (centred halfway along
them) and the foot (centred halfway between ankle and sole, above the sole centre).

Default values describe a small humanoid of the seed paper's class (a 12-DoF robot of a
few kg, ankle height h_0 close to the paper's foot spring range 0.039-0.049 m). They are
representative values chosen for grfdist, not the paper's robot (whose dimensions are
not given there): total mass 3.4 kg, leg length 0.285 m, CoM 0.30 m above the soles
when standing with straight legs.
"""

from __future__ import annotations

from dataclasses import asdict, fields
from typing import TYPE_CHECKING, Annotated

import numpy as np
from pydantic import BeforeValidator, Field

if TYPE_CHECKING:  # imported in the functions that use it: it is slow to import
    import pinocchio as pin

from ._params import Finite, parameters
from .robot import RobotModel, RobotModelError, soles_on_ground

__all__ = ["BipedParameters", "build_biped", "LEG_JOINTS"]

LEG_JOINTS = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
_SIDES = (("left", 1.0), ("right", -1.0))


Length = Annotated[Finite, Field(gt=0)]


def _three_lengths(value):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
        raise ValueError("must be 3 lengths (x, y, z) in m")
    return tuple(value)


#: a box size (x depth, y width, z height) [m], three positive lengths
BoxSize = Annotated[tuple[Length, Length, Length], BeforeValidator(_three_lengths)]


@parameters(RobotModelError)
class BipedParameters:
    """Dimensions [m], masses [kg] and the standing posture [rad] of the parametric biped.

    Box sizes are (x depth, y width, z height) [m]; the thigh and shank boxes are
    ``limb_section`` x ``limb_section`` x their length. ``knee_bend`` is the knee
    angle of the reference (standing) configuration, in [0, pi) rad, with hip and
    ankle pitch at ``-knee_bend / 2`` so that the soles stay flat. Masses and lengths
    are positive, ``trunk_com_height`` and ``sole_forward_offset`` any finite number;
    bad values raise :class:`~grfdist.motion.robot.RobotModelError` naming the field.
    """

    trunk_mass: Finite = Field(1.6, gt=0, description="kg")
    trunk_size: BoxSize = Field((0.08, 0.14, 0.20), description="m, box (x, y, z)")
    trunk_com_height: Finite = Field(0.10, description="m, trunk CoM above the pelvis centre")
    hip_half_width: Finite = Field(0.045, gt=0, description="m, pelvis centre to a hip joint")
    hip_mass: Finite = Field(0.15, gt=0, description="kg")
    hip_size: BoxSize = Field((0.05, 0.04, 0.05), description="m, box (x, y, z)")
    thigh_length: Finite = Field(0.12, gt=0, description="m, hip to knee")
    thigh_mass: Finite = Field(0.35, gt=0, description="kg")
    shank_length: Finite = Field(0.12, gt=0, description="m, knee to ankle")
    shank_mass: Finite = Field(0.25, gt=0, description="kg")
    limb_section: Finite = Field(0.04, gt=0, description="m, side of the thigh and shank boxes")
    ankle_height: Finite = Field(0.045, gt=0, description="m, ankle above the sole centre")
    foot_mass: Finite = Field(0.15, gt=0, description="kg")
    foot_length: Finite = Field(0.16, gt=0, description="m")
    foot_width: Finite = Field(0.08, gt=0, description="m")
    sole_forward_offset: Finite = Field(0.0, description="m, sole centre ahead of the ankle")
    knee_bend: Finite = Field(0.6, ge=0, lt=np.pi, description="rad, knee angle standing, [0, pi)")

    @classmethod
    def from_dict(cls, values: dict) -> "BipedParameters":
        """Parameters from a plain mapping (e.g. parsed YAML); missing keys keep their
        defaults, unknown keys are an error that lists the known ones."""
        if not isinstance(values, dict):
            raise RobotModelError(f"biped parameters must be a mapping, got {type(values).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise RobotModelError(f"unknown biped parameters {unknown}; known: {sorted(known)}")
        converted = {}
        for key, value in values.items():
            try:
                converted[key] = (tuple(float(v) for v in value) if key in ("trunk_size", "hip_size")
                                  else float(value))
            except (TypeError, ValueError):
                raise RobotModelError(f"biped parameter {key} must be numeric, got {value!r}") from None
        return cls(**converted)

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @property
    def total_mass(self) -> float:
        """m = m_trunk + 2 (m_hip + m_thigh + m_shank + m_foot) [kg]."""
        return self.trunk_mass + 2 * (self.hip_mass + self.thigh_mass + self.shank_mass + self.foot_mass)

    @property
    def leg_length(self) -> float:
        """Hip joint to sole, legs straight [m]."""
        return self.thigh_length + self.shank_length + self.ankle_height


def _box(mass: float, size, centre) -> pin.Inertia:
    import pinocchio as pin
    inertia = pin.Inertia.FromBox(mass, *size)
    return pin.Inertia(mass, np.asarray(centre, dtype=float), inertia.inertia)


def _translation(x: float, y: float, z: float) -> pin.SE3:
    import pinocchio as pin
    return pin.SE3(np.eye(3), np.array([x, y, z]))


def build_biped(parameters: BipedParameters | dict | None = None) -> RobotModel:
    """The biped of ``parameters`` (defaults when None) as a :class:`RobotModel`.

    Frames: ``trunk`` (the root body), ``left_sole`` / ``right_sole`` at the sole
    centres (contacts "L", "R"), one frame per joint (``left_knee`` etc.). Joint
    limits [rad]: hip yaw +-0.8, hip roll +-0.6, hip pitch -2.0..1.0, knee 0..2.6,
    ankle pitch -1.2..1.2, ankle roll +-0.6. The reference configuration bends the
    knees by ``knee_bend`` with the soles on z = 0 below the hips.
    """
    import pinocchio as pin
    if parameters is None:
        parameters = BipedParameters()
    elif isinstance(parameters, dict):
        parameters = BipedParameters.from_dict(parameters)
    p = parameters
    model = pin.Model()
    model.name = "grfdist_biped"
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(root, _box(p.trunk_mass, p.trunk_size, (0.0, 0.0, p.trunk_com_height)),
                            pin.SE3.Identity())
    root_frame = model.addJointFrame(root, 0)
    model.addBodyFrame("trunk", root, pin.SE3.Identity(), root_frame)

    axes = {"x": pin.JointModelRX, "y": pin.JointModelRY, "z": pin.JointModelRZ}
    limits = {"hip_yaw": (-0.8, 0.8), "hip_roll": (-0.6, 0.6), "hip_pitch": (-2.0, 1.0),
              "knee": (0.0, 2.6), "ankle_pitch": (-1.2, 1.2), "ankle_roll": (-0.6, 0.6)}
    section = (p.limb_section, p.limb_section)
    for side, s in _SIDES:
        chain = [  # (joint, axis, placement in the parent joint's frame, body inertia)
            ("hip_yaw", "z", _translation(0.0, s * p.hip_half_width, 0.0),
             _box(p.hip_mass, p.hip_size, (0.0, 0.0, 0.0))),
            ("hip_roll", "x", pin.SE3.Identity(), None),
            ("hip_pitch", "y", pin.SE3.Identity(),
             _box(p.thigh_mass, (*section, p.thigh_length), (0.0, 0.0, -p.thigh_length / 2))),
            ("knee", "y", _translation(0.0, 0.0, -p.thigh_length),
             _box(p.shank_mass, (*section, p.shank_length), (0.0, 0.0, -p.shank_length / 2))),
            ("ankle_pitch", "y", _translation(0.0, 0.0, -p.shank_length), None),
            ("ankle_roll", "x", pin.SE3.Identity(),
             _box(p.foot_mass, (p.foot_length, p.foot_width, p.ankle_height),
                  (p.sole_forward_offset, 0.0, -p.ankle_height / 2))),
        ]
        parent, parent_frame = root, root_frame
        for joint, axis, placement, inertia in chain:
            low, high = limits[joint]
            name = f"{side}_{joint}"
            parent = model.addJoint(parent, axes[axis](), placement, name,
                                    np.array([50.0]), np.array([20.0]), np.array([low]), np.array([high]))
            parent_frame = model.addJointFrame(parent, parent_frame)
            if inertia is not None:
                model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
        model.addFrame(pin.Frame(f"{side}_sole", parent, parent_frame,
                                 _translation(p.sole_forward_offset, 0.0, -p.ankle_height),
                                 pin.FrameType.OP_FRAME), False)

    q = pin.neutral(model)
    for side, _ in _SIDES:
        for joint, angle in (("hip_pitch", -p.knee_bend / 2), ("knee", p.knee_bend),
                             ("ankle_pitch", -p.knee_bend / 2)):
            q[model.joints[model.getJointId(f"{side}_{joint}")].idx_q] = angle
    feet = ("left_sole", "right_sole")
    return RobotModel(model=model, foot_frames=feet, names=("L", "R"), trunk_frame="trunk",
                      q_reference=soles_on_ground(model, q, feet), label="biped")
