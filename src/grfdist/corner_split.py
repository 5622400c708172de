"""The corner-split verdict on a sole wrench: is it a sum of four corner forces in their
Coulomb cones (the exact model of :mod:`grfdist.corner_cones`)? An explicit split proves
it inside, a weak-duality bound proves it outside, and what neither settles is left to
the second-order-cone solve of :func:`grfdist.sole.corner_cone_membership`. The compiled
twin is :mod:`grfdist.kernels.corner_split`."""

from __future__ import annotations

import numpy as np

__all__ = ["REFUTE_MARGIN", "SEARCH_REACH_STEPS", "SPLIT_SEARCH_STEPS", "corner_split_verdict"]

#: golden-section steps over the normal split's free parameter (after the bilinear split)
SPLIT_SEARCH_STEPS = 6

#: fixed-point steps of each split of the search, started from the best split's lambda
SEARCH_REACH_STEPS = 10

#: a wrench is refuted only when it misses a necessary bound by this fraction of
#: ``f_n`` (times the sole's ``X + Y`` for the yaw): far above the slack the cone
#: program accepts, so the two never disagree
REFUTE_MARGIN = 1e-5

_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0
_CORNER_SIGNS = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])


def corner_split_verdict(w: np.ndarray, mu, half_length, half_width) -> np.ndarray:
    """(S,) int8 verdict on the sole-frame centre wrenches ``w`` (S, 6) [N, N m] against
    four corner cones of ``mu`` (S,): 1 inside (an explicit corner split puts every
    corner force in its cone), -1 outside (a necessary condition fails by more than
    :data:`REFUTE_MARGIN`), 0 neither (the cone program decides).

    Normal forces: with the CoP ``(p_x, p_y) = (-tau_y, tau_x) / f_n``, ``a = p_x / X``,
    ``b = p_y / Y``, the corner loads that carry ``f_n`` and the CoP are the one-parameter
    family ``n_j(t) = f_n (1 + s_x a + s_y b + s_x s_y t) / 4`` (corner signs ``s_x, s_y``),
    non-negative for ``t`` in ``[-1 + |a + b|, 1 - |a - b|]``; ``t = a b`` is the
    bilinear split. Corner j may then carry a tangential force up to ``r_j = mu n_j(t)``.
    Tangential forces ``g_j`` must sum to ``f_t`` and carry the free yaw moment
    ``tau_n = tau_z - (p_x f_y - p_y f_x) = sum_j q_j . g_j`` (``q_j = e_z x d_j``,
    ``d_j`` the corner from the CoP); every yaw between 0 (``g_j = n_j f_t / f_n``) and
    the largest one of the sign ``sigma`` of ``tau_n`` is reached (the set is convex).

    Inside: at ``t = a b``, then over ``t`` by :data:`SPLIT_SEARCH_STEPS` golden-section
    steps (the largest yaw is concave in ``t``; each split from
    :data:`SEARCH_REACH_STEPS` fixed-point steps started at the best split's ``lambda``),
    a split of yaw at least ``|tau_n|`` from :func:`_yaw_reach`. Outside: ``f_n <= 0``, the CoP off the sole, ``|f_t| > mu
    f_n`` (each by the margin), or ``|tau_n|`` above the dual bound, valid for every
    ``lambda`` and ``t`` (weak duality):

        sigma sum_j q_j . g_j <= lambda . f_t + mu max_{t in {t_lo, t_hi}} sum_j n_j(t) |sigma q_j - lambda|,

    at the ``lambda`` of the best split found."""
    w = np.asarray(w, dtype=float)
    S = w.shape[0]
    fn = w[:, 2]
    X = np.broadcast_to(np.asarray(half_length, float), (S,))
    Y = np.broadcast_to(np.asarray(half_width, float), (S,))
    mu = np.broadcast_to(np.asarray(mu, float), (S,))
    verdict = np.zeros(S, np.int8)
    pressing = fn > 0
    verdict[~pressing] = -1
    safe = np.where(pressing, fn, 1.0)
    px, py = -w[:, 4] / safe, w[:, 3] / safe
    a, b = px / X, py / Y
    ft = w[:, :2]
    shear = np.hypot(ft[:, 0], ft[:, 1])
    slip = REFUTE_MARGIN * safe
    off = (np.abs(a) > 1.0 + REFUTE_MARGIN) | (np.abs(b) > 1.0 + REFUTE_MARGIN) | (shear > mu * fn + slip)
    verdict[pressing & off] = -1
    ok = pressing & (np.abs(a) <= 1.0) & (np.abs(b) <= 1.0) & (shear <= mu * fn)
    twist = w[:, 5] - (px * w[:, 1] - py * w[:, 0])
    sigma = np.where(twist >= 0, 1.0, -1.0)
    d = np.stack([_CORNER_SIGNS[:, 0] * X[:, None] - px[:, None],
                  _CORNER_SIGNS[:, 1] * Y[:, None] - py[:, None]], -1)
    q = sigma[:, None, None] * np.stack([-d[..., 1], d[..., 0]], -1)  # (S, 4, 2), signed
    limit = mu * fn
    target = np.abs(twist)

    def shares(t, rows):
        sx, sy = _CORNER_SIGNS[:, 0], _CORNER_SIGNS[:, 1]
        return np.clip((1.0 + sx * a[rows, None] + sy * b[rows, None] + sx * sy * t[:, None]) / 4.0, 0.0, None)

    def reach(t, rows, start=None):  # (yaw of a split, its lambda) at t for the samples rows
        r = mu[rows, None] * shares(t, rows) * fn[rows, None]
        if start is None:
            return _yaw_reach(q[rows], r, ft[rows], limit[rows])
        return _yaw_reach(q[rows], r, ft[rows], limit[rows], SEARCH_REACH_STEPS, start)

    rows = np.flatnonzero(ok)
    yaw, lam = reach(a[rows] * b[rows], rows)
    done = yaw >= target[rows]
    verdict[rows[done]] = 1
    rows = rows[~done]
    if rows.size:
        lo, hi = -1.0 + np.abs(a[rows] + b[rows]), 1.0 - np.abs(a[rows] - b[rows])
        best, best_lam = _search_splits(lambda t, start: reach(t, rows, start), lo, hi,
                                        yaw[~done], lam[~done])
        gap = np.linalg.norm(q[rows] - best_lam[:, None], axis=-1)  # (R, 4)
        ends = [np.einsum("rj,rj->r", shares(t, rows), gap) for t in (lo, hi)]
        bound = np.einsum("rc,rc->r", best_lam, ft[rows]) + limit[rows] * np.maximum(*ends)
        inside = best >= target[rows]
        outside = target[rows] > bound + REFUTE_MARGIN * fn[rows] * (X[rows] + Y[rows])
        verdict[rows[inside]] = 1
        verdict[rows[~inside & outside]] = -1
    return verdict


def _search_splits(reach, lo, hi, best, best_lam):
    """Golden-section search for the largest yaw over the normal split ``t`` in
    ``[lo, hi]`` (R,), each split from ``reach(t, start)`` started at the best split's
    ``lambda``: the best yaw (R,) and its ``lambda`` (R, 2), from ``best``, ``best_lam``."""
    def keep(value, at, best, best_lam):
        better = value > best
        return np.where(better, value, best), np.where(better[:, None], at, best_lam)

    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    (y1, l1), (y2, l2) = reach(x1, best_lam), reach(x2, best_lam)
    for _ in range(SPLIT_SEARCH_STEPS):
        best, best_lam = keep(y2, l2, *keep(y1, l1, best, best_lam))
        right = y1 < y2  # the maximum lies in [x1, hi], else in [lo, x2]
        lo, hi = np.where(right, x1, lo), np.where(right, hi, x2)
        new = np.where(right, lo + _GOLDEN * (hi - lo), hi - _GOLDEN * (hi - lo))
        y_new, l_new = reach(new, best_lam)
        r2 = right[:, None]
        x1, y1, l1, x2, y2, l2 = (np.where(right, x2, new), np.where(right, y2, y_new), np.where(r2, l2, l_new),
                                  np.where(right, new, x1), np.where(right, y_new, y1), np.where(r2, l_new, l1))
    return keep(y2, l2, *keep(y1, l1, best, best_lam))


def _yaw_reach(q, reach, ft, limit, steps: int = 30, start=None):
    """``(yaw, lambda)``: (S,) the yaw ``sum_j q_j . g_j`` of a feasible tangential split
    (``|g_j| <= r_j``, ``sum_j g_j = f_t``) built from ``steps`` fixed-point steps towards
    the minimiser ``lambda`` (S, 2) of ``lambda . f_t + sum_j r_j |q_j - lambda|`` (the
    largest yaw's dual), ``g_j = c r_j u_j + (r_j / limit) (f_t - c sum_k r_k u_k)`` with
    ``u_j`` the unit vector of ``q_j - lambda`` and the largest ``c`` in [0, 1] that keeps
    every ``|g_j| <= r_j``; 0 where none is found (the yaw-free split). ``limit`` = ``mu
    f_n`` = ``sum_j r_j``; the steps start from ``start`` (S, 2), or by default from the
    ``r``-weighted mean of the ``q_j``."""
    if start is None:
        lam = np.einsum("sj,sjc->sc", reach, q) / np.maximum(reach.sum(axis=1), 1e-300)[:, None]
    else:
        lam = np.array(start, dtype=float)
    for _ in range(steps):
        gap = np.maximum(np.linalg.norm(q - lam[:, None], axis=-1), 1e-12)
        weight = reach / gap
        lam = (np.einsum("sj,sjc->sc", weight, q) - ft) / np.maximum(weight.sum(axis=1), 1e-300)[:, None]
    diff = q - lam[:, None]
    unit = diff / np.maximum(np.linalg.norm(diff, axis=-1), 1e-12)[..., None]
    total = np.einsum("sj,sjc->sc", reach, unit)  # sum_j r_j u_j
    # largest c in [0, 1] with |f_t - c total| <= (1 - c) limit: Q(c) = qa c^2 + qb c + qk
    # has Q(0) <= 0 <= Q(1) = |f_t - total|^2 and qa <= 0, so c is its smaller root
    qa = (total * total).sum(-1) - limit ** 2
    qb = 2.0 * (limit ** 2 - (ft * total).sum(-1))
    qk = (ft * ft).sum(-1) - limit ** 2
    den = -qb - np.sqrt(np.maximum(qb * qb - 4.0 * qa * qk, 0.0))
    c = np.clip(2.0 * qk / np.where(den < 0, den, -1.0), 0.0, 1.0) * (den < 0) * (1.0 - 1e-9)
    return np.maximum(c * np.einsum("sj,sjc,sjc->s", reach, q, unit), 0.0), lam
