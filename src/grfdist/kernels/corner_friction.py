"""Least friction on the corner-cone model by the compiled kernels: a safeguarded Newton
root-finder on the slack ``sigma(mu)`` of :mod:`grfdist.kernels.corner_socp`, then the
least-norm split, with Newton's method on an active set
(:mod:`grfdist.kernels.corner_polish`) wherever it passes its KKT test.

This module is the driver, in Python: it calls the two compiled kernels ``socp`` and
``polish`` (each compiled once, for one signature). A compiled driver would link and
optimise both again inside itself (about a minute of compile time more), for a saving of
a few microseconds of call overhead per solve.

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
least-norm split is polished the same way.

Warm start (:func:`least_friction_batch`): where the previous sample of the trajectory
was solved, Newton's method on the active set of its answer is tried first, for the
least mu and then for the split (from the previous split, or from this sample's least-mu
corner forces, their active set read at mu*); it is accepted only on the polish's KKT
test, with no bound on how far the answer moves, so where it is accepted it is the same
point the polish of an interior-point answer gives. ``path`` records which way each was
found. At the lower bound (``|F_t| / F_z`` on
horizontal soles, else 0) the rule of the Clarabel path holds: where ``sigma`` there is
at most :data:`SLACK_TOLERANCE` the bound is the answer.

Codes: :data:`SOLVED`; :data:`CAPPED` (no feasible mu up to the cap: the caller's exact
path decides and builds the infeasible split) and :data:`FAILED` (a solve missed its
tolerance, the root-finder did not converge, or the squeeze bound was reached): the
caller solves those samples by its Clarabel path.
"""

from __future__ import annotations

import numpy as np

from .corner_polish import MOVE, polish
from .corner_socp import INEXACT, socp

SOLVED, CAPPED, FAILED = 0, 1, 2

#: :func:`least_mu`'s root from a last slack solve that met only ``ACCEPT``: kept only
#: where the polish of its active set passes the KKT test (else the Clarabel path)
INEXACT_ROOT = 3

#: how a sample's least mu and split were found (``path`` of :func:`least_friction_batch`)
WARM, COLD = 1, 2

#: a sample is feasible at mu where sigma(mu) is at most this (scaled by F_z)
SLACK_TOLERANCE = 1e-9

#: the root-finder stops when the Newton step is below this, relative to 1 + mu
NEWTON_TOL = 1e-8

#: relative moves of mu at which a slack solve that broke down is tried again
RETRY_BUMPS = (1e-6, 1e-3)

#: the most such retries of one sample's root (then the Clarabel path takes it)
MAX_RETRIES = 2

#: the most slack solves of one sample's root
MAX_EVALUATIONS = 40

#: the Newton step (relative to ``1 + mu``) below which :func:`least_mu` tries the root's
#: polish from the last slack solve
SHORTCUT_STEP = 0.1

#: per-contact bound on the corner normal forces of the slack program (scaled by F_z)
SQUEEZE_BOUND = 1e3


def _sigma(n, mu, E, d, h_l, P0, x, y, s_l, z_l, s_q, z_q):
    """``(solved, sigma(mu), sigma'(mu), exact)`` of one sample (scaled); ``exact`` is
    False where the solve met only :data:`grfdist.kernels.corner_socp.ACCEPT` (sigma
    then known to ~1e-7, which moves the root by about that over |sigma'|)."""
    its = socp(n, mu, True, P0, E, d, h_l, x, y, s_l, z_l, s_q, z_q)
    if its < 0:
        return False, 0.0, 0.0, False
    slope = -float(z_q[:4 * n, 0] @ x[2:12 * n:3])
    return True, float(x[12 * n]), slope, its < INEXACT


def least_mu(n, E, d, h_l, lower, guess, cap, work, root, P, mins):
    """``(code, mu*, slack solves)`` of one sample from the start ``guess``; ``root``
    (12 n) receives the corner forces of the last slack solve (scaled), the start of the
    root's polish and of the split's warm start.

    Once a Newton step is below :data:`SHORTCUT_STEP` (relative to ``1 + mu``), the
    root's polish is tried from that slack solve's corner forces at the Newton point: where it passes
    the KKT test inside the bracket its root is the answer, without the last slack
    solves."""
    P0, x, y, s_l, z_l, s_q, z_q = work
    lo, hi, lo_seen = lower, np.inf, False
    mu = min(max(guess, lower), cap)
    retries = 0
    for count in range(1, MAX_EVALUATIONS + 1):
        ok, sg, slope, exact = _sigma(n, mu, E, d, h_l, P0, x, y, s_l, z_l, s_q, z_q)
        for bump in RETRY_BUMPS if not ok and mu > lower and retries < MAX_RETRIES else ():
            retries += 1
            # a breakdown of the interior-point method is a property of the point: the
            # root-finder only needs sigma somewhere near mu
            trial = mu * (1.0 + bump) if mu * (1.0 + bump) <= cap else mu * (1.0 - bump)
            ok, sg, slope, exact = _sigma(n, trial, E, d, h_l, P0, x, y, s_l, z_l, s_q, z_q)
            if ok:
                mu = trial
                break
        if not ok:
            return FAILED, mu, count
        feasible = sg <= SLACK_TOLERANCE
        if mu == lower and feasible:
            root[:] = x[:12 * n]
            return SOLVED, lower, count
        if feasible:
            hi = mu
        else:
            lo, lo_seen = mu, True
            if mu >= cap:
                return CAPPED, mu, count
        cand = mu - sg / slope if slope < -1e-12 else np.nan
        if (cand == cand and max(lo, lower + 1e-7) < cand <= min(hi, cap)
                and abs(cand - mu) <= SHORTCUT_STEP * (1.0 + mu)):
            trial = x[:12 * n].copy()
            ok, m, _ = polish(n, E, d, P, mins, cand, trial, True, np.inf, -1.0)
            if ok and lo < m <= hi:
                root[:] = trial
                return SOLVED, m, count
        if cand == cand and abs(cand - mu) <= NEWTON_TOL * (1.0 + mu):
            if cand > lower + 1e-7 and _bound_slack(n, x) <= 0.5 * SQUEEZE_BOUND:
                root[:] = x[:12 * n]
                return (SOLVED if exact else INEXACT_ROOT), cand, count
            if cand > lower + 1e-7:
                return FAILED, cand, count
            cand = lower
        if cand == cand and lo < cand < hi:
            mu = cand
        elif cand == cand and cand <= lower and not lo_seen:
            mu = lower
        elif hi < np.inf:
            if lo_seen and hi - lo <= 1e-11 * (1.0 + hi):
                root[:] = x[:12 * n]
                return SOLVED, hi, count
            mu = 0.5 * (lo + hi)
        else:
            mu = min(cap, max(2.0 * mu, mu + 0.1, cand if cand == cand else 0.0))
    return FAILED, mu, MAX_EVALUATIONS


def _bound_slack(n, x) -> float:
    """The largest per-contact sum of corner normal forces of ``x``."""
    return float(x[2:12 * n:3].reshape(n, 4).sum(axis=1).max())


def least_norm_split(n, E, d, h_l, P, mu, work) -> int:
    """The least-norm split at ``mu`` into ``work``'s ``x``: the interior-point count of
    :func:`grfdist.kernels.corner_socp.socp` (below
    :data:`grfdist.kernels.corner_socp.INEXACT`: solved to its tolerance; at or above:
    an iterate that met only its ``ACCEPT``; -1: none)."""
    _, x, y, s_l, z_l, s_q, z_q = work
    return socp(n, mu, False, P, E, d, h_l[:5 * n], x[:12 * n], y, s_l[:5 * n], z_l[:5 * n],
                s_q, z_q)


def _split(n, E, d, h_l, P, mins, m, margin, starts, ats, work, out, fallback):
    """The least-norm split at ``m + margin`` (widened tenfold, up to three times, where
    no solver solves it) into ``out`` (12 n); returns ``(path, cone)``: :data:`WARM` where Newton's method on the active
    set of one of the ``starts`` (rows of corner forces, their active sets read in the
    cones of ``ats``) passed the KKT test, :data:`COLD` where the interior-point solve
    (polished) gave it (an iterate that met only ``ACCEPT`` counts where its polish
    passes the KKT test), or, where that broke down, ``fallback(cone)`` (the Clarabel
    least-norm solve, polished; ``(g, solved)``, None: no fallback), -1 where none did.

    A breakdown of the interior-point solve is not a property of the sample (the same
    sample may converge in another world frame), so it does not widen the margin while
    the fallback solves that cone."""
    cone = m + margin
    for _ in range(4):
        for r in range(starts.shape[0]):
            out[:] = starts[r]
            if polish(n, E, d, P, mins, cone, out, False, np.inf, ats[r])[0]:
                return WARM, cone
        its = least_norm_split(n, E, d, h_l, P, cone, work)
        if its > 0:  # an iterate that met only ACCEPT is kept only where its polish passes the KKT test
            out[:] = work[1][:12 * n]
            polished = polish(n, E, d, P, mins, cone, out, False, MOVE, -1.0)[0]
            if its < INEXACT or polished:
                return COLD, cone
        if fallback is not None:
            row, good = fallback(cone)
            if good:
                out[:] = row
                polish(n, E, d, P, mins, cone, out, False, MOVE, -1.0)
                return COLD, cone
        cone += 9.0 * (cone - m)
    return -1, cone


def least_friction_batch(E, d, mins, P, lower, guess, prev, cap, margin, g, g_root, mu, split,
                         code, evals, path, fallback=None):
    """Every sample of one contact set: ``E`` (S, 6, 12 n) equilibrium rows and ``d``
    (S, 6) demands (scaled), ``mins`` (S, n) scaled least normal forces, ``P`` (n, 12,
    12) the tie-break's blocks, ``lower`` and ``guess`` (S,) the lower bound and a first
    guess, ``prev`` (S,) the sample whose answer warm-starts each (-1: none). Writes
    the corner forces of the split ``g`` and of the least mu ``g_root`` (S, 12 n),
    ``mu``, ``split`` (the split's cone), ``code``, ``evals`` (slack solves) and
    ``path`` (S, 2): how the least mu and the split were found (:data:`WARM`: Newton's
    method on the active set of the previous sample's answer, KKT-checked, no
    interior-point solve; :data:`COLD`: the interior-point solver, polished).
    ``fallback(i, cone)`` (optional) is the least-norm split of sample ``i`` at ``cone``
    by another solver, ``(g (12 n), solved)``, for a split the interior-point solver
    breaks down on.

    The warm path solves the same square system as the polish and is accepted on the
    same KKT test, so where both find the answer they agree to rounding."""
    S, n = E.shape[0], E.shape[2] // 12
    nl = 6 * n
    work = (np.zeros((n, 12, 12)), np.zeros(12 * n + 1), np.zeros(6), np.zeros(nl), np.zeros(nl),
            np.zeros((4 * n, 3)), np.zeros((4 * n, 3)))
    h_l = np.zeros(nl)
    at_bound = np.zeros(S, np.bool_)
    starts, ats = np.zeros((2, 12 * n)), np.zeros(2)
    for i in range(S):
        h_l[:4 * n] = 0.0
        for k in range(n):
            h_l[4 * n + k] = -mins[i, k]
            h_l[5 * n + k] = SQUEEZE_BOUND
        p = prev[i]
        warm = p >= 0 and code[p] == SOLVED and not at_bound[p] and lower[i] == 0.0
        c, m, count = FAILED, 0.0, 0
        if warm:  # the previous answer's active set, Newton's method, the KKT test
            g_root[i, :] = g_root[p]
            ok, m, _ = polish(n, E[i], d[i], P, mins[i], mu[p], g_root[i], True, np.inf, -1.0)
            if ok and m <= cap:
                c = SOLVED
                path[i, 0] = WARM
        if c != SOLVED:
            start = guess[i]
            if p >= 0 and code[p] == SOLVED:
                start = lower[i] if at_bound[p] else mu[p]
            c, m, count = least_mu(n, E[i], d[i], h_l, lower[i], start, cap, work, g_root[i], P,
                                    mins[i])
            path[i, 0] = COLD
            if c in (SOLVED, INEXACT_ROOT) and m > lower[i]:  # the root on its active set
                polished, m, _ = polish(n, E[i], d[i], P, mins[i], m, g_root[i], True, MOVE, -1.0)
                if c == INEXACT_ROOT:  # a root from a slack known to ~1e-8 only if polished
                    c = SOLVED if polished else FAILED
        code[i], mu[i], evals[i] = c, m, count
        at_bound[i] = c == SOLVED and m == lower[i]
        if c != SOLVED:
            continue
        if n == 1:  # one contact carries the whole demand: its wrench needs no split
            g[i, :] = g_root[i]
            path[i, 1] = path[i, 0]
            split[i] = m + margin
            continue
        rows = 0
        if p >= 0 and code[p] == SOLVED:  # the previous split first: along a trajectory
            starts[0], ats[0] = g[p], split[p]  # its active set is the likelier one
            rows = 1
        starts[rows], ats[rows] = g_root[i], m
        rows += 1
        way, cone = _split(n, E[i], d[i], h_l, P, mins[i], m, margin, starts[:rows], ats[:rows],
                           work, g[i], None if fallback is None else lambda c: fallback(i, c))
        if way < 0:
            code[i] = FAILED
            continue
        path[i, 1] = way
        split[i] = cone
