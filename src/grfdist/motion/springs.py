"""The seed paper's foot spring, eq. (15), and support detection from foot heights.

Each foot of the paper's robot has a spring of stiffness ``k_s`` between the leg and
the lower foot (mass ``m_6``) that touches the ground. ``h`` is the spring's length
coordinate (the paper's h_j, m): ``h_max`` with the spring unloaded, ``h_min`` at the
rigid stop. The vertical ground reaction R_j [N] on foot j, eq. (15):

- ``h >= h_max``: ``R_j = 0`` (the lower foot does not press on the ground);
- ``h_min < h < h_max``: ``R_j = k_s (h_max - h)`` (the spring alone carries it);
- ``h <= h_min``: the spring is fully compressed and carries ``k_s (h_max - h_min)``;
  the rest of the leg's load goes through the rigid stop, and the ground carries the
  whole leg load plus the lower foot's weight: ``R_j = R_z,j - m_6 g_z`` with
  ``g_z = -g`` the vertical component of gravity (z up), i.e. ``R_j = R_z,j + m_6 g``,
  ``R_z,j`` [N] the normal force the leg passes to the foot (the foot's share of the
  demand from a force distribution). Eq. (15) has no m_6 in the spring branch;
  neither has this model.

Support rule: foot j is in support when ``R_j >= R_min``, ``R_min = k_s (h_max - h_min)``
(3 N with the paper's values). On the stop the spring already gives R_min and the stop
can only push, so ``h <= h_min`` always counts as support.

Foot height to spring length: a foot planted on the ground under the robot's weight
sits on its stop, so ``h = h_min + z`` with ``z`` [m] the lift of the foot (its sole
height above the ground in the generated gait). The lower foot stays on the ground,
pressed by the extending spring, until ``z = h_max - h_min`` (the spring's stroke).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field, model_validator

from ._params import Finite, parameters

__all__ = ["FootSpring"]


@parameters(ValueError)
class FootSpring:
    """Foot spring of eq. (15): ``stiffness`` k_s [N/m], ``h_min``/``h_max`` [m]
    (``h_min < h_max``), ``lower_foot_mass`` m_6 [kg] (not given in the paper: 0 by
    default), ``min_support_force`` R_min [N] in ``(0, k_s (h_max - h_min)]`` (None:
    ``k_s (h_max - h_min)``, the paper's rule), ``gravity`` g [m/s^2]. Bad values raise
    ValueError naming the field."""

    stiffness: Finite = Field(300.0, gt=0, description="N/m, k_s")
    h_min: Finite = Field(0.039, gt=0, description="m, spring length at the rigid stop")
    h_max: Finite = Field(0.049, gt=0, description="m, spring length unloaded")
    lower_foot_mass: Finite = Field(0.0, ge=0, description="kg, m_6")
    min_support_force: Finite | None = Field(
        None, gt=0, description="N, R_min (None: k_s (h_max - h_min))")
    gravity: Finite = Field(9.81, gt=0, description="m/s^2")

    @model_validator(mode="after")
    def _stroke_and_threshold(self):
        if not self.h_max > self.h_min:
            raise ValueError(f"FootSpring.h_max ({self.h_max} m) must exceed h_min ({self.h_min} m)")
        if self.min_support_force is not None and not self.min_support_force <= self.stop_force:
            raise ValueError(f"FootSpring.min_support_force must be in (0, {self.stop_force}] N "
                             f"(the spring force at the stop), got {self.min_support_force}")
        return self

    @property
    def stroke(self) -> float:
        """``h_max - h_min`` [m]."""
        return self.h_max - self.h_min

    @property
    def stop_force(self) -> float:
        """Spring force on the stop, ``k_s (h_max - h_min)`` [N]."""
        return self.stiffness * self.stroke

    @property
    def support_threshold(self) -> float:
        """R_min [N]."""
        return self.stop_force if self.min_support_force is None else float(self.min_support_force)

    def spring_length(self, lift) -> np.ndarray:
        """Spring coordinate ``h = h_min + z`` [m] of a foot lifted by ``z`` [m] (z >= 0)."""
        lift = np.asarray(lift, dtype=float)
        if not np.isfinite(lift).all():
            raise ValueError("lift must be finite")
        if (lift < -1e-12).any():
            k = np.argwhere(lift < -1e-12)[0]
            raise ValueError(f"lift must be >= 0 (the foot cannot go below the ground), "
                             f"got {lift[tuple(k)]} m at index {tuple(k)}")
        return self.h_min + np.maximum(lift, 0.0)

    def reaction(self, h, leg_load=None) -> np.ndarray:
        """Ground reaction R_j [N] of eq. (15) at spring coordinate ``h`` [m].

        ``leg_load`` (same shape as ``h``, or scalar) R_z,j [N] is needed only where
        ``h <= h_min``; there it must be at least the spring's stop force (a stop can
        only push), and ``R_j = R_z,j + m_6 g``.
        """
        h = np.asarray(h, dtype=float)
        if not np.isfinite(h).all():
            raise ValueError("h must be finite")
        spring = self.stiffness * np.clip(self.h_max - h, 0.0, self.stroke)
        on_stop = h <= self.h_min
        if not on_stop.any():
            return spring
        if leg_load is None:
            k = np.argwhere(on_stop)[0] if on_stop.ndim else ()
            raise ValueError(f"h <= h_min at index {tuple(k)}: the spring is on its stop and eq. (15) "
                             "needs the leg load R_z,j (leg_load)")
        load = np.broadcast_to(np.asarray(leg_load, dtype=float), h.shape)
        short = on_stop & ~(load >= self.stop_force)
        if short.any():
            k = np.argwhere(short)[0] if short.ndim else ()
            raise ValueError(f"leg_load {load[tuple(k)]} N at index {tuple(k)} is below the spring's "
                             f"stop force {self.stop_force} N: the foot cannot rest on its stop")
        return np.where(on_stop, load + self.lower_foot_mass * self.gravity, spring)

    def in_support(self, h) -> np.ndarray:
        """Support rule ``R_j >= R_min`` at spring coordinate ``h`` [m] (True on the stop)."""
        h = np.asarray(h, dtype=float)
        spring = self.stiffness * np.clip(self.h_max - h, 0.0, self.stroke)
        # relative slack so that R = R_min exactly is not lost to rounding of k_s (h_max - h)
        return (h <= self.h_min) | (spring >= self.support_threshold * (1.0 - 1e-12))

    def support_from_lift(self, lift) -> np.ndarray:
        """Support mask of feet lifted by ``lift`` [m] (any shape): ``in_support(h_min + z)``."""
        return self.in_support(self.spring_length(lift))
