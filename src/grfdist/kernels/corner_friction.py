"""Compiled least friction on the corner-cone model: a safeguarded Newton root-finder on
the slack ``sigma(mu)`` of :mod:`grfdist.kernels.corner_socp`, then the least-norm split.

``sigma(mu)`` (scaled by ``F_z``) is the least common relaxation ``s`` of every row of the
corner-cone program at ``mu``; it is continuous and nonincreasing, ``sigma <= 0``
exactly where the demand fits the cones of ``mu``, so the least friction mu* is its
root, and ``sigma'(mu) = -sum_c z_c0 g_n,c`` comes from the cone multipliers at no extra
cost. Where the program is smooth (strict complementarity) Newton's step
``mu - sigma / sigma'`` converges quadratically from either side; a bracket
``[lo, hi]`` (``sigma(lo) > 0 >= sigma(hi)``) guards it, with bisection where the step
leaves the bracket and doubling (up to the cap) while no feasible mu is known.

Unique answer: the iteration stops when the Newton step is below :data:`NEWTON_TOL`
(relative to ``1 + mu``) and reports that last Newton point, the root to the solver's
accuracy (about 1e-9), then polishes it on its active set
(:func:`grfdist.kernels.corner_polish.polish`), to rounding where the polish passes its
KKT test: the same alone, in any batch and warm-started from any sample. The
least-norm split is polished the same way. At the lower bound (``|F_t| / F_z`` on
horizontal soles, else 0) the rule of the Clarabel path holds: where ``sigma`` there is
at most :data:`SLACK_TOLERANCE` the bound is the answer.

Codes: :data:`SOLVED`; :data:`CAPPED` (no feasible mu up to the cap: the caller's exact
path decides and builds the infeasible split) and :data:`FAILED` (a solve missed its
tolerance, the root-finder did not converge, or the squeeze bound was reached): the
caller solves those samples by its Clarabel path.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .corner_polish import polish
from .corner_socp import socp

SOLVED, CAPPED, FAILED = 0, 1, 2

#: a sample is feasible at mu where sigma(mu) is at most this (scaled by F_z)
SLACK_TOLERANCE = 1e-9

#: the root-finder stops when the Newton step is below this, relative to 1 + mu
NEWTON_TOL = 1e-8

#: the most slack solves of one sample's root
MAX_EVALUATIONS = 40

#: the margin of a split widens where a cone multiplier (scaled) exceeds this: the cones
#: of ``mu* + margin`` then leave a set so thin that its least-norm point moves with
#: rounding (the multipliers grow as the set shrinks). The multipliers are the same in
#: any world frame to many digits, so unlike the solver's convergence this decision is
#: the same in every frame
THIN_MULTIPLIER = 500.0

#: per-contact bound on the corner normal forces of the slack program (scaled by F_z)
SQUEEZE_BOUND = 1e3


@njit(cache=True)
def _sigma(n, mu, E, d, h_l, P0, x, y, s_l, z_l, s_q, z_q):
    """``(solved, sigma(mu), sigma'(mu))`` of one sample (scaled)."""
    if socp(n, mu, True, P0, E, d, h_l, x, y, s_l, z_l, s_q, z_q) < 0:
        return False, 0.0, 0.0
    slope = 0.0
    for c in range(4 * n):
        slope -= z_q[c, 0] * x[3 * c + 2]
    return True, x[12 * n], slope


@njit(cache=True)
def least_mu(n, E, d, h_l, lower, guess, cap, work):
    """``(code, mu*, slack solves)`` of one sample from the start ``guess``."""
    P0, x, y, s_l, z_l, s_q, z_q = work
    lo, hi, lo_seen = lower, np.inf, False
    mu = min(max(guess, lower), cap)
    for count in range(1, MAX_EVALUATIONS + 1):
        ok, sg, slope = _sigma(n, mu, E, d, h_l, P0, x, y, s_l, z_l, s_q, z_q)
        if not ok:
            return FAILED, mu, count
        feasible = sg <= SLACK_TOLERANCE
        if mu == lower and feasible:
            return SOLVED, lower, count
        if feasible:
            hi = mu
        else:
            lo, lo_seen = mu, True
            if mu >= cap:
                return CAPPED, mu, count
        cand = mu - sg / slope if slope < -1e-12 else np.nan
        if cand == cand and abs(cand - mu) <= NEWTON_TOL * (1.0 + mu):
            if cand > lower + 1e-7 and _bound_slack(n, x) <= 0.5 * SQUEEZE_BOUND:
                return SOLVED, cand, count
            if cand > lower + 1e-7:
                return FAILED, cand, count
            cand = lower
        if cand == cand and lo < cand < hi:
            mu = cand
        elif cand == cand and cand <= lower and not lo_seen:
            mu = lower
        elif hi < np.inf:
            if lo_seen and hi - lo <= 1e-11 * (1.0 + hi):
                return SOLVED, hi, count
            mu = 0.5 * (lo + hi)
        else:
            mu = min(cap, max(2.0 * mu, mu + 0.1, cand if cand == cand else 0.0))
    return FAILED, mu, MAX_EVALUATIONS


@njit(cache=True)
def _bound_slack(n, x) -> float:
    """The largest per-contact sum of corner normal forces of ``x``."""
    worst = 0.0
    for k in range(n):
        total = 0.0
        for j in range(4):
            total += x[12 * k + 3 * j + 2]
        worst = max(worst, total)
    return worst


@njit(cache=True)
def least_norm_split(n, E, d, h_l, P, mu, work) -> bool:
    """The least-norm split at ``mu`` into ``work``'s ``x``; False when not solved."""
    _, x, y, s_l, z_l, s_q, z_q = work
    return socp(n, mu, False, P, E, d, h_l[:5 * n], x[:12 * n], y, s_l[:5 * n], z_l[:5 * n],
                s_q, z_q) > 0


@njit(cache=True)
def least_friction_batch(E, d, mins, P, lower, guess, prev, cap, margin, g, mu, split, code, evals):
    """Every sample of one contact set: ``E`` (S, 6, 12 n) equilibrium rows and ``d``
    (S, 6) demands (scaled), ``mins`` (S, n) scaled least normal forces, ``P`` (n, 12,
    12) the tie-break's blocks, ``lower`` and ``guess`` (S,) the lower bound and a first
    guess, ``prev`` (S,) the sample whose answer warm-starts each (-1: none). Writes
    the corner forces ``g`` (S, 12 n), ``mu``, ``split`` (the split's cone), ``code``
    and ``evals`` (slack solves)."""
    S, n = E.shape[0], E.shape[2] // 12
    nl = 6 * n
    work = (np.zeros((n, 12, 12)), np.zeros(12 * n + 1), np.zeros(6), np.zeros(nl), np.zeros(nl),
            np.zeros((4 * n, 3)), np.zeros((4 * n, 3)))
    h_l = np.zeros(nl)
    at_bound = np.zeros(S, np.bool_)
    for i in range(S):
        h_l[:4 * n] = 0.0
        for k in range(n):
            h_l[4 * n + k] = -mins[i, k]
            h_l[5 * n + k] = SQUEEZE_BOUND
        p = prev[i]
        start = guess[i]
        if p >= 0 and code[p] == SOLVED:
            start = lower[i] if at_bound[p] else mu[p]
        c, m, count = least_mu(n, E[i], d[i], h_l, lower[i], start, cap, work)
        if c == SOLVED and m > lower[i]:  # the root on its active set, to rounding
            m = polish(n, E[i], d[i], P, mins[i], m, work[1][:12 * n].copy(), True)[1]
        code[i], mu[i], evals[i] = c, m, count
        at_bound[i] = c == SOLVED and m == lower[i]
        if c != SOLVED:
            continue
        cone = m + margin
        done = False
        for _ in range(4):  # a set too thin for the solver: widen the margin tenfold
            solved = least_norm_split(n, E[i], d[i], h_l, P, cone, work)
            if _thin(work[6], n):
                solved = False
            if solved:
                done = True
                break
            cone += 9.0 * (cone - m)
        if not done:
            code[i] = FAILED
            continue
        split[i] = cone
        g[i, :] = work[1][:12 * n]
        polish(n, E[i], d[i], P, mins[i], cone, g[i], False)


@njit(cache=True)
def _thin(z_q, n) -> bool:
    """True where a cone multiplier of the split exceeds :data:`THIN_MULTIPLIER`."""
    for c in range(4 * n):
        if z_q[c, 0] > THIN_MULTIPLIER:
            return True
    return False
