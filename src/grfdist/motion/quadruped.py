"""A trotting quadruped: four feet, diagonal pairs in support, through the same
footstep plan and preview-controlled CoM as the biped (:func:`grfdist.motion.lipm.preview_gait`).

Feet ``("LF", "RF", "LH", "RH")`` at ``(+-a, +-w/2)`` in the centre-line frame, with
``a = stance_length / 2`` and ``w = plan.step_width``. The diagonal pairs (RF, LH) and
(LF, RH) alternate: one swings while the other supports, then all four feet stand
during a transfer (``double_support``). Both feet of a pair land at the same
centre-line pose, so the midpoint of a supporting pair is the centre-line point
``s_i`` of that pose: the reference ZMP sits there during the swing (on the diagonal
support line) and moves straight to the next pair's midpoint during the transfer; the
CoM comes from ZMP preview control of the cart-table model, as for the biped.

Every foot is a small square pad (``foot_half_size``), so the support polygon of a
diagonal pair is a thin strip about the diagonal: strategies that need a foot
polygon of finite size see it, and the preview controller's tracking error must stay
well inside that strip (see the tests). Strategies with ``max_contacts = 2`` are
biped-only and refuse this gait.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from ._params import Finite, parameters
from .footsteps import FootstepPlan, PlanError
from .gait import Gait
from .preview_gait import preview_gait
from .springs import FootSpring

__all__ = ["QUADRUPED", "QUADRUPED_NAMES", "Quadruped", "TROT_PLAN", "trot"]

QUADRUPED_NAMES = ("LF", "RF", "LH", "RH")


@parameters(PlanError)
class Quadruped:
    """Body parameters of a quadruped: ``mass`` [kg], ``com_height`` [m] (constant),
    ``stance_length`` [m] distance from the hind to the front feet, ``foot_half_size``
    [m] half side of the square foot pads, ``friction`` coefficient; all positive and
    finite (else :class:`PlanError` naming the field)."""

    mass: Finite = Field(gt=0, description="kg")
    com_height: Finite = Field(gt=0, description="m, constant")
    stance_length: Finite = Field(gt=0, description="m, hind to front feet")
    foot_half_size: Finite = Field(gt=0, description="m, half side of a square pad")
    friction: Finite = Field(gt=0, description="Coulomb coefficient")

    def contact(self) -> dict:
        """Keyword arguments of :meth:`Gait.to_problem` for the four foot pads (point-like
        feet, no ankle offset)."""
        return dict(half_length=self.foot_half_size, half_width=self.foot_half_size,
                    friction=self.friction, ankle_offset=None)


#: A 12 kg quadruped, CoM 0.30 m high, feet 0.40 m long x 0.20 m wide apart (plan's
#: step_width), 4 cm square pads, friction 0.7. Representative values.
QUADRUPED = Quadruped(mass=12.0, com_height=0.30, stance_length=0.40, foot_half_size=0.02,
                      friction=0.7)
#: its trot: 10 steps of 6 cm, 0.3 s diagonal support / 0.1 s four-foot transfer, 5 cm
#: step height (0.15 m/s); sampled at 10 ms (see :func:`trot`).
TROT_PLAN = FootstepPlan(n_steps=10, step_length=0.06, step_width=0.20, single_support=0.3,
                         double_support=0.1, step_height=0.05, initial_standing=1.0,
                         final_standing=1.0)


def trot(plan: FootstepPlan = TROT_PLAN, body: Quadruped = QUADRUPED, *, dt: float = 0.01,
         gravity: float = 9.81, preview_time: float = 1.6, error_weight: float = 1.0,
         input_weight: float = 1e-6, support_from: str = "timing",
         spring: FootSpring | None = None) -> Gait:
    """A trot (N = 4 feet, diagonal pairs in support) from a footstep plan.

    ``plan.first_swing`` ``"R"`` lifts (RF, LH) first, ``"L"`` lifts (LF, RH) first;
    other arguments as for :func:`grfdist.motion.lipm.lipm_walk`. Returns a
    :class:`Gait` with the ``info`` keys of :mod:`grfdist.motion.lipm`.
    """
    a, w = body.stance_length / 2, plan.step_width / 2
    offsets = np.array([[a, w], [a, -w], [-a, w], [-a, -w]])
    pairs = ((1, 2), (0, 3)) if plan.first_swing == "R" else ((0, 3), (1, 2))

    def pair_midpoint(stance_poses):
        mid = stance_poses[:, :2].mean(axis=0)
        return mid, mid

    return preview_gait(plan, offsets=offsets, groups=pairs, names=QUADRUPED_NAMES,
                        stance_zmp=pair_midpoint, mass=body.mass, com_height=body.com_height,
                        contact=body.contact(), body=body, dt=dt, gravity=gravity,
                        preview_time=preview_time, error_weight=error_weight,
                        input_weight=input_weight, support_from=support_from, spring=spring)
