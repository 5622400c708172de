"""Building blocks of closed-form strategies, for the built-in ones and for plug-ins.

A closed-form strategy fills the arrays of :class:`~grfdist.strategy.SolvedArrays`
sample by sample in batch. These helpers do the parts every such rule shares:

- :func:`single_support_split`: one supporting contact takes the whole demand at the
  ZMP of its sole's plane (the seed paper's eqs. 4 and 5);
- :func:`demand_at_zmp`: the same for chosen samples and contacts;
- :func:`segment_share`: a lever rule, the share of foot 1 from a point's projection on
  the segment between two reference points (Kajita's ratio, the seed paper's eq. 10);
- :func:`ankle_moment_demand` and :func:`cops_from_ankle_wrenches`: a force split given,
  the moment left for the ankles, and the wrench at each ankle turned into a CoP and a
  vertical free moment;
- :func:`mark_inadmissible`: the one rule that turns ``ok`` into ``inadmissible`` where
  a contact pulls, leaves its sole or exceeds friction.

A split that uses them meets the six equilibrium equations by construction when its
forces sum to the demand force (:func:`cops_from_ankle_wrenches` closes the moments).
"""

from __future__ import annotations

import numpy as np

from ..problem import Problem, line_of_action_point
from ..sole import admissibility, cop_from_centre_wrench
from ..solution import Status

__all__ = [
    "ankle_moment_demand",
    "cops_from_ankle_wrenches",
    "demand_at_zmp",
    "mark_inadmissible",
    "segment_share",
    "single_support_split",
]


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
    into a CoP by :func:`grfdist.sole.cop_from_centre_wrench`, exact for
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
