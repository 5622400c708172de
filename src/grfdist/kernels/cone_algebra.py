"""Linear algebra of :mod:`grfdist.kernels.corner_socp` (numba): the row operators
``G x`` and ``G^T z`` of the corner-cone program, the Nesterov-Todd scaling of the
nonnegative orthant and of 3-d second-order cones, the Jordan-product inverse, the
step to the cone boundary, the shift into the cone of the start, Mehrotra's combined
right-hand side, the duality gap, and the factorisation of the Newton system (a Cholesky
factor per contact block, an LU of the bordered system of ``s`` and the equality
multipliers).
"""

from __future__ import annotations

import math

from numba import njit

from .active_set import _triangular, cholesky

#: static regularisation of the contact blocks and of the bordered system (the
#: iterative refinement of :func:`grfdist.kernels.corner_socp._newton` removes it)
REGULARIZATION = 1e-9

#: a pivot of a contact block's Cholesky factor below this fraction of the block's
#: largest diagonal term (lost to rounding as the scaling grows ill-conditioned near
#: the solution) is replaced by it: dynamic regularisation, which the iterative
#: refinement of :func:`grfdist.kernels.corner_socp._newton` corrects
PIVOT = 1e-13


@njit(cache=True, error_model="numpy")
def apply_g(x, n, mu, has_s, out_l, out_q):
    """``G x`` of the rows ``G x + s = h``: nonnegative rows ``out_l``, cones ``out_q``."""
    nv = 12 * n
    s = x[nv] if has_s else 0.0
    for c in range(4 * n):
        gn = x[3 * c + 2]
        out_l[c] = -(gn + s)
        out_q[c, 0] = -(mu * gn + s)
        out_q[c, 1] = -x[3 * c]
        out_q[c, 2] = -x[3 * c + 1]
    for k in range(n):
        total = 0.0
        for j in range(4):
            total += x[12 * k + 3 * j + 2]
        out_l[4 * n + k] = -(total + s)
        if has_s:
            out_l[5 * n + k] = total


@njit(cache=True, error_model="numpy")
def apply_gt(z_l, z_q, n, mu, has_s, out):
    """``G^T z`` into ``out`` (length 12 n, + 1 with ``s``)."""
    nv = 12 * n
    out[:] = 0.0
    for c in range(4 * n):
        out[3 * c] -= z_q[c, 1]
        out[3 * c + 1] -= z_q[c, 2]
        out[3 * c + 2] -= z_l[c] + mu * z_q[c, 0]
        if has_s:
            out[nv] -= z_l[c] + z_q[c, 0]
    for k in range(n):
        v = -z_l[4 * n + k] + (z_l[5 * n + k] if has_s else 0.0)
        for j in range(4):
            out[12 * k + 3 * j + 2] += v
        if has_s:
            out[nv] -= z_l[4 * n + k]


@njit(cache=True, error_model="numpy")
def nt_scaling(s_l, z_l, s_q, z_q, w_l, lam_l, w_q, wi_q, lam_q) -> bool:
    """Nesterov-Todd scaling at ``(s, z)``: ``W`` (``w_l`` diagonal, ``w_q`` 3 x 3 per
    cone, ``wi_q`` its inverse) with ``W z = W^-1 s = lambda``; False off the cone."""
    for i in range(s_l.shape[0]):
        if not (s_l[i] > 0.0 and z_l[i] > 0.0):
            return False
        w_l[i] = math.sqrt(s_l[i] / z_l[i])
        lam_l[i] = math.sqrt(s_l[i] * z_l[i])
    for c in range(s_q.shape[0]):
        s0, s1, s2 = s_q[c, 0], s_q[c, 1], s_q[c, 2]
        z0, z1, z2 = z_q[c, 0], z_q[c, 1], z_q[c, 2]
        ns_ = math.hypot(s1, s2)
        nz_ = math.hypot(z1, z2)
        ds_ = (s0 - ns_) * (s0 + ns_)
        dz_ = (z0 - nz_) * (z0 + nz_)
        if not (s0 > ns_ and z0 > nz_ and ds_ > 0.0 and dz_ > 0.0):
            return False
        rs, rz = math.sqrt(ds_), math.sqrt(dz_)
        a0, a1, a2 = s0 / rs, s1 / rs, s2 / rs
        b0, b1, b2 = z0 / rz, z1 / rz, z2 / rz
        gamma = math.sqrt(0.5 * (1.0 + a0 * b0 + a1 * b1 + a2 * b2))
        w0, w1, w2 = (a0 + b0) / (2 * gamma), (a1 - b1) / (2 * gamma), (a2 - b2) / (2 * gamma)
        beta = math.sqrt(rs / rz)
        f = 1.0 / (1.0 + w0)
        for inv in range(2):
            m = w_q if inv == 0 else wi_q
            sc = beta if inv == 0 else 1.0 / beta
            sg = 1.0 if inv == 0 else -1.0
            m[c, 0, 0] = sc * w0
            m[c, 0, 1] = m[c, 1, 0] = sg * sc * w1
            m[c, 0, 2] = m[c, 2, 0] = sg * sc * w2
            m[c, 1, 1] = sc * (1.0 + w1 * w1 * f)
            m[c, 2, 2] = sc * (1.0 + w2 * w2 * f)
            m[c, 1, 2] = m[c, 2, 1] = sc * w1 * w2 * f
        for i in range(3):
            lam_q[c, i] = w_q[c, i, 0] * z0 + w_q[c, i, 1] * z1 + w_q[c, i, 2] * z2
    return True


@njit(cache=True, error_model="numpy")
def cholesky_solve(a, m, r):
    """``r <- A^-1 r`` with the factor of :func:`grfdist.kernels.active_set.cholesky`
    (``r`` length ``m``)."""
    _triangular(a, r, m, False)
    _triangular(a, r, m, True)


@njit(cache=True, error_model="numpy")
def lu_factor(a, piv, m) -> bool:
    """In-place LU with partial pivoting of the ``m`` x ``m`` matrix ``a``."""
    scale = 0.0
    for i in range(m):
        for j in range(m):
            scale = max(scale, abs(a[i, j]))
    for j in range(m):
        p = j
        for i in range(j + 1, m):
            if abs(a[i, j]) > abs(a[p, j]):
                p = i
        piv[j] = p
        if not abs(a[p, j]) > 1e-14 * scale:
            return False
        if p != j:
            for col in range(m):
                a[j, col], a[p, col] = a[p, col], a[j, col]
        for i in range(j + 1, m):
            a[i, j] /= a[j, j]
            for col in range(j + 1, m):
                a[i, col] -= a[i, j] * a[j, col]
    return True


@njit(cache=True, error_model="numpy")
def lu_solve(a, piv, m, r):
    """``r <- A^-1 r`` with the factor of :func:`lu_factor`."""
    for j in range(m):
        p = piv[j]
        if p != j:
            r[j], r[p] = r[p], r[j]
    for j in range(m):
        for i in range(j + 1, m):
            r[i] -= a[i, j] * r[j]
    for j in range(m - 1, -1, -1):
        for col in range(j + 1, m):
            r[j] -= a[j, col] * r[col]
        r[j] /= a[j, j]


@njit(cache=True, error_model="numpy")
def kkt_factor(n, mu, has_s, P, E, d_l, wi2_q, H, C, V, M, piv) -> bool:
    """Factor the Newton system with ``W^-2`` (``d_l`` diagonal, ``wi2_q`` per cone):
    the contact blocks ``H_k`` (Cholesky), ``V_k = H_k^-1 C_k`` with ``C_k`` the columns
    of ``s`` and of ``E^T`` on contact k, and the LU of the bordered matrix ``M``."""
    ns = 1 if has_s else 0
    nb = ns + 6
    pi = (1, 2, 0)
    M[:, :] = 0.0
    hss = 0.0
    for k in range(n):
        H[k, :, :] = P[k]
        C[k, :, :] = 0.0
        for j in range(4):
            c = 4 * k + j
            cf = (1.0, 1.0, mu)
            for a in range(3):
                for b in range(3):
                    H[k, 3 * j + a, 3 * j + b] += cf[a] * cf[b] * wi2_q[c, pi[a], pi[b]]
                if has_s:
                    C[k, 3 * j + a, 0] += cf[a] * wi2_q[c, pi[a], 0]
            H[k, 3 * j + 2, 3 * j + 2] += d_l[c]
            if has_s:
                C[k, 3 * j + 2, 0] += d_l[c] + d_l[4 * n + k]
                hss += wi2_q[c, 0, 0] + d_l[c]
        for v in range(12):
            H[k, v, v] += REGULARIZATION
        dk = d_l[4 * n + k] + (d_l[5 * n + k] if has_s else 0.0)
        for a in range(4):
            for b in range(4):
                H[k, 3 * a + 2, 3 * b + 2] += dk
        if has_s:
            hss += d_l[4 * n + k]
        for i in range(6):
            for v in range(12):
                C[k, v, ns + i] = E[i, 12 * k + v]
        if not cholesky(H[k], 12, PIVOT, True):
            return False
        for col in range(nb):
            for v in range(12):
                V[k, v, col] = C[k, v, col]
            cholesky_solve(H[k], 12, V[k, :, col])
        for a in range(nb):
            for b in range(nb):
                acc = 0.0
                for v in range(12):
                    acc += C[k, v, a] * V[k, v, b]
                M[a, b] -= acc
    if has_s:
        M[0, 0] += hss + REGULARIZATION
    for i in range(ns, nb):
        M[i, i] -= REGULARIZATION
    return lu_factor(M, piv, nb)


@njit(cache=True, error_model="numpy")
def kkt_solve(n, has_s, H, C, V, M, piv, rx, ry, dx, dy, u, t):
    """Solve ``[H E^T; E 0] (dx, dy) = (rx, ry)`` with the factors of :func:`kkt_factor`."""
    ns = 1 if has_s else 0
    nb = ns + 6
    nv = 12 * n
    if has_s:
        u[0] = rx[nv]
    for i in range(6):
        u[ns + i] = ry[i]
    for k in range(n):
        for v in range(12):
            t[v] = rx[12 * k + v]
        cholesky_solve(H[k], 12, t)
        for v in range(12):
            dx[12 * k + v] = t[v]
        for a in range(nb):
            acc = 0.0
            for v in range(12):
                acc += C[k, v, a] * t[v]
            u[a] -= acc
    lu_solve(M, piv, nb, u)
    for k in range(n):
        for v in range(12):
            acc = 0.0
            for a in range(nb):
                acc += V[k, v, a] * u[a]
            dx[12 * k + v] -= acc
    if has_s:
        dx[nv] = u[0]
    for i in range(6):
        dy[i] = u[ns + i]


@njit(cache=True, error_model="numpy")
def jordan_div(lam_l, lam_q, r_l, r_q, out_l, out_q):
    """``u`` with ``lambda o u = r`` (the inverse of the Jordan product)."""
    for i in range(lam_l.shape[0]):
        out_l[i] = r_l[i] / lam_l[i]
    for c in range(lam_q.shape[0]):
        l0, l1, l2 = lam_q[c, 0], lam_q[c, 1], lam_q[c, 2]
        det = (l0 - math.hypot(l1, l2)) * (l0 + math.hypot(l1, l2))
        u0 = (l0 * r_q[c, 0] - l1 * r_q[c, 1] - l2 * r_q[c, 2]) / det
        out_q[c, 0] = u0
        out_q[c, 1] = (r_q[c, 1] - u0 * l1) / l0
        out_q[c, 2] = (r_q[c, 2] - u0 * l2) / l0


@njit(cache=True, error_model="numpy")
def max_step(lam_l, lam_q, d_l, d_q) -> float:
    """Largest ``alpha`` (at most 1e30) with ``lambda + alpha d`` in the cone."""
    alpha = 1e30
    for i in range(lam_l.shape[0]):
        if d_l[i] < 0.0:
            alpha = min(alpha, -lam_l[i] / d_l[i])
    for c in range(lam_q.shape[0]):
        l0, l1, l2 = lam_q[c, 0], lam_q[c, 1], lam_q[c, 2]
        e0, e1, e2 = d_q[c, 0], d_q[c, 1], d_q[c, 2]
        qa = e0 * e0 - e1 * e1 - e2 * e2
        qb = l0 * e0 - l1 * e1 - l2 * e2
        qc = (l0 - math.hypot(l1, l2)) * (l0 + math.hypot(l1, l2))
        disc = qb * qb - qa * qc
        if qa == 0.0:
            if qb < 0.0:
                alpha = min(alpha, -qc / (2.0 * qb))
            continue
        if disc < 0.0:
            continue
        root = -qb - math.copysign(math.sqrt(disc), qb)
        for r in (root / qa, qc / root if root != 0.0 else 1e30):
            if r > 0.0:
                alpha = min(alpha, r)
    return alpha


@njit(cache=True, error_model="numpy")
def shift_into_cone(u_l, u_q):
    """``u + (1 + a) e`` where ``a = -min eigenvalue(u) >= 0``, else ``u`` unchanged."""
    a = -1e300
    for i in range(u_l.shape[0]):
        a = max(a, -u_l[i])
    for c in range(u_q.shape[0]):
        a = max(a, math.hypot(u_q[c, 1], u_q[c, 2]) - u_q[c, 0])
    if a >= 0.0:
        for i in range(u_l.shape[0]):
            u_l[i] += 1.0 + a
        for c in range(u_q.shape[0]):
            u_q[c, 0] += 1.0 + a


@njit(cache=True, error_model="numpy")
def combined_rhs(lam_l, lam_q, as_l, as_q, az_l, az_q, sigma_mu, r_l, r_q):
    """``-lambda o lambda - ds~ o dz~ + sigma mu e`` of the affine scaled directions."""
    for i in range(lam_l.shape[0]):
        r_l[i] = -lam_l[i] * lam_l[i] - as_l[i] * az_l[i] + sigma_mu
    for c in range(lam_q.shape[0]):
        l0, l1, l2 = lam_q[c, 0], lam_q[c, 1], lam_q[c, 2]
        a0, a1, a2 = as_q[c, 0], as_q[c, 1], as_q[c, 2]
        b0, b1, b2 = az_q[c, 0], az_q[c, 1], az_q[c, 2]
        r_q[c, 0] = -(l0 * l0 + l1 * l1 + l2 * l2) - (a0 * b0 + a1 * b1 + a2 * b2) + sigma_mu
        r_q[c, 1] = -2.0 * l0 * l1 - (a0 * b1 + b0 * a1)
        r_q[c, 2] = -2.0 * l0 * l2 - (a0 * b2 + b0 * a2)


@njit(cache=True, error_model="numpy")
def duality_gap(s_l, z_l, s_q, z_q) -> float:
    """``s . z`` over every cone."""
    gap = 0.0
    for i in range(s_l.shape[0]):
        gap += s_l[i] * z_l[i]
    for c in range(s_q.shape[0]):
        gap += s_q[c, 0] * z_q[c, 0] + s_q[c, 1] * z_q[c, 1] + s_q[c, 2] * z_q[c, 2]
    return gap
