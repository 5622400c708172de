"""Compiled interior-point solver of one sample's corner-cone program (numba).

The program, over the sole-frame corner forces ``g`` (12 per contact, corner ``c`` at
``3 c``: ``g_x, g_y, g_n``) and, in the slack form, a free scalar ``s``:

    minimise   1/2 g^T P g + q_s s
    subject to E g = d                                  (6 equilibrium rows)
               (mu g_n,c + s, g_x,c, g_y,c) in Q^3       (a 3-d second-order cone per corner)
               g_n,c + s >= 0                            (per corner)
               sum_j g_n,kj + s >= m_k                    (per contact)
               sum_j g_n,kj <= B                          (per contact, slack form only)

The slack form (``P = 0``, ``q_s = 1``) has value ``sigma(mu)``, the least common
relaxation of every row: ``sigma <= 0`` exactly where the demand fits the cones of
``mu`` (its root in mu is the least friction), and ``d sigma / d mu = -sum_c z_c0 g_n,c``
from the cone multipliers ``z_c``. The bound ``B`` keeps the program bounded where
the cones allow unbounded internal (squeezing) forces; the least-norm form (``s``
absent, ``P`` the weighted wrench norm of each contact) is the returned split.

Algorithm: the primal-dual path-following method with Nesterov-Todd scaling and
Mehrotra's predictor-corrector of CVXOPT's ``coneqp`` (L. Vandenberghe, "The CVXOPT
linear and quadratic cone program solvers", 2010), written for this structure. The
Newton system ``[H E^T; E 0]`` with ``H = P + G^T W^-2 G`` is block diagonal per contact
(12 x 12, each factored by Cholesky) apart from ``s`` and the six equality multipliers,
which form a bordered system of size 6 + 1, solved by LU with pivoting after the
contact blocks are eliminated: about 5k flops an iteration for two contacts.
Everything is scaled (forces by ``F_z``, lengths by the largest sole half-size), so the
tolerances are absolute: residuals below :data:`TOLERANCE`, duality gap below
:data:`GAP_TOLERANCE`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .cone_algebra import (apply_g, apply_gt, combined_rhs, duality_gap, jordan_div, kkt_factor,
                           kkt_solve, max_step, nt_scaling, shift_into_cone)

#: residuals (scaled units) at which a solve is converged
TOLERANCE = 1e-11

#: duality gap (scaled units) at which a solve is converged: the value (the slack
#: ``sigma``) is then within it of the optimum, which moves the root in mu by about
#: ``GAP_TOLERANCE / |sigma'|``, well inside the root-finder's step tolerance once the
#: active-set polish has run; a tighter gap drives the Nesterov-Todd scaling of corners
#: at the apex to a conditioning the Newton system no longer resolves
GAP_TOLERANCE = 1e-9

#: the most interior-point iterations of one solve
MAX_ITERATIONS = 60

#: fraction of the step to the cone boundary taken
STEP_FRACTION = 0.99

#: the loosest residual and gap of an iterate returned when the iterations break down
#: (where the dual residual stalls on a sole's warping direction of corner normal forces,
#: a null direction of equilibrium the Newton system no longer resolves near the apex)
ACCEPT = 1e-7

#: added to the iteration count :func:`socp` returns where its iterate meets only
#: :data:`ACCEPT` (the iterations broke down before :data:`TOLERANCE`)
INEXACT = 1000

#: the most iterative-refinement steps of one Newton solve
REFINEMENTS = 4

#: a Newton solve is refined only while the residual of its unreduced system is above
#: this, relative to ``1 +`` the largest right-hand side of its rows (the stationarity
#: and equality rows apart from the cone rows), and while refinement more than halves it
REFINE_TOL = 1e-13


@njit(cache=True, error_model="numpy")
def _add_block_product(n, P, x, out):
    """``out += P x`` for the block-diagonal ``P`` (n, 12, 12) (one block per contact)."""
    for k in range(n):
        for a in range(12):
            acc = 0.0
            for b in range(12):
                acc += P[k, a, b] * x[12 * k + b]
            out[12 * k + a] += acc


@njit(cache=True, error_model="numpy")
def _residuals(n, mu, has_s, P, E, d, h_l, x, y, s_l, z_l, s_q, z_q, r_x, r_y, r_l, r_q):
    """``r_x = P x + q + E^T y + G^T z``, ``r_y = E x - d``, ``r = G x + s - h``; returns
    the largest of their magnitudes."""
    nv = 12 * n
    apply_gt(z_l, z_q, n, mu, has_s, r_x)
    worst = 0.0
    _add_block_product(n, P, x, r_x)
    for i in range(6):
        acc = -d[i]
        for v in range(nv):
            acc += E[i, v] * x[v]
            r_x[v] += E[i, v] * y[i]
        r_y[i] = acc
        worst = max(worst, abs(acc))
    if has_s:
        r_x[nv] += 1.0
    for v in range(r_x.shape[0]):
        worst = max(worst, abs(r_x[v]))
    apply_g(x, n, mu, has_s, r_l, r_q)
    for i in range(r_l.shape[0]):
        r_l[i] += s_l[i] - h_l[i]
        worst = max(worst, abs(r_l[i]))
    for c in range(r_q.shape[0]):
        for a in range(3):
            r_q[c, a] += s_q[c, a]
            worst = max(worst, abs(r_q[c, a]))
    return worst


@njit(cache=True, error_model="numpy")
def _newton_once(n, mu, has_s, F, W, bx, by, b_l, b_q, dx, dy, dz_l, dz_q, buf_l, buf_q):
    """One solve of :func:`_newton`'s system by the factors; ``dz`` holds ``W dz``."""
    H, C, V, M, piv, u, t, gx = F[:8]
    w_l, w_q, wi_q = W
    _scaled(w_l, wi_q, b_l, b_q, dz_l, dz_q, True)
    _scaled(w_l, wi_q, dz_l, dz_q, buf_l, buf_q, True)
    apply_gt(buf_l, buf_q, n, mu, has_s, gx)
    for v in range(gx.shape[0]):
        gx[v] += bx[v]
    kkt_solve(n, has_s, H, C, V, M, piv, gx, by, dx, dy, u, t)
    apply_g(dx, n, mu, has_s, buf_l, buf_q)
    buf_l -= b_l
    buf_q -= b_q
    _scaled(w_l, wi_q, buf_l, buf_q, dz_l, dz_q, True)


@njit(cache=True, error_model="numpy")
def _newton(n, mu, has_s, F, W, P, E, bx, by, b_l, b_q, dx, dy, dz_l, dz_q, buf_l, buf_q,
            refinements):
    """Solve ``P dx + E^T dy + G^T dz = bx``, ``E dx = by``, ``G dx - W^2 dz = b`` for
    ``dx, dy`` and ``W dz`` (into ``dz``) with the factored system ``F`` and the scaling
    ``W = (W diagonal, W per cone, W^-1 per cone)``, then again on the residual of the
    unreduced system where it is above :data:`REFINE_TOL` (iterative refinement: the
    reduced system loses accuracy as ``W`` grows ill-conditioned, and the factor is
    regularised)."""
    _newton_once(n, mu, has_s, F, W, bx, by, b_l, b_q, dx, dy, dz_l, dz_q, buf_l, buf_q)
    e_x, e_y, e_l, e_q, c_x, c_y, c_l, c_q = F[8:]
    w_l, w_q, wi_q = W
    size_x = 1.0 + max(np.abs(bx).max(), np.abs(by).max())
    size_z = 1.0 + max(np.abs(b_l).max(), np.abs(b_q).max())
    last = np.inf
    for _ in range(refinements):
        _scaled(w_l, wi_q, dz_l, dz_q, c_l, c_q, True)  # dz
        apply_gt(c_l, c_q, n, mu, has_s, e_x)
        _add_block_product(n, P, dx, e_x)
        for i in range(6):
            acc = 0.0
            for v in range(12 * n):
                acc += E[i, v] * dx[v]
                e_x[v] += E[i, v] * dy[i]
            e_y[i] = by[i] - acc
        worst = 0.0
        for v in range(e_x.shape[0]):
            e_x[v] = bx[v] - e_x[v]
            worst = max(worst, abs(e_x[v]))
        for i in range(6):
            worst = max(worst, abs(e_y[i]))
        worst /= size_x
        apply_g(dx, n, mu, has_s, e_l, e_q)
        _scaled(w_l, w_q, dz_l, dz_q, c_l, c_q, False)  # W (W dz)
        e_l[:] = b_l - (e_l - c_l)
        e_q[:, :] = b_q - (e_q - c_q)
        worst_z = 0.0
        for i in range(e_l.shape[0]):
            worst_z = max(worst_z, abs(e_l[i]))
        for c in range(e_q.shape[0]):
            for a in range(3):
                worst_z = max(worst_z, abs(e_q[c, a]))
        worst = max(worst, worst_z / size_z)
        if worst <= REFINE_TOL or worst > 0.5 * last:
            break
        last = worst
        _newton_once(n, mu, has_s, F, W, e_x, e_y, e_l, e_q, c_x, c_y, c_l, c_q, buf_l, buf_q)
        dx += c_x
        dy += c_y
        dz_l += c_l
        dz_q += c_q


@njit(cache=True, error_model="numpy")
def _scaled(W_l, Wq, u_l, u_q, out_l, out_q, inverse):
    """``W u`` (or with ``inverse``, where ``W_l`` and ``Wq`` hold the inverse, ``W^-1 u``)."""
    for i in range(u_l.shape[0]):
        out_l[i] = u_l[i] / W_l[i] if inverse else u_l[i] * W_l[i]
    for c in range(u_q.shape[0]):
        for a in range(3):
            out_q[c, a] = Wq[c, a, 0] * u_q[c, 0] + Wq[c, a, 1] * u_q[c, 1] + Wq[c, a, 2] * u_q[c, 2]


@njit(cache=True, error_model="numpy")
def _dot(a_l, a_q, b_l, b_q, alpha_a, alpha_b, base_l, base_q) -> float:
    """``(base + alpha_a a) . (base + alpha_b b)`` over every cone."""
    acc = 0.0
    for i in range(a_l.shape[0]):
        acc += (base_l[i] + alpha_a * a_l[i]) * (base_l[i] + alpha_b * b_l[i])
    for c in range(a_q.shape[0]):
        for j in range(3):
            acc += (base_q[c, j] + alpha_a * a_q[c, j]) * (base_q[c, j] + alpha_b * b_q[c, j])
    return acc


@njit(cache=True, error_model="numpy")
def _workspace(n, has_s, nl):
    nx = 12 * n + (1 if has_s else 0)
    nb = 7 if has_s else 6
    nq = 4 * n
    nl_ = nl
    F = (np.zeros((n, 12, 12)), np.zeros((n, 12, nb)), np.zeros((n, 12, nb)), np.zeros((nb, nb)),
         np.zeros(nb, np.int64), np.zeros(nb), np.zeros(12), np.zeros(nx),
         np.zeros(nx), np.zeros(6), np.zeros(nl_), np.zeros((nq, 3)),
         np.zeros(nx), np.zeros(6), np.zeros(nl_), np.zeros((nq, 3)))
    vec = (np.zeros(nx), np.zeros(nx), np.zeros(6), np.zeros(6))
    lin = np.zeros((13, nl))
    soc = np.zeros((13, nq, 3))
    mats = (np.zeros((nq, 3, 3)), np.zeros((nq, 3, 3)), np.zeros((nq, 3, 3)), np.zeros((nq, 3, 3)))
    return F, vec, lin, soc, mats


@njit(cache=True, error_model="numpy")
def _start(n, mu, has_s, P, E, d, h_l, x, y, s_l, z_l, s_q, z_q, F, lin, soc, mats) -> bool:
    """CVXOPT's default start: the Newton system with ``W = I`` (the least-squares
    point), ``s = -z`` shifted into the cone, and ``z`` likewise."""
    w_q, wi_q, wi2_q = mats[0], mats[1], mats[2]
    lin[3, :] = 1.0
    lin[0, :] = 1.0
    w_q[:, :, :] = 0.0
    for c in range(w_q.shape[0]):
        for a in range(3):
            w_q[c, a, a] = 1.0
    wi_q[:, :, :] = w_q
    wi2_q[:, :, :] = w_q
    H, C, V, M, piv = F[0], F[1], F[2], F[3], F[4]
    if not kkt_factor(n, mu, has_s, P, E, lin[0], wi2_q, H, C, V, M, piv):
        return False
    bx = np.zeros(x.shape[0])
    if has_s:
        bx[12 * n] = -1.0
    b_q = np.zeros(s_q.shape)
    _newton(n, mu, has_s, F, (lin[3], w_q, wi_q), P, E, bx, d, h_l, b_q, x, y, z_l, z_q,
            lin[1], soc[1], REFINEMENTS)
    s_l[:] = -z_l
    s_q[:, :] = -z_q
    shift_into_cone(s_l, s_q)
    shift_into_cone(z_l, z_q)
    return True


@njit(cache=True, error_model="numpy")
def _direction(n, mu, has_s, F, W, P, E, r_x, r_y, r_l, r_q, t_l, t_q, lin, soc, mats, vec,
               refinements):
    """Newton direction for the scaled right-hand side ``t`` (``lambda o`` of the
    complementarity row): leaves ``dx, dy`` in ``vec``, ``W dz`` in ``lin[5], soc[5]``,
    ``dz`` in ``lin[8], soc[8]``, ``W^-1 ds = t - W dz`` in ``lin[6], soc[6]`` and ``ds``
    in ``lin[1], soc[1]``."""
    dx, bx, dy, by = vec
    w_l, w_q, wi_q = W
    b_l, b_q = lin[7], soc[7]
    _scaled(w_l, w_q, t_l, t_q, b_l, b_q, False)
    b_l[:] = -r_l - b_l
    b_q[:, :] = -r_q - b_q
    bx[:] = -r_x
    by[:] = -r_y
    _newton(n, mu, has_s, F, W, P, E, bx, by, b_l, b_q, dx, dy, lin[5], soc[5], lin[1], soc[1],
            refinements)
    _scaled(w_l, wi_q, lin[5], soc[5], lin[8], soc[8], True)
    lin[6, :] = t_l - lin[5]
    soc[6, :, :] = t_q - soc[5]
    _scaled(w_l, w_q, lin[6], soc[6], lin[1], soc[1], False)


@njit(cache=True, error_model="numpy")
def _scaling_matrices(lin, mats):
    """``W^-2`` of the nonnegative rows (``lin[0]`` from ``W`` in ``lin[3]``), and
    ``W^-2``, ``W^2`` of every cone from ``W`` and ``W^-1``."""
    w_q, wi_q, wi2_q, w2_q = mats
    for i in range(lin.shape[1]):
        lin[0, i] = 1.0 / (lin[3, i] * lin[3, i])
    for c in range(w_q.shape[0]):
        for a in range(3):
            for b in range(3):
                wi2_q[c, a, b] = (wi_q[c, a, 0] * wi_q[c, 0, b] + wi_q[c, a, 1] * wi_q[c, 1, b]
                                  + wi_q[c, a, 2] * wi_q[c, 2, b])
                w2_q[c, a, b] = (w_q[c, a, 0] * w_q[c, 0, b] + w_q[c, a, 1] * w_q[c, 1, b]
                                 + w_q[c, a, 2] * w_q[c, 2, b])


@njit(cache=True, error_model="numpy")
def _step(n, mu, has_s, P, E, F, lin, soc, mats, vec, r_x, r_y) -> float:
    """One predictor-corrector step direction at the current scaling (``lin[4], soc[4]``
    hold lambda); returns the step length to take."""
    nl, nq = lin.shape[1], soc.shape[1]
    lam_l, lam_q, r_l, r_q = lin[4], soc[4], lin[2], soc[2]
    W = (lin[3], mats[0], mats[1])
    # the affine direction sets only the centring and is not refined
    _direction(n, mu, has_s, F, W, P, E, r_x, r_y, r_l, r_q, -lam_l, -lam_q, lin, soc, mats, vec, 0)
    alpha = min(1.0, max_step(lam_l, lam_q, lin[6], soc[6]), max_step(lam_l, lam_q, lin[5], soc[5]))
    lin[9, :], soc[9, :, :], lin[10, :], soc[10, :, :] = lin[6], soc[6], lin[5], soc[5]
    gap = _dot(lam_l, lam_q, lam_l, lam_q, 0.0, 0.0, lam_l, lam_q)
    aff = _dot(lin[9], soc[9], lin[10], soc[10], alpha, alpha, lam_l, lam_q)
    sigma = min(1.0, max(0.0, aff / gap)) ** 3
    combined_rhs(lam_l, lam_q, lin[9], soc[9], lin[10], soc[10], sigma * gap / (nl + nq),
                  lin[11], soc[11])
    t_l, t_q = lin[12], soc[12]
    jordan_div(lam_l, lam_q, lin[11], soc[11], t_l, t_q)
    _direction(n, mu, has_s, F, W, P, E, r_x, r_y, r_l, r_q, t_l, t_q, lin, soc, mats, vec,
               REFINEMENTS)
    step = min(max_step(lam_l, lam_q, lin[6], soc[6]), max_step(lam_l, lam_q, lin[5], soc[5]))
    return min(1.0, STEP_FRACTION * step)


#: the one signature :func:`socp` is compiled for (a literal ``has_s`` would compile the
#: whole solver twice)
SOCP_SIGNATURE = ("int64(int64, float64, boolean, float64[:, :, ::1], float64[:, ::1], float64[::1], "
                  "float64[::1], float64[::1], float64[::1], float64[::1], float64[::1], "
                  "float64[:, ::1], float64[:, ::1])")


@njit(SOCP_SIGNATURE, cache=True, error_model="numpy")
def socp(n, mu, has_s, P, E, d, h_l, x, y, s_l, z_l, s_q, z_q):
    """Solve the program of this module at ``mu``; ``h_l`` holds the right-hand sides of
    the nonnegative rows (``0``, ``-m_k``, ``B``). Returns the iterations taken (> 0) with
    ``x, y, s, z`` the primal-dual solution, or ``-1`` when no iterate met
    :data:`ACCEPT`. Stops at :data:`TOLERANCE` and :data:`GAP_TOLERANCE`; when the iterations break down before
    it (the Newton system grows too ill-conditioned), the best iterate is returned, and
    the count is :data:`INEXACT` plus its iterations."""
    nl = h_l.shape[0]
    F, vec, lin, soc, mats = _workspace(n, has_s, nl)
    if not _start(n, mu, has_s, P, E, d, h_l, x, y, s_l, z_l, s_q, z_q, F, lin, soc, mats):
        return -1
    r_x, r_y = np.zeros(x.shape[0]), np.zeros(6)
    best = (x.copy(), y.copy(), s_l.copy(), z_l.copy(), s_q.copy(), z_q.copy())
    best_merit, best_it = np.inf, -1
    for it in range(1, MAX_ITERATIONS + 1):
        worst = _residuals(n, mu, has_s, P, E, d, h_l, x, y, s_l, z_l, s_q, z_q, r_x, r_y,
                           lin[2], soc[2])
        gap = duality_gap(s_l, z_l, s_q, z_q)
        if worst <= TOLERANCE and gap <= GAP_TOLERANCE:
            return it
        if max(worst, gap) <= ACCEPT and max(worst, gap) < best_merit:
            best_merit, best_it = max(worst, gap), it
            for a, b in ((best[0], x), (best[1], y), (best[2], s_l), (best[3], z_l)):
                a[:] = b
            best[4][:, :], best[5][:, :] = s_q, z_q
        if best_it > 0 and (worst > 1e3 * ACCEPT or gap <= 1e-3 * GAP_TOLERANCE):
            break  # the residual grows, or stalls while the gap closes: keep the best
        if not nt_scaling(s_l, z_l, s_q, z_q, lin[3], lin[4], mats[0], mats[1], soc[4]):
            break
        _scaling_matrices(lin, mats)
        if not kkt_factor(n, mu, has_s, P, E, lin[0], mats[2], F[0], F[1], F[2], F[3], F[4]):
            break
        alpha = _step(n, mu, has_s, P, E, F, lin, soc, mats, vec, r_x, r_y)
        if not alpha > 1e-8:
            break
        dx, _, dy, _ = vec
        x += alpha * dx
        y += alpha * dy
        s_l += alpha * lin[1]
        z_l += alpha * lin[8]
        s_q += alpha * soc[1]
        z_q += alpha * soc[8]
    if best_merit <= ACCEPT:
        x[:], y[:], s_l[:], z_l[:] = best[0], best[1], best[2], best[3]
        s_q[:, :], z_q[:, :] = best[4], best[5]
        return INEXACT + best_it
    return -1
