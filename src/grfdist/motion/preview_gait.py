"""A walk of any number of feet from a footstep plan with a preview-controlled CoM:
the machinery under :func:`grfdist.motion.lipm.lipm_walk` (two feet) and
:func:`grfdist.motion.quadruped.trot` (four feet).

The reference ZMP is piecewise linear through the knots of every phase end (standing:
the centre of the feet; a swing: through the stance feet as ``stance_zmp`` says; a
transfer: from one stance to the next); the CoM follows it by ZMP preview control
(:mod:`grfdist.motion.preview`); the feet by :mod:`grfdist.motion.swing`.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .footsteps import FootstepPlan, Phase, PlanError, footholds, phases, swing_group
from .gait import Gait
from .preview import preview_gains, track_zmp
from .springs import FootSpring
from .swing import foot_trajectories

__all__ = ["preview_gait", "sample_count"]


def sample_count(plan: FootstepPlan, dt: float) -> int:
    """Samples of a walk of ``plan`` at period ``dt`` [s]: ``floor(duration / dt) + 1``."""
    return int(np.floor(plan.duration / dt + 1e-9)) + 1


def preview_gait(plan: FootstepPlan, *, offsets, groups: Sequence[Sequence[int]],
                 names: Sequence[str],
                 stance_zmp: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                 mass: float, com_height: float, contact: dict, body=None, dt: float,
                 gravity: float = 9.81, preview_time: float = 1.6, error_weight: float = 1.0,
                 input_weight: float = 1e-6, support_from: str = "timing",
                 spring: FootSpring | None = None) -> Gait:
    """A walk of any number of feet from a plan, with a preview-controlled CoM.

    ``offsets`` (N, 2) [m] feet in the centre-line frame; ``groups`` the two
    alternating groups of feet; ``stance_zmp(poses)`` maps the (M, 3) poses
    ``(x, y, yaw)`` of the supporting feet during a swing to the reference ZMP's
    ``(entry, exit)`` points (2,) [m] (it moves linearly from entry to exit during the
    swing); standing still and at both ends the reference is the centre of all feet.
    Other arguments as for :func:`grfdist.motion.lipm.lipm_walk`.
    """
    if support_from not in ("timing", "springs"):
        raise PlanError(f"support_from must be 'timing' or 'springs', got {support_from!r}")
    if spring is not None and support_from != "springs":
        raise PlanError("spring is used only with support_from='springs'")
    if not (np.isfinite(dt) and dt > 0):
        raise PlanError(f"dt must be positive and finite, got {dt}")
    schedule = phases(plan)
    for phase in schedule:
        if phase.end - phase.start < dt * (1 - 1e-9):
            raise PlanError(f"the {phase.kind} phase at t = {phase.start:.6g} s lasts "
                            f"{phase.end - phase.start:.6g} s, shorter than dt = {dt} s")
    poses = footholds(plan, offsets, groups)
    n_feet = poses.shape[1]
    if n_feet != len(names):
        raise PlanError(f"names must name the {n_feet} feet, got {names}")
    n_samples = sample_count(plan, dt)
    time = dt * np.arange(n_samples)

    zmp_ref = _reference_zmp(time, schedule, poses, groups, stance_zmp)
    gains = preview_gains(dt, com_height, gravity, preview_time=preview_time,
                          error_weight=error_weight, input_weight=input_weight)
    cart = track_zmp(zmp_ref, gains, initial_position=poses[0, :, :2].mean(axis=0))

    feet = foot_trajectories(time, schedule, poses, groups, plan.step_height)
    positions = feet.positions.copy()
    if support_from == "timing":
        support = ~feet.swinging
    else:
        spring = FootSpring() if spring is None else spring
        support = spring.support_from_lift(positions[..., 2])
        positions[..., 2] = np.where(support, 0.0, positions[..., 2])  # lower foot on the ground

    zeros = np.zeros((n_samples, 1))
    com = np.hstack([cart.position, np.full((n_samples, 1), float(com_height))])
    com_acc = np.hstack([cart.acceleration, zeros])
    zmp_ref3 = np.hstack([zmp_ref, zeros])
    info = {
        "contact": contact, "plan": plan, "body": body, "phases": schedule, "footholds": poses,
        "com_vel": np.hstack([cart.velocity, zeros]), "com_jerk": np.hstack([cart.jerk, zeros]),
        "zmp_cart_table": np.hstack([cart.zmp, zeros]),
        "zmp_tracking_error": float(np.abs(cart.zmp - zmp_ref).max()),
        "swinging": feet.swinging, "support_from": support_from, "preview": gains,
    }
    return Gait(time=time, com=com, com_acc=com_acc, feet=positions, foot_yaw=feet.yaw,
                support=support, mass=float(mass), names=tuple(names), zmp_ref=zmp_ref3,
                gravity=float(gravity), info=info)


def _reference_zmp(time, schedule: Sequence[Phase], poses, groups, stance_zmp) -> np.ndarray:
    """(T, 2) piecewise-linear reference ZMP through the knots of every phase end."""
    n_steps = poses.shape[0] - 1
    entry_exit = {}
    for i in range(1, n_steps + 1):
        stance = [f for f in range(poses.shape[1]) if f not in swing_group(i, groups)]
        entry_exit[i] = [np.asarray(p, dtype=float) for p in stance_zmp(poses[i - 1, stance])]
    knot_t = [0.0]
    knot_p = [poses[0, :, :2].mean(axis=0)]
    for phase in schedule:
        if phase.kind == "swing":
            end = entry_exit[phase.step][1]
        elif phase.kind == "transfer" and phase.step < n_steps:
            end = entry_exit[phase.step + 1][0]
        else:  # standing, or the last transfer: centre of the feet
            end = poses[phase.step, :, :2].mean(axis=0)
        knot_t.append(phase.end)
        knot_p.append(end)
    knot_t = np.array(knot_t)
    knot_p = np.array(knot_p)
    return np.column_stack([np.interp(time, knot_t, knot_p[:, d]) for d in range(2)])
