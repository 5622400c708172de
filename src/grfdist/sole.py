"""Quantities of single soles: sole frames, corners, CoP margin, friction demand (eq. 16),
the CoP form of a centre wrench and the admissibility of a split.

Each sole is a rectangle in its own frame (:mod:`grfdist.rotations`): centre ``o``,
rotation ``R`` (world from sole, columns sole x, sole y, outward normal ``n``). CoPs,
margins and friction demand are judged in that frame. Functions that take ``normals``
(..., 3) read ``None`` as world z (every sole horizontal), the fast path of flat ground;
:func:`sole_normals` gives the right argument for a problem.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .problem import Problem

__all__ = [
    "Admissibility",
    "AdmissibilityTolerance",
    "admissibility",
    "cop_from_centre_wrench",
    "cop_margin",
    "corner_cone_membership",
    "equivalent_cop",
    "friction_demand",
    "normal_force",
    "sole_corners",
    "sole_normals",
    "to_sole_frame",
]


def sole_normals(problem: Problem) -> np.ndarray | None:
    """(T, N, 3) sole normals of ``problem``, or None when every sole is horizontal."""
    return None if problem.horizontal_soles else problem.contact_normals


def normal_force(forces: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
    """(...) normal component ``f . n`` [N] of ``forces`` (..., 3); ``f_z`` for None."""
    if normals is None:
        return forces[..., 2]
    return (forces * normals).sum(axis=-1)


def to_sole_frame(problem: Problem, points: np.ndarray) -> np.ndarray:
    """(T, N, 2) in-plane coordinates (u, v) [m] of ``points`` (T, N, 3) in each sole
    frame: the first two components of ``R^T (p - o)`` with ``o`` the sole centre
    (``Rz(-yaw) (p - o)_xy`` on horizontal soles)."""
    R = problem.contact_rotation
    if problem.horizontal_soles:
        d = points[..., :2] - problem.contact_positions[..., :2]
        c, s = R[..., 0, 0], R[..., 1, 0]
        return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)
    d = points - problem.contact_positions
    return np.einsum("tnji,tnj->tni", R[..., :2], d)


def sole_corners(problem: Problem, samples=slice(None)) -> np.ndarray:
    """(S, N, 4, 2) horizontal projections [m] of the corners of every sole rectangle at
    ``samples``, counter-clockwise seen from the normal: ``(o + R (+-X, +-Y, 0))_xy``."""
    signs = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    local = signs[None, :, :] * np.stack([problem.half_length, problem.half_width], axis=1)[:, None, :]
    R = problem.contact_rotation[samples]
    x_axis, y_axis = R[..., None, :2, 0], R[..., None, :2, 1]  # (S, N, 1, 2)
    u, v = local[None, ..., 0, None], local[None, ..., 1, None]  # (1, N, 4, 1)
    centre = problem.contact_positions[samples][..., None, :2]
    return centre + (u * x_axis + v * y_axis)


def cop_margin(problem: Problem, cops: np.ndarray) -> np.ndarray:
    """(T, N) signed distance [m] from each CoP to its sole's edge, in the sole plane
    (coordinates of :func:`to_sole_frame`): positive inside,
    ``min(X - |u|, Y - |v|)``; negative outside, minus the Euclidean distance to the
    rectangle ``-sqrt(max(|u| - X, 0)^2 + max(|v| - Y, 0)^2)``."""
    uv = np.abs(to_sole_frame(problem, cops))
    du = uv[..., 0] - problem.half_length
    dv = uv[..., 1] - problem.half_width
    inside = np.minimum(-du, -dv)
    outside = -np.hypot(np.maximum(du, 0.0), np.maximum(dv, 0.0))
    return np.where((du <= 0) & (dv <= 0), inside, outside)


def _tangential_and_normal(forces: np.ndarray, normals: np.ndarray | None):
    """``(||f_t||, |f . n|)`` [N] of ``forces`` (..., 3) in the sole frames."""
    if normals is None:
        return np.hypot(forces[..., 0], forces[..., 1]), np.abs(forces[..., 2])
    along = (forces * normals).sum(axis=-1)
    return np.linalg.norm(forces - along[..., None] * normals, axis=-1), np.abs(along)


def friction_demand(forces: np.ndarray, normals: np.ndarray | None = None) -> np.ndarray:
    """Eq. (16) in each sole's frame: friction coefficient needed by each contact,
    ``mu_k = ||f - (f . n) n|| / |f . n|`` (``sqrt(f_x^2 + f_y^2) / |f_z|`` on horizontal
    soles, ``normals=None``); 0 for a contact carrying nothing, inf for a tangential force
    without normal force."""
    tangential, normal = _tangential_and_normal(forces, normals)
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = tangential / normal
    return np.where(tangential == 0, 0.0, mu)


def cop_from_centre_wrench(centres: np.ndarray, forces: np.ndarray, centre_moments: np.ndarray,
                           min_normal: float = 1e-9,
                           normals: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Centre of pressure and free moment of a wrench given at the sole centre.

    For ``f . n > min_normal`` [N]: ``r = (n x tau) / (f . n)`` (on horizontal soles,
    ``normals=None``: ``r = (-tau_y / f_z, tau_x / f_z, 0)``), ``p = o + r`` and the free
    moment ``tau - r x f = ((tau . f) / (f . n)) n``, normal to the sole, so that
    ``r x f + tau_free`` equals the moment at the centre. Otherwise the CoP stays at the
    centre and the whole moment is kept as the free moment. Returns ``(cops,
    free_moments)``, both (..., 3).
    """
    if normals is not None:
        fn = (forces * normals).sum(axis=-1)
        pressing = fn > min_normal
        safe = np.where(pressing, fn, 1.0)[..., None]
        r = np.where(pressing[..., None], np.cross(normals, centre_moments) / safe, 0.0)
        twist = (centre_moments * forces).sum(axis=-1, keepdims=True) / safe
        free = np.where(pressing[..., None], twist * normals, centre_moments)
        return centres + r, free
    fz = forces[..., 2]
    pressing = fz > min_normal
    safe_fz = np.where(pressing, fz, 1.0)
    rx = np.where(pressing, -centre_moments[..., 1] / safe_fz, 0.0)
    ry = np.where(pressing, centre_moments[..., 0] / safe_fz, 0.0)
    cops = centres.copy()
    cops[..., 0] += rx
    cops[..., 1] += ry
    free = np.where(pressing[..., None], 0.0, centre_moments)
    free[..., 2] = np.where(pressing,
                            centre_moments[..., 2] - (rx * forces[..., 1] - ry * forces[..., 0]),
                            centre_moments[..., 2])
    return cops, free


def equivalent_cop(forces: np.ndarray, cops: np.ndarray, moments: np.ndarray,
                   pressing: np.ndarray, normals: np.ndarray | None = None,
                   centres: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Equivalent CoP and free moment of each pressing contact's wrench (DESIGN section 7).

    A flat sole with normal n transmits only a normal free moment. The wrench ``f`` [N]
    at ``p`` [m] with moment ``tau`` [N m] is the same wrench as ``f`` at

        p' = p + (n x tau + h f) / (n . f),   h = n . (o - p)

    with the normal moment ``tau' = tau - (p' - p) x f = ((tau . f) / (n . f)) n``; the
    ``h f`` term slides the point along the force to the sole plane through the centre
    ``o`` (``h = 0`` when ``p`` is on it, or when ``centres`` is None). On horizontal
    soles (``normals=None``, n = z, ``p`` taken on the plane):
    ``p' = p + (-tau_y, tau_x, 0) / f_z`` and ``tau' = (0, 0, tau_z - (dx f_y - dy f_x))``,
    ``(dx, dy) = p' - p``; contacts without a horizontal moment are left as they are
    (the inputs themselves when no contact changes). Contacts where ``pressing``
    (..., N) is False are returned unchanged. Returns ``(cops, moments)``, both (..., N, 3).
    """
    if normals is not None:
        fn = np.where(pressing, (forces * normals).sum(axis=-1), 1.0)[..., None]
        lift = 0.0 if centres is None else ((centres - cops) * normals).sum(axis=-1, keepdims=True)
        shift = (np.cross(normals, moments) + lift * forces) / fn
        twist = ((moments * forces).sum(axis=-1, keepdims=True) / fn) * normals
        keep = ~pressing[..., None]
        return np.where(keep, cops, cops + shift), np.where(keep, moments, twist)
    move = pressing & ((moments[..., 0] != 0) | (moments[..., 1] != 0))
    if not move.any():
        return cops, moments
    idx = np.nonzero(move)
    f, tau = forces[idx], moments[idx]  # (M, 3)
    dx = -tau[:, 1] / f[:, 2]
    dy = tau[:, 0] / f[:, 2]
    out_cops = np.array(cops, dtype=float)
    out_moments = np.array(moments, dtype=float)
    out_cops[idx + (0,)] += dx
    out_cops[idx + (1,)] += dy
    out_moments[idx + (0,)] = 0.0
    out_moments[idx + (1,)] = 0.0
    out_moments[idx + (2,)] = tau[:, 2] - (dx * f[:, 1] - dy * f[:, 0])
    return out_cops, out_moments


class AdmissibilityTolerance(NamedTuple):
    """Slack allowed before a contact counts as violating a limit."""

    normal_force: float = 1e-6  # N: f_z >= -normal_force
    cop: float = 1e-6  # m: cop_margin >= -cop
    friction: float = 1e-6  # relative: mu_k <= friction_k (1 + friction)
    tangential_force: float = 1e-6  # N: ||f_t|| <= friction_k (1 + friction) |f_n| + this
    moment: float = 1e-6  # N m: a CoP outside by d passes while |f_n| d <= this


class Admissibility(NamedTuple):
    """(T, N) booleans per supporting contact (True for swing contacts). ``cone`` is the
    corner-cone test of the whole wrench, yaw moment included (all True when
    :func:`admissibility` was not given the moments)."""

    unilateral: np.ndarray
    cop_in_sole: np.ndarray
    friction: np.ndarray
    cone: np.ndarray | None = None

    @property
    def all(self) -> np.ndarray:
        """(T,) True where every contact of the sample meets every limit."""
        ok = self.unilateral & self.cop_in_sole & self.friction
        if self.cone is not None:
            ok = ok & self.cone
        return ok.all(axis=1)


def admissibility(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                  tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                  moments: np.ndarray | None = None) -> Admissibility:
    """Physical limits per contact, in its sole frame: unilateral ``f . n >= 0``, CoP
    inside the sole (``cop_margin >= -tol.cop``, or outside by ``d`` with
    ``|f . n| d <= tol.moment``), friction demand (eq. 16) within the contact's
    coefficient (``||f_t|| <= mu (1 + tol.friction) |f . n| + tol.tangential_force``):
    a contact carrying rounding-size forces is never judged by ratios of them.

    With the free ``moments`` (T, N, 3) at the CoPs, ``cone`` tests the whole wrench
    against the exact sole model (:func:`corner_cone_membership`): its yaw moment too."""
    swing = ~problem.support
    normals = sole_normals(problem)
    unilateral = normal_force(forces, normals) >= -tol.normal_force
    tangential, normal = _tangential_and_normal(forces, normals)
    margin = cop_margin(problem, cops)
    # a CoP outside only by what a rounding-size moment moves it (a nearly unloaded contact)
    cop_ok = (margin >= -tol.cop) | (-margin * normal <= tol.moment)
    # eq. (16) written without the division, so a contact carrying only rounding noise passes
    friction_ok = tangential <= problem.friction * (1.0 + tol.friction) * normal + tol.tangential_force
    cone = None
    if moments is not None:
        centre_moments = moments + np.cross(cops - problem.contact_positions, forces)
        cone = corner_cone_membership(problem, forces, centre_moments, tol) | swing
    return Admissibility(unilateral | swing, cop_ok | swing, friction_ok | swing, cone)


def corner_cone_membership(problem: Problem, forces: np.ndarray, centre_moments: np.ndarray,
                           tol: AdmissibilityTolerance = AdmissibilityTolerance()) -> np.ndarray:
    """(T, N) True where the wrench (``forces``, ``centre_moments`` about the sole centre)
    of a supporting contact is a sum of four corner forces in Coulomb cones of the
    contact's coefficient ``mu (1 + tol.friction)`` (DESIGN section 7): CoP, friction and
    yaw moment at once. Three tiers: the 16 rows of :mod:`grfdist.wrench_cone` with ``mu``
    (the corner pyramids, a set containing the circular corner cones) failed by more than
    the tolerances: outside; the 16 rows with ``mu / sqrt 2`` (inside the circular
    cones) met: inside; in between, :func:`corner_split_verdict` (an explicit corner split, or a dual bound
    that refutes), and where it cannot tell, one second-order-cone feasibility solve per
    contact (:mod:`grfdist.corner_cones`). A contact whose wrench is of rounding size
    (``|f| <= tol.tangential_force`` and ``|tau| <= tol.moment``) passes."""
    from .wrench_cone import sole_wrench_cone

    R = problem.contact_rotation
    f_sole = np.einsum("tnji,tnj->tni", R, forces)
    tau_sole = np.einsum("tnji,tnj->tni", R, centre_moments)
    w = np.concatenate([f_sole, tau_sole], axis=-1)  # (T, N, 6)
    mu = problem.friction * (1.0 + tol.friction)
    slack = np.array([tol.tangential_force] * 4 + [tol.moment] * 12)
    outer = sole_wrench_cone(mu, problem.half_length, problem.half_width)  # (N, 16, 6)
    inner = sole_wrench_cone(mu / np.sqrt(2.0), problem.half_length, problem.half_width)
    outside = (np.einsum("nrc,tnc->tnr", outer, w) > slack).any(axis=-1)
    inside = (np.einsum("nrc,tnc->tnr", inner, w) <= slack).all(axis=-1)
    tiny = (np.linalg.norm(forces, axis=-1) <= tol.tangential_force) & \
        (np.linalg.norm(centre_moments, axis=-1) <= tol.moment)
    member = (inside | tiny) & problem.support
    unsure = problem.support & ~outside & ~member
    if unsure.any():
        k = np.nonzero(unsure)[1]
        verdict = corner_split_verdict(w[unsure], mu[k], problem.half_length[k], problem.half_width[k])
        member[unsure] = verdict == 1
        unsure[unsure] = verdict == 0
    if unsure.any():
        member[unsure] = _corner_cone_test(problem, forces, centre_moments, unsure, mu)
    return member | (tiny & problem.support)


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
    rows, lam = rows[~done], lam[~done]
    if rows.size:
        lo, hi = -1.0 + np.abs(a[rows] + b[rows]), 1.0 - np.abs(a[rows] - b[rows])
        x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
        best, best_lam = yaw[~done], lam
        (y1, l1), (y2, l2) = reach(x1, rows, best_lam), reach(x2, rows, best_lam)
        for _ in range(SPLIT_SEARCH_STEPS):
            for value, at in ((y1, l1), (y2, l2)):
                better = value > best
                best, best_lam = np.where(better, value, best), np.where(better[:, None], at, best_lam)
            right = y1 < y2  # the maximum lies in [x1, hi], else in [lo, x2]
            lo, hi = np.where(right, x1, lo), np.where(right, hi, x2)
            new = np.where(right, lo + _GOLDEN * (hi - lo), hi - _GOLDEN * (hi - lo))
            y_new, l_new = reach(new, rows, best_lam)
            r2 = right[:, None]
            x1, y1, l1, x2, y2, l2 = (np.where(right, x2, new), np.where(right, y2, y_new), np.where(r2, l2, l_new),
                                      np.where(right, new, x1), np.where(right, y_new, y1), np.where(r2, l_new, l1))
        for value, at in ((y1, l1), (y2, l2)):
            better = value > best
            best, best_lam = np.where(better, value, best), np.where(better[:, None], at, best_lam)
        inside = best >= target[rows]
        gap = np.linalg.norm(q[rows] - best_lam[:, None], axis=-1)  # (R, 4)
        ends = [np.einsum("rj,rj->r", shares(t, rows), gap)
                for t in (-1.0 + np.abs(a[rows] + b[rows]), 1.0 - np.abs(a[rows] - b[rows]))]
        bound = np.einsum("rc,rc->r", best_lam, ft[rows]) + limit[rows] * np.maximum(*ends)
        outside = target[rows] > bound + REFUTE_MARGIN * fn[rows] * (X[rows] + Y[rows])
        verdict[rows[inside]] = 1
        verdict[rows[~inside & outside]] = -1
    return verdict


def bilinear_split_fits(w: np.ndarray, mu, half_length, half_width) -> np.ndarray:
    """(S,) True where :func:`corner_split_verdict` certifies the sole-frame centre
    wrenches ``w`` (S, 6) inside the four corner cones of ``mu`` (False says nothing)."""
    return corner_split_verdict(w, mu, half_length, half_width) == 1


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


def _corner_cone_test(problem, forces, centre_moments, mask, mu) -> np.ndarray:
    """Second-order-cone feasibility of the contacts where ``mask`` (T, N), in the
    order of ``np.nonzero(mask)``."""
    from .corner_cones import SLACK_TOLERANCE, LeastFriction, corner_points

    t, k = np.nonzero(mask)
    out = np.zeros(t.size, bool)
    corners = corner_points(problem.half_length, problem.half_width)
    length = float(max(problem.half_length.max(), problem.half_width.max()))
    for contact in np.unique(k):
        pick = np.flatnonzero(k == contact)
        tt = t[pick]
        R = problem.contact_rotation[tt, contact][:, None]
        o = problem.contact_positions[tt, contact]
        f = forces[tt, contact]
        fn = (f * R[:, 0, :, 2]).sum(axis=-1)
        scale = np.maximum(np.abs(fn), 1e-12)
        moment = centre_moments[tt, contact] + np.cross(o, f)
        solver = LeastFriction(R, o[:, None], f, moment, corners[[contact]], length, 0.0,
                               [1.0] * 6, scale=scale)
        s, _ = solver.slack(np.full(tt.size, mu[contact]), np.arange(tt.size))
        out[pick] = (fn > 0) & (s <= 100 * SLACK_TOLERANCE)
    return out

