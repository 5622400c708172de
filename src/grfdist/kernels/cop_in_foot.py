"""Compiled per-sample ``cop_in_foot`` (hard equilibrium, :mod:`grfdist.strategies.cop_in_foot`):
its Hessian ``ankle_torque_weight J'J + pressure_ratio_weight r r' + wrench_weight I`` over
the world-frame centre wrenches (J the in-plane ankle torques in each sole frame, r the
pressure-ratio row of two feet) and the dense active-set solve of :mod:`.active_set`."""

from __future__ import annotations

from numba import njit

from .active_set import active_set, qp_rows, qp_scratch, write_wrenches
from .contract import DECLINE, body_side, carve, check_inputs, sample_demand, scratch
from .inlining import in_batch
from .kajita import ankle_points, segment_share


@njit(cache=True, inline=in_batch)
def _hessian(pos, R, ankle, index, ns, wa, wp, ww, F, M, P, rest) -> None:
    """The Hessian of the objective into ``P[:6 ns, :6 ns]`` (``rest``: 24 floats of
    scratch)."""
    nv = 6 * ns
    P[:nv, :nv] = 0.0
    J = rest[:12].reshape((2, 6))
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
        r = rest[12:24]
        r[:] = 0.0
        for i in range(3):
            r[i] = (1.0 - s) * R[k0, i, 2]
            r[6 + i] = -s * R[k1, i, 2]
        for u in range(12):
            for v in range(12):
                P[u, v] += wp * r[u] * r[v]
    for u in range(nv):
        P[u, u] += ww


@njit(cache=True, inline=in_batch)
def cop_in_foot_split(com, acc, pos, sup, L, R, c, out, state, work, qp, checked) -> int:
    """Status of a two-contact sample, or a negative code (:mod:`.contract`). ``c``: the
    constants ``(mass, gravity, ankle_torque_weight, pressure_ratio_weight, wrench_weight,
    size, min_normal_force, cop_margin, half_length (2), half_width (2), friction (2),
    ankle_offset (2 x 3))``; ``work`` and ``qp`` the scratch of :func:`.contract.scratch`
    and :func:`.active_set.qp_scratch`, ``checked`` as in :func:`.contract.sample_start`."""
    if not checked:
        code = check_inputs(com, acc, pos, sup, L, R, out)
        if code < 0:
            return code
    mass, g, wa, wp, ww, size, min_normal, margin = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]
    mu, offset = c[12:14], c[14:20].reshape((2, 3))
    nrm, F, M, rest = carve(work, 2)
    hl, hw, ankle = rest[:2], rest[2:4], rest[4:10].reshape((2, 3))
    for k in range(2):  # the soles shrunk by the margin
        hl[k], hw[k] = c[8 + k] - margin, c[10 + k] - margin
    flat = sample_demand(mass, g, com, acc, L, R, sup, nrm, F, M, checked)
    if flat < 0 or not (checked or body_side(com, pos, sup, nrm)):
        return DECLINE
    G, h, A, b, P, x, index = qp[0], qp[1], qp[2], qp[3], qp[4], qp[5], qp[11]
    ns = qp_rows(pos, R, sup, mu, hl, hw, min_normal, G, h, A, b, F, M, index, qp[12])
    _hessian(pos, R, ankle_points(pos, R, flat == 1, offset, ankle), index, ns, wa, wp, ww, F, M, P, rest[10:])
    if not active_set(A, b, G, h, P, 6 * ns, 17 * ns, x, 1e-9 * F[2], state, True, qp):
        return DECLINE
    return write_wrenches(x, index, ns, pos, nrm, flat == 1, mass * g, size, F, M, com, sup, out, rest[10:])


@njit(cache=True, inline=in_batch)
def cop_in_foot_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`cop_in_foot_split` of one sample (its own scratch)."""
    return cop_in_foot_split(com, acc, pos, sup, L, R, c, out, state, scratch(2), qp_scratch(2), False)


@njit(cache=True, nogil=True)
def cop_in_foot_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`cop_in_foot_split` of every sample t of (T, ...) arrays of a built Problem,
    one scratch for all."""
    work, qp = scratch(2), qp_scratch(2)
    for t in range(com.shape[0]):
        status[t] = cop_in_foot_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], state, work, qp, True)
