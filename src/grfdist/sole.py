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

from .corner_split import corner_split_verdict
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

