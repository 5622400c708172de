"""Smooth transition assumption (Ren, Jones & Howard 2008, J Biomech; as in OpenSimRT).

During double support the trailing foot's load decays along fixed curves of time and
the leading foot takes the rest. With ``t`` the time since the leading foot's heel
strike and ``T`` half the double-support duration, ``x = t / T`` in [0, 2]:

- vertical force, medio-lateral force and the ankle moments:
  ``c_v(x) = exp(-x^3)`` (1 at x = 0, e^-1 at x = 1, e^-8 at x = 2);
- antero-posterior force:
  ``c_ap(x) = k1 exp(-(x - 2/3)^2) - k2 x``, ``k1 = e^(4/9)``, ``k2 = (k1 / 2) e^(-16/9)``
  (``Tp = 2T/3``; 1 at x = 0 and 0 at x = 2; peaks near 1.47 at x = 2/3: the trailing
  foot pushes harder than the total while the leading foot brakes).

Trailing force ``f_T = c_ap (W . e_ap) e_ap + c_v (W . e_ml) e_ml + c_v W_z e_z`` with
``e_ap = (cos psi, sin psi, 0)``, ``e_ml = (-sin psi, cos psi, 0)`` the heading frame
(``psi = Problem.heading_yaw``) and ``W`` the reference force; leading ``f_L = F - f_T``.
``reference="instantaneous"`` (default): ``W = F(t)``, the current total.
``reference="heel_strike"``: ``W = F(t_HS)``, the total at the leading foot's heel strike
(Ren et al.'s and OpenSimRT's form). ``anterior="exponential"`` replaces ``c_ap`` by ``c_v`` (what OpenSimRT's
current code does).

Moments: with the forces applied at the ankle points ``a_k``, the ankles must supply
``tau_0 = M_O - sum_k a_k x f_k``. The trailing ankle moment is ``c_v tau_0`` (or, with
``reference="heel_strike"``, ``c_v`` times the trailing ankle moment at the reference
sample, ``M_O - a_T x F`` there) and the leading one the rest, so both the force and the
moment equations hold identically. Each ankle wrench becomes a CoP on its sole's plane
plus a vertical free moment, exact while ``f_z > 0`` (see
:func:`~grfdist.strategies.closed_form.cops_from_ankle_wrenches`). Single support:
the whole demand at the ZMP of the sole's plane plus the free yaw moment.

Scope: the rule describes a transition, so the curves apply only from an observed heel
strike to the matching toe off (:mod:`grfdist.support_phases`; events at the first sample of
the new state): ``t = time - heel_strike`` and ``2T = toe_off - heel_strike``, the
trailing foot being the one that lifts off at the toe off. Every other double-support
sample is outside the rule and gets the ZMP lever split instead,

    ``s_a = clip((z - o_b) . (o_a - o_b) / |o_a - o_b|^2, 0, 1)``,  ``s_b = 1 - s_a``,

with ``z`` the ZMP (``Problem.zmp``, plane at the mean sole height) and ``o_a``, ``o_b``
the sole centres (horizontal); ``f_k = s_k F`` and ankle moments ``s_k tau_0`` (above),
so equilibrium holds and a ZMP midway between the feet gives 50/50. These samples have
status ``fallback`` and ``extras["outside_transition"]`` says why (the codes of
:data:`.transition.REASONS`: no heel strike, no toe off, neither, or the landing foot
lifting off again). Real time stamps are required (:mod:`.transition`).

Per-sample statuses: ``singular`` where a foot with a vanishing normal force (below
``min_normal_share F_z``) would need a horizontal moment (kept as a free moment at the
sole centre; this takes precedence over ``fallback``); ``inadmissible`` where a sample
is otherwise ``ok`` (a transition or single support) and a foot pulls, a CoP leaves its
sole or the friction demand (16) exceeds the coefficient. The curves ignore the ZMP,
so with exact moment equilibrium the CoPs often leave the soles: near ``x = 0`` the leading foot carries ``~x^3 F_z`` of normal force
but ``~1.2 x F_ap`` of antero-posterior force (friction, and a lever ``h_0 f_ap / f_z``
at the ankle), near ``x = 2`` the trailing foot likewise.

``extras`` (T,) arrays: ``x``, ``phase_time`` t [s], ``half_duration`` T [s] (NaN outside
transitions), ``trailing`` contact index (-1 outside transitions), ``outside_transition``
(int8 codes above), ``outside_assumption`` (below).

Contact frames: a rule of flat coplanar ground (``assumes_flat_coplanar``); soles at
different heights, single support on any sole and the ``fallback`` substitute of
double support on tilted soles (``extras["outside_assumption"]``) are described in
:mod:`grfdist.strategies.closed_form`.
"""

from __future__ import annotations

import numpy as np

from .closed_form import ankle_moment_demand, cops_from_ankle_wrenches, mark_inadmissible, segment_share
from ..problem import Problem
from ..registry import register
from ..solution import Status
from ..strategy import SolvedArrays, Strategy, StrategyError
from .transition_clock import REASONS, PhaseClock, phase_clock, transition_clock

__all__ = ["K1", "K2", "REASONS", "PhaseClock", "SmoothTransition", "anterior_curve", "phase_clock",
           "vertical_curve"]

K1 = float(np.exp(4.0 / 9.0))
K2 = float(K1 / 2.0 * np.exp(-16.0 / 9.0))


def vertical_curve(x):
    """Trailing share of the vertical and medio-lateral force and of the moments,
    ``exp(-x^3)``, at ``x = t / T``."""
    x = np.asarray(x, dtype=float)
    return np.exp(-x**3)


def anterior_curve(x):
    """Trailing share of the antero-posterior force,
    ``k1 exp(-(x - 2/3)^2) - k2 x``, at ``x = t / T``."""
    x = np.asarray(x, dtype=float)
    return K1 * np.exp(-(x - 2.0 / 3.0) ** 2) - K2 * x


def zmp_lever_shares(problem: Problem, samples: np.ndarray) -> np.ndarray:
    """(S, N) shares of the two supporting contacts of ``samples`` by the ZMP lever rule
    of the module docstring (horizontal sole centres, clamped to [0, 1]); 0 elsewhere."""
    shares = np.zeros((samples.size, problem.n_contacts))
    pair = np.argsort(~problem.support[samples], axis=1, kind="stable")[:, :2]  # (S, 2)
    rows = samples[:, None]
    centres = problem.contact_positions[rows, pair, :2]  # (S, 2, 2)
    share_a = segment_share(centres[:, 0], centres[:, 1], problem.zmp[samples, :2])
    np.put_along_axis(shares, pair, np.stack([share_a, 1.0 - share_a], axis=1), axis=1)
    return shares


@register
class SmoothTransition(Strategy):
    name = "smooth_transition"
    summary = "Smooth transition assumption: trailing foot's load decays along fixed curves of time"
    max_contacts = 2
    assumes_flat_coplanar = True

    def __init__(self, *, reference: str = "instantaneous", anterior: str = "ren",
                 min_normal_share: float = 1e-6):
        if reference not in ("instantaneous", "heel_strike"):
            raise StrategyError(f"smooth_transition reference must be 'instantaneous' or "
                                f"'heel_strike', got {reference!r}")
        if anterior not in ("ren", "exponential"):
            raise StrategyError(f"smooth_transition anterior must be 'ren' or 'exponential', "
                                f"got {anterior!r}")
        if not 0 <= min_normal_share < 1:
            raise StrategyError(f"smooth_transition min_normal_share must be in [0, 1), "
                                f"got {min_normal_share}")
        self.reference = reference
        self.anterior = anterior
        self.min_normal_share = float(min_normal_share)

    def _solve(self, problem: Problem) -> SolvedArrays:
        _, clock = transition_clock(problem, self.name)
        n_t, n = problem.support.shape
        status = np.full(n_t, Status.OK, dtype=np.int8)
        shares = problem.support.astype(float)  # single support: the whole demand

        outside = np.flatnonzero(clock.reason > 0)
        if outside.size:
            shares[outside] = zmp_lever_shares(problem, outside)
        forces = shares[..., None] * problem.force[:, None, :]

        ds = np.flatnonzero(clock.reason == 0)
        if ds.size:
            x = clock.x[ds]
            c_v = vertical_curve(x)
            c_ap = anterior_curve(x) if self.anterior == "ren" else c_v
            lead, trail = clock.leading[ds], clock.trailing[ds]
            ref = ds if self.reference == "instantaneous" else clock.reference[ds]
            f_trail = _trailing_force(problem.force[ref], problem.heading_yaw[ref],
                                      problem.heading_yaw[ds], c_ap, c_v)
            forces[ds, trail] = f_trail
            forces[ds, lead] = problem.force[ds] - f_trail

        tau_0 = ankle_moment_demand(problem, forces)
        ankle_moments = shares[..., None] * tau_0[:, None, :]
        if ds.size:
            if self.reference == "instantaneous":
                tau_trail = c_v[:, None] * tau_0[ds]
            else:
                a_trail = problem.ankle_points[ref, trail]
                whole = problem.moment[ref] - np.cross(a_trail, problem.force[ref])
                tau_trail = c_v[:, None] * whole
            ankle_moments[ds, trail] = tau_trail
            ankle_moments[ds, lead] = tau_0[ds] - tau_trail

        cops, moments, substituted = cops_from_ankle_wrenches(
            problem, forces, ankle_moments, min_normal_share=self.min_normal_share)
        status[outside] = Status.FALLBACK
        status[substituted] = Status.SINGULAR
        mark_inadmissible(problem, forces, cops, status)
        extras = {"x": clock.x, "phase_time": clock.t, "half_duration": clock.half_duration,
                  "trailing": clock.trailing, "outside_transition": clock.reason}
        return SolvedArrays(forces, cops, moments, status, extras=extras)


def _trailing_force(reference_force, reference_yaw, yaw, c_ap, c_v) -> np.ndarray:
    """(D, 3) trailing force: the reference force's heading-frame components (at the
    reference sample's heading) scaled by the curves, along the current heading axes."""
    ap_ref = np.stack([np.cos(reference_yaw), np.sin(reference_yaw)], axis=1)
    ml_ref = np.stack([-np.sin(reference_yaw), np.cos(reference_yaw)], axis=1)
    ap_now = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)
    ml_now = np.stack([-np.sin(yaw), np.cos(yaw)], axis=1)
    f_ap = (reference_force[:, :2] * ap_ref).sum(axis=1)
    f_ml = (reference_force[:, :2] * ml_ref).sum(axis=1)
    horizontal = (c_ap * f_ap)[:, None] * ap_now + (c_v * f_ml)[:, None] * ml_now
    return np.column_stack([horizontal, c_v * reference_force[:, 2]])
