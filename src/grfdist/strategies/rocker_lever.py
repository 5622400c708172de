"""Rocker lever: the ZMP shared between physiological CoP priors of the two soles,
forces through a virtual pivot above the ZMP. Closed form, vectorised over time.

Walking double support has a typical CoP in each foot (foot rockers): the trailing
foot rolls over its forefoot, the leading foot has just landed on its heel and its
CoP advances as it takes the load. With ``r_k`` the rear edge of sole k, ``u_k`` its
long axis and ``L_k = 2 X_k`` its length, the prior CoPs are

    trailing  p_T = r_T + a_T L_T u_T,
    leading   p_L(s) = r_L + (a_0 + a_1 s) L_L u_L,

with ``s`` the leading foot's share of the normal force. The leading foot is the one
further forward along the heading (``Problem.heading_yaw``), so the rule is for
forward walking. Defaults (fractions of sole length from the rear edge; on recorded
feet the sole runs from the heel to the toe tip whatever the marker set, with the
metatarsal heads at 0.635 (fifth) to 0.74 (second), :mod:`grfdist.human.body.feet`):
``trailing_cop = 0.68`` (the metatarsal heads: with the sole of
:mod:`grfdist.human.body.feet` they sit at 1/1.35 = 0.74 of its length),
``leading_cop_start = 0.15`` (under the heel) and ``leading_cop_gain = 0.11`` (the
heel-rocker advance while the foot takes the load); the antero-posterior force's
``pivot_height = 2.17`` m, ``shear_exchange = 0.21`` and ``exchange_ap_weight = -2.09``
(below). They are the rounded fit (:func:`grfdist.studies.fitting.fit_rocker`) to the 12 trials of
Schreiber & Moissenet (2019, Sci. Data 6:111) with the plates' support mask;
``experiments/validate_human.py --loso`` repeats the fit leaving one subject out
(:func:`grfdist.studies.fitting.loso`) and reports held-out and in-sample scores.

Share: the ZMP ``z`` (plane at the mean sole height) must be ``(1 - s) p_T + s p_L(s)``
along the heading ``h``:

    a_1 L_L (u_L . h) s^2 + (p_L(0) - p_T) . h s - (z - p_T) . h = 0,

whose root in [0, 1] is taken (clamped; ``s`` is monotonic in ``(z - p_T) . h``
while ``p_L(0)`` is ahead of ``p_T``). The CoPs are the priors shifted by the same
vector ``e = q - (1 - s) p_T - s p_L`` (the least ``sum_k s_k |shift_k|^2`` that puts
the share-weighted CoP on the demand's line of action, ``q`` its point on the plane
``z = sum_k s_k z_k``); with the quadratic root ``e`` is lateral. Where ``e`` takes one
CoP out of its sole, that CoP is clamped to the sole's rectangle and the other moves
so that ``sum_k s_k p_k`` stays at ``q`` (kept when it then lies inside its own sole).
``cop_contraction`` c (default 0; :mod:`.rocker_anchored` uses it) first moves the priors
towards each other along the heading with the share-weighted point and the shares held,
``p_T += s_L c L h``, ``p_L -= s_T c L h`` (``L`` the mean sole length).

Forces: a virtual pivot ``P = q + (h_p / F_z) F`` on the demand's line of action,
``h_p`` = ``pivot_height`` above the ZMP (ground reaction forces of walking point
roughly at a point above the centre of mass), plus an exchange ``x`` of
antero-posterior force from the leading foot to the trailing one:

    f_k = s_k F + s_k F_z [((q - p_k) . h) h + (q_z - z_k) e_z] / h_p  +/-  x h,
    x = s_T s_L (beta F_z + gamma s_T (F . h))     (+ trailing, - leading),

with ``beta`` = ``shear_exchange`` and ``gamma`` = ``exchange_ap_weight`` (with
``gamma < 0`` the trailing foot takes less of the demand's antero-posterior force than
its vertical share ``s_T``). ``x`` vanishes as either share does, so the split joins
single support continuously. The trailing foot pushes forward and the leading foot brakes
(measured double support: each foot's shear is further from its share of ``F`` than a
single pivot makes it, :func:`grfdist.studies.fitting.fit_shear`); the lateral force is
shared like the vertical one (a lateral lever towards ``P`` would make the feet push
inwards far more than measured). ``sum_k f_k = F`` because ``sum_k s_k (q - p_k) = 0``
and the exchange cancels. ``beta = gamma = 0`` is the pivot alone (the rule before
the exchange, with ``pivot_height = 1.4``). The moment equations are then closed exactly: both CoPs
move by the same horizontal ``delta`` that cancels the horizontal moment left about
the origin (``delta_x = -R_y / F_z``, ``delta_y = R_x / F_z``; zero on coplanar
soles), and the vertical moment left, ``tau = M_z - sum_k (p_k x f_k)_z``, is shared
as free moments ``tau_k = s_k tau``. All six equations hold to rounding.

Phase prior (``phase_weight`` w > 0, for a demand whose ZMP is blurred, such as one
from markers): on the samples of a transition (an observed heel strike to the matching
toe off, :mod:`.transition`) the leading share is blended with a ramp of the time
within double support,

    s = (1 - w) s_ZMP + w g(tau),   g(tau) = clip((tau - tau_0) / (tau_1 - tau_0), 0, 1),

with ``tau = (t - t_HS) / (t_TO - t_HS)`` in [0, 1), ``tau_0`` = ``phase_start`` and
``tau_1`` = ``phase_end`` (fractions of the double support's duration; ``g`` is the
share of the foot that landed); other double-support samples keep ``s_ZMP``
(``extras["outside_transition"]`` says why, ``extras["phase"]`` holds ``tau``, NaN
outside transitions). Equilibrium still holds exactly: the share-weighted prior is
then off the ZMP, and the common shift ``e`` above moves both CoPs along the heading
too. The default ``w = 0`` is the rule fitted to the plates' sharp ZMP (any ``w > 0``
scores worse there). Fitted to the markers' demand of :mod:`grfdist.human.body.segments`
(:func:`grfdist.studies.fitting.fit_phase_prior`; 15 Hz cut-off) the prior is ``w`` 0.3-0.4,
``tau_0`` 0.3-0.35, ``tau_1`` 0.85-0.9, the defaults of ``tau_0`` and ``tau_1``.
Real time stamps are needed only with ``w > 0``.

Single support: the foot takes ``F`` at the ZMP of its sole's plane plus the vertical
free moment that closes the yaw equation. Statuses: ``singular`` where the share is
clamped (the ZMP lies behind the trailing prior or ahead of the leading one) or the
prior CoPs do not separate along the heading (steps shorter than about half a sole
length, ``(p_L(0) - p_T) . h <= min_separation``: the share is then the ZMP lever
between the sole centres, ``clip((z - o_T) . (o_L - o_T) / |o_L - o_T|^2, 0, 1)``); ``inadmissible`` where a CoP leaves its
sole or the friction demand (16) exceeds the coefficient.

Contact frames: a rule of flat coplanar ground (``assumes_flat_coplanar``); soles at
different heights, single support on any sole and the ``fallback`` substitute of
double support on tilted soles (``extras["outside_assumption"]``) are described in
:mod:`grfdist.strategies.closed_form`.
"""

from __future__ import annotations

import numpy as np

from .closed_form import mark_inadmissible, segment_share, single_support_split
from .transition_clock import transition_clock
from ..problem import Problem, line_of_action_point
from ..registry import register
from ..solution import Status
from ..strategy import SolvedArrays, Strategy, StrategyError

__all__ = ["RockerLever"]


@register
class RockerLever(Strategy):
    name = "rocker_lever"
    summary = ("ZMP lever between foot-rocker CoP priors (trailing forefoot, advancing "
               "leading heel), forces through a virtual pivot")
    max_contacts = 2
    assumes_flat_coplanar = True
    #: the parameters ``grfdist calibrate`` may fit, with their ranges
    fit = {"trailing_cop": (0.5, 0.85), "leading_cop_start": (0.0, 0.35),
           "leading_cop_gain": (0.0, 0.3)}

    def __init__(self, *, trailing_cop: float = 0.68, leading_cop_start: float = 0.15,
                 leading_cop_gain: float = 0.11, pivot_height: float = 2.17,
                 shear_exchange: float = 0.21, exchange_ap_weight: float = -2.09,
                 phase_weight: float = 0.0, phase_start: float = 0.3, phase_end: float = 0.9,
                 min_separation: float = 1e-3, cop_contraction: float = 0.0):
        for label, value in (("trailing_cop", trailing_cop), ("leading_cop_start", leading_cop_start)):
            if not 0.0 <= value <= 1.0:
                raise StrategyError(f"rocker_lever: {label} is a fraction of sole length in "
                                    f"[0, 1], got {value}")
        if not 0.0 <= leading_cop_start + leading_cop_gain <= 1.0:
            raise StrategyError("rocker_lever: leading_cop_start + leading_cop_gain must be in "
                                f"[0, 1], got {leading_cop_start + leading_cop_gain}")
        if not pivot_height > 0:
            raise StrategyError(f"rocker_lever: pivot_height must be positive [m], got {pivot_height}")
        if not -1.0 <= shear_exchange <= 1.0:
            raise StrategyError(f"rocker_lever: shear_exchange is a fraction of s_T s_L F_z in "
                                f"[-1, 1], got {shear_exchange}")
        if not -5.0 <= exchange_ap_weight <= 5.0:
            raise StrategyError(f"rocker_lever: exchange_ap_weight must be in [-5, 5], got {exchange_ap_weight}")
        if not 0.0 <= cop_contraction <= 0.5:
            raise StrategyError("rocker_lever: cop_contraction is a fraction of sole length in "
                                f"[0, 0.5], got {cop_contraction}")
        if not min_separation >= 0:
            raise StrategyError(f"rocker_lever: min_separation must be >= 0 m, got {min_separation}")
        if not 0.0 <= phase_weight <= 1.0:
            raise StrategyError(f"rocker_lever: phase_weight must be in [0, 1], got {phase_weight}")
        if not 0.0 <= phase_start < phase_end <= 1.0:
            raise StrategyError("rocker_lever: phase_start and phase_end are fractions of the "
                                "double support's duration with 0 <= phase_start < phase_end "
                                f"<= 1, got {phase_start} and {phase_end}")
        self.trailing_cop = float(trailing_cop)
        self.leading_cop_start = float(leading_cop_start)
        self.leading_cop_gain = float(leading_cop_gain)
        self.pivot_height = float(pivot_height)  # m
        self.shear_exchange = float(shear_exchange)
        self.exchange_ap_weight = float(exchange_ap_weight)
        self.cop_contraction = float(cop_contraction)
        self.phase_weight = float(phase_weight)
        self.phase_start = float(phase_start)
        self.phase_end = float(phase_end)
        self.min_separation = float(min_separation)  # m

    def _solve(self, problem: Problem) -> SolvedArrays:
        forces, cops, moments = single_support_split(problem)
        status = np.full(problem.n_samples, Status.OK, dtype=np.int8)
        extras = {}
        phase_share = None
        if self.phase_weight > 0:
            _, clock = transition_clock(problem, self.name)
            phase = clock.x / 2.0  # t / D, fraction of the double support
            ramp = np.clip((phase - self.phase_start) / (self.phase_end - self.phase_start), 0, 1)
            phase_share = (ramp, clock.leading)
            extras = {"phase": phase, "outside_transition": clock.reason}

        double = np.flatnonzero(problem.n_support == 2)
        if double.size:
            f, p, tau, singular = self._double_support(problem, double, phase_share)
            forces[double], cops[double], moments[double] = f, p, tau
            status[double[singular]] = Status.SINGULAR

        mark_inadmissible(problem, forces, cops, status)
        return SolvedArrays(forces, cops, moments, status, extras=extras)

    def priors(self, problem: Problem, idx: np.ndarray):
        """``(p_T, p_L(0), gain)`` (D, 2) of the double-support samples ``idx``, and their
        ``(u, h, lead)``: the soles' long axes (D, 2, 2), the heading (D, 2) and the
        leading foot (D,)."""
        centres = problem.contact_positions[idx]  # (D, 2, 3)
        u = problem.contact_rotation[idx][..., :2, 0]  # (D, 2, 2) sole x axes (cos, sin of yaw)
        length = 2.0 * problem.half_length  # (2,)
        rear = centres[..., :2] - (length / 2)[None, :, None] * u
        psi = problem.heading_yaw[idx]
        h = np.stack([np.cos(psi), np.sin(psi)], axis=1)  # (D, 2)
        forward = np.einsum("dkj,dj->dk", centres[..., :2], h)
        lead = np.argmax(forward, axis=1)
        return self._priors(problem, idx, rear, u, length, lead, h), (u, h, lead)

    def _double_support(self, problem: Problem, idx: np.ndarray, phase_share=None):
        F = problem.force[idx]
        M = problem.moment[idx]
        centres = problem.contact_positions[idx]  # (D, 2, 3)
        (p_t, p_l0, gain), (u, h, lead) = self.priors(problem, idx)
        trail = 1 - lead
        rows = np.arange(idx.size)
        z_soles = centres[..., 2]
        zmp = line_of_action_point(F, M, z_soles.mean(axis=1))[:, :2]
        a = (gain * h).sum(axis=1)
        b = ((p_l0 - p_t) * h).sum(axis=1)
        c = -((zmp - p_t) * h).sum(axis=1)
        separated = b > self.min_separation
        s = _quadratic_share(a, np.where(separated, b, 1.0), c)
        clamped = (s < 0.0) | (s > 1.0) | ~separated
        centre_share = segment_share(centres[rows, lead, :2], centres[rows, trail, :2], zmp)
        s = np.where(separated, np.clip(s, 0.0, 1.0), centre_share)
        if phase_share is not None:
            ramp, landed = phase_share[0][idx], phase_share[1][idx]
            ramp = np.where(landed == lead, ramp, 1.0 - ramp)  # the rocker's leading foot
            s = np.where(np.isfinite(ramp), (1.0 - self.phase_weight) * s
                         + self.phase_weight * ramp, s)

        shares = np.zeros((idx.size, 2))
        shares[rows, lead] = s
        shares[rows, trail] = 1.0 - s
        prior = np.zeros((idx.size, 2, 2))
        prior[rows, lead] = p_l0 + s[:, None] * gain
        prior[rows, trail] = p_t
        q_z = (shares * z_soles).sum(axis=1)
        q = line_of_action_point(F, M, q_z)
        shift = q[:, :2] - np.einsum("dk,dkj->dj", shares, prior)
        closer = self.cop_contraction * float(np.mean(2.0 * problem.half_length)) * h  # (D, 2)
        prior[rows, trail] += shares[rows, lead, None] * closer
        prior[rows, lead] -= shares[rows, trail, None] * closer
        planar = _keep_in_soles(prior + shift[:, None, :], shares, centres[..., :2], u,
                                problem.half_length, problem.half_width)
        cops = np.concatenate([planar, z_soles[..., None]], axis=-1)

        lever = q[:, None, :] - cops  # (D, 2, 3)
        along = np.einsum("dkj,dj->dk", lever[..., :2], h)
        sagittal = np.concatenate([along[..., None] * h[:, None, :], lever[..., 2:]], axis=-1)
        forces = shares[..., None] * (F[:, None, :]
                                      + F[:, 2, None, None] * sagittal / self.pivot_height)
        both = shares[:, 0] * shares[:, 1]  # s_T s_L
        exchange = both * (self.shear_exchange * F[:, 2]
                           + self.exchange_ap_weight * shares[rows, trail] * (F[:, :2] * h).sum(axis=1))
        forces[rows, trail, :2] += exchange[:, None] * h
        forces[rows, lead, :2] -= exchange[:, None] * h
        residual = M - np.cross(cops, forces).sum(axis=1)  # moment the forces leave, about O
        cops[..., 0] += (-residual[:, 1] / F[:, 2])[:, None]
        cops[..., 1] += (residual[:, 0] / F[:, 2])[:, None]
        yaw_left = M[:, 2] - np.cross(cops, forces).sum(axis=1)[:, 2]
        moments = np.zeros_like(forces)
        moments[..., 2] = shares * yaw_left[:, None]
        return forces, cops, moments, clamped


    def _priors(self, problem: Problem, idx: np.ndarray, rear, u, length, lead, h):
        """(p_T, p_L(0), gain) (D, 2) of the double-support samples ``idx``: the priors
        at fractions of sole length from the rear edges ``rear`` along the long axes ``u``
        (``lead`` the leading foot per sample, ``h`` the heading); ``p_L(s) = p_L(0) + s
        gain``."""
        rows = np.arange(idx.size)
        trail = 1 - lead
        u_l, u_t = u[rows, lead], u[rows, trail]
        len_l, len_t = length[lead], length[trail]
        p_t = rear[rows, trail] + (self.trailing_cop * len_t)[:, None] * u_t
        p_l0 = rear[rows, lead] + (self.leading_cop_start * len_l)[:, None] * u_l
        gain = (self.leading_cop_gain * len_l)[:, None] * u_l  # p_L(s) = p_l0 + s gain
        return p_t, p_l0, gain


def _keep_in_soles(cops, shares, centres, u, half_length, half_width) -> np.ndarray:
    """(D, 2, 2) CoPs with the share-weighted CoP ``sum_k s_k p_k`` unchanged, moved
    back into the soles where the common shift took one out: that CoP is clamped to
    its rectangle (sole frame: ``u`` the long axis, half sizes ``X_k``, ``Y_k``) and the
    other takes ``p_j = (sum_k s_k p_k - s_k p_k') / s_j``; kept only where that one
    then lies inside its own sole (otherwise the sample stays as it was)."""
    v = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    rel = cops - centres
    along, across = (rel * u).sum(-1), (rel * v).sum(-1)  # (D, 2)
    limit_x, limit_y = np.asarray(half_length)[None, :], np.asarray(half_width)[None, :]
    clamped = (np.clip(along, -limit_x, limit_x)[..., None] * u
               + np.clip(across, -limit_y, limit_y)[..., None] * v + centres)
    outside = (np.abs(along) > limit_x) | (np.abs(across) > limit_y)
    target = np.einsum("dk,dkj->dj", shares, cops)
    out = cops.copy()
    for k in (0, 1):
        j = 1 - k
        rows = np.flatnonzero(outside[:, k] & ~outside[:, j] & (shares[:, j] > 1e-6))
        if not rows.size:
            continue
        other = (target[rows] - shares[rows, k, None] * clamped[rows, k]) / shares[rows, j, None]
        rel_j = other - centres[rows, j]
        inside = ((np.abs((rel_j * u[rows, j]).sum(-1)) <= half_length[j])
                  & (np.abs((rel_j * v[rows, j]).sum(-1)) <= half_width[j]))
        rows = rows[inside]
        out[rows, k], out[rows, j] = clamped[rows, k], other[inside]
    return out


def _quadratic_share(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Root of ``a s^2 + b s + c = 0`` continuous with ``-c / b`` as ``a -> 0``
    (b > 0): ``s = 2 (-c) / (b + sqrt(b^2 - 4 a c))``; where the discriminant is
    negative the vertex ``-b / (2 a)`` (then clamped by the caller)."""
    disc = b * b - 4.0 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        s = -2.0 * c / (b + root)
        vertex = -b / (2.0 * a)
    return np.where(disc >= 0, s, vertex)
