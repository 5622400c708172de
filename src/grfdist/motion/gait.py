"""A gait: the kinematics and contact schedule that a motion source produces."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..problem import Problem

__all__ = ["Gait"]


@dataclass(eq=False)
class Gait:
    """Sampled motion of a legged system (world frame, z up, SI units).

    ``time`` (T,) s; ``com``, ``com_acc`` (T, 3) m, m/s^2; ``angmom_rate`` (T, 3) N m
    (Ldot_G; None = 0); ``feet`` (T, N, 3) sole centres (swing feet in the air);
    ``foot_yaw`` (T, N) rad; ``support`` (T, N) bool; ``zmp_ref`` (T, 3) the planned
    ZMP where the source has one; ``foot_rotation`` (T, N, 3, 3) the sole frames
    (world from sole) where the soles are not horizontal (None: ``Rz(foot_yaw)``).
    Contact geometry (sole size, friction, ankle offset) is given when turning the
    gait into a Problem.
    """

    time: np.ndarray
    com: np.ndarray
    com_acc: np.ndarray
    feet: np.ndarray
    foot_yaw: np.ndarray
    support: np.ndarray
    mass: float
    names: tuple[str, ...]
    angmom_rate: np.ndarray | None = None
    zmp_ref: np.ndarray | None = None
    gravity: float = 9.81
    foot_rotation: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def to_problem(self, *, half_length, half_width, friction, ankle_offset=None) -> Problem:
        """The force-distribution Problem of this gait (contacts = the feet, on the
        ground where they support: a supporting foot's sole centre is used as is)."""
        return Problem.from_arrays(
            mass=self.mass, com=self.com, com_acc=self.com_acc, angmom_rate=self.angmom_rate,
            contact_positions=self.feet, support=self.support, half_length=half_length,
            half_width=half_width, friction=friction,
            **({"contact_yaw": self.foot_yaw} if self.foot_rotation is None
               else {"contact_rotation": self.foot_rotation}),
            ankle_offset=ankle_offset, gravity=self.gravity, names=self.names, time=self.time)
