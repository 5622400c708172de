"""The bilinear corner split of one sole-frame wrench, compiled: the certificate of
:func:`grfdist.sole.bilinear_split_fits` (same formula, one contact)."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def bilinear_split_fits(w0, w1, w2, w3, w4, w5, mu, x, y) -> bool:
    """True where the bilinear split of the centre wrench ``w`` (sole frame; half sizes
    ``x``, ``y`` [m]) puts every loaded corner's force in its cone of ``mu``."""
    if not w2 > 0:
        return False
    px, py = -w4 / w2, w3 / w2
    a, b = px / x, py / y
    if abs(a) > 1.0 or abs(b) > 1.0:
        return False
    spread = x * x * (1.0 - a * a) + y * y * (1.0 - b * b)
    twist = w5 - (px * w1 - py * w0)
    if not spread > 0 and twist != 0:
        return False
    alpha = twist / spread if spread > 0 else 0.0
    for sx in (-1.0, 1.0):
        for sy in (-1.0, 1.0):
            if (1.0 + sx * a) * (1.0 + sy * b) > 0:
                gx, gy = w0 - alpha * (sy * y - py), w1 + alpha * (sx * x - px)
                if math.sqrt(gx * gx + gy * gy) > mu * w2:
                    return False
    return True
