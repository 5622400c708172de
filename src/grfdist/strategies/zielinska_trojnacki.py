"""The seed paper's closed-form split (Zielinska & Trojnacki), vectorised over time.

Single support (contact s): eq. (4) ``f_s = F``; eq. (5) ``p_s`` = the ZMP of the
sole's plane.

Double support (contacts 1, 2), with ``A_k`` the ankle points (the paper's F_k) and
``y`` the lateral axis of the heading frame (circular mean of the two soles' yaw):

- (10) lever rule: ``s_1 = (y_zmp - y_A2) / (y_A1 - y_A2)``, ``s_2 = 1 - s_1``,
  ``f_z,k = s_k F_z``;
- (9)/(11) tangential forces parallel to the gravito-inertial resultant:
  ``f_k = s_k F`` (so ``f_x,k / f_z,k = c''_x / (c''_z + g)``);
- (7) contact point ``p_k = A_k + (dx_k, dy_k, -h_0)``: on the sole's plane;
- (14a)/(14b) corrected: the horizontal moment equations of ``sum p_k x f_k = M_O``
  ask that ``q = sum_k s_k p_k`` lie on the demand's line of action, i.e. its x, y
  equal the ZMP of the plane ``z = q_z = sum_k s_k z_k``. The mismatch
  ``e = q_xy - sum_k s_k A_k,xy`` is shared equally: ``(dx_k, dy_k) = e / (2 s_k)``.
  On flat ground ``e_y = 0`` by (10), which is (14b) reduced to ``dy_k = 0``, and
  ``e_x`` is (14a). Both offsets are parallel to ``e``, so the paper's assumption (8)
  of equal offset directions holds whenever both shares are positive.

Enforced exactly: the force equations and the two horizontal moment equations.
The yaw equation holds when ``Ldot_G = 0`` (then the demand has no free moment about
its ZMP); otherwise the point-contact model leaves the residual
``-(Ldot_G . (c'' - g)) / (c''_z + g)``, in single support (the demand at the ZMP)
as in double support. ``yaw_moment=True`` (not in the paper) closes
it with a vertical free moment at each CoP, shared in proportion to ``s_k``.

Per-sample statuses: ``singular`` where the feet are in line
(``|y_A1 - y_A2| < min_lateral_separation``, by default the mean half-width of the two
soles: the soles then overlap laterally by more than half their width and (10) divides
the ZMP's lateral offset by a length comparable to its own uncertainty, so the shares
grow without bound; they then come from the ZMP's projection on the segment A_1 A_2,
clamped) or a share vanishes
(``|s_k| < min_share``; that foot then gets no offset and the other takes the whole
mismatch); ``inadmissible`` where a foot pulls (ZMP outside [y_A2, y_A1]), a contact
point leaves its sole, or the friction demand (16) exceeds the coefficient.

Contact frames: a rule of flat coplanar ground (``assumes_flat_coplanar``); soles at
different heights, single support on any sole and the ``fallback`` substitute of
double support on tilted soles (``extras["outside_assumption"]``) are described in
:mod:`grfdist.strategies.closed_form`.
"""

from __future__ import annotations

import numpy as np

from .closed_form import mark_inadmissible, segment_share, single_support_split
from ..problem import Problem, line_of_action_point
from ..registry import register
from ..solution import Status
from ..strategy import SolvedArrays, Strategy, StrategyError


@register
class ZielinskaTrojnacki(Strategy):
    name = "zielinska_trojnacki"
    aliases = ("zielinska_trojnecki",)  # the spelling of releases up to 0.1
    summary = "Seed paper: ZMP lever rule on the lateral axis, forces parallel to the resultant"
    max_contacts = 2
    assumes_flat_coplanar = True

    def __init__(self, *, yaw_moment: bool = False, min_lateral_separation: float | None = None,
                 min_share: float = 1e-6):
        if min_lateral_separation is not None and not min_lateral_separation >= 0:
            raise StrategyError("zielinska_trojnacki min_lateral_separation must be >= 0 m, got "
                                f"{min_lateral_separation}")
        if not 0 < min_share < 0.5:
            raise StrategyError("zielinska_trojnacki min_share is a fraction of F_z in (0, 0.5), "
                                f"got {min_share}")
        self.yaw_moment = bool(yaw_moment)
        self.min_lateral_separation = (None if min_lateral_separation is None
                                       else float(min_lateral_separation))  # m
        self.min_share = float(min_share)  # fraction of F_z

    def lateral_threshold(self, problem: Problem) -> float:
        """Lateral ankle separation [m] below which the feet count as in line:
        ``min_lateral_separation``, or by default the mean of the two soles' half-widths."""
        if self.min_lateral_separation is not None:
            return self.min_lateral_separation
        return float(np.mean(problem.half_width[:2]))

    def _solve(self, problem: Problem) -> SolvedArrays:
        forces, cops, _ = single_support_split(problem)
        moments = np.zeros_like(forces)
        status = np.full(problem.n_samples, Status.OK, dtype=np.int8)

        double = np.flatnonzero(problem.n_support == 2)
        if double.size:
            f_d, p_d, singular = self._double_support(problem, double)
            forces[double] = f_d
            cops[double] = p_d
            status[double[singular]] = Status.SINGULAR

        if self.yaw_moment:
            moments[..., 2] = _yaw_share(problem, forces, cops)

        mark_inadmissible(problem, forces, cops, status)
        return SolvedArrays(forces, cops, moments, status)

    def _double_support(self, problem: Problem, idx: np.ndarray):
        f_tot = problem.force[idx]
        m_tot = problem.moment[idx]
        ankles = problem.ankle_points[idx]  # (D, 2, 3)
        soles_z = problem.contact_positions[idx, :, 2]  # (D, 2)
        psi = problem.heading_yaw[idx]
        lateral = np.stack([-np.sin(psi), np.cos(psi)], axis=1)  # (D, 2)

        zmp = line_of_action_point(f_tot, m_tot, soles_z.mean(axis=1))
        y_ankle = np.einsum("dkj,dj->dk", ankles[..., :2], lateral)
        y_zmp = np.einsum("dj,dj->d", zmp[:, :2], lateral)
        separation = y_ankle[:, 0] - y_ankle[:, 1]
        in_line = np.abs(separation) < self.lateral_threshold(problem)
        s1 = (y_zmp - y_ankle[:, 1]) / np.where(in_line, 1.0, separation)  # eq. (10)
        if in_line.any():
            s1[in_line] = segment_share(ankles[in_line, 0, :2], ankles[in_line, 1, :2],
                                         zmp[in_line, :2])
        shares = np.stack([s1, 1.0 - s1], axis=1)  # (D, 2)
        forces = shares[..., None] * f_tot[:, None, :]  # eqs. (9), (11)

        q_z = (shares * soles_z).sum(axis=1)
        target = line_of_action_point(f_tot, m_tot, q_z)[:, :2]
        mismatch = target - np.einsum("dk,dkj->dj", shares, ankles[..., :2])
        vanishing = np.abs(shares) < self.min_share
        portion = np.where(vanishing, 0.0, np.where(vanishing[:, ::-1], 1.0, 0.5))
        offsets = (portion / np.where(vanishing, 1.0, shares))[..., None] * mismatch[:, None, :]
        cops = np.concatenate([ankles[..., :2] + offsets, soles_z[..., None]], axis=-1)  # (7), (14)
        return forces, cops, in_line | vanishing.any(axis=1)


def _yaw_share(problem: Problem, forces: np.ndarray, cops: np.ndarray) -> np.ndarray:
    """(T, N) vertical free moments that close the yaw equation, shared by f_z."""
    yaw_of_forces = (cops[..., 0] * forces[..., 1] - cops[..., 1] * forces[..., 0]).sum(axis=1)
    missing = problem.moment[:, 2] - yaw_of_forces
    return forces[..., 2] / problem.force[:, 2:3] * missing[:, None]
