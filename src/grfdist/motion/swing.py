"""Swing-foot trajectories and the timing support mask.

During a swing of duration D starting at t_0, with ``tau = (t - t_0) / D`` in [0, 1]:

- horizontal position and yaw follow the minimum-jerk blend
  ``b(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` from the old foothold to the new one;
- the sole's height is ``z(tau) = H 64 tau^3 (1 - tau)^3``, apex H (``step_height``)
  at ``tau = 1/2``.

Both have zero velocity and zero acceleration at lift-off and touch-down, so the foot
leaves and meets the ground smoothly. A foot that does not swing stands at its last
foothold on the ground (z = 0).
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from .footsteps import Phase, swing_group

__all__ = ["FootTrajectories", "blend", "foot_trajectories", "lift_profile"]


def blend(tau):
    """Minimum-jerk blend ``10 tau^3 - 15 tau^4 + 6 tau^5`` (0 -> 0, 1 -> 1)."""
    tau = np.asarray(tau, dtype=float)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def lift_profile(tau):
    """Normalised sole height ``64 tau^3 (1 - tau)^3`` (0 at both ends, 1 at tau = 1/2)."""
    tau = np.asarray(tau, dtype=float)
    return 64.0 * tau**3 * (1.0 - tau) ** 3


class FootTrajectories(NamedTuple):
    """Sampled feet: ``positions`` (T, N, 3) sole centres [m], ``yaw`` (T, N) [rad],
    ``swinging`` (T, N) bool (the foot's group is in its swing phase)."""

    positions: np.ndarray
    yaw: np.ndarray
    swinging: np.ndarray


def phase_index(time: np.ndarray, schedule: Sequence[Phase]) -> np.ndarray:
    """(T,) index of the phase each sample falls in (``start <= t < end``; the last
    phase also takes ``t = end``). Boundaries are compared with a 1e-9 s tolerance so
    that samples on a boundary belong to the phase that starts there."""
    starts = np.array([p.start for p in schedule])
    index = np.searchsorted(starts, np.asarray(time) + 1e-9, side="right") - 1
    return np.clip(index, 0, len(schedule) - 1)


def foot_trajectories(time, schedule: Sequence[Phase], poses: np.ndarray,
                      groups: Sequence[Sequence[int]], step_height: float) -> FootTrajectories:
    """Feet of a walk sampled at ``time`` (T,) [s].

    ``schedule``: the phases (:func:`~grfdist.motion.footsteps.phases`); ``poses``
    (n+1, N, 3): ``(x, y, yaw)`` of every foot after each step
    (:func:`~grfdist.motion.footsteps.footholds`); ``groups``: the two alternating
    groups of feet; ``step_height`` [m]: apex of the sole.
    """
    time = np.asarray(time, dtype=float)
    n_feet = poses.shape[1]
    index = phase_index(time, schedule)
    # feet at rest: at the foothold of the last completed step of their phase
    completed = np.array([p.step - 1 if p.kind == "swing" else p.step for p in schedule])
    positions = np.zeros((time.size, n_feet, 3))
    positions[..., :2] = poses[completed[index], :, :2]
    yaw = poses[completed[index], :, 2]
    swinging = np.zeros((time.size, n_feet), dtype=bool)
    # the samples of each phase, found once (O(T log T)) rather than by a mask per phase
    order = np.argsort(index, kind="stable")
    bounds = np.searchsorted(index[order], np.arange(len(schedule) + 1))
    for k, phase in enumerate(schedule):
        if phase.kind != "swing" or bounds[k] == bounds[k + 1]:
            continue
        feet = list(swing_group(phase.step, groups))
        rows = order[bounds[k]:bounds[k + 1]]
        tau = np.clip((time[rows] - phase.start) / (phase.end - phase.start), 0.0, 1.0)
        b = blend(tau)[:, None]
        start, end = poses[phase.step - 1, feet], poses[phase.step, feet]
        positions[np.ix_(rows, feet, [0, 1])] = start[None, :, :2] + b[..., None] * (end - start)[None, :, :2]
        positions[np.ix_(rows, feet, [2])] = step_height * lift_profile(tau)[:, None, None]
        yaw[np.ix_(rows, feet)] = start[None, :, 2] + b * (end - start)[None, :, 2]
        swinging[np.ix_(rows, feet)] = True
    return FootTrajectories(positions, yaw, swinging)
