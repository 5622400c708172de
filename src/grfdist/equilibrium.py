"""Equilibrium residual of any solution, computed independently of every strategy.

The check is written from the definition only: the contact wrenches must add up to
the demand. About a reference point ``q_t`` of each sample,

    sum_k f_k - F = 0                                            (force, N)
    sum_k ((p_k - q) x f_k + tau_k) - (M_O - q x F) = 0          (moment about q, N m)

with the cross product spelled out component by component, and no use of the ZMP,
shares or offsets. :func:`equilibrium_residual` takes q = the world origin;
:func:`centroidal_residual` takes the CoM (or, without one, the centroid of the
supporting soles), which moves with the world, so its value does not depend on where
the trajectory is placed. :func:`equilibrium_tolerance` gives the one tolerance per
unit that :meth:`grfdist.Strategy.solve` holds every strategy to.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .problem import Problem
from .solution import Solution

__all__ = ["EquilibriumTolerance", "centroidal_residual", "equilibrium_residual",
           "equilibrium_tolerance", "reference_points", "residual_about", "trajectory_size"]

#: tolerance of the contract, relative to the body weight (force) and weight x size (moment)
RELATIVE_TOLERANCE = 1e-6


class EquilibriumTolerance(NamedTuple):
    """Largest equilibrium residual of a balanced sample: ``force`` [N] for the norm of
    the force residual, ``moment`` [N m] for the norm of the moment residual about the CoM."""

    force: float
    moment: float


def residual_about(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                   moments: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(T, 6) residual of the contact wrenches (``forces`` N applied at ``cops`` m plus
    the free ``moments`` N m, each (T, N, 3)): columns 0-2 force [N], columns 3-5 moment
    about ``points`` (T, 3) [m] [N m]."""
    f, tau = forces, moments
    if f.shape != problem.contact_positions.shape:
        raise ValueError(f"solution forces have shape {f.shape}, problem expects "
                         f"{problem.contact_positions.shape}")
    q = np.asarray(points, dtype=float)
    lever = cops - q[:, None, :]
    mx = lever[..., 1] * f[..., 2] - lever[..., 2] * f[..., 1] + tau[..., 0]
    my = lever[..., 2] * f[..., 0] - lever[..., 0] * f[..., 2] + tau[..., 1]
    mz = lever[..., 0] * f[..., 1] - lever[..., 1] * f[..., 0] + tau[..., 2]
    F, M = problem.force, problem.moment
    residual = np.empty((problem.n_samples, 6))
    residual[:, 0:3] = f.sum(axis=1) - F
    # demand moment about q: M_O - q x F
    residual[:, 3] = mx.sum(axis=1) - (M[:, 0] - (q[:, 1] * F[:, 2] - q[:, 2] * F[:, 1]))
    residual[:, 4] = my.sum(axis=1) - (M[:, 1] - (q[:, 2] * F[:, 0] - q[:, 0] * F[:, 2]))
    residual[:, 5] = mz.sum(axis=1) - (M[:, 2] - (q[:, 0] * F[:, 1] - q[:, 1] * F[:, 0]))
    return residual


def equilibrium_residual(problem: Problem, solution: Solution) -> np.ndarray:
    """(T, 6) residual: columns 0-2 force [N], columns 3-5 moment about the origin [N m]."""
    return residual_about(problem, solution.forces, solution.cops, solution.moments,
                          np.zeros((problem.n_samples, 3)))


def reference_points(problem: Problem) -> np.ndarray:
    """(T, 3) point [m] the contract takes moments about: the CoM when the problem has
    one, else the mean centre of the supporting soles."""
    if problem.com is not None:
        return np.asarray(problem.com)
    on = problem.support[..., None]
    return (problem.contact_positions * on).sum(axis=1) / problem.n_support[:, None]


def centroidal_residual(problem: Problem, solution: Solution) -> np.ndarray:
    """(T, 6) residual: columns 0-2 force [N], columns 3-5 moment about
    :func:`reference_points` (the CoM) [N m]; unchanged when the world is shifted."""
    return residual_about(problem, solution.forces, solution.cops, solution.moments,
                          reference_points(problem))


def trajectory_size(problem: Problem) -> float:
    """Length scale L [m] of the trajectory: the diagonal of the box holding every
    contact position (all samples, all contacts) and every CoM position, at least 1 m."""
    points = problem.contact_positions.reshape(-1, 3)
    if problem.com is not None:
        points = np.concatenate([points, problem.com])
    extent = points.max(axis=0) - points.min(axis=0)
    return max(1.0, float(np.sqrt((extent ** 2).sum())))


def equilibrium_tolerance(problem: Problem, relative: float = RELATIVE_TOLERANCE) -> EquilibriumTolerance:
    """``relative`` x W [N] for the force residual and ``relative`` x W x L [N m] for the
    moment residual about the CoM, with W = m g (the body weight; without a known mass,
    the largest demand force magnitude) and L = :func:`trajectory_size`."""
    weight = problem.weight
    if weight is None:
        weight = float(np.sqrt((problem.force ** 2).sum(axis=1)).max())
    return EquilibriumTolerance(relative * weight, relative * weight * trajectory_size(problem))
