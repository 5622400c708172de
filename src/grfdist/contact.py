"""Quantities of single contacts: sole frames, CoP margin, friction demand, CoP form.

All soles are horizontal rectangles (normal = world z), so a sole frame differs from
the world only by its yaw about z and its centre.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .problem import Problem, line_of_action_point
from .solution import Status

__all__ = [
    "AdmissibilityTolerance",
    "admissibility",
    "ankle_moment_demand",
    "cop_from_centre_wrench",
    "cop_margin",
    "cops_from_ankle_wrenches",
    "demand_at_zmp",
    "friction_demand",
    "mark_inadmissible",
    "segment_share",
    "single_support_split",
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


def demand_at_zmp(problem: Problem, samples: np.ndarray, contacts: np.ndarray):
    """The whole demand of ``samples`` on one contact each (``contacts``, same length):
    its CoP is the ZMP of that sole's plane (eq. 5) and ``free_yaw`` (S,) [N m] the
    vertical free moment that closes the yaw equation,
    ``M_z - (p_x F_y - p_y F_x)`` (zero when Ldot_G = 0). Returns ``(cops, free_yaw)``."""
    force, moment = problem.force[samples], problem.moment[samples]
    cops = line_of_action_point(force, moment, problem.contact_positions[samples, contacts, 2])
    free_yaw = moment[:, 2] - (cops[:, 0] * force[:, 1] - cops[:, 1] * force[:, 0])
    return cops, free_yaw


def single_support_split(problem: Problem):
    """Arrays of a closed-form split with the single-support samples filled in: the
    supporting contact takes the whole demand at the ZMP of its sole (eqs. 4, 5).
    Returns ``forces`` (T, N, 3) [N], ``cops`` (T, N, 3) [m] (sole centres elsewhere) and
    ``free_yaw`` (T, N) [N m], the vertical free moment that would close the yaw
    equation there (zero elsewhere)."""
    forces = np.zeros(problem.contact_positions.shape)
    cops = np.array(problem.contact_positions)
    free_yaw = np.zeros(problem.support.shape)
    single = np.flatnonzero(problem.n_support == 1)
    if single.size:
        k = np.argmax(problem.support[single], axis=1)
        forces[single, k] = problem.force[single]
        cops[single, k], free_yaw[single, k] = demand_at_zmp(problem, single, k)
    return forces, cops, free_yaw


def segment_share(a1: np.ndarray, a2: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Share of foot 1 from the projection of ``point`` on segment a2 -> a1, clamped
    to [0, 1]; 0.5 where the two points coincide."""
    u = a1 - a2
    length2 = (u * u).sum(axis=1)
    share = ((point - a2) * u).sum(axis=1) / np.where(length2 > 0, length2, 1.0)
    return np.where(length2 > 0, np.clip(share, 0.0, 1.0), 0.5)


def ankle_moment_demand(problem: Problem, forces: np.ndarray) -> np.ndarray:
    """(T, 3) moment the ankles must supply [N m]: ``M_O - sum_k a_k x f_k`` with the
    forces ``forces`` (T, N, 3) applied at the ankle points ``a_k``."""
    return problem.moment - np.cross(problem.ankle_points, forces).sum(axis=1)


def cops_from_ankle_wrenches(problem: Problem, forces: np.ndarray, ankle_moments: np.ndarray,
                             min_normal_share: float = 1e-9):
    """CoP on each sole's plane and vertical free moment of the wrench ``(f_k, tau_k)``
    given at the ankle point ``a_k``.

    The moment at the sole centre ``o_k`` is ``tau_k + (a_k - o_k) x f_k``; it is turned
    into a CoP by :func:`grfdist.contact.cop_from_centre_wrench`, exact for
    ``f_k,z > min_normal_share F_z``. Below that the wrench stays at the sole centre
    with its whole moment as free moment (still exact). Swing contacts get zero.

    Returns ``(cops, free_moments, substituted)``: (T, N, 3), (T, N, 3) and (T,) True
    where a supporting contact keeps a non-zero horizontal free moment.
    """
    support = problem.support[..., None]
    forces = np.where(support, forces, 0.0)
    lever = problem.ankle_points - problem.contact_positions
    centre_moments = np.where(support, ankle_moments + np.cross(lever, forces), 0.0)
    threshold = min_normal_share * problem.force[:, 2:3]  # (T, 1) N
    cops, free = cop_from_centre_wrench(np.array(problem.contact_positions), forces,
                                        centre_moments, min_normal=threshold)
    substituted = ((free[..., :2] != 0).any(axis=-1) & problem.support).any(axis=1)
    return cops, free, substituted


def mark_inadmissible(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                      status: np.ndarray) -> np.ndarray:
    """Set ``status`` (T,) to ``inadmissible`` where it is ``ok`` but a contact pulls,
    leaves its sole or exceeds friction (:func:`admissibility`); returns ``status``."""
    status[~admissibility(problem, forces, cops).all & (status == Status.OK)] = Status.INADMISSIBLE
    return status
