"""Gait events from marker motion only: heel strike and toe off of each foot.

Method (documented, two steps, on a cubic-spline interpolant of the markers
evaluated every ``step`` seconds):

1. Zeni et al. (2008, Gait & Posture 27:710): with ``d`` the walking direction
   (horizontal pelvis displacement over the trial) and the pelvis centre ``P`` (mean
   of the pelvis markers), heel-strike candidates are the local maxima of
   ``(heel - P) . d`` and toe-off instants the local minima of ``(forefoot - P) . d``
   (forefoot: the marker the sole model uses, second metatarsal head here).
2. The heel's forward-most instant precedes contact (by 43 +- 11 ms on the trials
   of Schreiber & Moissenet 2019), so heel strike is placed at the first instant
   after it at which the heel marker's horizontal speed falls below ``heel_speed``
   (a foot-velocity threshold, cf. O'Connor et al. 2007, Ghoussayni et al. 2004), if
   that happens within ``max_delay`` (0.15 s), else at the Zeni instant.
   ``heel_speed=None`` keeps Zeni's instant (no refinement). The default 0.3 m/s was
   chosen by comparing 0.3, 0.5 and 1.0 m/s with the plates' onsets of those 12
   trials (error +1 +- 12.5 ms, range -20 .. +23 ms); it is a calibration on that
   data set, not a literature value.

Without pelvis markers the mean of the two heels stands in for ``P``.
The support of a foot is the set of samples between one of its heel strikes and the
next toe off; before the first event it is in support iff that event is a toe off.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = ["GaitEvent", "detect_events", "support_from_events"]


@dataclass(frozen=True)
class GaitEvent:
    foot: str
    kind: str  # "heel_strike" | "toe_off"
    time: float  # s


def _local_extrema(values: np.ndarray, maxima: bool) -> np.ndarray:
    v = values if maxima else -values
    inner = (v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:])
    return np.flatnonzero(inner) + 1


def detect_events(time: np.ndarray, feet: dict, pelvis: np.ndarray | None, *,
                  heel_speed: float | None = 0.3, max_delay: float = 0.15,
                  step: float = 0.001) -> list[GaitEvent]:
    """Heel strikes and toe offs of every foot, sorted by time.

    ``time`` (T,) s of the marker frames; ``feet`` foot name -> (heel (T, 3),
    forefoot (T, 3)) marker trajectories [m, z up]; ``pelvis`` (T, 3) or None.
    """
    time = np.asarray(time, dtype=float)
    fine = np.arange(time[0], time[-1] + 0.5 * step, step)
    fine = fine[fine <= time[-1]]
    heels = {k: CubicSpline(time, np.asarray(h, dtype=float)) for k, (h, _) in feet.items()}
    fores = {k: CubicSpline(time, np.asarray(f, dtype=float)) for k, (_, f) in feet.items()}
    if pelvis is None:
        centre = np.mean([heels[k](fine) for k in feet], axis=0)
    else:
        centre = CubicSpline(time, np.asarray(pelvis, dtype=float))(fine)
    travel = centre[-1, :2] - centre[0, :2]
    if np.linalg.norm(travel) < 1e-6:
        raise ValueError("markers: the pelvis does not travel; cannot tell the walking direction")
    direction = travel / np.linalg.norm(travel)

    events: list[GaitEvent] = []
    for name in feet:
        heel = heels[name](fine)
        heel_rel = (heel[:, :2] - centre[:, :2]) @ direction
        fore_rel = (fores[name](fine)[:, :2] - centre[:, :2]) @ direction
        speed = np.linalg.norm(heels[name](fine, 1)[:, :2], axis=1)
        for i in _local_extrema(heel_rel, maxima=True):
            j = i
            if heel_speed is not None:
                window = np.flatnonzero((fine >= fine[i]) & (fine <= fine[i] + max_delay)
                                        & (speed < heel_speed))
                j = window[0] if window.size else i
            events.append(GaitEvent(name, "heel_strike", float(fine[j])))
        for i in _local_extrema(fore_rel, maxima=False):
            events.append(GaitEvent(name, "toe_off", float(fine[i])))
    return sorted(events, key=lambda e: e.time)


def support_from_events(time: np.ndarray, events: list[GaitEvent], feet) -> np.ndarray:
    """(T, N) kinematic support of the feet (in the order of ``feet``) at ``time``."""
    time = np.asarray(time, dtype=float)
    support = np.zeros((time.size, len(feet)), dtype=bool)
    for k, name in enumerate(feet):
        own = [e for e in events if e.foot == name]
        if not own:
            continue
        state = np.full(time.size, own[0].kind == "toe_off")
        for event in own:
            state[time >= event.time] = event.kind == "heel_strike"
        support[:, k] = state
    return support
