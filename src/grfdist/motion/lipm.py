"""LIPM walking generator: a footstep plan -> a :class:`~grfdist.motion.gait.Gait`.

Pipeline (world frame, z up, flat ground z = 0, SI units):

1. footholds and phases from the :class:`~grfdist.motion.footsteps.FootstepPlan`;
2. the reference ZMP, piecewise linear in time: standing still at the centre of the
   feet; in each swing it runs through the stance sole along the sole's x axis, from
   ``-zmp_travel / 2`` to ``+zmp_travel / 2`` about the sole centre; in each transfer it
   moves straight from sole to sole (at the ends: from / to the centre of the feet);
3. the CoM from ZMP preview control of the cart-table model at the constant height
   ``com_height`` (:mod:`grfdist.motion.preview`): ``c'' `` is the model's state, so the
   cart-table ZMP ``p = c - z_c c''/g`` is exactly the controller's output;
4. swing feet (:mod:`grfdist.motion.swing`) and the support mask, from the timing
   (a foot supports unless it swings) or, with ``support_from="springs"``, from the
   paper's foot-spring rule applied to the feet's lift (:mod:`grfdist.motion.springs`).
   With the paper's threshold R_min = k_s (h_max - h_min) a foot supports only while
   its lift is zero, so the spring mask equals the timing mask except at the lift-off
   samples (lift still 0). A lower threshold keeps a foot in support while its lift is
   below ``(h_max - h_min) (1 - R_min / (k_s (h_max - h_min)))``; such a foot is drawn on
   the ground (its lower foot touches while the spring extends) but its horizontal
   swing has started: it moves by up to ``blend(tau)`` of the stride (5.5 mm of a 10 cm
   stride for R_min = 1.5 N and a 2 cm step height, measured 5.2 mm).

The walk starts and ends standing still in double support with the CoM above the
centre of the feet.

Public entry points: :func:`lipm_walk` (defaults: the seed paper's small biped) and
:func:`human_walk` (human-sized parameters), over the N-foot machinery of
:func:`grfdist.motion.preview_gait.preview_gait` that :func:`grfdist.motion.quadruped.trot`
also uses. The body is a :class:`PointMassBiped` (the multibody robots are in
:mod:`grfdist.motion.biped_model` and :mod:`grfdist.motion.robot`).

``Gait.info`` keys (stable): ``"contact"`` the keyword arguments of
:meth:`Gait.to_problem` for this body (``gait.to_problem(**gait.info["contact"])``);
``"plan"`` the FootstepPlan; ``"body"`` the body parameters; ``"phases"`` the list of
:class:`~grfdist.motion.footsteps.Phase`; ``"footholds"`` (n+1, N, 3) poses
``(x, y, yaw)`` after each step; ``"com_vel"`` (T, 3) m/s; ``"com_jerk"`` (T, 3) m/s^3;
``"zmp_cart_table"`` (T, 3) the cart-table ZMP of the CoM; ``"zmp_tracking_error"``
largest ``|p - p_ref|`` over samples and the x, y axes [m] (measured with the defaults:
1.9 mm for :data:`SMALL_BIPED`, 7.0 mm for :data:`HUMAN`, 3.6 mm for the trot); ``"swinging"`` (T, N) bool (timing);
``"support_from"``; ``"preview"`` the :class:`~grfdist.motion.preview.PreviewGains`.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field, model_validator

from ._params import Finite, parameters
from .footsteps import FootstepPlan, PlanError
from .gait import Gait
from .preview_gait import preview_gait
from .springs import FootSpring

__all__ = ["HUMAN", "HUMAN_PLAN", "PointMassBiped", "SMALL_BIPED", "SMALL_BIPED_PLAN", "TALOS", "TALOS_PLAN",
           "human_walk", "lipm_walk"]


@parameters(PlanError)
class PointMassBiped:
    """Body parameters of a point-mass biped for the LIPM generator (not a multibody model).

    ``mass`` [kg]; ``com_height`` z_c [m] of the CoM above the ground (constant);
    ``sole_half_length``/``sole_half_width`` [m] rectangular soles; ``friction``
    coefficient; ``ankle_height`` [m] ankle above the sole centre (the paper's h_0);
    ``zmp_travel`` [m] length of the ZMP's path through a stance sole in single support,
    ``0 <= zmp_travel < 2 sole_half_length``. Bad values raise :class:`PlanError`
    naming the field.
    """

    mass: Finite = Field(gt=0, description="kg")
    com_height: Finite = Field(gt=0, description="m, z_c above the ground")
    sole_half_length: Finite = Field(gt=0, description="m, along the sole")
    sole_half_width: Finite = Field(gt=0, description="m, across the sole")
    friction: Finite = Field(gt=0, description="Coulomb coefficient")
    ankle_height: Finite = Field(description="m, ankle above the sole centre (h_0)")
    zmp_travel: Finite = Field(ge=0, description="m, ZMP path through a stance sole")

    @model_validator(mode="after")
    def _travel_within_the_sole(self):
        if not self.zmp_travel < 2 * self.sole_half_length:
            raise PlanError(f"PointMassBiped.zmp_travel must be in [0, sole length = "
                            f"{2 * self.sole_half_length}) m, got {self.zmp_travel}")
        return self

    def contact(self) -> dict:
        """Keyword arguments of :meth:`Gait.to_problem` for this biped's feet."""
        return dict(half_length=self.sole_half_length, half_width=self.sole_half_width,
                    friction=self.friction, ankle_offset=[[0.0, 0.0, self.ankle_height]] * 2)


#: The seed paper's small biped (12 DoF, a few kg): 4 kg, CoM 0.25 m above the ground,
#: soles 0.10 m x 0.06 m, ankle 0.04 m above the sole, friction 0.6; the ZMP runs 3 cm
#: through each sole. Values chosen as representative, not taken from the paper.
SMALL_BIPED = PointMassBiped(mass=4.0, com_height=0.25, sole_half_length=0.05, sole_half_width=0.03,
                    friction=0.6, ankle_height=0.04, zmp_travel=0.03)
#: its walk: 8 steps of 5 cm, feet 8 cm apart, 0.6 s single / 0.2 s double support,
#: 2 cm step height (0.0625 m/s); sampled at 5 ms (see :func:`lipm_walk`).
SMALL_BIPED_PLAN = FootstepPlan()

#: A human-sized body: 70 kg, LIPM height 0.8 m, soles 0.22 m x 0.10 m, ankle 0.08 m,
#: friction 0.8; the ZMP runs 10 cm through each sole (heel to forefoot).
HUMAN = PointMassBiped(mass=70.0, com_height=0.8, sole_half_length=0.11, sole_half_width=0.05,
              friction=0.8, ankle_height=0.08, zmp_travel=0.10)
#: its walk: 10 steps of 0.4 m, feet 0.18 m apart, 0.45 s single / 0.15 s double
#: support, 8 cm step height (0.67 m/s); sampled at 10 ms (see :func:`human_walk`).
HUMAN_PLAN = FootstepPlan(n_steps=10, step_length=0.4, step_width=0.18, single_support=0.45,
                          double_support=0.15, step_height=0.08, initial_standing=1.6,
                          final_standing=1.5)

#: Walking body of the Talos humanoid (example-robot-data) for the generator: CoM 0.85 m
#: above the ground, soles 0.20 m x 0.10 m, ankle 0.107 m above the sole, friction 0.8,
#: ZMP travel 6 cm. ``mass`` is a placeholder: use ``dataclasses.replace(TALOS, mass=
#: robot.mass)`` with the loaded model's mass.
TALOS = PointMassBiped(mass=90.0, com_height=0.85, sole_half_length=0.10, sole_half_width=0.05,
              friction=0.8, ankle_height=0.107, zmp_travel=0.06)
#: its walk: 7 steps of 0.2 m, feet 0.17 m apart, 0.8 s single / 0.2 s double support (9.8 s).
TALOS_PLAN = FootstepPlan(n_steps=7, step_length=0.2, step_width=0.17, single_support=0.8,
                          double_support=0.2, step_height=0.05, initial_standing=1.6,
                          final_standing=1.0)

#: feet of a biped: left (+y), right (-y)
BIPED_NAMES = ("L", "R")


def _rotate(yaw: float, vector) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


def lipm_walk(plan: FootstepPlan = SMALL_BIPED_PLAN, body: PointMassBiped = SMALL_BIPED, *,
              dt: float = 0.005, gravity: float = 9.81, preview_time: float = 1.6,
              error_weight: float = 1.0, input_weight: float = 1e-6,
              support_from: str = "timing", spring: FootSpring | None = None) -> Gait:
    """A biped's walk from a footstep plan with ZMP preview control (Kajita et al. 2003).

    ``plan``: footsteps and timing; ``body``: mass, CoM height, soles, ZMP travel;
    ``dt`` [s] sampling period; ``preview_time`` [s], ``error_weight`` Q_e and
    ``input_weight`` R: the preview controller (:func:`~grfdist.motion.preview.preview_gains`);
    ``support_from``: ``"timing"`` (a foot supports unless it swings) or ``"springs"``
    (eq. 15's rule on the feet's lift, with ``spring``, default the paper's
    :class:`~grfdist.motion.springs.FootSpring`). Feet ``("L", "R")``; returns a
    :class:`Gait` whose ``info`` is described in the module docstring.
    """
    w = plan.step_width / 2
    offsets = np.array([[0.0, w], [0.0, -w]])
    groups = ((1,), (0,)) if plan.first_swing == "R" else ((0,), (1,))
    half = body.zmp_travel / 2

    def through_sole(stance_poses):
        (x, y, yaw), = stance_poses
        return (np.array([x, y]) + _rotate(yaw, (-half, 0.0)),
                np.array([x, y]) + _rotate(yaw, (half, 0.0)))

    return preview_gait(plan, offsets=offsets, groups=groups, names=BIPED_NAMES,
                        stance_zmp=through_sole, mass=body.mass, com_height=body.com_height,
                        contact=body.contact(), body=body, dt=dt, gravity=gravity,
                        preview_time=preview_time, error_weight=error_weight,
                        input_weight=input_weight, support_from=support_from, spring=spring)


def human_walk(plan: FootstepPlan = HUMAN_PLAN, body: PointMassBiped = HUMAN, *, dt: float = 0.01,
               **options) -> Gait:
    """:func:`lipm_walk` with the human-sized defaults (:data:`HUMAN`, :data:`HUMAN_PLAN`,
    10 ms sampling); ``options`` as for :func:`lipm_walk`."""
    return lipm_walk(plan, body, dt=dt, **options)
