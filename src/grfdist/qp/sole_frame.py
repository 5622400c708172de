"""Whole-trajectory fast path of contact QPs in sole-frame variables.

The QP ``min 1/2 x'Px`` subject to equalities and the contact wrench cones can be
written over the *sole-frame* centre wrenches ``x_s = blockdiag(R^T) x`` (``R`` the
yaw rotations of the soles). Then the cone rows ``G`` and bounds ``h`` are the same
for every sample (:func:`grfdist.wrench_cone.sole_inequalities`, bounds scaled per
sample) and only the equality rows ``A_s = A blockdiag(R)`` and the objective
``P_s = blockdiag(R^T) P blockdiag(R)`` may change. Two kinds of ``P_s``:

- diagonal and shared, ``P = diag(w)`` with weights that are the same for the three
  force and the three moment components of a contact (rotation invariant):
  ``min_norm``, ``min_friction``'s parallel splits;
- per sample, dense (``cop_in_foot``: ankle-torque and pressure-ratio rows).

With the active rows W, the KKT system

    P x + A^T mu + G_W^T l = 0,   A x = b,   G_W x = h_W

is solved with the equalities taken out once per sample (:class:`_EqualityQP`): a
k x k solve per sample and round for k active rows. Each answer is accepted only
where the KKT conditions hold (``|A x - b|``, ``max(G x - h)``, ``min(l)``;
stationarity holds by construction); the rounds, guesses and the dense fallback (DAQP
with the equalities) are those of :func:`grfdist.qp.active_set.active_set_rounds`.
"""

from __future__ import annotations

import numpy as np

from .active_set import (ActiveSetResult, KKTTolerance, active_set_rounds, matvec, rmatvec, scatter,
                         spd_inverse)
from .batch import BatchResult
from ..solution import Status

__all__ = ["sole_frame_reduction", "solve_equality_qp", "solve_sole_frame_chunk", "solve_weighted_min_norm", "to_sole_columns",
           "to_world_wrenches"]


def to_sole_columns(M: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """``M blockdiag(R_1, R_1, ..., R_n, R_n)`` for rows ``M`` (S, a, 6 n) acting on
    world-frame centre wrenches, ``R_k = Rz(yaw[:, k])``: the same rows acting on
    sole-frame wrenches. Column pair (x, y): ``(x c + y s, -x s + y c)``."""
    out = np.array(M)
    c, s = np.cos(yaw)[:, None, :], np.sin(yaw)[:, None, :]  # (S, 1, n)
    for block in (0, 3):
        mx, my = M[..., block::6], M[..., block + 1::6]
        out[..., block::6] = mx * c + my * s
        out[..., block + 1::6] = -mx * s + my * c
    return out


def to_world_wrenches(x: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """World-frame wrenches (S, 6 n) from sole-frame ones: ``blockdiag(R) x``."""
    out = np.array(x)
    c, s = np.cos(yaw), np.sin(yaw)  # (S, n)
    for block in (0, 3):
        ux, uy = x[:, block::6], x[:, block + 1::6]
        out[:, block::6] = c * ux - s * uy
        out[:, block + 1::6] = s * ux + c * uy
    return out


def _rows_times(X: np.ndarray, M: np.ndarray) -> np.ndarray:
    """``X @ M`` for many rows ``X`` (R, a) and a small ``M`` (a, b), in blocks of rows
    whose product BLAS runs on one thread: with inner sizes of 12, spreading one
    product over threads costs more than it saves, and far more on a loaded machine."""
    out = np.empty((X.shape[0], M.shape[1]))
    block = max(64, (1 << 17) // max(1, M.size))
    for i in range(0, X.shape[0], block):
        np.matmul(X[i:i + block], M, out=out[i:i + block])
    return out


class _EqualityQP:
    """Kernel: ``min 1/2 x'P_i x`` s.t. ``A_i x = b_i``, ``G x <= h_i`` (G shared). ``P``
    and ``P_inv`` are the diagonal (m,) of a shared P and its inverse, or per-sample
    matrices (S, m, m).

    The equalities are taken out once per sample: ``x_eq`` is the optimum without
    inequalities and ``Q`` the inverse Hessian on ``A x = 0``, either from a null-space
    basis ``reduction = (x0, Z)`` (``A x0 = b``, ``A Z = 0``) as ``Q = Z (Z'PZ)^-1 Z'``,
    ``x_eq = x0 - Q P x0``, or from ``P_inv`` as ``Q = P^-1 - P^-1 A'KAP^-1``,
    ``x_eq = P^-1 A'K b`` with ``K = (A P^-1 A')^-1``. Active rows W then give
    ``(G_W Q G_W') l = G_W x_eq - h_W`` and ``x = x_eq - Q G_W' l``: a k x k solve for
    k active rows (none when W is empty), with ``G Q`` formed once."""

    def __init__(self, P, A, b, G, h, tol: KKTTolerance, *, P_inv=None, reduction=None):
        self.P, self.A, self.b, self.G, self.h, self.tol = P, A, b, G, h, tol
        s, e, m = A.shape
        r = G.shape[0]
        self.diagonal = P.ndim == 1
        if reduction is not None:
            x0, Z = reduction
            PZ = P[:, None] * Z if self.diagonal else P @ Z
            ZR = Z @ spd_inverse(np.swapaxes(Z, 1, 2) @ PZ)  # Z (Z'PZ)^-1
            Q = ZR @ np.swapaxes(Z, 1, 2)
            self.x_eq = x0 - matvec(ZR, rmatvec(PZ, x0))
        else:
            AP = A * P_inv if self.diagonal else A @ P_inv  # A P^-1 (P symmetric)
            KAP = spd_inverse(AP @ np.swapaxes(A, 1, 2)) @ AP
            Q = -(np.swapaxes(AP, 1, 2) @ KAP)
            if self.diagonal:
                idx = np.arange(m)
                Q[:, idx, idx] += P_inv
            else:
                Q += P_inv
            self.x_eq = rmatvec(KAP, b)
        self.GQ = G @ Q  # (S, r, m)
        self.slack = _rows_times(self.x_eq, G.T) - h  # G x_eq - h

    def kkt(self, members, rows):
        every = members.size == len(self.b)
        pick = slice(None) if every else members
        A, b, h, x_eq = self.A[pick], self.b[pick], self.h[pick], self.x_eq[pick]
        k = rows.shape[1]
        if k > A.shape[2] - A.shape[1]:  # more active rows than free variables: dependent
            l_w, x = np.full((len(b), k), np.nan), np.full(x_eq.shape, np.nan)
        elif k:
            at = (np.arange(len(b)) if every else members)[:, None]
            GQw = self.GQ[at, rows]  # (S, k, m)
            l_w = matvec(spd_inverse(GQw @ np.swapaxes(self.G[rows], 1, 2)), self.slack[at, rows])
            x = x_eq - rmatvec(GQw, l_w)
        else:
            l_w, x = np.zeros((len(b), 0)), np.array(x_eq)
        lam = scatter(l_w, rows, h.shape[1])
        with np.errstate(invalid="ignore"):
            if rows.shape[1]:
                primal = (_rows_times(x, self.G.T) - h).max(axis=1, initial=-np.inf)
            else:  # x = x_eq
                primal = self.slack[pick].max(axis=1, initial=-np.inf)
            equality = np.abs(matvec(A, x) - b).max(axis=1)
            dual = l_w.min(axis=1, initial=np.inf)
            tol = self.tol
            sound = equality <= tol.primal  # else a (nearly) singular solve: no multipliers
            lam[~sound] = np.nan
            ok = (primal <= tol.primal) & sound & (dual >= -tol.dual)
        return x, lam, ok & np.isfinite(x).all(axis=1)

    def violation(self, members, x):
        with np.errstate(invalid="ignore"):
            return _rows_times(x, self.G.T) - self.h[members]

    def dense(self, i):
        """DAQP on sample i with the equalities as ``sense = 5`` rows."""
        import daqp
        e, r = self.b.shape[1], self.G.shape[0]
        rows = np.ascontiguousarray(np.vstack([self.A[i], self.G]))
        upper = np.concatenate([self.b[i], self.h[i]])
        lower = np.concatenate([self.b[i], np.full(r, -1e30)])
        sense = np.r_[np.full(e, 5), np.zeros(r)].astype(np.intc)
        P = np.diag(self.P) if self.diagonal else np.ascontiguousarray(self.P[i])
        x, _, exitflag, info = daqp.solve(P, np.zeros(P.shape[0]), rows, upper, lower,
                                          sense, primal_tol=self.tol.primal * 0.1,
                                          dual_tol=self.tol.dual)
        if exitflag != 1:
            return None
        return np.asarray(x, dtype=float), np.maximum(np.asarray(info["lam"])[e:], 0.0)


def solve_equality_qp(P, A, b, G, h, *, P_inv=None, reduction=None,
                      tol: KKTTolerance = KKTTolerance(), max_rounds: int = 32,
                      max_steps: int = 16) -> ActiveSetResult:
    """Minimise ``1/2 x'P_s x`` subject to ``A_s x = b_s`` and ``G x <= h_s`` for every
    sample s: ``P`` (m,) (a shared diagonal) or (S, m, m) positive definite, ``A``
    (S, e, m) full row rank, ``b`` (S, e), ``G`` (r, m) shared, ``h`` (S, r). The
    equalities are taken out by the null-space basis ``reduction = (x0, Z)`` ((S, m),
    (S, m, m - e)) when given, else with ``P_inv`` (the inverse of ``P``, same shape).
    ``ActiveSetResult.z`` holds ``x``."""
    if (P_inv is None) == (reduction is None):
        raise ValueError("solve_equality_qp needs exactly one of P_inv and reduction")
    kernel = _EqualityQP(P, A, b, np.asarray(G, dtype=float), h, tol, P_inv=P_inv,
                         reduction=reduction)
    return active_set_rounds(kernel, b.shape[0], A.shape[2], G.shape[0], max_rounds=max_rounds,
                             max_steps=max_steps)


def solve_weighted_min_norm(weights, A, b, G, h, *, tol: KKTTolerance = KKTTolerance(),
                            max_rounds: int = 32, max_steps: int = 16) -> ActiveSetResult:
    """:func:`solve_equality_qp` with ``P = diag(weights)``, ``weights`` (m,) > 0."""
    weights = np.asarray(weights, dtype=float)
    return solve_equality_qp(weights, A, b, G, h, P_inv=1.0 / weights, tol=tol,
                             max_rounds=max_rounds, max_steps=max_steps)


def sole_frame_reduction(x0: np.ndarray, Z: np.ndarray, yaw: np.ndarray):
    """A null-space pair ``(x0, Z)`` of world-frame equalities (S, 6 n), (S, 6 n, f) as
    the pair of the same equalities on sole-frame wrenches: ``blockdiag(R^T) x0``,
    ``blockdiag(R^T) Z``."""
    x0_s = to_sole_columns(x0[:, None, :], yaw)[:, 0, :]
    Z_s = np.swapaxes(to_sole_columns(np.swapaxes(Z, 1, 2), yaw), 1, 2)
    return x0_s, Z_s


def solve_sole_frame_chunk(P, A, b, G, h, yaw, scale, rest, *, P_inv=None,
                           reduction=None) -> BatchResult:
    """BatchResult (world-frame wrenches, N and N m) of one chunk of samples solved in
    sole-frame variables by :func:`solve_equality_qp`: ``P``, ``A`` (S, e, m), ``G``
    (r, m) and ``P_inv`` or ``reduction`` act on the sole-frame wrenches; ``b`` (S, e),
    ``h`` (r,) and the ``x0`` of ``reduction`` are in physical units and divided by
    ``scale`` (S,) (the normal load) here; ``yaw`` (S, n). The samples the kernel leaves
    unresolved (infeasible, degenerate) go to ``rest(indices) -> BatchResult`` (the
    generic path) and keep its answers, statuses and per-sample marks."""
    h_scaled = h[None, :] / scale[:, None]
    if reduction is not None:
        reduction = (reduction[0] / scale[:, None], reduction[1])
    fast = solve_equality_qp(P, A, b / scale[:, None], G, h_scaled, P_inv=P_inv,
                             reduction=reduction)
    z = np.nan_to_num(fast.z)
    x = to_world_wrenches(z, yaw) * scale[:, None]
    violation = np.maximum(_rows_times(z, G.T) - h_scaled, 0.0).max(axis=1)
    status = np.full(scale.size, Status.OK, dtype=np.int8)
    per_sample = np.zeros(scale.size, dtype=bool)
    left = np.flatnonzero(~fast.resolved)
    if left.size:
        other = rest(left)
        x[left], status[left], violation[left] = other.x, other.status, other.violation
        per_sample[left] = other.per_sample
    return BatchResult(x, status, np.where(np.isfinite(violation), violation, 0.0), per_sample)
