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

Contact frames (:mod:`grfdist.rotations`). The built-in closed forms are rules of flat
ground (``Strategy.assumes_flat_coplanar``). Their documented generalisation to
horizontal soles at different heights (stairs): the ZMP is taken on the plane at the
mean supporting sole height and each CoP on its own sole's plane, and the moment
equations are closed exactly there. Single support is exact on any sole: the demand
acts where its line of action meets the sole plane, with the free moment along the
normal (:func:`demand_at_zmp`). A double-support sample with a tilted supporting sole
(normal not world z) is outside their assumptions: :meth:`grfdist.Strategy.solve` gives
it the least-norm split of ``pseudo_inverse`` (default weights, equilibrium exact),
status ``fallback``, and ``extras["outside_assumption"]`` (T,) int8 says why
(:data:`grfdist.least_norm.ASSUMPTION_REASONS`), for every strategy that declares
``assumes_flat_coplanar``, plug-ins included: a rule need not handle tilted soles.
"""

from __future__ import annotations

import numpy as np

from ..problem import Problem, line_of_action_point
from ..sole import admissibility, cop_from_centre_wrench, normal_force, sole_normals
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
    its CoP is the ZMP of that sole's plane (eq. 5), where the demand's line of action
    meets it, and ``free`` (S, 3) [N m] the free moment along the sole normal that
    closes the moment equations. Horizontal sole: ``p`` from
    :func:`grfdist.problem.line_of_action_point`, ``free = (0, 0, M_z - (p_x F_y - p_y F_x))``
    (zero when Ldot_G = 0). Sole with normal n through o:
    ``p = (n x M_O + (n . o) F) / (n . F)`` and ``free = ((M_O . F) / (n . F)) n``.
    Returns ``(cops, free)``."""
    force, moment = problem.force[samples], problem.moment[samples]
    centres = problem.contact_positions[samples, contacts]
    free = np.zeros_like(force)
    if problem.horizontal_soles:
        cops = line_of_action_point(force, moment, centres[:, 2])
        free[:, 2] = moment[:, 2] - (cops[:, 0] * force[:, 1] - cops[:, 1] * force[:, 0])
        return cops, free
    n = problem.contact_normals[samples, contacts]
    fn = (n * force).sum(axis=1, keepdims=True)
    cops = (np.cross(n, moment) + (n * centres).sum(axis=1, keepdims=True) * force) / fn
    free = ((moment * force).sum(axis=1, keepdims=True) / fn) * n
    return cops, free


def single_support_split(problem: Problem):
    """Arrays of a closed-form split with the single-support samples filled in: the
    supporting contact takes the whole demand at the ZMP of its sole (eqs. 4, 5).
    Returns ``forces`` (T, N, 3) [N], ``cops`` (T, N, 3) [m] (sole centres elsewhere) and
    ``free`` (T, N, 3) [N m], the free moment along the sole normal that would close the
    moment equations there (vertical on horizontal soles; zero elsewhere)."""
    forces = np.zeros(problem.contact_positions.shape)
    cops = np.array(problem.contact_positions)
    free = np.zeros(problem.contact_positions.shape)
    single = np.flatnonzero(problem.n_support == 1)
    if single.size:
        k = np.argmax(problem.support[single], axis=1)
        forces[single, k] = problem.force[single]
        cops[single, k], free[single, k] = demand_at_zmp(problem, single, k)
    return forces, cops, free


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
    """CoP on each sole's plane and free moment along its normal of the wrench
    ``(f_k, tau_k)`` given at the ankle point ``a_k``.

    The moment at the sole centre ``o_k`` is ``tau_k + (a_k - o_k) x f_k``; it is turned
    into a CoP by :func:`grfdist.sole.cop_from_centre_wrench`, exact for
    ``f_k . n_k > min_normal_share F_z``. Below that the wrench stays at the sole centre
    with its whole moment as free moment (still exact). Swing contacts get zero.

    Returns ``(cops, free_moments, substituted)``: (T, N, 3), (T, N, 3) and (T,) True
    where a supporting contact keeps a non-zero in-plane free moment.
    """
    support = problem.support[..., None]
    forces = np.where(support, forces, 0.0)
    lever = problem.ankle_points - problem.contact_positions
    centre_moments = np.where(support, ankle_moments + np.cross(lever, forces), 0.0)
    threshold = min_normal_share * problem.force[:, 2:3]  # (T, 1) N
    normals = sole_normals(problem)
    cops, free = cop_from_centre_wrench(np.array(problem.contact_positions), forces,
                                        centre_moments, min_normal=threshold, normals=normals)
    if normals is None:
        stuck = (free[..., :2] != 0).any(axis=-1)
    else:
        in_plane = centre_moments - (centre_moments * normals).sum(axis=-1, keepdims=True) * normals
        stuck = (normal_force(forces, normals) <= threshold) & (in_plane != 0).any(axis=-1)
    substituted = (stuck & problem.support).any(axis=1)
    return cops, free, substituted


def mark_inadmissible(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                      status: np.ndarray) -> np.ndarray:
    """Set ``status`` (T,) to ``inadmissible`` where it is ``ok`` but a contact pulls,
    leaves its sole or exceeds friction (:func:`admissibility`); returns ``status``."""
    status[~admissibility(problem, forces, cops).all & (status == Status.OK)] = Status.INADMISSIBLE
    return status
