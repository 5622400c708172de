"""The corner split of one sole-frame wrench, compiled: the certificate of
:func:`grfdist.sole.bilinear_split_fits` (same formulas and steps, one contact)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_SIGNS = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
_STEPS = 40  # grfdist.sole._yaw_reach's default


@njit(cache=True)
def _yaw_reach(q, reach, f0, f1, limit, sigma) -> float:
    """``grfdist.sole._yaw_reach`` of one contact for the yaw of sign ``sigma``."""
    total_r = reach.sum()
    l0 = l1 = 0.0
    for j in range(4):
        l0 += reach[j] * sigma * q[j, 0]
        l1 += reach[j] * sigma * q[j, 1]
    l0, l1 = l0 / max(total_r, 1e-300), l1 / max(total_r, 1e-300)
    for _ in range(_STEPS):
        s0 = s1 = sw = 0.0
        for j in range(4):
            wgt = reach[j] / max(math.hypot(sigma * q[j, 0] - l0, sigma * q[j, 1] - l1), 1e-12)
            s0 += wgt * sigma * q[j, 0]
            s1 += wgt * sigma * q[j, 1]
            sw += wgt
        l0, l1 = (s0 - f0) / max(sw, 1e-300), (s1 - f1) / max(sw, 1e-300)
    t0 = t1 = yaw = 0.0
    for j in range(4):
        d0, d1 = sigma * q[j, 0] - l0, sigma * q[j, 1] - l1
        n = max(math.hypot(d0, d1), 1e-12)
        t0 += reach[j] * d0 / n
        t1 += reach[j] * d1 / n
        yaw += reach[j] * (sigma * q[j, 0] * d0 + sigma * q[j, 1] * d1) / n
    qa = t0 * t0 + t1 * t1 - limit * limit
    qb = 2.0 * (limit * limit - (f0 * t0 + f1 * t1))
    qk = f0 * f0 + f1 * f1 - limit * limit
    den = -qb - math.sqrt(max(qb * qb - 4.0 * qa * qk, 0.0))  # the smaller root 2 qk / den
    c = min(max(2.0 * qk / den, 0.0), 1.0) if den < 0 else 0.0
    return max(c * (1.0 - 1e-9) * yaw, 0.0)


@njit(cache=True)
def bilinear_split_fits(w0, w1, w2, w3, w4, w5, mu, x, y) -> bool:
    """True where the corner split of the centre wrench ``w`` (sole frame; half sizes
    ``x``, ``y`` [m]) puts every corner's force in its cone of ``mu``."""
    if not w2 > 0:
        return False
    px, py = -w4 / w2, w3 / w2
    a, b = px / x, py / y
    if abs(a) > 1.0 or abs(b) > 1.0 or math.hypot(w0, w1) > mu * w2:
        return False
    q = np.empty((4, 2))
    reach = np.empty(4)
    for j in range(4):
        q[j, 0] = -(_SIGNS[j, 1] * y - py)
        q[j, 1] = _SIGNS[j, 0] * x - px
        reach[j] = mu * max((1.0 + _SIGNS[j, 0] * a) * (1.0 + _SIGNS[j, 1] * b) / 4.0, 0.0) * w2
    twist = w5 - (px * w1 - py * w0)
    top = _yaw_reach(q, reach, w0, w1, mu * w2, 1.0)
    bottom = -_yaw_reach(q, reach, w0, w1, mu * w2, -1.0)
    return twist <= top and twist >= bottom
