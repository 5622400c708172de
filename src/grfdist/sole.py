"""Quantities of single soles: sole frames, corners, CoP margin, friction demand (eq. 16),
the CoP form of a centre wrench and the admissibility of a split.

All soles are horizontal rectangles (normal = world z), so a sole frame differs from
the world only by its yaw about z and its centre.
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
    "equivalent_cop",
    "friction_demand",
    "sole_corners",
    "to_sole_frame",
]


def to_sole_frame(problem: Problem, points: np.ndarray) -> np.ndarray:
    """(T, N, 2) horizontal coordinates (u, v) [m] of ``points`` (T, N, 3) in each sole
    frame: ``(u, v) = Rz(-yaw) (p - o)_xy`` with ``o`` the sole centre."""
    d = points[..., :2] - problem.contact_positions[..., :2]
    c, s = np.cos(problem.contact_yaw), np.sin(problem.contact_yaw)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def sole_corners(problem: Problem, samples=slice(None)) -> np.ndarray:
    """(S, N, 4, 2) horizontal corners [m] of every sole rectangle at ``samples``,
    counter-clockwise: ``o + Rz(yaw) (+-X, +-Y)``."""
    signs = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    local = signs[None, :, :] * np.stack([problem.half_length, problem.half_width], axis=1)[:, None, :]
    yaw = problem.contact_yaw[samples]
    c, s = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
    u, v = local[None, ..., 0], local[None, ..., 1]  # (1, N, 4)
    centre = problem.contact_positions[samples][..., None, :2]
    return centre + np.stack([c * u - s * v, s * u + c * v], axis=-1)


def cop_margin(problem: Problem, cops: np.ndarray) -> np.ndarray:
    """(T, N) signed distance [m] from each CoP to its sole's edge: positive inside,
    ``min(X - |u|, Y - |v|)``; negative outside, minus the Euclidean distance to the
    rectangle ``-sqrt(max(|u| - X, 0)^2 + max(|v| - Y, 0)^2)``."""
    uv = np.abs(to_sole_frame(problem, cops))
    du = uv[..., 0] - problem.half_length
    dv = uv[..., 1] - problem.half_width
    inside = np.minimum(-du, -dv)
    outside = -np.hypot(np.maximum(du, 0.0), np.maximum(dv, 0.0))
    return np.where((du <= 0) & (dv <= 0), inside, outside)


def friction_demand(forces: np.ndarray) -> np.ndarray:
    """Eq. (16): friction coefficient needed by each contact,
    ``mu_k = sqrt(f_x^2 + f_y^2) / |f_z|``; 0 for a contact carrying nothing, inf for a
    tangential force without normal force."""
    tangential = np.hypot(forces[..., 0], forces[..., 1])
    normal = np.abs(forces[..., 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = tangential / normal
    return np.where(tangential == 0, 0.0, mu)


def cop_from_centre_wrench(centres: np.ndarray, forces: np.ndarray, centre_moments: np.ndarray,
                           min_normal: float = 1e-9) -> tuple[np.ndarray, np.ndarray]:
    """Centre of pressure and free moment of a wrench given at the sole centre.

    For ``f_z > min_normal`` [N]: ``r = (-tau_y / f_z, tau_x / f_z, 0)``, ``p = o + r``
    and the free moment ``(0, 0, tau_z - (r x f)_z)`` so that ``r x f + tau_free`` equals
    the moment at the centre. Otherwise the CoP stays at the centre and the whole
    moment is kept as the free moment. Returns ``(cops, free_moments)``, both (..., 3).
    """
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
                   pressing: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Equivalent CoP and free moment of each pressing contact's wrench (DESIGN section 7).

    A flat sole with normal n (world z here) transmits only a normal free moment. The
    wrench ``f`` [N] at ``p`` [m] with moment ``tau`` [N m] is the same wrench as ``f`` at

        p' = p + (n x tau) / (n . f) = p + (-tau_y, tau_x, 0) / f_z

    with the normal moment ``tau' = tau - (p' - p) x f = (0, 0, tau_z - (dx f_y - dy f_x))``,
    ``(dx, dy) = p' - p``. Contacts where ``pressing`` (..., N) is False, and those
    without a horizontal moment, are returned unchanged (the inputs themselves when no
    contact changes, else copies). Returns ``(cops, moments)``, both (..., N, 3).
    """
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


class Admissibility(NamedTuple):
    """(T, N) booleans per supporting contact (True for swing contacts)."""

    unilateral: np.ndarray
    cop_in_sole: np.ndarray
    friction: np.ndarray

    @property
    def all(self) -> np.ndarray:
        """(T,) True where every contact of the sample meets every limit."""
        return (self.unilateral & self.cop_in_sole & self.friction).all(axis=1)


def admissibility(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                  tol: AdmissibilityTolerance = AdmissibilityTolerance()) -> Admissibility:
    """Physical limits per contact: unilateral ``f_z >= 0``, CoP inside the sole,
    friction demand (eq. 16) within the contact's coefficient."""
    swing = ~problem.support
    unilateral = forces[..., 2] >= -tol.normal_force
    cop_ok = cop_margin(problem, cops) >= -tol.cop
    friction_ok = friction_demand(forces) <= problem.friction * (1.0 + tol.friction)
    return Admissibility(unilateral | swing, cop_ok | swing, friction_ok | swing)
