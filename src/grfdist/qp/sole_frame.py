"""Whole-trajectory fast path of weighted minimum-norm QPs, in sole-frame variables.

When the objective is ``1/2 sum_i w_i x_i^2`` with weights that are the same for the
three force and the three moment components of a contact (rotation invariant), the
QP can be written over the *sole-frame* centre wrenches ``x_s = blockdiag(R^T) x``.
Then the contact wrench cone rows ``G`` and bounds ``h`` are the same for every sample
(:func:`grfdist.wrench_cone.sole_inequalities`) and only the equilibrium rows
``A_s = A blockdiag(R)`` change. With the active rows W, the KKT system

    W x + A^T mu + G_W^T l = 0,   A x = b,   G_W x = h_W

is solved through ``E = [A; G_W]``: ``(E W^-1 E^T) nu = -(b, h_W)``,
``x = -W^-1 E^T nu``, where ``A W^-1 A^T`` and ``A W^-1 G^T`` are formed once per
sample and ``G W^-1 G^T`` once for all. Each answer is accepted only where the KKT
conditions hold (``|A x - b|``, ``max(G x - h)``, ``min(l)``; stationarity holds by
construction); the rounds, guesses and the dense fallback (DAQP with the equalities)
are those of :func:`grfdist.qp.active_set.active_set_rounds`.
"""

from __future__ import annotations

import numpy as np

from .active_set import ActiveSetResult, KKTTolerance, active_set_rounds, matvec, rmatvec, solve_each

__all__ = ["solve_weighted_min_norm", "to_sole_columns", "to_world_wrenches"]


def _yaw_only(rotation: np.ndarray) -> bool:
    """True when every frame of ``rotation`` (S, n, 3, 3) is a rotation about z."""
    return not (rotation[..., 2, :2].any() or rotation[..., :2, 2].any())


def to_sole_columns(M: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``M blockdiag(R_1, R_1, ..., R_n, R_n)`` for rows ``M`` (S, a, 6 n) acting on
    world-frame centre wrenches, ``R_k = rotation[:, k]`` (S, n, 3, 3) world from sole:
    the same rows acting on sole-frame wrenches. Column j of a 3-block becomes
    ``sum_i M_i R_ij``; for rotations about z (c, s) only the x, y columns change,
    ``(x c + y s, -x s + y c)``."""
    out = np.array(M)
    if _yaw_only(rotation):
        c, s = rotation[:, None, :, 0, 0], rotation[:, None, :, 1, 0]  # (S, 1, n)
        for block in (0, 3):
            mx, my = M[..., block::6], M[..., block + 1::6]
            out[..., block::6] = mx * c + my * s
            out[..., block + 1::6] = -mx * s + my * c
        return out
    R = rotation[:, None]  # (S, 1, n, 3, 3)
    for block in (0, 3):
        m = [M[..., block + i::6] for i in range(3)]  # (S, a, n) each
        for j in range(3):
            out[..., block + j::6] = m[0] * R[..., 0, j] + m[1] * R[..., 1, j] + m[2] * R[..., 2, j]
    return out


def to_world_wrenches(x: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """World-frame wrenches (S, 6 n) from sole-frame ones: ``blockdiag(R) x`` with
    ``R_k = rotation[:, k]`` (S, n, 3, 3)."""
    out = np.array(x)
    if _yaw_only(rotation):
        c, s = rotation[..., 0, 0], rotation[..., 1, 0]  # (S, n)
        for block in (0, 3):
            ux, uy = x[:, block::6], x[:, block + 1::6]
            out[:, block::6] = c * ux - s * uy
            out[:, block + 1::6] = s * ux + c * uy
        return out
    for block in (0, 3):
        u = [x[:, block + j::6] for j in range(3)]  # (S, n) each
        for i in range(3):
            out[:, block + i::6] = (rotation[..., i, 0] * u[0] + rotation[..., i, 1] * u[1]
                                    + rotation[..., i, 2] * u[2])
    return out


class _EqualityQP:
    """Kernel: ``min 1/2 x'diag(w)x`` s.t. ``A_i x = b_i``, ``G x <= h_i`` (G shared)."""

    def __init__(self, weights, A, b, G, h, tol: KKTTolerance):
        self.w, self.A, self.b, self.G, self.h, self.tol = weights, A, b, G, h, tol
        self.winv = 1.0 / weights
        AW = A * self.winv
        self.AWA = AW @ np.swapaxes(A, 1, 2)  # (S, e, e)
        s, e, m = A.shape
        self.AWG = (AW.reshape(s * e, m) @ G.T).reshape(s, e, -1)  # (S, e, r), one GEMM
        self.GWG = (G * self.winv) @ G.T  # (r, r)

    def kkt(self, members, rows):
        pick = slice(None) if members.size == len(self.b) else members
        A, b, h = self.A[pick], self.b[pick], self.h[pick]
        e, k = b.shape[1], rows.size
        M = np.empty((len(b), e + k, e + k))
        M[:, :e, :e] = self.AWA[pick]
        cross = (self.AWG[:, :, rows] if members.size == len(self.b)
                 else self.AWG[np.ix_(members, np.arange(e), rows)])
        M[:, :e, e:] = cross
        M[:, e:, :e] = np.swapaxes(cross, 1, 2)
        M[:, e:, e:] = self.GWG[np.ix_(rows, rows)]
        rhs = -np.concatenate([b, h[:, rows]], axis=1)
        nu = solve_each(M, rhs)
        x = -self.winv * (rmatvec(A, nu[:, :e]) + nu[:, e:] @ self.G[rows])
        lam = np.zeros(h.shape)
        lam[:, rows] = nu[:, e:]
        with np.errstate(invalid="ignore"):
            primal = (x @ self.G.T - h).max(axis=1, initial=-np.inf)
            equality = np.abs(matvec(A, x) - b).max(axis=1)
            dual = nu[:, e:].min(axis=1, initial=np.inf)
            tol = self.tol
            ok = (primal <= tol.primal) & (equality <= tol.primal) & (dual >= -tol.dual)
        return x, lam, ok & np.isfinite(x).all(axis=1)

    def violation(self, members, x):
        with np.errstate(invalid="ignore"):
            return x @ self.G.T - self.h[members]

    def dense(self, i):
        """DAQP on sample i with the equalities as ``sense = 5`` rows."""
        import daqp
        e, r = self.b.shape[1], self.G.shape[0]
        rows = np.ascontiguousarray(np.vstack([self.A[i], self.G]))
        upper = np.concatenate([self.b[i], self.h[i]])
        lower = np.concatenate([self.b[i], np.full(r, -1e30)])
        sense = np.r_[np.full(e, 5), np.zeros(r)].astype(np.intc)
        x, _, exitflag, info = daqp.solve(np.diag(self.w), np.zeros(self.w.size), rows, upper, lower,
                                          sense, primal_tol=self.tol.primal * 0.1,
                                          dual_tol=self.tol.dual)
        if exitflag != 1:
            return None
        return np.asarray(x, dtype=float), np.maximum(np.asarray(info["lam"])[e:], 0.0)


def solve_weighted_min_norm(weights, A, b, G, h, *, tol: KKTTolerance = KKTTolerance(),
                            max_rounds: int = 32, max_steps: int = 6) -> ActiveSetResult:
    """Minimise ``1/2 sum_i weights_i x_i^2`` subject to ``A_s x = b_s`` and ``G x <= h_s``
    for every sample s: ``weights`` (m,) > 0, ``A`` (S, e, m) full row rank, ``b``
    (S, e), ``G`` (r, m) shared, ``h`` (S, r). ``ActiveSetResult.z`` holds ``x``."""
    weights = np.asarray(weights, dtype=float)
    kernel = _EqualityQP(weights, A, b, np.asarray(G, dtype=float), h, tol)
    return active_set_rounds(kernel, b.shape[0], weights.size, G.shape[0], max_rounds=max_rounds,
                             max_steps=max_steps)
