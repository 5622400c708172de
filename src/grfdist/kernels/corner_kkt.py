"""Active sets of the corner-cone polish (numba): how corners are read from a point
(:func:`classify`: apex, cone boundary, inside), how a split's active set is revised
from its solution (:func:`revise`), the KKT test that accepts a polished point
(:func:`optimal`), and the split's move in the tie-break's norm
(:func:`tie_break_move`). Used by :func:`grfdist.kernels.corner_polish.polish`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: a corner is taken as unloaded where its normal force (scaled) is below this
APEX = 1e-6

#: a loaded corner is on its cone's boundary where ``mu g_n - ||g_t||`` is below this
BOUNDARY = 1e-6

#: slack of the optimality tests (multiplier signs, cone membership), scaled
SLACK = 1e-9


@njit(cache=True)
def classify(g, mu, kind):
    """``kind[c]``: 0 apex, 1 boundary, 2 inside; returns the counts (free, boundary)."""
    nf, nb = 0, 0
    for c in range(kind.shape[0]):
        gn = g[3 * c + 2]
        r = math.hypot(g[3 * c], g[3 * c + 1])
        if gn < APEX and r < APEX:
            kind[c] = 0
            continue
        nf += 1
        if mu * gn - r < BOUNDARY and r > 0.5 * APEX:
            kind[c] = 1
            nb += 1
        else:
            kind[c] = 2
    return nf, nb


@njit(cache=True)
def revise(n, E, P, mu, x, y, lam, kind) -> bool:
    """One revision of the split's active set from its solution on it: a boundary corner
    with a negative multiplier goes inside, an inside corner outside its cone goes to the
    boundary (to the apex where its tangential force is below :data:`APEX`), an apex
    corner whose dual leaves the dual cone is loaded. Returns True where ``kind`` changed."""
    changed, q = False, 0
    for c in range(4 * n):
        k = kind[c]
        gx, gy, gn = x[3 * c], x[3 * c + 1], x[3 * c + 2]
        r = math.hypot(gx, gy)
        if k == 1:
            if lam[q] < -SLACK:
                kind[c] = 2
                changed = True
            q += 1
        elif k == 2 and mu * gn - r < -SLACK:
            kind[c] = 1 if r > APEX else 0
            if kind[c] == 0:
                x[3 * c:3 * c + 3] = 0.0
            changed = True
        elif k == 0 and _apex_dual_gap(n, E, P, mu, x, y, c, False) > SLACK:
            kind[c] = 2
            changed = True
    return changed


@njit(cache=True)
def _apex_dual_gap(n, E, P, mu, g, y, c, root) -> float:
    """``mu ||z_t|| - z_n`` of corner ``c``'s dual ``z = E^T y (+ P g)``: positive where it
    leaves the dual cone (the unloaded corner should carry load)."""
    k = c // 4
    z = np.zeros(3)
    for a in range(3):
        v = 3 * c + a
        for e in range(6):
            z[a] += E[e, v] * y[e]
        if not root:
            for w in range(12 * k, 12 * k + 12):
                z[a] += P[k, v - 12 * k, w - 12 * k] * g[w]
    return mu * math.hypot(z[0], z[1]) - z[2]


@njit(cache=True)
def optimal(n, E, P, mu, g, y, lam, kind, mins, root) -> bool:
    """KKT test of a converged polish: multiplier signs, cones, apex duals, least loads."""
    for q in range(lam.shape[0]):
        if lam[q] < -SLACK:
            return False
    for k in range(n):
        total = 0.0
        for j in range(4):
            c = 4 * k + j
            total += g[3 * c + 2]
            if kind[c] == 2 and mu * g[3 * c + 2] - math.hypot(g[3 * c], g[3 * c + 1]) < -SLACK:
                return False
            if kind[c] == 0 and _apex_dual_gap(n, E, P, mu, g, y, c, root) > SLACK:
                return False
        if total < mins[k] - SLACK:
            return False
    return True


@njit(cache=True)
def tie_break_move(n, P, x, g) -> float:
    """``sqrt(sum_k (x_k - g_k)^T P_k (x_k - g_k))``: the change of the split in the
    tie-break's norm, the weighted change of the contact wrenches (the corner forces
    themselves are fixed only by the tie-break's ridge, to the solver's accuracy over
    it)."""
    acc = 0.0
    for k in range(n):
        for a in range(12):
            da = x[12 * k + a] - g[12 * k + a]
            for b in range(12):
                acc += da * P[k, a, b] * (x[12 * k + b] - g[12 * k + b])
    return math.sqrt(max(acc, 0.0))
