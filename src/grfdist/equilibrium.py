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

from .problem import Problem, ProblemError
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


#: samples per block of :func:`residual_about` (its temporaries stay in the CPU cache)
BLOCK = 4096


def check_pair(problem, solution, caller: str) -> None:
    """A :class:`~grfdist.problem.ProblemError` naming ``caller`` unless ``problem`` is a
    Problem and ``solution`` (a Solution, or anything with its ``forces``, ``cops`` and
    ``moments``) has (T, N, 3) arrays of its T samples and N contacts."""
    if not isinstance(problem, Problem):
        raise ProblemError(f"{caller}() needs a grfdist Problem, got {type(problem).__name__}")
    if not all(hasattr(solution, name) for name in ("forces", "cops", "moments")):
        raise ProblemError(f"{caller}() needs a grfdist Solution (forces, cops, moments), got "
                           f"{type(solution).__name__}")
    shape = problem.contact_positions.shape
    for name in ("forces", "cops", "moments"):
        got = np.shape(getattr(solution, name))
        if got != shape:
            raise ProblemError(f"{caller}(): the solution's {name} have shape {got}, the problem's "
                               f"(T, N, 3) is {shape}: a solution of another problem?")


def residual_about(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                   moments: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(T, 6) residual of the contact wrenches (``forces`` N applied at ``cops`` m plus
    the free ``moments`` N m, each (T, N, 3)): columns 0-2 force [N], columns 3-5 moment
    about ``points`` (T, 3) [m] [N m].

    Written per contact and component on contiguous columns, in blocks of
    :data:`BLOCK` samples, so the cost is linear in T whatever the arrays' memory layout."""
    if forces.shape != problem.contact_positions.shape:
        raise ProblemError(f"solution forces have shape {forces.shape}, problem expects "
                         f"{problem.contact_positions.shape}")
    points = np.asarray(points, dtype=float)
    residual = np.empty((6, problem.n_samples))  # returned transposed: contiguous columns
    for start in range(0, problem.n_samples, BLOCK):
        rows = slice(start, start + BLOCK)
        residual[:, rows] = _block_residual(forces[rows], cops[rows], moments[rows], points[rows],
                                            problem.force[rows], problem.moment[rows])
    return residual.T


def _block_residual(forces, cops, moments, points, F, M) -> np.ndarray:
    # (3, N, B): f[i, k] is component i of contact k over the block's samples
    f, p, tau = (np.ascontiguousarray(np.transpose(a, (2, 1, 0))) for a in (forces, cops, moments))
    qx, qy, qz = np.ascontiguousarray(points.T)
    F, M = np.ascontiguousarray(F.T), np.ascontiguousarray(M.T)
    sx = sy = sz = mx = my = mz = 0.0
    for k in range(f.shape[1]):
        fx, fy, fz = f[0, k], f[1, k], f[2, k]
        lx, ly, lz = p[0, k] - qx, p[1, k] - qy, p[2, k] - qz
        sx, sy, sz = sx + fx, sy + fy, sz + fz
        mx = mx + (ly * fz - lz * fy + tau[0, k])
        my = my + (lz * fx - lx * fz + tau[1, k])
        mz = mz + (lx * fy - ly * fx + tau[2, k])
    # demand moment about q: M_O - q x F
    return np.stack([sx - F[0], sy - F[1], sz - F[2],
                     mx - (M[0] - (qy * F[2] - qz * F[1])),
                     my - (M[1] - (qz * F[0] - qx * F[2])),
                     mz - (M[2] - (qx * F[1] - qy * F[0]))])


def equilibrium_residual(problem: Problem, solution: Solution) -> np.ndarray:
    """The equilibrium residual of a split, computed from the definition only.

    ``r_F = sum_k f_k - F`` [N] and ``r_M = sum_k (p_k x f_k + tau_k) - M_O`` [N m], the
    moments about the world origin.

    Parameters
    ----------
    problem : Problem
        The demand ``F``, ``M_O`` of each sample.
    solution : Solution
        Forces ``f_k``, points ``p_k`` and free moments ``tau_k`` (T, N, 3).

    Returns
    -------
    numpy.ndarray
        (T, 6): columns 0-2 the force residual [N], columns 3-5 the moment residual [N m].
    """
    check_pair(problem, solution, "equilibrium_residual")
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
    check_pair(problem, solution, "centroidal_residual")
    return residual_about(problem, solution.forces, solution.cops, solution.moments,
                          reference_points(problem))


def trajectory_size(problem: Problem) -> float:
    """Length scale L [m] of the trajectory: the diagonal of the box holding every
    contact position (all samples, all contacts) and every CoM position, at least 1 m."""
    extent = []
    for i in range(3):  # per component: cheap whatever the memory layout
        column = problem.contact_positions[..., i]
        low, high = column.min(), column.max()
        if problem.com is not None:
            low, high = min(low, problem.com[:, i].min()), max(high, problem.com[:, i].max())
        extent.append(float(high - low))
    return max(1.0, float(np.sqrt(sum(e * e for e in extent))))


def equilibrium_tolerance(problem: Problem, relative: float = RELATIVE_TOLERANCE) -> EquilibriumTolerance:
    """``relative`` x W [N] for the force residual and ``relative`` x W x L [N m] for the
    moment residual about the CoM, with W = m g (the body weight; without a known mass,
    the largest demand force magnitude) and L = :func:`trajectory_size`."""
    weight = problem.weight
    if weight is None:
        weight = float(np.sqrt((problem.force ** 2).sum(axis=1)).max())
    return EquilibriumTolerance(relative * weight, relative * weight * trajectory_size(problem))
