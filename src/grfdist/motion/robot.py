"""A floating-base robot for the multibody demand: a pinocchio model plus the frames
that the motion is tracked with.

A :class:`RobotModel` names, in the contact order of a :class:`~grfdist.motion.Gait`,
the frames placed at the sole centres (their z axis normal to a flat sole), a trunk
frame whose orientation the inverse kinematics holds, and a reference (standing)
configuration with the soles on the plane z = 0. It is built either by
:func:`grfdist.motion.biped_model.build_biped` or from any URDF with a free-flyer
root (:func:`load_urdf`); :func:`load_talos` loads PAL Robotics' Talos from the
optional ``example-robot-data`` package (extra ``robots``).
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np
from pydantic import Field, model_validator

from ._params import FloatArray, parameters

from ..errors import GrfdistError

if TYPE_CHECKING:  # imported in the functions that use it: it is slow to import
    import pinocchio as pin

__all__ = ["RobotModel", "RobotModelError", "RobotUnavailable", "load_talos", "load_urdf",
           "soles_on_ground", "talos_available"]


class RobotModelError(GrfdistError, ValueError):
    """Invalid robot description; the message names the frame, joint or field."""


class RobotUnavailable(GrfdistError, ImportError):
    """A robot description that needs an optional package which is not installed."""


@parameters(RobotModelError, eq=False)
class RobotModel:
    """A pinocchio model with a free-flyer root joint and its tracking frames.

    ``foot_frames[k]`` is the sole-centre frame of contact ``names[k]``;
    ``trunk_frame`` is the frame kept upright (yaw = walking heading) by the inverse
    kinematics; ``q_reference`` (nq,) is a standing configuration with the soles on
    z = 0, used to start the inverse kinematics and as the posture of redundant joints
    (stored as a read-only float array). A model without a free-flyer root, a frame it
    does not have, names that are not one per foot frame or a ``q_reference`` of the
    wrong size raise :class:`RobotModelError` naming the frame or field.
    """

    model: Any = Field(description="pinocchio.Model with a free-flyer root joint")
    foot_frames: tuple[str, ...] = Field(description="sole-centre frames, in contact order")
    names: tuple[str, ...] = Field(description="contact names, one per foot frame")
    trunk_frame: str = Field(description="frame held upright by the inverse kinematics")
    q_reference: FloatArray = Field(description="(nq,) standing configuration, soles on z = 0")
    label: str = Field("robot", description="name used in messages")

    @model_validator(mode="after")
    def _frames_and_configuration(self):
        import pinocchio as pin
        model = self.model
        if not isinstance(model, pin.Model):
            raise RobotModelError(f"{self.label}: model must be a pinocchio.Model, "
                                  f"got {type(model).__name__}")
        if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
            raise RobotModelError(f"{self.label}: the first joint must be a free-flyer "
                                  "(build the model with pin.JointModelFreeFlyer())")
        for frame in (*self.foot_frames, self.trunk_frame):
            if not model.existFrame(frame):
                near = [f.name for f in model.frames if any(
                    word in f.name.lower() for word in ("sole", "foot", "ankle", "base", "torso"))]
                raise RobotModelError(f"{self.label}: no frame named {frame!r}; frames that look "
                                      f"related: {near}")
        if len(self.names) != len(self.foot_frames) or len(set(self.names)) != len(self.names):
            raise RobotModelError(f"{self.label}: names {self.names} must be distinct, one per "
                                  f"foot frame {self.foot_frames}")
        q = self.q_reference
        if q.shape != (model.nq,) or not np.isfinite(q).all():
            raise RobotModelError(f"{self.label}: q_reference must be {model.nq} finite numbers, "
                                  f"got shape {q.shape}")
        return self

    @property
    def mass(self) -> float:
        """Total mass [kg] (sum of the body masses)."""
        import pinocchio as pin
        return float(pin.computeTotalMass(self.model))

    @property
    def foot_frame_ids(self) -> tuple[int, ...]:
        return tuple(self.model.getFrameId(name) for name in self.foot_frames)

    @property
    def trunk_frame_id(self) -> int:
        return self.model.getFrameId(self.trunk_frame)

    def frame_placements(self, q) -> dict[str, pin.SE3]:
        """World placements of the foot and trunk frames at configuration ``q``."""
        import pinocchio as pin
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        return {name: data.oMf[self.model.getFrameId(name)].copy()
                for name in (*self.foot_frames, self.trunk_frame)}

    def sole_rotations(self, qs) -> np.ndarray:
        """(T, N, 3, 3) rotations (world from sole) of the foot frames at the
        configurations ``qs`` (T, nq), in the order of ``names``."""
        import pinocchio as pin
        data = self.model.createData()
        ids = self.foot_frame_ids
        out = np.empty((len(qs), len(ids), 3, 3))
        for t, q in enumerate(np.asarray(qs, dtype=float)):
            pin.framesForwardKinematics(self.model, data, q)
            for k, frame in enumerate(ids):
                out[t, k] = data.oMf[frame].rotation
        return out

    def center_of_mass(self, q) -> np.ndarray:
        """(3,) CoM [m] at configuration ``q``."""
        import pinocchio as pin
        data = self.model.createData()
        return np.array(pin.centerOfMass(self.model, data, np.asarray(q, dtype=float)))


def soles_on_ground(model: pin.Model, q, foot_frames: Sequence[str]) -> np.ndarray:
    """``q`` with the free-flyer raised or lowered so that the mean height of the
    sole frames is 0 m."""
    import pinocchio as pin
    q = np.array(q, dtype=float)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    heights = [data.oMf[model.getFrameId(name)].translation[2] for name in foot_frames]
    q[2] -= float(np.mean(heights))
    return q


def load_urdf(path, *, foot_frames: Sequence[str], trunk_frame: str,
              names: Sequence[str] = ("L", "R"), reference_configuration=None,
              srdf=None, reference_name: str = "half_sitting", label: str | None = None) -> RobotModel:
    """A :class:`RobotModel` from a URDF file, with a free-flyer root joint.

    The reference configuration is, in this order of preference,
    ``reference_configuration`` (nq,), the SRDF's ``reference_name`` configuration,
    or pinocchio's neutral configuration; the free-flyer height is then set so that
    the sole frames' mean height is 0. Only kinematics and inertias are read (no meshes).
    """
    import pinocchio as pin
    path = Path(path)
    if not path.is_file():
        raise RobotModelError(f"URDF file not found: {path}")
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    if reference_configuration is not None:
        q = np.asarray(reference_configuration, dtype=float)
    elif srdf is not None:
        pin.loadReferenceConfigurations(model, str(srdf), False)
        if reference_name not in model.referenceConfigurations:
            raise RobotModelError(f"SRDF {srdf} has no reference configuration {reference_name!r}")
        q = np.array(model.referenceConfigurations[reference_name])
    else:
        q = pin.neutral(model)
    label = label or path.stem
    if q.shape != (model.nq,):
        raise RobotModelError(f"{label}: reference_configuration must have {model.nq} entries, "
                              f"got {q.shape}")
    for frame in foot_frames:
        if not model.existFrame(frame):
            soles = [f.name for f in model.frames if "sole" in f.name or "foot" in f.name]
            raise RobotModelError(f"{label}: no frame named {frame!r} in {path.name}; "
                                  f"sole/foot frames: {soles}")
    return RobotModel(model=model, foot_frames=tuple(foot_frames), names=tuple(names),
                      trunk_frame=trunk_frame, q_reference=soles_on_ground(model, q, foot_frames),
                      label=label)


_TALOS_DIR = "cmeel.prefix/share/example-robot-data/robots/talos_data"


def _talos_directory() -> Path | None:
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    directory = Path(distribution.locate_file(_TALOS_DIR))
    return directory if (directory / "robots" / "talos_reduced.urdf").is_file() else None


def talos_available() -> bool:
    """True when example-robot-data (with the Talos URDF) is installed."""
    return _talos_directory() is not None


def load_talos() -> RobotModel:
    """PAL Robotics' Talos (``talos_reduced.urdf``, 32 joints + free-flyer, about 90 kg)
    in its SRDF ``half_sitting`` configuration, soles ``left_sole_link`` /
    ``right_sole_link`` as contacts ("L", "R"), trunk frame ``base_link`` (the pelvis).

    Needs the optional package ``example-robot-data`` (``pip install grfdist[robots]``).
    """
    directory = _talos_directory()
    if directory is None:
        raise RobotUnavailable("Talos needs the optional package example-robot-data: "
                               "pip install 'grfdist[robots]' (or example-robot-data)")
    return load_urdf(directory / "robots" / "talos_reduced.urdf",
                     foot_frames=("left_sole_link", "right_sole_link"), trunk_frame="base_link",
                     srdf=directory / "srdf" / "talos.srdf", label="talos")
