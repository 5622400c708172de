"""Compiled per-sample ``min_norm`` with active inequalities: a small dense active-set
solve of the 6 n-variable QP of one sample (diagonal weights, equilibrium rows, the
16-row cone of each sole and its minimum normal force, :mod:`grfdist.wrench_cone`).

For an active set W the optimum of ``1/2 x^T P x`` under ``A x = b`` and the rows of W
held at equality solves the KKT system ``[P K^T; K 0] (x, -nu) = (0, (b, h_W))``,
``K = (A; G_W)`` (so ``P x = K^T nu``), here in its range-space form: with ``P = L L^T``
(factored once per sample) and ``W = L^-1 K^T`` (a column per row, kept from step to
step, and the factor of ``W^T W`` a row per added row), ``(W^T W) nu = (b, h_W)`` and ``x = L^-T W nu``.
Rows are dropped while a multiplier of W has the wrong sign and the most violated row is
added otherwise. An answer is accepted only where the KKT conditions hold (every row met
to ``1e-9 F_z``, every multiplier of W of the right sign): with P positive definite that
is the unique optimum, the answer of the batched path. Anything else (no convergence, a
singular system, an infeasible sample) declines the sample to the generic path.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contract import DECLINE, OK, carve, cop_from_centre, finite, hold_to_contract, sample_start, scratch
from .inlining import in_batch
from .least_norm import min_norm_closed

MAX_ITERATIONS = 40
#: steps the warm start (the previous sample's active set) gets before the cold start:
#: enough for the next tick of a trajectory, little to lose on an unrelated sample
WARM_STEPS = 2


@njit(cache=True, inline=in_batch)
def qp_rows(pos, R, sup, mu, hl, hw, min_normal, G, h, A, b, F, M, index, U) -> int:
    """World-frame rows of the supporting contacts (their indices into ``index``): ``G x
    <= h`` (17 per contact) and ``A x = b`` (equilibrium about the origin); returns their
    number. ``U`` (17, 6): scratch, a contact's sole-frame rows."""
    ns = 0
    for k in range(pos.shape[0]):
        if sup[k]:
            index[ns] = k
            ns += 1
    G[:, :] = 0.0
    h[:] = 0.0
    A[:, :] = 0.0
    for j in range(ns):
        k = index[j]
        m, x, y = mu[k] / math.sqrt(2.0), hl[k], hw[k]
        U[:, :] = 0.0
        for row, axis, sign in ((0, 0, 1.0), (1, 0, -1.0), (2, 1, 1.0), (3, 1, -1.0)):
            U[row, axis], U[row, 2] = sign, -m
        for row, axis, sign, size in ((4, 3, 1.0, y), (5, 3, -1.0, y), (6, 4, 1.0, x), (7, 4, -1.0, x)):
            U[row, axis], U[row, 2] = sign, -size
        row = 8
        for side in (-1.0, 1.0):
            for s1 in (1.0, -1.0):
                for s2 in (1.0, -1.0):
                    U[row, 0], U[row, 1], U[row, 2] = s1 * y, s2 * x, -m * (x + y)
                    U[row, 3], U[row, 4], U[row, 5] = s1 * side * m, s2 * side * m, side
                    row += 1
        U[16, 2] = -1.0
        h[17 * j + 16] = -min_normal
        for r in range(17):  # world rows: U (R^T f, R^T tau)
            for i in range(3):
                gf = gt = 0.0
                for a in range(3):
                    gf += U[r, a] * R[k, i, a]
                    gt += U[r, 3 + a] * R[k, i, a]
                G[17 * j + r, 6 * j + i] = gf
                G[17 * j + r, 6 * j + 3 + i] = gt
        o = pos[k]
        for i in range(3):
            A[i, 6 * j + i] = 1.0
            A[3 + i, 6 * j + 3 + i] = 1.0
        # moment rows: o x f
        A[3, 6 * j + 1], A[3, 6 * j + 2] = -o[2], o[1]
        A[4, 6 * j + 0], A[4, 6 * j + 2] = o[2], -o[0]
        A[5, 6 * j + 0], A[5, 6 * j + 1] = -o[1], o[0]
    for i in range(3):
        b[i], b[3 + i] = F[i], M[i]
    return ns


@njit(cache=True, inline=in_batch)
def cholesky(S, n, relative=1e-12, regularize=False) -> bool:
    """Lower Cholesky factor of ``S[:n, :n]`` in its lower triangle; False when a pivot
    is negligible (``relative`` of the largest diagonal term, default 1e-12: a dependent
    active set; 0: only a pivot that is not positive). With ``regularize`` such a pivot
    is replaced by ``relative`` times that term (dynamic regularisation: the factor of a
    nearby positive definite matrix, for an iteratively refined solve), never failing."""
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(S[i, i]))
    for j in range(n):
        d = S[j, j]
        for k in range(j):
            d -= S[j, k] * S[j, k]
        if not d > relative * scale:
            if not regularize or not 0.0 < scale < math.inf:
                return False
            d = relative * scale
        d = math.sqrt(d)
        S[j, j] = d
        for i in range(j + 1, n):
            t = S[i, j]
            for k in range(j):
                t -= S[i, k] * S[j, k]
            S[i, j] = t / d
    return True


@njit(cache=True, inline=in_batch)
def _column(L, row, nv, W, c, dense) -> None:
    """Column ``c`` of ``W = L^-1 K^T``: ``L^-1 row`` (forward substitution; ``dense``
    False: ``L`` is diagonal and its zeros are skipped)."""
    for i in range(nv):
        t = row[i]
        if dense:
            for k in range(i):
                t -= L[i, k] * W[k, c]
        W[i, c] = t / L[i, i]


@njit(cache=True, inline=in_batch)
def _triangular(L, v, n, transposed, dense=True) -> None:
    """``L^-1 v`` (or ``L^-T v``) in place, ``L`` lower triangular (n, n); ``dense``
    False: ``L`` is diagonal."""
    if not dense:
        for i in range(n):
            v[i] = v[i] / L[i, i]
        return
    if not transposed:
        for i in range(n):
            t = v[i]
            for k in range(i):
                t -= L[i, k] * v[k]
            v[i] = t / L[i, i]
        return
    for i in range(n - 1, -1, -1):
        t = v[i]
        for k in range(i + 1, n):
            t -= L[k, i] * v[k]
        v[i] = t / L[i, i]


@njit(cache=True, inline=in_batch)
def _range_space(W, L, M, e, nv, s, g, dx, dnu, dense) -> None:
    """``(dx, dnu)`` with ``P dx - K^T dnu = g`` and ``K dx = s`` (``W = L^-1 K^T``, ``M``
    the Cholesky factor of ``W^T W``; ``dense`` False: ``L`` diagonal); ``g`` is
    overwritten."""
    _triangular(L, g, nv, False, dense)  # z = L^-1 g
    for i in range(e):  # dnu = M^-1 (s - W^T z)
        t = s[i]
        for v in range(nv):
            t -= W[v, i] * g[v]
        dnu[i] = t
    _triangular(M, dnu, e, False)
    _triangular(M, dnu, e, True)
    for v in range(nv):  # dx = L^-T (W dnu + z)
        t = g[v]
        for i in range(e):
            t += W[v, i] * dnu[i]
        dx[v] = t
    _triangular(L, dx, nv, True, dense)


@njit(cache=True, inline=in_batch)
def _gram_factor(W, M, e, nv, done, diag, pivot) -> bool:
    """Cholesky factor of ``W^T W`` (``e`` columns) in ``M``: rows ``:done`` kept (their
    columns unchanged), rows ``done:e`` by :func:`cholesky`'s formula and order, so the
    same factor to the bit (``diag``, ``pivot``: each ``S_ii`` and pivot); False as there
    (a pivot, kept ones too, not above 1e-12 of the largest ``S_ii``)."""
    for i in range(done, e):
        for j in range(i + 1):
            t = 0.0
            for v in range(nv):
                t += W[v, i] * W[v, j]
            M[i, j] = t
        diag[i] = M[i, i]
    scale = 0.0
    for i in range(e):
        scale = max(scale, abs(diag[i]))
    for j in range(done):
        if not pivot[j] > 1e-12 * scale:
            return False
    for i in range(done, e):
        for j in range(i):
            t = M[i, j]
            for k in range(j):
                t -= M[i, k] * M[j, k]
            M[i, j] = t / M[j, j]
        d = M[i, i]
        for k in range(i):
            d -= M[i, k] * M[i, k]
        pivot[i] = d
        if not d > 1e-12 * scale:
            return False
        M[i, i] = math.sqrt(d)
    return True


@njit(cache=True, inline=in_batch)
def _kkt(A, G, P, active, W, L, r, e, nv, x, nu, M, refine, vectors, done) -> bool:
    """Optimum ``x`` and multipliers ``nu`` (e) of the active set (rows ``A`` and
    ``G[active]``, right-hand side ``r``; ``W = L^-1 K^T``, ``P = L L^T``): the range-space
    form of the KKT system, ``(W^T W) nu = r`` (factor from row ``done``: :func:`_gram_factor`)
    and ``x = L^-T W nu``; ``refine``: one step of iterative refinement on the whole system
    (the range space squares the condition of ``P``: needed where ``P`` is not
    diagonal); ``vectors`` (8, nv or more): scratch."""
    if not _gram_factor(W, M, e, nv, done, vectors[6], vectors[7]):
        return False
    g, s, dx, dnu = vectors[0], vectors[1], vectors[2], vectors[3]
    g[:nv] = 0.0
    _range_space(W, L, M, e, nv, r, g, x, nu, refine)
    if not refine:
        return True
    for v in range(nv):  # residuals: g = K^T nu - P x, s = r - K x
        t = 0.0
        for u in range(nv):
            t -= P[v, u] * x[u]
        g[v] = t
    for i in range(e):
        t = r[i]
        if i < 6:
            for v in range(nv):
                t -= A[i, v] * x[v]
                g[v] += A[i, v] * nu[i]
        else:
            j = active[i - 6]
            for v in range(6 * (j // 17), 6 * (j // 17) + 6):  # a contact's row: its 6 variables
                t -= G[j, v] * x[v]
                g[v] += G[j, v] * nu[i]
        s[i] = t
    _range_space(W, L, M, e, nv, s, g, dx, dnu, refine)
    for v in range(nv):
        x[v] += dx[v]
    for i in range(e):
        nu[i] += dnu[i]
    return True


@njit(cache=True, inline=in_batch)
def _iterate(A, b, G, h, P, L, nv, n_rows, x, tol, active, n_active, refine, steps, qp) -> int:
    """At most ``steps`` active-set steps from the rows ``active[:n_active]`` (``L`` the
    Cholesky factor of the Hessian): the final number of active rows, or -1 where the
    optimum is not reached (see the module); ``qp`` the scratch of :func:`qp_scratch`."""
    W, M, vectors = qp[6], qp[8], qp[9]
    r, nu, done = vectors[4], vectors[5], 0  # done: the rows of the factor of W^T W that stand
    for i in range(6):
        _column(L, A[i], nv, W, i, refine)
        r[i] = b[i]
    for a in range(n_active):
        _column(L, G[active[a]], nv, W, 6 + a, refine)
        r[6 + a] = h[active[a]]
    for _ in range(steps):
        e = 6 + n_active
        if n_active > nv - 6 or not _kkt(A, G, P, active, W, L, r, e, nv, x, nu, M, refine, vectors, done):
            return -1
        done = e
        worst, drop, largest = 0.0, -1, 0.0
        for a in range(6 + n_active):
            largest = max(largest, abs(nu[a]))
        for a in range(n_active):  # nu of an active row is minus its (non-negative) multiplier
            if nu[6 + a] > worst:
                worst, drop = nu[6 + a], a
        if drop >= 0 and worst > 1e-12 * (1.0 + largest):
            n_active -= 1
            active[drop] = active[n_active]
            W[:, 6 + drop], r[6 + drop] = W[:, 6 + n_active], r[6 + n_active]
            done = 6 + drop  # the last column moved into the dropped one's place
            continue
        violation, add = tol, -1
        for row in range(n_rows):  # the 17 rows of contact j act on its 6 variables only
            g = -h[row]
            j = row // 17
            for v in range(6 * j, 6 * j + 6):
                g += G[row, v] * x[v]
            if g > violation:
                violation, add = g, row
        if add < 0:
            return n_active
        for a in range(n_active):
            if active[a] == add or n_active == nv - 6:
                return -1
        active[n_active] = add
        _column(L, G[add], nv, W, 6 + n_active, refine)
        r[6 + n_active] = h[add]
        n_active += 1
    return -1


@njit(cache=True, inline=in_batch)
def active_set(A, b, G, h, P, nv, n_rows, x, tol, state, refine, qp) -> bool:
    """The QP's optimum into ``x``; False where it is not reached (``refine``: ``P`` is
    not diagonal, see :func:`_kkt`; False: ``P`` is diagonal and the triangular solves
    skip its zeros). ``state`` (int64,
    ``state[0]`` rows then the rows) holds the active set of the previous solve: the
    warm start, tried first for :data:`WARM_STEPS` steps; the cold start (no active row)
    follows if it fails. The
    active set found is written back. ``qp``: the scratch of :func:`qp_scratch`."""
    L = qp[7]
    L[:nv, :nv] = P[:nv, :nv]
    if not cholesky(L, nv):
        return False
    active = qp[10]
    warm = state[0]
    if 0 < warm <= min(nv - 6, n_rows):
        valid = True
        for a in range(warm):
            active[a] = state[1 + a]
            valid = valid and 0 <= active[a] < n_rows
        found = -1
        if valid:
            found = _iterate(A, b, G, h, P, L, nv, n_rows, x, tol, active, warm, refine, WARM_STEPS, qp)
        if found >= 0:
            state[0] = found
            state[1:1 + found] = active[:found]
            return True
    found = _iterate(A, b, G, h, P, L, nv, n_rows, x, tol, active, 0, refine, MAX_ITERATIONS, qp)
    state[0] = max(found, 0)
    if found > 0:
        state[1:1 + found] = active[:found]
    return found >= 0


@njit(cache=True)
def qp_scratch(n):
    """The scratch of one sample's QP over ``n`` contacts (6 n variables, 17 n rows),
    allocated once per batch (or per step): ``(G, h, A, b, P, x, W, L, M, vectors (8, 6
    n), active (17 n,) int, index (n,) int, U (17, 6))``; the active-set solve reads
    their leading blocks of the sample's size."""
    nv = 6 * n
    return (np.empty((17 * n, nv)), np.empty(17 * n), np.empty((6, nv)), np.empty(6), np.empty((nv, nv)),
            np.empty(nv), np.empty((nv, nv)), np.empty((nv, nv)), np.empty((nv, nv)), np.empty((8, nv)),
            np.empty(17 * n, np.int64), np.empty(n, np.int64), np.empty((17, 6)))


@njit(cache=True, inline=in_batch)
def min_norm_split(com, acc, pos, sup, L, R, c, out, state, work, qp, checked) -> int:
    """``min_norm`` of one sample: the closed form where no inequality is active
    (:func:`.least_norm.min_norm_closed`), else the active-set solve above; constants as
    there; ``work`` and ``qp`` the scratch of :func:`.contract.scratch` and
    :func:`qp_scratch`, ``checked`` as in :func:`.contract.sample_start`."""
    n = pos.shape[0]
    mass, g, wf, wm, size, min_normal = c[0], c[1], c[2], c[3], c[4], c[5]
    hl, hw, mu = c[6:6 + n], c[6 + n:6 + 2 * n], c[6 + 2 * n:]
    nrm, F, M, rest = carve(work, n)
    flat = sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M, checked)
    if flat < 0:
        return flat
    code = min_norm_closed(F, M, nrm, flat, com, pos, sup, R, c, out, state, rest)
    if code != DECLINE:
        return code
    G, h, A, b, P, x, index = qp[0], qp[1], qp[2], qp[3], qp[4], qp[5], qp[11]
    ns = qp_rows(pos, R, sup, mu, hl, hw, min_normal, G, h, A, b, F, M, index, qp[12])
    nv = 6 * ns
    P[:nv, :nv] = 0.0
    for v in range(nv):
        P[v, v] = wf if v % 6 < 3 else wm
    if not active_set(A, b, G, h, P, nv, 17 * ns, x, 1e-9 * F[2], state, False, qp):  # P diagonal
        return DECLINE
    return write_wrenches(x, index, ns, pos, nrm, flat == 1, mass * g, size, F, M, com, sup, out, rest)


@njit(cache=True, inline=in_batch)
def min_norm_active_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`min_norm_split` of one sample (its own scratch)."""
    n = pos.shape[0]
    return min_norm_split(com, acc, pos, sup, L, R, c, out, state, scratch(n), qp_scratch(n), False)


@njit(cache=True, inline=in_batch)
def write_wrenches(x, index, ns, pos, nrm, flat, weight, size, F, M, com, sup, out, rest) -> int:
    """The QP's centre wrenches ``x`` as forces, CoPs and free moments in ``out``, held
    to the contract; returns the status (``ok`` unless the contract says otherwise).
    ``rest``: scratch of 3 N floats."""
    n = pos.shape[0]
    f, p, m = out[0], out[1], out[2]
    tau = rest[:3 * n].reshape((n, 3))
    tau[:, :] = 0.0
    f[:, :] = 0.0
    for j in range(ns):
        for i in range(3):
            f[index[j], i] = x[6 * j + i]
            tau[index[j], i] = x[6 * j + 3 + i]
    cop_from_centre(pos, f, tau, 1e-9, nrm, flat, p, m)
    if not finite(out):
        return DECLINE
    return hold_to_contract(OK, weight, size, F, M, com, pos, sup, nrm, flat, f, p, m)


@njit(cache=True, nogil=True)
def min_norm_active_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`min_norm_split` of every sample t of (T, ...) arrays of a built Problem,
    one scratch for all."""
    n = pos.shape[1]
    work, qp = scratch(n), qp_scratch(n)
    for t in range(com.shape[0]):
        status[t] = min_norm_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], state, work, qp, True)
