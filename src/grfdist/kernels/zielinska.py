"""Compiled per-sample ``zielinska_trojnacki``
(:mod:`grfdist.strategies.zielinska_trojnacki`): the single-support split at the sole's
ZMP, the seed paper's double-support shares and CoPs (eqs. 7, 9-11, 14), the optional yaw
share, ``mark_inadmissible``, the least-norm substitute of double support on a tilted
sole and the contract of :meth:`grfdist.Strategy.solve`, on one sample's arrays."""

from __future__ import annotations

import math

from numba import njit

from .contract import OK, SINGULAR, at_centres, finish, scratch
from .inlining import in_batch
from .kajita import ankle_points, segment_share
from .least_norm import rule_start


@njit(cache=True, inline=in_batch)
def single_cop(F, M, pos, nrm, flat, k, f, p) -> None:
    """The whole demand on contact k at the ZMP of its sole's plane."""
    for i in range(3):
        f[k, i] = F[i]
    if flat:
        z = pos[k, 2]
        p[k, 0], p[k, 1], p[k, 2] = (z * F[0] - M[1]) / F[2], (M[0] + z * F[1]) / F[2], z
        return
    n0, n1, n2 = nrm[k, 0], nrm[k, 1], nrm[k, 2]
    fn = n0 * F[0] + n1 * F[1] + n2 * F[2]
    no = n0 * pos[k, 0] + n1 * pos[k, 1] + n2 * pos[k, 2]
    p[k, 0] = ((n1 * M[2] - n2 * M[1]) + no * F[0]) / fn
    p[k, 1] = ((n2 * M[0] - n0 * M[2]) + no * F[1]) / fn
    p[k, 2] = ((n0 * M[1] - n1 * M[0]) + no * F[2]) / fn


@njit(cache=True, inline=in_batch)
def _double(F, M, pos, R, flat, offset, min_lat, min_share, f, p, ankle) -> bool:
    """Eqs. (7), (9)-(11), (14) of a double-support sample (``ankle`` (2, 3) receives the
    ankle points); True where singular."""
    ankle_points(pos, R, flat, offset, ankle)
    psi = math.atan2(R[0, 1, 0] + R[1, 1, 0], R[0, 0, 0] + R[1, 0, 0])
    lx, ly = -math.sin(psi), math.cos(psi)
    zm = (pos[0, 2] + pos[1, 2]) / 2.0
    zx, zy = (zm * F[0] - M[1]) / F[2], (M[0] + zm * F[1]) / F[2]
    y0, y1 = ankle[0, 0] * lx + ankle[0, 1] * ly, ankle[1, 0] * lx + ankle[1, 1] * ly
    separation = y0 - y1
    in_line = abs(separation) < min_lat
    if in_line:
        s1 = segment_share(ankle[0, 0], ankle[0, 1], ankle[1, 0], ankle[1, 1], zx, zy)
    else:
        s1 = ((zx * lx + zy * ly) - y1) / separation
    shares = (s1, 1.0 - s1)
    for k in range(2):
        for i in range(3):
            f[k, i] = shares[k] * F[i]
    qz = shares[0] * pos[0, 2] + shares[1] * pos[1, 2]
    tx, ty = (qz * F[0] - M[1]) / F[2], (M[0] + qz * F[1]) / F[2]
    mx = tx - (shares[0] * ankle[0, 0] + shares[1] * ankle[1, 0])
    my = ty - (shares[0] * ankle[0, 1] + shares[1] * ankle[1, 1])
    vanishing = (abs(shares[0]) < min_share, abs(shares[1]) < min_share)
    for k in range(2):
        portion = 0.0 if vanishing[k] else (1.0 if vanishing[1 - k] else 0.5)
        scale = portion / (1.0 if vanishing[k] else shares[k])
        p[k, 0], p[k, 1], p[k, 2] = ankle[k, 0] + scale * mx, ankle[k, 1] + scale * my, pos[k, 2]
    return in_line or vanishing[0] or vanishing[1]


@njit(cache=True, inline=in_batch)
def zielinska_split(com, acc, pos, sup, L, R, c, out, work, checked) -> int:
    """Status of a two-contact sample, or a negative code (:mod:`.contract`). ``c``: the
    constants ``(mass, gravity, yaw_moment, min_lateral_separation, min_share, size,
    half_length (2), half_width (2), friction (2), ankle_offset (2 x 3))``; ``out`` (3, 2,
    3): forces, CoPs, free moments; ``work`` the scratch (:func:`.contract.scratch`); ``checked`` as in
    :func:`.contract.sample_start`."""
    mass, g, yaw_moment, min_lat, min_share, size = c[0], c[1], c[2], c[3], c[4], c[5]
    hl, hw, mu, offset = c[6:8], c[8:10], c[10:12], c[12:18].reshape((2, 3))
    f, p, m = out[0], out[1], out[2]
    flat, status, nrm, F, M, rest = rule_start(com, acc, pos, sup, L, R, out, mass, g, work, checked)
    if flat < 0:
        return flat
    if status == OK:  # else outside the rule: the least-norm substitute
        at_centres(pos, out)
        if sup[0] and sup[1]:
            if _double(F, M, pos, R, flat == 1, offset, min_lat, min_share, f, p, rest[:6].reshape((2, 3))):
                status = SINGULAR
        else:
            single_cop(F, M, pos, nrm, flat == 1, 0 if sup[0] else 1, f, p)
        if yaw_moment != 0.0:
            missing = M[2] - ((p[0, 0] * f[0, 1] - p[0, 1] * f[0, 0]) + (p[1, 0] * f[1, 1] - p[1, 1] * f[1, 0]))
            for k in range(2):
                m[k, 2] = f[k, 2] / F[2] * missing
    return finish(status, mass * g, size, F, M, com, pos, sup, R, nrm, flat == 1, hl, hw, mu, out)


@njit(cache=True, inline=in_batch)
def zielinska_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`zielinska_split` of one sample (its own scratch)."""
    return zielinska_split(com, acc, pos, sup, L, R, c, out, scratch(pos.shape[0]), False)


@njit(cache=True, nogil=True)
def zielinska_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`zielinska_split` of every sample t of (T, ...) arrays of a built Problem, one
    scratch for all."""
    work = scratch(pos.shape[1])
    for t in range(com.shape[0]):
        status[t] = zielinska_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], work, True)
