"""Random admissible biped states for property tests (hypothesis strategies).

A state is built backwards from its ZMP so that it is admissible by construction:
the ZMP is a convex combination of points well inside the two soles, the CoM sits
on the line of action through it, and the tangential/normal ratio stays well below
the friction coefficient.
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import grfdist

FRICTION = 0.8
HALF_LENGTH = 0.11
HALF_WIDTH = 0.05


@st.composite
def double_support_states(draw, angular_momentum: bool = False):
    """One admissible double-support sample as a dict of arrays."""
    f = lambda lo, hi: draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))
    left = np.array([f(-0.3, 0.3), f(0.06, 0.25), 0.0])
    right = np.array([f(-0.3, 0.3), f(-0.25, -0.06), 0.0])
    yaw = np.array([f(-0.4, 0.4), f(-0.4, 0.4)])
    # a point inside each sole (70 % of its size), then the ZMP between them
    inner = []
    for centre, psi in zip((left, right), yaw):
        u, v = f(-0.7, 0.7) * HALF_LENGTH, f(-0.7, 0.7) * HALF_WIDTH
        inner.append(centre[:2] + [np.cos(psi) * u - np.sin(psi) * v, np.sin(psi) * u + np.cos(psi) * v])
    w = f(0.1, 0.9)
    zmp = w * inner[0] + (1 - w) * inner[1]
    height = f(0.4, 1.0)
    acc = np.array([f(-2.0, 2.0), f(-1.5, 1.5), f(-3.0, 3.0)])
    g = 9.81
    com_xy = zmp + height * acc[:2] / (acc[2] + g)
    ldot = np.array([f(-5, 5), f(-5, 5), f(-2, 2)]) if angular_momentum else np.zeros(3)
    if angular_momentum:  # keep the ZMP where it was: shift the CoM against Ldot's effect
        mass_fz = 60.0 * (acc[2] + g)
        com_xy = com_xy + np.array([ldot[1], -ldot[0]]) / mass_fz
    return {
        "com": np.array([com_xy[0], com_xy[1], height]),
        "com_acc": acc,
        "angmom_rate": ldot,
        "feet": np.stack([left, right]),
        "yaw": yaw,
    }


def problem_from_states(states, mass: float = 60.0, ankle_height: float = 0.05) -> grfdist.Problem:
    """A Problem whose samples are the given states (time 0.01 s apart)."""
    n = len(states)
    return grfdist.Problem.from_arrays(
        mass=mass,
        com=np.array([s["com"] for s in states]),
        com_acc=np.array([s["com_acc"] for s in states]),
        angmom_rate=np.array([s["angmom_rate"] for s in states]),
        contact_positions=np.array([s["feet"] for s in states]),
        contact_yaw=np.array([s["yaw"] for s in states]),
        support=np.ones((n, 2), dtype=bool),
        half_length=HALF_LENGTH, half_width=HALF_WIDTH, friction=FRICTION,
        ankle_offset=[[0.0, 0.0, ankle_height]] * 2,
        time=0.01 * np.arange(n))
