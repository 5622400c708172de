"""Small built-in problems for demos, tests and documentation."""

from __future__ import annotations

import numpy as np

from .problem import Problem

__all__ = ["double_support_transfer"]


def double_support_transfer(n_samples: int = 201, duration: float = 0.2, mass: float = 60.0,
                            com_height: float = 0.8, step_length: float = 0.3,
                            step_width: float = 0.2, gravity: float = 9.81) -> Problem:
    """One double-support phase of a biped walking forward, load passing from the right
    (trailing) foot to the left (leading) foot.

    The ZMP moves at constant speed from the right sole's toe region
    ``(0.08, -w/2)`` to the left sole's heel region ``(L - 0.08, w/2)`` [m]; the CoM is
    the linear inverted pendulum's motion over it,
    ``c_xy(t) = zmp(t) + a sinh(omega (t - D/2)) + b cosh(omega (t - D/2))`` with
    ``omega = sqrt(g / h)``, at the constant height h (so c''_z = 0). Soles
    0.22 m x 0.10 m, friction 0.7, ankles 0.05 m above the sole centres.
    """
    t = np.linspace(0.0, duration, n_samples)
    omega = np.sqrt(gravity / com_height)
    start = np.array([0.08, -step_width / 2])
    end = np.array([step_length - 0.08, step_width / 2])
    zmp = start + np.outer(t / duration, end - start)
    tau = omega * (t - duration / 2)
    a = np.array([0.02, 0.0])  # m, CoM lead along the walking direction
    b = np.array([0.0, -0.01])  # m, CoM lateral sway
    sinh, cosh = np.sinh(tau)[:, None], np.cosh(tau)[:, None]
    com_xy = zmp + a * sinh + b * cosh
    acc_xy = omega**2 * (a * sinh + b * cosh)
    com = np.column_stack([com_xy, np.full(n_samples, com_height)])
    com_acc = np.column_stack([acc_xy, np.zeros(n_samples)])
    feet = np.array([[step_length, step_width / 2, 0.0], [0.0, -step_width / 2, 0.0]])
    return Problem.from_arrays(
        mass=mass, com=com, com_acc=com_acc,
        contact_positions=np.broadcast_to(feet, (n_samples, 2, 3)),
        support=np.ones((n_samples, 2), dtype=bool),
        half_length=0.11, half_width=0.05, friction=0.7,
        ankle_offset=[[0.0, 0.0, 0.05]] * 2, gravity=gravity, names=("L", "R"), time=t)
