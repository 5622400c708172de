"""The weighted minimum-norm split of the equilibrium equations without inequalities,
in closed form: the equality-only case of the contact QPs, shared by the
``pseudo_inverse`` strategy, the QPs' documented fallback and the substitute that
:meth:`grfdist.Strategy.solve` gives rules of flat coplanar ground on double support
with a tilted sole (:func:`substitute_tilted_double_support`).

Unknowns per supporting contact k: the wrench ``w_k = (f_k, tau_k)`` at its sole
centre ``o_k``. With ``r_k = o_k - o`` relative to the mean supporting centre ``o``:

    minimise   sum_k  w_f ||f_k||^2 + w_tau ||tau_k||^2
    subject to sum_k f_k = F,   sum_k (r_k x f_k + tau_k) = M_O - o x F.

The KKT conditions give ``f_k = (lambda_f + lambda_m x r_k) / w_f`` and
``tau_k = lambda_m / w_tau``. Because ``sum_k r_k = 0`` the multipliers decouple:
``lambda_f = w_f F / n`` and ``K lambda_m = M_O - o x F`` with the 3x3 matrix
``K = (n / w_tau) I + (1 / w_f) sum_k (|r_k|^2 I - r_k r_k^T)``, solved in batch.
"""

from __future__ import annotations

import numpy as np

from .rotations import tilted
from .problem import Problem
from .sole import cop_from_centre_wrench
from .solution import Status

__all__ = ["ASSUMPTION_REASONS", "least_norm_wrenches", "substitute_tilted_double_support"]

#: codes of ``extras["outside_assumption"]``
ASSUMPTION_REASONS = {0: "within the flat coplanar assumption (or single support)",
                      1: "double support with a tilted supporting sole (normal not world z)"}


def least_norm_wrenches(problem: Problem, force_weight: float = 1.0,
                        moment_weight: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    """``(forces, centre_moments)``, both (T, N, 3) [N], [N m]: the weighted minimum-norm
    wrenches at the sole centres (zero on swing contacts); ``force_weight`` w_f
    [1/N^2], ``moment_weight`` w_tau [1/(N m)^2]. Every sample needs a supporting contact."""
    support = problem.support
    n = problem.n_support.astype(float)  # (T,)
    centres = problem.contact_positions
    origin = (centres * support[..., None]).sum(axis=1) / n[:, None]
    r = np.where(support[..., None], centres - origin[:, None, :], 0.0)  # (T, N, 3)

    wf, wm = force_weight, moment_weight
    eye = np.eye(3)
    rr = np.einsum("tki,tkj->tij", r, r)
    r2 = np.einsum("tki,tki->t", r, r)
    k_mat = (n / wm)[:, None, None] * eye + (r2[:, None, None] * eye - rr) / wf
    rhs = problem.moment - np.cross(origin, problem.force)
    lam_m = np.linalg.solve(k_mat, rhs[..., None])[..., 0]  # (T, 3)

    forces = problem.force[:, None, :] / n[:, None, None] + np.cross(lam_m[:, None, :], r) / wf
    centre_moments = np.broadcast_to((lam_m / wm)[:, None, :], forces.shape)
    forces = np.where(support[..., None], forces, 0.0)
    centre_moments = np.where(support[..., None], centre_moments, 0.0)
    return forces, centre_moments


def substitute_tilted_double_support(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                                     moments: np.ndarray, status: np.ndarray) -> np.ndarray:
    """Replace, in place, every sample with two or more supporting contacts of which one
    is tilted (:func:`grfdist.rotations.tilted`) by the least-norm split
    (:func:`least_norm_wrenches`, default weights, written as CoP + normal free moment)
    with status ``fallback``. Returns ``outside_assumption`` (T,) int8, the
    :data:`ASSUMPTION_REASONS` code per sample."""
    reason = np.zeros(problem.n_samples, dtype=np.int8)
    if problem.horizontal_soles:
        return reason
    on_tilt = tilted(problem.contact_rotation) & problem.support
    outside = np.flatnonzero(on_tilt.any(axis=1) & (problem.n_support >= 2))
    if outside.size == 0:
        return reason
    part = problem.select(outside)
    f, centre_moments = least_norm_wrenches(part)
    p, tau = cop_from_centre_wrench(np.array(part.contact_positions), f, centre_moments,
                                    normals=part.contact_normals)
    forces[outside], cops[outside], moments[outside] = f, p, tau
    status[outside] = Status.FALLBACK
    reason[outside] = 1
    return reason
