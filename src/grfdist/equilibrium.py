"""Equilibrium residual of any solution, computed independently of every strategy.

The check is written from the definition only: the contact wrenches must add up to
the demand,

    sum_k f_k - F = 0                                  (force, N)
    sum_k (p_k x f_k + tau_k) - M_O = 0                (moment about the world origin, N m)

with the cross product spelled out component by component, about the world origin
(strategies work about other points), and no use of the ZMP, shares or offsets.
"""

from __future__ import annotations

import numpy as np

from .problem import Problem
from .solution import Solution

__all__ = ["equilibrium_residual"]


def equilibrium_residual(problem: Problem, solution: Solution) -> np.ndarray:
    """(T, 6) residual: columns 0-2 force [N], columns 3-5 moment about the origin [N m]."""
    f = solution.forces
    p = solution.cops
    tau = solution.moments
    if f.shape != problem.contact_positions.shape:
        raise ValueError(f"solution forces have shape {f.shape}, problem expects "
                         f"{problem.contact_positions.shape}")
    mx = p[..., 1] * f[..., 2] - p[..., 2] * f[..., 1] + tau[..., 0]
    my = p[..., 2] * f[..., 0] - p[..., 0] * f[..., 2] + tau[..., 1]
    mz = p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0] + tau[..., 2]
    residual = np.empty((problem.n_samples, 6))
    residual[:, 0:3] = f.sum(axis=1) - problem.force
    residual[:, 3] = mx.sum(axis=1) - problem.moment[:, 0]
    residual[:, 4] = my.sum(axis=1) - problem.moment[:, 1]
    residual[:, 5] = mz.sum(axis=1) - problem.moment[:, 2]
    return residual
