"""The corner-split verdict on one sole-frame wrench, compiled: the twin of
:func:`grfdist.corner_split.corner_split_verdict` (same formulas and steps, one contact)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_SIGNS = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
_STEPS = 30  # grfdist.corner_split._yaw_reach's default
_SEARCH = 6  # grfdist.corner_split.SPLIT_SEARCH_STEPS
_SEARCH_STEPS = 10  # grfdist.corner_split.SEARCH_REACH_STEPS
_MARGIN = 1e-5  # grfdist.corner_split.REFUTE_MARGIN
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@njit(cache=True)
def _yaw_reach(q, reach, f0, f1, limit, steps, start, l0, l1):
    """``grfdist.corner_split._yaw_reach`` of one contact (``q`` already signed): the yaw of
    the split and its ``lambda``, after ``steps`` steps from ``(l0, l1)`` if ``start``
    else from the ``r``-weighted mean of the ``q_j``."""
    if not start:
        total_r = reach.sum()
        l0 = l1 = 0.0
        for j in range(4):
            l0 += reach[j] * q[j, 0]
            l1 += reach[j] * q[j, 1]
        l0, l1 = l0 / max(total_r, 1e-300), l1 / max(total_r, 1e-300)
    for _ in range(steps):
        s0 = s1 = sw = 0.0
        for j in range(4):
            d0, d1 = q[j, 0] - l0, q[j, 1] - l1
            wgt = reach[j] / max(math.sqrt(d0 * d0 + d1 * d1), 1e-12)
            s0 += wgt * q[j, 0]
            s1 += wgt * q[j, 1]
            sw += wgt
        l0, l1 = (s0 - f0) / max(sw, 1e-300), (s1 - f1) / max(sw, 1e-300)
    t0 = t1 = yaw = 0.0
    for j in range(4):
        d0, d1 = q[j, 0] - l0, q[j, 1] - l1
        n = max(math.sqrt(d0 * d0 + d1 * d1), 1e-12)
        t0 += reach[j] * (d0 / n)
        t1 += reach[j] * (d1 / n)
        yaw += reach[j] * (q[j, 0] * (d0 / n) + q[j, 1] * (d1 / n))
    qa = t0 * t0 + t1 * t1 - limit * limit
    qb = 2.0 * (limit * limit - (f0 * t0 + f1 * t1))
    qk = f0 * f0 + f1 * f1 - limit * limit
    den = -qb - math.sqrt(max(qb * qb - 4.0 * qa * qk, 0.0))  # the smaller root 2 qk / den
    c = min(max(2.0 * qk / den, 0.0), 1.0) * (1.0 - 1e-9) if den < 0 else 0.0
    return max(c * yaw, 0.0), l0, l1


@njit(cache=True)
def _shares(a, b, t, out) -> None:
    """The corner loads per unit ``f_n`` of the normal split ``t``."""
    for j in range(4):
        sx, sy = _SIGNS[j, 0], _SIGNS[j, 1]
        out[j] = max((1.0 + sx * a + sy * b + sx * sy * t) / 4.0, 0.0)


@njit(cache=True)
def _reach_at(q, a, b, t, mu, fn, f0, f1, share, reach, steps, start, l0, l1):
    _shares(a, b, t, share)
    for j in range(4):
        reach[j] = mu * share[j] * fn
    return _yaw_reach(q, reach, f0, f1, mu * fn, steps, start, l0, l1)


@njit(cache=True)
def corner_split_verdict(w0, w1, w2, w3, w4, w5, mu, x, y) -> int:
    """1 inside, -1 outside, 0 undecided for the centre wrench ``w`` (sole frame; half
    sizes ``x``, ``y`` [m]) against four corner cones of ``mu``."""
    if not w2 > 0:
        return -1
    px, py = -w4 / w2, w3 / w2
    a, b = px / x, py / y
    shear = math.hypot(w0, w1)
    if abs(a) > 1.0 + _MARGIN or abs(b) > 1.0 + _MARGIN or shear > mu * w2 + _MARGIN * w2:
        return -1
    if abs(a) > 1.0 or abs(b) > 1.0 or shear > mu * w2:
        return 0
    twist = w5 - (px * w1 - py * w0)
    sigma = 1.0 if twist >= 0 else -1.0
    target = abs(twist)
    q = np.empty((4, 2))
    share, reach = np.empty(4), np.empty(4)
    for j in range(4):
        q[j, 0] = sigma * -(_SIGNS[j, 1] * y - py)
        q[j, 1] = sigma * (_SIGNS[j, 0] * x - px)
    best, b0, b1 = _reach_at(q, a, b, a * b, mu, w2, w0, w1, share, reach, _STEPS, False, 0.0, 0.0)
    if best >= target:
        return 1
    lo, hi = -1.0 + abs(a + b), 1.0 - abs(a - b)
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    y1, m0, m1 = _reach_at(q, a, b, x1, mu, w2, w0, w1, share, reach, _SEARCH_STEPS, True, b0, b1)
    y2, n0, n1 = _reach_at(q, a, b, x2, mu, w2, w0, w1, share, reach, _SEARCH_STEPS, True, b0, b1)
    for _ in range(_SEARCH + 1):
        if y1 > best:
            best, b0, b1 = y1, m0, m1
        if y2 > best:
            best, b0, b1 = y2, n0, n1
        if _ == _SEARCH:
            break
        if y1 < y2:  # the maximum lies in [x1, hi]
            lo = x1
            new = lo + _GOLDEN * (hi - lo)
            yn, k0, k1 = _reach_at(q, a, b, new, mu, w2, w0, w1, share, reach, _SEARCH_STEPS, True, b0, b1)
            x1, y1, m0, m1 = x2, y2, n0, n1
            x2, y2, n0, n1 = new, yn, k0, k1
        else:
            hi = x2
            new = hi - _GOLDEN * (hi - lo)
            yn, k0, k1 = _reach_at(q, a, b, new, mu, w2, w0, w1, share, reach, _SEARCH_STEPS, True, b0, b1)
            x2, y2, n0, n1 = x1, y1, m0, m1
            x1, y1, m0, m1 = new, yn, k0, k1
    if best >= target:
        return 1
    ends = np.zeros(2)
    for e in range(2):
        _shares(a, b, -1.0 + abs(a + b) if e == 0 else 1.0 - abs(a - b), share)
        for j in range(4):
            d0, d1 = q[j, 0] - b0, q[j, 1] - b1
            ends[e] += share[j] * math.sqrt(d0 * d0 + d1 * d1)
    bound = (b0 * w0 + b1 * w1) + mu * w2 * max(ends[0], ends[1])
    return -1 if target > bound + _MARGIN * w2 * (x + y) else 0
