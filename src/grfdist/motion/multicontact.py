"""Quasi-static multi-contact scenario: standing on both feet with a hand on a wall.

The feet are horizontal soles at ``x = 0``, ``y = +-step_width / 2`` on the ground
``z = 0``; the hand presses a vertical wall ``wall_distance`` [m] ahead (the plane
``x = wall_distance``) at ``hand_height`` [m], its contact frame having columns
sole x = up ``(0, 0, 1)``, sole y = ``(0, 1, 0)`` and outward normal ``(-1, 0, 0)``
(the wall pushes the hand back). The CoM sweeps forward at ``com_height`` from
``sweep_start`` to ``sweep_end`` [m] (x, relative to the feet) along a minimum-jerk
profile over ``duration`` [s], ``x(s) = x0 + (x1 - x0)(10 s^3 - 15 s^4 + 6 s^5)``,
``s = t / duration``; its acceleration is that profile's second derivative, Ldot_G = 0.
All three contacts support at every sample. Once the CoM's line of action leaves the
feet (ahead of the toes) only the hand's push keeps the demand feasible: with the CoM
``d`` [m] ahead of the toes the hand must push with about ``m g d / hand_height`` [N].
"""

from __future__ import annotations

import numpy as np

from .gait import Gait

__all__ = ["HAND_FRAME", "hand_on_wall"]

#: contact frame of a hand on a wall ahead (+x): sole x up, sole y left, normal -x
HAND_FRAME = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def hand_on_wall(*, mass: float, com_height: float, sweep_start: float = 0.0,
                 sweep_end: float = 0.25, duration: float = 2.0, dt: float = 0.01,
                 step_width: float = 0.2, wall_distance: float = 0.5,
                 hand_height: float = 1.2, gravity: float = 9.81) -> Gait:
    """The scenario of the module docstring as a :class:`Gait` with contacts
    ``("L", "R", "hand")`` and ``foot_rotation`` set (feet: identity, hand:
    :data:`HAND_FRAME`)."""
    if not (duration > 0 and dt > 0 and duration >= 2 * dt):
        raise ValueError(f"hand_on_wall needs duration >= 2 dt > 0, got {duration} s, {dt} s")
    if not wall_distance > 0 or not hand_height > 0:
        raise ValueError("hand_on_wall: wall_distance and hand_height must be positive [m]")
    time = np.arange(int(round(duration / dt)) + 1) * dt
    s = time / time[-1]
    span = sweep_end - sweep_start
    com = np.zeros((time.size, 3))
    com[:, 0] = sweep_start + span * (10 * s**3 - 15 * s**4 + 6 * s**5)
    com[:, 2] = com_height
    acc = np.zeros_like(com)
    acc[:, 0] = span * (60 * s - 180 * s**2 + 120 * s**3) / time[-1] ** 2
    contacts = np.array([[0.0, step_width / 2, 0.0], [0.0, -step_width / 2, 0.0],
                         [wall_distance, 0.0, hand_height]])
    frames = np.stack([np.eye(3), np.eye(3), HAND_FRAME])
    t = time.size
    return Gait(time=time, com=com, com_acc=acc, feet=np.broadcast_to(contacts, (t, 3, 3)).copy(),
                foot_yaw=np.zeros((t, 3)), support=np.ones((t, 3), bool), mass=float(mass),
                names=("L", "R", "hand"), gravity=gravity,
                foot_rotation=np.broadcast_to(frames, (t, 3, 3, 3)).copy(),
                info={"wall_distance": wall_distance, "hand_height": hand_height})
