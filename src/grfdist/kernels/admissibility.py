"""Compiled admissibility of one sample's split: the limits of
:func:`grfdist.sole.admissibility` (unilateral, CoP in the sole, friction) and the last
test of :meth:`grfdist.Strategy.solve`, the corner-cone test of each contact's whole
wrench (:func:`grfdist.sole.corner_cone_membership`). Arrays as in :mod:`.contract`."""

from __future__ import annotations

import math

from numba import njit

from .corner_split import corner_split_verdict
from .inlining import in_batch

OK, INADMISSIBLE = 0, 1  # grfdist.Status codes
#: a kernel's code for an ``ok`` sample whose corner-cone test needs the second-order-cone
#: solve (see :mod:`.contract`'s codes)
UNSURE = -101


@njit(cache=True, inline=in_batch)
def _normal_tangential(f, nrm, flat, k):
    if flat:
        return f[k, 2], math.hypot(f[k, 0], f[k, 1])
    fn = f[k, 0] * nrm[k, 0] + f[k, 1] * nrm[k, 1] + f[k, 2] * nrm[k, 2]
    t0, t1, t2 = f[k, 0] - fn * nrm[k, 0], f[k, 1] - fn * nrm[k, 1], f[k, 2] - fn * nrm[k, 2]
    return fn, math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)


@njit(cache=True, inline=in_batch)
def _margin(pos, R, flat, hl, hw, p, k) -> float:
    """:func:`grfdist.sole.cop_margin` of contact k's CoP ``p[k]``."""
    if flat:
        dx, dy = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1]
        c, s = R[k, 0, 0], R[k, 1, 0]
        u, v = c * dx + s * dy, -s * dx + c * dy
    else:
        d0, d1, d2 = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1], p[k, 2] - pos[k, 2]
        u = R[k, 0, 0] * d0 + R[k, 1, 0] * d1 + R[k, 2, 0] * d2
        v = R[k, 0, 1] * d0 + R[k, 1, 1] * d1 + R[k, 2, 1] * d2
    du, dv = abs(u) - hl[k], abs(v) - hw[k]
    if du <= 0 and dv <= 0:
        return min(-du, -dv)
    return -math.hypot(max(du, 0.0), max(dv, 0.0))


@njit(cache=True, inline=in_batch)
def admissible(pos, sup, R, nrm, flat, hl, hw, mu, f, p) -> bool:
    """:func:`grfdist.sole.admissibility` of the sample (default tolerances)."""
    for k in range(pos.shape[0]):
        if not sup[k]:
            continue
        fn, ft = _normal_tangential(f, nrm, flat, k)
        if not fn >= -1e-6:
            return False
        margin = _margin(pos, R, flat, hl, hw, p, k)
        if not (margin >= -1e-6 or -margin * abs(fn) <= 1e-6):
            return False
        if not ft <= mu[k] * (1.0 + 1e-6) * abs(fn) + 1e-6:
            return False
    return True


@njit(cache=True)
def cone_rows(w0, w1, w2, w3, w4, w5, mu, x, y) -> float:
    """Largest row of :func:`grfdist.wrench_cone.sole_wrench_cone` (coefficient ``mu``,
    half sizes ``x``, ``y``) at the sole-frame centre wrench ``w``."""
    worst = max(w0 - mu * w2, -w0 - mu * w2, w1 - mu * w2, -w1 - mu * w2,
                w3 - y * w2, -w3 - y * w2, w4 - x * w2, -w4 - x * w2)
    for side in (-1.0, 1.0):
        for s1 in (1.0, -1.0):
            for s2 in (1.0, -1.0):
                row = (s1 * y * w0 + s2 * x * w1 + s1 * side * mu * w3 + s2 * side * mu * w4
                       - mu * (x + y) * w2 + side * w5)
                worst = max(worst, row)
    return worst


@njit(cache=True, inline=in_batch)
def final_verdict(status, pos, sup, R, nrm, flat, hl, hw, mu, f, p, m, checked=False) -> int:
    """The last test of :meth:`grfdist.Strategy.solve` on an ``ok`` sample: the limits of
    :func:`admissible` at the final CoPs (skipped when ``checked``: the caller found them
    met at these forces and CoPs) and the corner-cone test of the whole wrench, yaw
    moment included (:func:`grfdist.sole.corner_cone_membership`, default tolerances);
    returns the status, or UNSURE where only its second-order-cone solve can tell."""
    if status != OK:
        return status
    if not checked and not admissible(pos, sup, R, nrm, flat, hl, hw, mu, f, p):
        return INADMISSIBLE
    unsure = False
    for k in range(pos.shape[0]):
        if not sup[k]:
            continue
        lx, ly, lz = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1], p[k, 2] - pos[k, 2]
        c0 = m[k, 0] + (ly * f[k, 2] - lz * f[k, 1])
        c1 = m[k, 1] + (lz * f[k, 0] - lx * f[k, 2])
        c2 = m[k, 2] + (lx * f[k, 1] - ly * f[k, 0])
        if (math.sqrt(f[k, 0] * f[k, 0] + f[k, 1] * f[k, 1] + f[k, 2] * f[k, 2]) <= 1e-6
                and math.sqrt(c0 * c0 + c1 * c1 + c2 * c2) <= 1e-6):
            continue  # a rounding-size wrench passes
        w0 = R[k, 0, 0] * f[k, 0] + R[k, 1, 0] * f[k, 1] + R[k, 2, 0] * f[k, 2]
        w1 = R[k, 0, 1] * f[k, 0] + R[k, 1, 1] * f[k, 1] + R[k, 2, 1] * f[k, 2]
        w2 = R[k, 0, 2] * f[k, 0] + R[k, 1, 2] * f[k, 1] + R[k, 2, 2] * f[k, 2]
        w3 = R[k, 0, 0] * c0 + R[k, 1, 0] * c1 + R[k, 2, 0] * c2
        w4 = R[k, 0, 1] * c0 + R[k, 1, 1] * c1 + R[k, 2, 1] * c2
        w5 = R[k, 0, 2] * c0 + R[k, 1, 2] * c1 + R[k, 2, 2] * c2
        coefficient = mu[k] * (1.0 + 1e-6)
        if cone_rows(w0, w1, w2, w3, w4, w5, coefficient / math.sqrt(2.0), hl[k], hw[k]) <= 1e-6:
            continue  # inside the inner pyramid, so inside the outer one
        if cone_rows(w0, w1, w2, w3, w4, w5, coefficient, hl[k], hw[k]) > 1e-6:
            return INADMISSIBLE
        verdict = corner_split_verdict(w0, w1, w2, w3, w4, w5, coefficient, hl[k], hw[k])
        if verdict < 0:
            return INADMISSIBLE
        if verdict == 0:
            unsure = True
    return UNSURE if unsure else OK
