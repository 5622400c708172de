"""The weighted minimum-norm split of the equilibrium equations without inequalities,
in closed form: the equality-only case of the contact QPs, shared by the
``pseudo_inverse`` strategy and the QPs' documented fallback.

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

from ..problem import Problem

__all__ = ["least_norm_wrenches"]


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
