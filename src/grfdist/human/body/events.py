"""Gait events from marker motion only: heel strike and toe off of each foot.

Every method works on a cubic-spline interpolant of the markers evaluated every
``step`` seconds and starts from the events of Zeni et al. (2008, Gait & Posture
27:710), which need no parameter and give one candidate per step:

- ``"zeni"`` (default): with ``d`` the walking direction (horizontal pelvis
  displacement over the trial) and the pelvis centre ``P`` (mean of the pelvis
  markers), heel strike is a local maximum of ``(heel - P) . d`` and toe off a local
  minimum of ``(forefoot - P) . d`` (forefoot: second metatarsal head here).
- ``"foot_velocity"`` (O'Connor et al. 2007, Gait & Posture 25:469): with the foot
  centre ``c`` the midpoint of heel and forefoot, heel strike is the local minimum of
  the vertical velocity ``dc_z/dt`` and toe off its local maximum.
- ``"acceleration"`` (Hreljac & Marshall 2000, J. Biomech. 33:783): heel strike is
  the local maximum of the heel's vertical acceleration, toe off the local maximum of
  the forefoot's forward acceleration ``d^2(forefoot . d)/dt^2``.

The derivative-based methods low-pass the markers first (zero-lag 2nd-order
Butterworth, ``cutoff`` 7 Hz, the value of O'Connor et al.); for each Zeni candidate
they take the extremum of their own signal nearest to it within ``max_delay``
(0.15 s), else keep the Zeni instant.

Optional refinement of the Zeni heel strike (``heel_speed``, m/s): the first
instant within ``max_delay`` after the Zeni instant at which the heel marker's
horizontal speed falls below ``heel_speed`` (a foot-velocity threshold, cf. O'Connor
et al. 2007, Ghoussayni et al. 2004). 0.3 m/s was calibrated on the 12 trials of
Schreiber & Moissenet (2019) against their plates (error +1 +- 12.5 ms); it is off by
default.

Defaults: Zeni's heel strike and Hreljac & Marshall's toe off (``"zeni"`` /
``"acceleration"``), no parameter fitted to any data. The rule behind the choice is
physical: a stance mask that starts too early or ends too late costs a ZMP-based
split little (a foot the ZMP has not reached, or has left, takes next to no load),
one that starts late or ends early forces a loaded foot's share onto the other foot.
On the 12 trials of Schreiber & Moissenet (2019) (marker minus plate onset / release
at 20 N, ``experiments/validate_human.py --events``), the heel strike of Zeni comes
43 +- 11 ms before the onset (range -57 .. -25 ms), the only method always early
(foot velocity +14 +- 12, acceleration +16 +- 46 ms); the toe off of Hreljac &
Marshall 24 +- 8 ms after the release (range +5 .. +41 ms), the only one always late
(Zeni +6 +- 8 with -10 ms at worst, foot velocity -18 +- 11). Choosing the pair inside
each leave-one-subject-out fold by the training subjects' score picks this pair in
every fold.

Only the dominant Zeni extremum within ``ZENI_SEPARATION`` (0.15 s) on either side is
an event: marker noise splits one step's extremum into a cluster of local ones (2 mm of
noise left 3 of the 12 shared trials without a double support); a clean signal has one
extremum per step, and its events are unchanged.

Without pelvis markers the mean of the two heels stands in for ``P``.
The support of a foot is the set of samples between one of its heel strikes and the
next toe off; before the first event it is in support iff that event is a toe off.
A sample within :data:`EVENT_TIME_SLACK` of an event counts as at it (on the event's
side): events lie on a 1 ms grid that often falls on the samples of a 1 kHz force
plate, where round-off alone would otherwise decide the side, and so would a shift of
the trial's clock.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["EVENT_METHODS", "GaitEvent", "detect_events", "support_from_events"]

#: event detection methods of :func:`detect_events`
EVENT_METHODS = ("zeni", "foot_velocity", "acceleration")


@dataclass(frozen=True)
class GaitEvent:
    foot: str
    kind: str  # "heel_strike" | "toe_off"
    time: float  # s


def _local_extrema(values: np.ndarray, maxima: bool) -> np.ndarray:
    v = values if maxima else -values
    inner = (v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])
    return np.flatnonzero(inner) + 1


def _dominant_extrema(values: np.ndarray, maxima: bool, half_window: int) -> np.ndarray:
    """The local extrema of ``values`` that are also the extreme of the ``half_window``
    samples on either side (the first of equal ones): marker noise splits one step's
    extremum into a cluster of local ones, of which only the dominant is an event."""
    v = values if maxima else -values
    out = []
    for i in _local_extrema(values, maxima):
        lo, hi = max(i - half_window, 0), min(i + half_window + 1, v.size)
        if v[i] >= v[lo:hi].max() and not (out and i - out[-1] <= half_window and v[out[-1]] >= v[i]):
            out.append(int(i))
    return np.asarray(out, dtype=int)


def _lowpass(time: np.ndarray, xyz: np.ndarray, cutoff: float) -> np.ndarray:
    """Zero-lag 2nd-order Butterworth low-pass of (T, 3) samples at ``cutoff`` Hz."""
    rate = 1.0 / float(np.median(np.diff(time)))
    if not 0 < cutoff < rate / 2:
        raise ValueError(f"cutoff {cutoff} Hz must lie in (0, {rate / 2:g}) Hz for "
                         f"markers at {rate:g} Hz")
    if len(time) < 10:
        raise ValueError(f"markers: {len(time)} frames are too few to filter (need 10)")
    from scipy.signal import butter, filtfilt
    b, a = butter(2, cutoff / (rate / 2))
    return filtfilt(b, a, xyz, axis=0)


#: a sample this close [s] to an event (before it or after it) counts as at the event;
#: far above the round-off of a clock of a few hundred seconds (~1e-13 s), far below
#: any sampling period (1e-4 s at 10 kHz)
EVENT_TIME_SLACK = 1e-7

#: Zeni candidates of one foot closer than this [s] to a larger one are not events
ZENI_SEPARATION = 0.15


def _nearest_extremum(fine: np.ndarray, signal: np.ndarray, maxima: bool, anchor: int,
                      max_delay: float) -> int:
    """Index of the local extremum of ``signal`` nearest to ``fine[anchor]`` within
    ``max_delay`` s, else ``anchor``."""
    candidates = _local_extrema(signal, maxima)
    if candidates.size == 0:
        return anchor
    best = candidates[np.argmin(np.abs(fine[candidates] - fine[anchor]))]
    return int(best) if abs(fine[best] - fine[anchor]) <= max_delay else anchor


def detect_events(time: np.ndarray, feet: dict, pelvis: np.ndarray | None, *,
                  heel_strike: str = "zeni", toe_off: str = "zeni",
                  heel_speed: float | None = None, max_delay: float = 0.15,
                  cutoff: float = 7.0, step: float = 0.001,
                  direction: np.ndarray | None = None) -> list[GaitEvent]:
    """Heel strikes and toe offs of every foot, sorted by time.

    ``time`` (T,) s of the marker frames; ``feet`` foot name -> (heel (T, 3),
    forefoot (T, 3)) marker trajectories [m, z up]; ``pelvis`` (T, 3) or None;
    ``heel_strike`` / ``toe_off`` the method of each event (:data:`EVENT_METHODS`);
    ``heel_speed`` [m/s] the optional refinement of the Zeni heel strike;
    ``cutoff`` [Hz] the low-pass of the derivative-based methods; ``direction`` (2,)
    the walking direction (None: the pelvis's travel; :mod:`grfdist.human.body.treadmill`
    resolves it from the settings). See the module docstring.
    """
    for label, method in (("heel_strike", heel_strike), ("toe_off", toe_off)):
        if method not in EVENT_METHODS:
            raise ValueError(f"{label} method must be one of {EVENT_METHODS}, got {method!r}")
    if heel_speed is not None and heel_strike != "zeni":
        raise ValueError(f"heel_speed refines the 'zeni' heel strike only, not {heel_strike!r}")
    from scipy.interpolate import CubicSpline
    time = np.asarray(time, dtype=float)
    fine = np.arange(time[0], time[-1] + 0.5 * step, step)
    fine = fine[fine <= time[-1]]
    heels = {k: CubicSpline(time, np.asarray(h, dtype=float)) for k, (h, _) in feet.items()}
    fores = {k: CubicSpline(time, np.asarray(f, dtype=float)) for k, (_, f) in feet.items()}
    if pelvis is None:
        centre = np.mean([heels[k](fine) for k in feet], axis=0)
    else:
        centre = CubicSpline(time, np.asarray(pelvis, dtype=float))(fine)
    if direction is None:
        travel = centre[-1, :2] - centre[0, :2]
        if np.linalg.norm(travel) < 1e-6:
            raise ValueError("markers: the pelvis does not travel; cannot tell the walking direction")
        direction = travel / np.linalg.norm(travel)
    direction = np.asarray(direction, dtype=float)

    events: list[GaitEvent] = []
    for name, (heel_xyz, fore_xyz) in feet.items():
        heel_rel = (heels[name](fine)[:, :2] - centre[:, :2]) @ direction
        fore_rel = (fores[name](fine)[:, :2] - centre[:, :2]) @ direction
        strikes = _dominant_extrema(heel_rel, True, int(round(ZENI_SEPARATION / step)))
        offs = _dominant_extrema(fore_rel, False, int(round(ZENI_SEPARATION / step)))
        if heel_speed is not None:
            speed = np.linalg.norm(heels[name](fine, 1)[:, :2], axis=1)
            strikes = [_first_below(fine, speed, i, heel_speed, max_delay) for i in strikes]
        if heel_strike != "zeni" or toe_off != "zeni":
            heel_f = CubicSpline(time, _lowpass(time, np.asarray(heel_xyz, float), cutoff))
            fore_f = CubicSpline(time, _lowpass(time, np.asarray(fore_xyz, float), cutoff))
            vz = 0.5 * (heel_f(fine, 1)[:, 2] + fore_f(fine, 1)[:, 2])  # foot centre
            signals = {  # method -> (heel-strike signal, its maxima?, toe-off signal, maxima?)
                "foot_velocity": (vz, False, vz, True),
                "acceleration": (heel_f(fine, 2)[:, 2], True,
                                 fore_f(fine, 2)[:, :2] @ direction, True)}
            if heel_strike != "zeni":
                sig, top = signals[heel_strike][:2]
                strikes = [_nearest_extremum(fine, sig, top, i, max_delay) for i in strikes]
            if toe_off != "zeni":
                sig, top = signals[toe_off][2:]
                offs = [_nearest_extremum(fine, sig, top, i, max_delay) for i in offs]
        events += [GaitEvent(name, "heel_strike", float(fine[i])) for i in strikes]
        events += [GaitEvent(name, "toe_off", float(fine[i])) for i in offs]
    return sorted(events, key=lambda e: e.time)


def _first_below(fine: np.ndarray, speed: np.ndarray, anchor: int, threshold: float,
                 max_delay: float) -> int:
    """First index at or after ``anchor`` within ``max_delay`` s where ``speed`` is
    below ``threshold``, else ``anchor``."""
    window = np.flatnonzero((fine >= fine[anchor]) & (fine <= fine[anchor] + max_delay)
                            & (speed < threshold))
    return int(window[0]) if window.size else anchor


def support_from_events(time: np.ndarray, events: list[GaitEvent], feet) -> np.ndarray:
    """(T, N) kinematic support of the feet (in the order of ``feet``) at ``time`` [s]:
    a foot is in support from each heel strike (inclusive) to its next toe off
    (exclusive), a sample at ``t >= event.time - EVENT_TIME_SLACK`` being at or after
    the event."""
    time = np.asarray(time, dtype=float)
    support = np.zeros((time.size, len(feet)), dtype=bool)
    for k, name in enumerate(feet):
        own = [e for e in events if e.foot == name]
        if not own:
            continue
        state = np.full(time.size, own[0].kind == "toe_off")
        for event in own:
            state[time >= event.time - EVENT_TIME_SLACK] = event.kind == "heel_strike"
        support[:, k] = state
    return support
