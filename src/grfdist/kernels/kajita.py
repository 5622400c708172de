"""Compiled per-sample ``kajita_ratio`` (:mod:`grfdist.strategies.kajita_ratio`): the
closest points of the two soles, the ratio, the ankle wrenches written as CoPs,
``mark_inadmissible``, the least-norm substitute of double support on a tilted sole and
the contract of :meth:`grfdist.Strategy.solve`, on one sample's arrays."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contract import OK, SINGULAR, cop_from_centre, finish, scratch
from .inlining import in_batch
from .least_norm import rule_start

_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])


@njit(cache=True, inline=in_batch)
def _corners(pos, R, hl, hw, k, out) -> None:
    """The (4, 2) horizontal corners of sole k (:func:`grfdist.sole.sole_corners`) into
    ``out``."""
    for v in range(4):
        u, w = _SIGNS[v, 0] * hl[k], _SIGNS[v, 1] * hw[k]
        out[v, 0] = pos[k, 0] + (u * R[k, 0, 0] + w * R[k, 0, 1])
        out[v, 1] = pos[k, 1] + (u * R[k, 1, 0] + w * R[k, 1, 1])


@njit(cache=True, inline=in_batch)
def _nearest(vertices, poly, near, vertex_first):
    """Vertex-edge pairs of :func:`grfdist.strategies.kajita_ratio.closest_points`, in
    its order; updates ``near``: the squared distance, then the two points."""
    for v in range(4):
        for e in range(4):
            e1 = (e + 1) % 4
            ex, ey = poly[e1, 0] - poly[e, 0], poly[e1, 1] - poly[e, 1]
            rx, ry = vertices[v, 0] - poly[e, 0], vertices[v, 1] - poly[e, 1]
            length2 = ex * ex + ey * ey
            u = min(max((rx * ex + ry * ey) / (length2 if length2 > 0 else 1.0), 0.0), 1.0)
            fx, fy = poly[e, 0] + u * ex, poly[e, 1] + u * ey
            gx, gy = vertices[v, 0] - fx, vertices[v, 1] - fy
            d2 = gx * gx + gy * gy
            if d2 < near[0]:
                near[0] = d2
                if vertex_first:
                    near[1], near[2], near[3], near[4] = vertices[v, 0], vertices[v, 1], fx, fy
                else:
                    near[1], near[2], near[3], near[4] = fx, fy, vertices[v, 0], vertices[v, 1]


@njit(cache=True, inline=in_batch)
def _overlapping(a, b) -> bool:
    """Separating-axis test of two convex quadrilaterals."""
    for poly in (a, b):
        for e in range(4):
            e1 = (e + 1) % 4
            nx, ny = -(poly[e1, 1] - poly[e, 1]), poly[e1, 0] - poly[e, 0]
            amin = bmin = np.inf
            amax = bmax = -np.inf
            for v in range(4):
                pa = nx * a[v, 0] + ny * a[v, 1]
                pb = nx * b[v, 0] + ny * b[v, 1]
                amin, amax = min(amin, pa), max(amax, pa)
                bmin, bmax = min(bmin, pb), max(bmax, pb)
            if amin > bmax or bmin > amax:
                return False
    return True


@njit(cache=True, inline=in_batch)
def segment_share(a1x, a1y, a2x, a2y, px, py) -> float:
    """:func:`grfdist.strategies.closed_form.segment_share` of one point."""
    ux, uy = a1x - a2x, a1y - a2y
    length2 = ux * ux + uy * uy
    if not length2 > 0:
        return 0.5
    return min(max(((px - a2x) * ux + (py - a2y) * uy) / length2, 0.0), 1.0)


@njit(cache=True, inline=in_batch)
def _alpha(F, M, pos, R, hl, hw, min_sep, rest):
    """``(alpha, touching)`` of a double-support sample (``rest``: 21 floats of scratch)."""
    corners = rest[:16].reshape((2, 4, 2))
    _corners(pos, R, hl, hw, 0, corners[0])
    _corners(pos, R, hl, hw, 1, corners[1])
    a, b = corners[0], corners[1]
    near = rest[16:21]
    near[:] = np.inf
    _nearest(a, b, near, True)
    _nearest(b, a, near, False)
    distance = 0.0 if _overlapping(a, b) else math.sqrt(near[0])
    z = (pos[0, 2] + pos[1, 2]) / 2.0
    zx, zy = (z * F[0] - M[1]) / F[2], (M[0] + z * F[1]) / F[2]
    if distance < min_sep:
        return segment_share(pos[1, 0], pos[1, 1], pos[0, 0], pos[0, 1], zx, zy), True
    return segment_share(near[3], near[4], near[1], near[2], zx, zy), False


@njit(cache=True, inline=in_batch)
def ankle_points(pos, R, flat, offset, ankle):
    """The (N, 3) ankle points ``o_k + R_k offset_k`` (:attr:`grfdist.Problem.ankle_points`)
    into ``ankle``; returns it."""
    n = pos.shape[0]
    for k in range(n):
        ox, oy, oz = offset[k, 0], offset[k, 1], offset[k, 2]
        if flat:
            c, s = R[k, 0, 0], R[k, 1, 0]
            ankle[k, 0], ankle[k, 1], ankle[k, 2] = pos[k, 0] + (c * ox - s * oy), pos[k, 1] + (s * ox + c * oy), \
                pos[k, 2] + oz
        else:
            for i in range(3):
                ankle[k, i] = pos[k, i] + (R[k, i, 0] * ox + R[k, i, 1] * oy + R[k, i, 2] * oz)
    return ankle


@njit(cache=True, inline=in_batch)
def ankle_split(F, M, pos, R, nrm, flat, sup, shares, offset, min_share, f, p, m, ankle) -> bool:
    """Forces ``s_k F`` and ankle moments ``s_k tau_0`` (:func:`ankle_wrenches`; ``ankle``
    (N, 3) receives the ankle points); True where a supporting contact keeps an in-plane
    free moment (status ``singular``)."""
    n = pos.shape[0]
    ankle_points(pos, R, flat, offset, ankle)
    for k in range(n):
        for i in range(3):
            f[k, i] = shares[k] * F[i]
    t0 = t1 = t2 = 0.0
    for k in range(n):
        t0 += ankle[k, 1] * f[k, 2] - ankle[k, 2] * f[k, 1]
        t1 += ankle[k, 2] * f[k, 0] - ankle[k, 0] * f[k, 2]
        t2 += ankle[k, 0] * f[k, 1] - ankle[k, 1] * f[k, 0]
    for k in range(n):  # the ankle moments, in the free moments' buffer
        m[k, 0], m[k, 1], m[k, 2] = shares[k] * (M[0] - t0), shares[k] * (M[1] - t1), shares[k] * (M[2] - t2)
    return ankle_wrenches(pos, nrm, flat, sup, ankle, min_share * F[2], f, p, m)


@njit(cache=True, inline=in_batch)
def ankle_wrenches(pos, nrm, flat, sup, ankle, threshold, f, p, m) -> bool:
    """The wrenches (``f``, ankle moments ``m``) at the ``ankle`` points written as CoPs
    ``p`` and free moments ``m`` in place
    (:func:`grfdist.strategies.closed_form.cops_from_ankle_wrenches`, the normal force
    ``threshold`` [N]; swing contacts get zero); True where a supporting contact keeps an
    in-plane free moment (status ``singular``)."""
    n = pos.shape[0]
    for k in range(n):  # the moments at the sole centres
        if not sup[k]:
            for i in range(3):
                f[k, i] = 0.0
                m[k, i] = 0.0
            continue
        lx, ly, lz = ankle[k, 0] - pos[k, 0], ankle[k, 1] - pos[k, 1], ankle[k, 2] - pos[k, 2]
        m[k, 0] = m[k, 0] + (ly * f[k, 2] - lz * f[k, 1])
        m[k, 1] = m[k, 1] + (lz * f[k, 0] - lx * f[k, 2])
        m[k, 2] = m[k, 2] + (lx * f[k, 1] - ly * f[k, 0])
    cop_from_centre(pos, f, m, threshold, nrm, flat, p, m)  # reads each centre moment before it writes
    for k in range(n):
        if not sup[k]:
            continue
        if flat:
            if m[k, 0] != 0 or m[k, 1] != 0:
                return True
            continue
        fn = f[k, 0] * nrm[k, 0] + f[k, 1] * nrm[k, 1] + f[k, 2] * nrm[k, 2]
        if fn <= threshold:  # the centre moment is kept whole: its in-plane part
            cn = m[k, 0] * nrm[k, 0] + m[k, 1] * nrm[k, 1] + m[k, 2] * nrm[k, 2]
            for i in range(3):
                if m[k, i] - cn * nrm[k, i] != 0:
                    return True
    return False


@njit(cache=True, inline=in_batch)
def kajita_split(com, acc, pos, sup, L, R, c, out, work, checked) -> int:
    """Status of a two-contact sample, or a negative code (:mod:`.contract`). ``c``: the
    constants ``(mass, gravity, min_separation, size, half_length (2), half_width (2),
    friction (2), ankle_offset (2 x 3))``; ``out`` (3, 2, 3): forces, CoPs, free moments;
    ``work`` the scratch (:func:`.contract.scratch`); ``checked`` as in
    :func:`.contract.sample_start`."""
    mass, g, min_sep, size = c[0], c[1], c[2], c[3]
    hl, hw, mu, offset = c[4:6], c[6:8], c[8:10], c[10:16].reshape((2, 3))
    f, p, m = out[0], out[1], out[2]
    flat, status, nrm, F, M, rest = rule_start(com, acc, pos, sup, L, R, out, mass, g, work, checked)
    if flat < 0:
        return flat
    if status == OK:  # else outside the rule: the least-norm substitute
        ankle, shares = rest[:6].reshape((2, 3)), rest[6:8]
        for k in range(2):
            shares[k] = 1.0 if sup[k] else 0.0
        if sup[0] and sup[1]:
            alpha, touching = _alpha(F, M, pos, R, hl, hw, min_sep, rest[8:])
            shares[0], shares[1] = 1.0 - alpha, alpha
            if touching:
                status = SINGULAR
        if ankle_split(F, M, pos, R, nrm, flat == 1, sup, shares, offset, 1e-9, f, p, m, ankle):
            status = SINGULAR
    return finish(status, mass * g, size, F, M, com, pos, sup, R, nrm, flat == 1, hl, hw, mu, out)


@njit(cache=True, inline=in_batch)
def kajita_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`kajita_split` of one sample (its own scratch)."""
    return kajita_split(com, acc, pos, sup, L, R, c, out, scratch(pos.shape[0]), False)


@njit(cache=True, nogil=True)
def kajita_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`kajita_split` of every sample t of (T, ...) arrays of a built Problem, one
    scratch for all."""
    work = scratch(pos.shape[1])
    for t in range(com.shape[0]):
        status[t] = kajita_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], work, True)
