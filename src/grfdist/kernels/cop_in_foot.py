"""Compiled per-sample ``cop_in_foot`` (hard equilibrium, :mod:`grfdist.strategies.cop_in_foot`):
its Hessian ``ankle_torque_weight J'J + pressure_ratio_weight r r' + wrench_weight I`` over
the world-frame centre wrenches (J the in-plane ankle torques in each sole frame, r the
pressure-ratio row of two feet) and the dense active-set solve of :mod:`.active_set`."""

from __future__ import annotations

import numpy as np
from numba import njit

from .active_set import active_set, qp_rows, write_wrenches
from .contract import DECLINE, body_side, check_inputs, sample_demand
from .kajita import ankle_points, segment_share


@njit(cache=True)
def _hessian(pos, R, ankle, index, ns, wa, wp, ww, F, M):
    """The Hessian ``P`` (6 ns, 6 ns) of the objective."""
    nv = 6 * ns
    P = np.zeros((nv, nv))
    J = np.zeros((2, 6))
    for j in range(ns):
        k = index[j]
        lx, ly, lz = pos[k, 0] - ankle[k, 0], pos[k, 1] - ankle[k, 1], pos[k, 2] - ankle[k, 2]
        for t in range(2):  # tangent t of the sole: (t . (lever x f + tau))
            ax, ay, az = R[k, 0, t], R[k, 1, t], R[k, 2, t]
            # t . (l x f) = f . (t x l)
            J[t, 0], J[t, 1], J[t, 2] = ay * lz - az * ly, az * lx - ax * lz, ax * ly - ay * lx
            J[t, 3], J[t, 4], J[t, 5] = ax, ay, az
        for u in range(6):
            for v in range(6):
                P[6 * j + u, 6 * j + v] += wa * (J[0, u] * J[0, v] + J[1, u] * J[1, v])
    if ns == 2:
        k0, k1 = index[0], index[1]
        z = (pos[k0, 2] + pos[k1, 2]) / 2.0
        zx, zy = (z * F[0] - M[1]) / F[2], (M[0] + z * F[1]) / F[2]
        s = segment_share(ankle[k0, 0], ankle[k0, 1], ankle[k1, 0], ankle[k1, 1], zx, zy)
        r = np.zeros(12)
        for i in range(3):
            r[i] = (1.0 - s) * R[k0, i, 2]
            r[6 + i] = -s * R[k1, i, 2]
        for u in range(12):
            for v in range(12):
                P[u, v] += wp * r[u] * r[v]
    for u in range(nv):
        P[u, u] += ww
    return P


@njit(cache=True)
def cop_in_foot_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """Status of a two-contact sample, or a negative code (:mod:`.contract`). ``c``: the
    constants ``(mass, gravity, ankle_torque_weight, pressure_ratio_weight, wrench_weight,
    size, min_normal_force, cop_margin, half_length (2), half_width (2), friction (2),
    ankle_offset (2 x 3))``."""
    code = check_inputs(com, acc, pos, sup, L, R, out)
    if code < 0:
        return code
    mass, g, wa, wp, ww, size, min_normal, margin = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
    hl, hw, mu, offset = c[8:10] - margin, c[10:12] - margin, c[12:14], c[14:20].reshape((2, 3))
    nrm, F, M = np.empty((2, 3)), np.empty(3), np.empty(3)
    flat = sample_demand(mass, g, com, acc, L, R, sup, nrm, F, M)
    if flat < 0 or not body_side(com, pos, sup, nrm):
        return DECLINE
    G, h = np.empty((34, 12)), np.empty(34)
    A, b = np.empty((6, 12)), np.empty(6)
    index = np.empty(2, np.int64)
    ns = qp_rows(pos, R, sup, mu, hl, hw, min_normal, G, h, A, b, F, M, index)
    P = _hessian(pos, R, ankle_points(pos, R, flat == 1, offset), index, ns, wa, wp, ww, F, M)
    x = np.empty(6 * ns)
    if not active_set(A, b, G, h, P, 6 * ns, 17 * ns, x, 1e-9 * F[2], state, True):
        return DECLINE
    return write_wrenches(x, index, ns, pos, nrm, flat == 1, mass * g, size, F, M, com, sup, out)


@njit(cache=True, nogil=True)
def cop_in_foot_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`cop_in_foot_sample` of every sample t of (T, ...) arrays."""
    for t in range(com.shape[0]):
        status[t] = cop_in_foot_sample(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], state)
