"""Newton polish of the corner-cone answers on their active set (numba).

An interior-point solve ends a little inside the cones, where its answer is only as
accurate as the square root of its tolerance wherever the solution is not strictly
complementary (a corner at the cone's apex), and the least mu ends where the slack
has been solved to that accuracy: both would move with rounding (a different world
frame, a different warm start, the other solver). Both answers are the solution of a
smooth square system once it is known which corners are unloaded (``g_c = 0``, the
apex) and which lie on their cone's boundary (``phi_c = mu g_n,c - ||g_t,c|| = 0``):

- the split at a fixed ``mu``: ``min 1/2 g^T P g`` subject to ``E g = d`` and those
  corners; stationarity ``P g + E^T y - sum_b lambda_b grad phi_b = 0`` on the loaded
  corners, ``E g = d``, ``phi_b = 0``;
- the least mu: the same rows without the objective, with ``mu`` an unknown and the
  certificate normalised by ``sum_b lambda_b = 1`` (``E^T y = sum_b lambda_b grad phi_b``
  is the Farkas certificate that no smaller mu is feasible).

:func:`polish` classifies the corners from the given ``g`` (apex where ``g_n,c`` is below
:data:`grfdist.kernels.corner_kkt.APEX`, boundary where the cone's slack is below :data:`~grfdist.kernels.corner_kkt.BOUNDARY`), takes the
multipliers by least squares, runs Newton's method to a residual of :data:`RESIDUAL`
(least-norm steps where the active set is degenerate and the matrix singular); for the
split it revises the active set where that solution leaves a cone or has a negative
boundary multiplier, and solves again (at most :data:`REVISIONS` times: the previous
sample's split, a warm start, differs from this one's by a corner or two). It
accepts the result only where it is optimal (KKT): ``lambda_b >= 0``, every other
corner inside its cone, the dual of every apex corner in the dual cone
``mu ||z_t|| <= z_n``, and ``mu`` (and the split, in the tie-break's norm) moved by at
most :data:`MOVE`. Otherwise the input is kept. The solution of that system is unique, so two starts (two solvers, two frames)
that find the same active set agree to rounding.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .cone_algebra import lu_factor, lu_solve
from .corner_kkt import classify, optimal, revise, tie_break_move

#: residual (scaled) at which Newton's method has converged
RESIDUAL = 1e-13

#: the most Newton steps of one polish
STEPS = 8

#: the largest change of a corner force (scaled) a polish may make
MOVE = 1e-4

#: the most revisions of a split's active set in one polish (:func:`grfdist.kernels.corner_kkt.revise`)
REVISIONS = 3

#: relative damping of the least-norm steps of a singular active-set system
DAMPING = 1e-13

@njit(cache=True)
def _system(n, E, d, P, mu, g, y, lam, kind, free, bnd, root, F, J):
    """Residual ``F`` and Jacobian ``J`` of the active-set system at ``(g, mu, y,
    lambda)``; returns ``max |F|``."""
    nf, nb = free.shape[0], bnd.shape[0]
    r0 = 3 * nf
    ry = r0 + (1 if root else 0)
    rp = ry + 6
    F[:] = 0.0
    J[:, :] = 0.0
    for i in range(nf):  # stationarity rows: objective and E^T y
        for a in range(3):
            v = 3 * free[i] + a
            row = 3 * i + a
            if not root:
                k = v // 12
                for j in range(nf):
                    if free[j] // 4 != k:
                        continue
                    for b in range(3):
                        w = 3 * free[j] + b
                        F[row] += P[k, v - 12 * k, w - 12 * k] * g[w]
                        J[row, 3 * j + b] += P[k, v - 12 * k, w - 12 * k]
            for e in range(6):
                F[row] += E[e, v] * y[e]
                J[row, ry + e] = E[e, v]
                J[ry + e, row] = E[e, v]
    for e in range(6):
        acc = -d[e]
        for i in range(nf):
            for a in range(3):
                acc += E[e, 3 * free[i] + a] * g[3 * free[i] + a]
        F[ry + e] = acc
    for q in range(nb):
        i = bnd[q]
        c = free[i]
        gx, gy, gn = g[3 * c], g[3 * c + 1], g[3 * c + 2]
        r = math.hypot(gx, gy)
        tx, ty = gx / r, gy / r
        grad = (-tx, -ty, mu)
        col = rp + q
        F[rp + q] = mu * gn - r
        for a in range(3):
            F[3 * i + a] -= lam[q] * grad[a]
            J[3 * i + a, col] = -grad[a]
            J[rp + q, 3 * i + a] = grad[a]
        h = lam[q] / r  # lambda (I - t t^T) / r on the tangential block
        J[3 * i, 3 * i] += h * (1.0 - tx * tx)
        J[3 * i + 1, 3 * i + 1] += h * (1.0 - ty * ty)
        J[3 * i, 3 * i + 1] -= h * tx * ty
        J[3 * i + 1, 3 * i] -= h * tx * ty
        if root:
            J[3 * i + 2, r0] -= lam[q]
            J[rp + q, r0] = gn
            J[r0, col] = 1.0
            F[r0] += lam[q]
    if root:
        F[r0] -= 1.0
    worst = 0.0
    for v in range(F.shape[0]):
        worst = max(worst, abs(F[v]))
    return worst


@njit(cache=True)
def _multipliers(F, J, nf, nb, root, y, lam):
    """Least-squares ``y`` and ``lambda`` of the stationarity rows ``c + A u = 0`` (``c``
    and ``A`` from ``F``, ``J`` at zero multipliers); with ``root``, ``A u = 0`` with
    ``sum lambda = 1``. The least-norm solution where they are not unique."""
    r0 = 3 * nf
    ry = r0 + (1 if root else 0)
    nu = 6 + nb
    m = nu + (1 if root else 0)
    N = np.zeros((m, m))
    rhs = np.zeros(m)
    for a in range(nu):
        for b in range(nu):
            acc = 0.0
            for v in range(r0):
                acc += J[v, ry + a] * J[v, ry + b]
            N[a, b] = acc
        if not root:
            acc = 0.0
            for v in range(r0):
                acc += J[v, ry + a] * F[v]
            rhs[a] = -acc
    if root:
        for q in range(nb):
            N[nu, 6 + q] = N[6 + q, nu] = 1.0
        rhs[nu] = 1.0
    piv = np.zeros(m, np.int64)
    factor = N.copy()
    if lu_factor(factor, piv, m):
        u = rhs.copy()
        lu_solve(factor, piv, m, u)
    else:
        u = _least_norm_solve(N, rhs)
    y[:] = u[:6]
    lam[:] = u[6:6 + nb]


@njit(cache=True)
def _least_norm_solve(A, b):
    """``A^T (A A^T + eps I)^-1 b`` for a square ``A``, ``eps = DAMPING`` times the largest
    diagonal entry of ``A A^T``: the least-norm solution of ``A x = b`` where ``A`` is
    singular to rounding (a degenerate active set), damped so that it stays finite."""
    m = A.shape[0]
    G = np.zeros((m, m))
    top = 0.0
    for i in range(m):
        for j in range(i + 1):
            acc = 0.0
            for v in range(m):
                acc += A[i, v] * A[j, v]
            G[i, j] = G[j, i] = acc
        top = max(top, G[i, i])
    for i in range(m):
        G[i, i] += DAMPING * top + 1e-300
    piv = np.zeros(m, np.int64)
    u = b.copy()
    if not lu_factor(G, piv, m):
        return np.zeros(m)
    lu_solve(G, piv, m, u)
    x = np.zeros(m)
    for i in range(m):
        for v in range(m):
            x[v] += A[i, v] * u[i]
    return x


@njit(cache=True)
def _solve_on(n, E, d, P, mu, x, kind, root, patient):
    """Newton's method on the active set ``kind`` from ``x`` (updated in place), with
    least-squares multipliers to start: returns ``(nu, converged, y, lambda)``."""
    nf, nb = 0, 0
    for c in range(kind.shape[0]):
        nf += kind[c] != 0
        nb += kind[c] == 1
    free, bnd = np.zeros(nf, np.int64), np.zeros(nb, np.int64)
    i, q = 0, 0
    for c in range(kind.shape[0]):
        if kind[c] != 0:
            free[i] = c
            if kind[c] == 1:
                bnd[q] = i
                q += 1
            i += 1
    m = 3 * nf + (1 if root else 0) + 6 + nb
    F, J = np.zeros(m), np.zeros((m, m))
    y, lam = np.zeros(6), np.zeros(nb)
    _system(n, E, d, P, mu, x, y, lam, kind, free, bnd, root, F, J)
    _multipliers(F, J, nf, nb, root, y, lam)
    nu, done = _newton(n, E, d, P, mu, x, y, lam, kind, free, bnd, root, F, J, patient)
    return nu, done, y, lam


@njit(cache=True)
def _newton(n, E, d, P, nu, x, y, lam, kind, free, bnd, root, F, J, patient):
    """Newton's method on :func:`_system` from ``(x, nu, y, lambda)`` (updated in place);
    returns ``(nu, converged)``. A step by LU that does not halve the residual, or a
    singular matrix (a degenerate active set: corner forces or multipliers not unique),
    is replaced by the least-norm step. Unless ``patient``, a least-norm step that does
    not halve the residual either ends the method (the start is only a guess, such as
    the previous sample's answer: from outside Newton's basin those steps seldom
    converge, at several times the cost of the solve that replaces them)."""
    nf, m = free.shape[0], F.shape[0]
    r0 = 3 * nf
    ry = r0 + (1 if root else 0)
    piv = np.zeros(m, np.int64)
    least_norm = False
    worst = _system(n, E, d, P, nu, x, y, lam, kind, free, bnd, root, F, J)
    for _ in range(STEPS):
        if worst <= RESIDUAL:
            return nu, True
        saved = (x.copy(), y.copy(), lam.copy(), nu)
        step = -F
        factor = J.copy()
        if least_norm or not lu_factor(factor, piv, m):
            least_norm = True
            step = _least_norm_solve(J, step)
        else:
            lu_solve(factor, piv, m, step)
        for i in range(nf):
            for a in range(3):
                x[3 * free[i] + a] += step[3 * i + a]
        if root:
            nu += step[r0]
        y += step[ry:ry + 6]
        lam += step[ry + 6:]
        new = _system(n, E, d, P, nu, x, y, lam, kind, free, bnd, root, F, J)
        if not new <= 0.5 * worst:
            if least_norm and not patient:
                return nu, False
            if not least_norm:
                x[:], y[:], lam[:], nu = saved[0], saved[1], saved[2], saved[3]
                least_norm = True
                new = _system(n, E, d, P, nu, x, y, lam, kind, free, bnd, root, F, J)
        worst = new
    return nu, worst <= RESIDUAL


#: the one signature :func:`polish` is compiled for (every caller passes these types, so
#: numba compiles it once instead of once per literal ``root`` and per omitted argument)
POLISH_SIGNATURE = ("Tuple((boolean, float64, float64))(int64, float64[:, ::1], float64[::1], "
                    "float64[:, :, ::1], float64[::1], float64, float64[::1], boolean, float64, float64)")


@njit(POLISH_SIGNATURE, cache=True)
def polish(n, E, d, P, mins, mu, g, root, move, at):
    """Polish ``g`` (12 n, scaled corner forces) in place, and with ``root`` also ``mu``:
    returns ``(accepted, mu, lambda_max)`` with ``lambda_max`` the largest cone
    multiplier of the accepted point (0 without a boundary corner); ``g`` and ``mu`` are
    unchanged where not accepted. ``move`` bounds the change of ``mu`` and of the split's
    corner forces (:data:`MOVE` for a polish of a solver's answer; ``inf`` where ``g`` and ``mu`` are only a
    start, the previous sample's answer, and the KKT test alone decides); the split's
    move is measured in the tie-break's norm (:func:`grfdist.kernels.corner_kkt.tie_break_move`). The active set
    is read from ``g`` in the cones of ``at`` (``mu`` where ``at < 0``): a split at ``mu* +
    margin`` started from the corner forces of the least mu ``mu*`` takes its active
    set at ``mu*``."""
    kind = np.zeros(4 * n, np.int64)
    nf, nb = classify(g, mu if at < 0.0 else at, kind)
    if nb == 0 and root:
        return False, mu, 0.0
    x = g.copy()
    for c in range(4 * n):
        if kind[c] == 0:
            x[3 * c:3 * c + 3] = 0.0
    nu = mu
    # the root's active set is taken as read; the split's is revised where its solution
    # leaves a cone or a boundary multiplier is negative (at most ``REVISIONS`` times)
    for _ in range(1 if root else REVISIONS + 1):
        nu, done, y, lam = _solve_on(n, E, d, P, mu, x, kind, root, move < np.inf)
        # a residual test drops NaN (``max`` keeps its finite operand): a non-finite
        # point from a singular step is refused here
        if not (done and np.isfinite(x).all() and np.isfinite(y).all()
                and np.isfinite(lam).all() and math.isfinite(nu)):
            return False, mu, 0.0
        if root or not revise(n, E, P, nu, x, y, lam, kind):
            break
    # at the root the corner forces need not be unique (only mu is returned)
    if abs(nu - mu) > move or (not root and tie_break_move(n, P, x, g) > move):
        return False, mu, 0.0
    if not nu > 0.0 or not optimal(n, E, P, nu, x, y, lam, kind, mins, root):
        return False, mu, 0.0
    g[:] = x
    top = 0.0
    for q in range(lam.shape[0]):
        top = max(top, lam[q])
    return True, nu, top
