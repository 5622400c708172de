"""Anchored rocker: :mod:`.rocker_lever` with CoP priors taken from the demand itself,
so that no parameter names a point of one laboratory's marker placement.

Around a double support the demand's own ZMP says where each foot presses: in the
single support just before it, the ZMP *is* the trailing foot's CoP (rolling over its
forefoot), and in the single support just after it, the leading foot's (just landed,
rolling over its heel). Per run of double-support samples ``[t_a, t_b]`` with single
support on both sides, with ``A`` the ZMP at the last single-support sample before it
(time ``t_A``), ``B`` at the first one after it (time ``t_B``), and ``v_A``, ``v_B``
the ZMP's horizontal velocities over the ``speed_window`` of single support before and
after (least-squares slopes, zero with fewer than two samples), the priors are

    trailing  p_T(t) = A + (w_T + k_T (v_A - w_T)) (t - t_A),
    leading   p_L(t) = B - (w_L + k_L (v_B - w_L)) (t_B - t),

with ``w_T = w_L = w`` the ground's velocity under the feet (the median over the
Problem's support samples of the soles' horizontal velocity from the markers: zero on
the ground, the belt's on a treadmill) and ``k_T`` = ``trailing_speed_gain``,
``k_L`` = ``leading_speed_gain`` the share of the single-support CoP speed relative to
the sole that carries on into double support (the trailing foot's forefoot rocker, the
leading foot's heel rocker); and the leading share is the
lever between them, ``s = (z - p_T) . d / |d|^2`` with ``d = p_L - p_T`` (rocker_lever's
quadratic with no gain, along the heading), clamped to [0, 1]; CoPs, forces, the
virtual pivot and the exact moment closure are rocker_lever's.

What this buys: the priors move with the foot's real rockers whatever the markers say
about the sole (a heel marker placed off, a toe marker over the heads, no metatarsal
markers, a treadmill's moving soles), and kinematic events that come early (heel
strike) or late (toe off) cost nothing: between the kinematic and the real event the
ZMP keeps moving with the single-support foot, and the share stays near 0 (or 1).
The soles from the markers are still used to tell the leading foot, to keep CoPs in
their rectangles and for single support. A double support without single support on
one side within the Problem (cut by its ends) keeps rocker_lever's sole-fraction prior
(``trailing_cop``, or ``leading_cop_start`` and ``leading_cop_gain``) for the foot whose
single support is missing; ``extras["anchored"]`` codes each sample: 1 the trailing prior
anchored, 2 the leading one, 3 both, 0 neither (rocker_lever's priors). Real time stamps
are needed. rocker_lever's phase prior is not offered: the anchors already carry the
timing.

Demand: the rule reads the ZMP of a measured total (a lab's plates, a robot's force
sensors). A ZMP blurred by a model of the body's motion (``data.demand: markers``)
misplaces the anchors: on the shared trials it scores 22.7 % BW against
rocker_lever's 9.6 (6.2 with its phase prior), so there rocker_lever stays the rule.

Defaults ``k_T = 0``, ``k_L = 1``, ``speed_window`` 0.03 s: the grid fit
(:func:`grfdist.studies.foreign_lab.fit_anchored`) to the 12 shared trials of Schreiber
& Moissenet (2019) with kinematic events and the plates' demand (held out by subject in
``docs/studies.md``). The anchored priors sit too far apart in the middle of double
support (trailing CoP 5-27 mm behind the measured one, leading 28-3 mm ahead, steady
within a trial), so ``cop_contraction`` = 0.10 of the sole length draws them together
with the shares held (:func:`grfdist.studies.fitting.fit_contraction`, least CoP error:
16.6 -> 10.4 mm, vertical force unchanged); then ``pivot_height`` 1.72 m,
``shear_exchange`` 0.16, ``exchange_ap_weight`` -2.14 (:func:`grfdist.studies.fitting.
fit_shear` on the same trials).
"""

from __future__ import annotations

import numpy as np

from .rocker_lever import RockerLever
from ..problem import Problem, line_of_action_point
from ..registry import register
from ..strategy import StrategyError

__all__ = ["RockerAnchored"]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    padded = np.concatenate([[False], mask, [False]]).astype(int)
    edges = np.flatnonzero(np.diff(padded))
    return list(zip(edges[::2], edges[1::2]))


def _anchored_runs(problem: Problem) -> list[tuple[int, int, bool, bool]]:
    """(start, stop, before, after) of the double-support runs [start, stop) with single
    support just before (``before``) or just after (``after``) them, at least one."""
    single = problem.n_support == 1
    out = []
    for a, b in _runs(problem.n_support == 2):
        before, after = bool(a > 0 and single[a - 1]), bool(b < problem.n_samples and single[b])
        if before or after:
            out.append((a, b, before, after))
    return out


def _ground_velocity(problem: Problem) -> np.ndarray:
    """(2,) the velocity of the ground under the feet: the median, over every sample
    of support of either foot, of the sole's horizontal velocity (finite differences of
    the sole centres): zero on the ground, the belt's on a treadmill (a foot in stance
    travels with its belt; its rockers move it only briefly)."""
    time = np.asarray(problem.time, float)
    if time.size < 2:
        return np.zeros(2)
    velocity = np.diff(problem.contact_positions[..., :2], axis=0) / np.diff(time)[:, None, None]
    both = problem.support[1:] & problem.support[:-1]
    samples = velocity[both]
    return np.median(samples, axis=0) if samples.size else np.zeros(2)


def _slope(time: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(2,) least-squares velocity of ``points`` (K, 2) over ``time`` (K,); zero for K < 2."""
    if time.size < 2 or np.ptp(time) <= 0:
        return np.zeros(2)
    dt = time - time.mean()
    return (dt[:, None] * (points - points.mean(axis=0))).sum(axis=0) / (dt * dt).sum()


@register
class RockerAnchored(RockerLever):
    name = "rocker_anchored"
    summary = ("ZMP lever between CoP priors anchored on the demand's ZMP in the single "
               "supports around each double support, moved by their rockers")
    #: the parameters ``grfdist calibrate`` may fit, with their ranges
    fit = {"trailing_speed_gain": (0.0, 1.0), "leading_speed_gain": (0.0, 2.0),
           "speed_window": (0.01, 0.1)}

    def __init__(self, *, trailing_speed_gain: float = 0.0, leading_speed_gain: float = 1.0,
                 speed_window: float = 0.03, trailing_cop: float = 0.68,
                 leading_cop_start: float = 0.15, leading_cop_gain: float = 0.11,
                 pivot_height: float = 1.72, shear_exchange: float = 0.16,
                 exchange_ap_weight: float = -2.14, min_separation: float = 1e-3,
                 cop_contraction: float = 0.10):
        super().__init__(trailing_cop=trailing_cop, leading_cop_start=leading_cop_start,
                         leading_cop_gain=leading_cop_gain, pivot_height=pivot_height,
                         shear_exchange=shear_exchange, exchange_ap_weight=exchange_ap_weight,
                         min_separation=min_separation, cop_contraction=cop_contraction)
        for label, value in (("trailing_speed_gain", trailing_speed_gain),
                             ("leading_speed_gain", leading_speed_gain)):
            if not 0.0 <= value <= 2.0:
                raise StrategyError(f"rocker_anchored: {label} must be in [0, 2], got {value}")
        if not speed_window >= 0:
            raise StrategyError(f"rocker_anchored: speed_window must be >= 0 s, got {speed_window}")
        self.trailing_speed_gain = float(trailing_speed_gain)
        self.leading_speed_gain = float(leading_speed_gain)
        self.speed_window = float(speed_window)

    def _window_velocity(self, single: np.ndarray, time: np.ndarray, zmp: np.ndarray, edge: int,
                         step: int) -> np.ndarray:
        """(2,) the ZMP's velocity over the ``speed_window`` [s] of single support that ends
        (``step`` -1) or starts (+1) at sample ``edge``: the chord between the ZMP at the
        edge and the ZMP interpolated linearly at ``speed_window`` from it (shorter where the
        single support is), so the estimate does not depend on the sampling interval; zero
        without a second sample."""
        k = edge
        while 0 <= k + step < single.size and single[k + step] \
                and abs(time[k + step] - time[edge]) < self.speed_window:
            k += step
        if 0 <= k + step < single.size and single[k + step]:  # interpolate at the window's end
            span = self.speed_window
            w = (span - abs(time[k] - time[edge])) / abs(time[k + step] - time[k])
            far = zmp[k] + w * (zmp[k + step] - zmp[k])
        else:
            span, far = abs(time[k] - time[edge]), zmp[k]
        if span <= 0:
            return np.zeros(2)
        return (zmp[edge] - far) / span * (-step)

    def _priors(self, problem: Problem, idx: np.ndarray, rear, u, length, lead, h):
        p_t, p_l0, gain = super()._priors(problem, idx, rear, u, length, lead, h)
        time = np.asarray(problem.time, float)
        heights = problem.contact_positions[..., 2].mean(axis=1)
        zmp = line_of_action_point(problem.force, problem.moment, heights)[:, :2]
        ground = _ground_velocity(problem)
        single = problem.n_support == 1
        row = np.full(problem.n_samples, -1)
        row[idx] = np.arange(idx.size)
        k_t, k_l = self.trailing_speed_gain, self.leading_speed_gain
        for start, stop, has_before, has_after in _anchored_runs(problem):
            t = time[start:stop]
            rows = row[start:stop]
            if has_before:  # anchored at the switch, half a sample after the last single support
                v_a = self._window_velocity(single, time, zmp, start - 1, -1)
                t_a = 0.5 * (time[start - 1] + time[start])
                anchor = zmp[start - 1] + v_a * (t_a - time[start - 1])
                p_t[rows] = anchor + (ground + k_t * (v_a - ground)) * (t - t_a)[:, None]
            if has_after:  # and half a sample before the first single support after it
                v_b = self._window_velocity(single, time, zmp, stop, +1)
                t_b = 0.5 * (time[stop - 1] + time[stop])
                anchor = zmp[stop] - v_b * (time[stop] - t_b)
                p_l0[rows] = anchor - (ground + k_l * (v_b - ground)) * (t_b - t)[:, None]
                gain[rows] = 0.0
        return p_t, p_l0, gain

    def _solve(self, problem: Problem):
        solved = super()._solve(problem)
        anchored = np.zeros(problem.n_samples, dtype=np.int8)
        for start, stop, before, after in _anchored_runs(problem):
            anchored[start:stop] = int(before) + 2 * int(after)
        solved.extras["anchored"] = anchored
        return solved
