"""Batched Hessians of the form "scaled identity plus a low-rank Gram matrix".

A least-squares objective ``1/2 (eps ||x||^2 + ||U x||^2)`` with few rows ``U``
(S, p, m), p < m, has the Hessian ``P = eps I + U^T U``. Its inverse follows from the
Woodbury identity with one p x p solve per sample instead of an m x m inversion:

    P^-1 = (I - U^T (eps I_p + U U^T)^-1 U) / eps.

``eps I_p + U U^T`` is positive definite with eigenvalues >= eps, so the solve is safe
for any ``U`` (even ``U = 0``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["identity_plus_gram", "identity_plus_gram_inverse"]


def identity_plus_gram(eps: float, U: np.ndarray) -> np.ndarray:
    """``eps I + U^T U`` (S, m, m) for rows ``U`` (S, p, m)."""
    P = np.swapaxes(U, 1, 2) @ U
    idx = np.arange(U.shape[2])
    P[:, idx, idx] += eps
    return P


def identity_plus_gram_inverse(eps: float, U: np.ndarray) -> np.ndarray:
    """``(eps I + U^T U)^-1`` (S, m, m) for rows ``U`` (S, p, m) and ``eps > 0``, by the
    Woodbury identity (see the module docstring)."""
    if not eps > 0:
        raise ValueError(f"identity_plus_gram_inverse needs eps > 0, got {eps}")
    small = U @ np.swapaxes(U, 1, 2)
    idx = np.arange(U.shape[1])
    small[:, idx, idx] += eps
    K_U = np.linalg.solve(small, U)  # (eps I_p + U U^T)^-1 U, (S, p, m)
    out = -(np.swapaxes(U, 1, 2) @ K_U)
    idx = np.arange(U.shape[2])
    out[:, idx, idx] += 1.0
    return out / eps
