"""The markers of a recorded trial: the check that each foot has its markers, each
marker sampled at chosen times (a cubic spline through the frames it is seen in,
which also fills its gaps), the forefoot point the gait events use, and the gaps
themselves (:class:`MarkerGap`, for ``settings.max_marker_gap``). Errors are raised
as the caller's class ``error`` (:class:`TrialError` for a trial)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ..body.events import detect_events
from ..body.treadmill import DirectionError, belt_shift, resolve_walking
from ..recordings.lab_frames import to_z_up
from ..recordings.readers import MarkerData
from ..recordings.trial_files import check_foot_markers  # noqa: F401 (its home before)
from ..recordings.settings import LabSettings
from .windows import runs

__all__ = ["MarkerGap", "check_foot_markers", "event_forefoot", "gait_events", "marker_gaps", "sample_marker"]


@dataclass(frozen=True)
class MarkerGap:
    """Frames where ``marker`` is not seen: from its last frame seen before
    (``start``, s; the recording's start if none) to its first frame seen after
    (``stop``; the recording's end if none)."""

    marker: str
    start: float
    stop: float

    @property
    def duration(self) -> float:
        return self.stop - self.start


def marker_gaps(markers: MarkerData, names) -> list[MarkerGap]:
    """Every gap of the markers ``names`` present in ``markers``."""
    gaps = []
    t = markers.time
    for name in dict.fromkeys(n for n in names if n and n in markers.positions):
        seen = np.isfinite(markers.positions[name]).all(axis=1)
        for start, stop in runs(~seen):
            gaps.append(MarkerGap(name, float(t[start - 1] if start > 0 else t[0]),
                                  float(t[stop] if stop < len(t) else t[-1])))
    return gaps


def sample_marker(markers: MarkerData, name: str | None, frame, scale: float, times: np.ndarray,
                  notes: list) -> np.ndarray | None:
    """A marker at ``times`` [s] (cubic spline through its frames), (T, 3) [m] in
    grfdist's frame (``scale``: file units to metres), or None when absent or seen in
    fewer than 4 frames (noted in ``notes`` and warned)."""
    if name is None:
        return None
    if name not in markers.positions:
        said = f"marker {name} is not in the marker file; using a fallback"
        notes.append(said)
        warnings.warn(said, UserWarning, stacklevel=3)
        return None
    xyz = to_z_up(markers.positions[name], frame, scale)
    seen = np.isfinite(xyz).all(axis=1)
    if seen.sum() < 4:
        said = f"marker {name} is seen in fewer than 4 frames; using a fallback"
        notes.append(said)
        warnings.warn(said, UserWarning, stacklevel=3)
        return None
    return CubicSpline(markers.time[seen], xyz[seen])(times)


def event_forefoot(roles: dict, markers: MarkerData, frame, scale: float, error) -> np.ndarray:
    """(T, 3) the forefoot point the events use, at the marker frames [m]: the first
    present of the second metatarsal head, the toe tip, the mean of the first and
    fifth heads, the first head, the fifth head (the lateral forefoot leaves the
    ground first at push-off, so the fifth alone gives early toe offs)."""
    def get(role):
        name = roles.get(role)
        if not name or name not in markers.positions:
            return None
        return sample_marker(markers, name, frame, scale, markers.time, [])
    for pick in (("second_met",), ("toe",), ("first_met", "fifth_met"), ("first_met",), ("fifth_met",)):
        points = [get(role) for role in pick]
        if all(p is not None for p in points):
            return np.mean(points, axis=0)
    raise error(f"{markers.source}: no forefoot marker (second_met, toe, first_met, "
                "fifth_met) in the file")


def gait_events(name: str, markers: MarkerData, frame, scale: float, frame_markers: dict,
                settings: LabSettings, notes: list, error) -> tuple[list, np.ndarray, float]:
    """(events, walking direction (3,), belt speed [m/s]) from the feet's heel and
    forefoot points at the marker frames (``frame_markers``: foot -> (heel, forefoot),
    (F, 3) m) and the pelvis (mean of ``settings.pelvis_markers``); on a treadmill the
    markers are moved by the belt's travel first. Warnings go to ``notes`` too; a walking
    direction that cannot be found is ``error``."""
    pelvis_parts = [to_z_up(markers.positions[m], frame, scale) for m in settings.pelvis_markers
                    if m in markers.positions]
    pelvis = np.nanmean(pelvis_parts, axis=0) if pelvis_parts else None
    absent = [m for m in settings.pelvis_markers if m not in markers.positions]
    if pelvis is None:
        notes.append(f"no pelvis marker (data.settings.pelvis_markers {list(settings.pelvis_markers)} "
                     "are not in the file); events use the mean of the heels")
    elif absent:
        notes.append(f"pelvis markers {absent} (data.settings.pelvis_markers) are not in the file; "
                     "the pelvis is the mean of the others")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            direction, belt = resolve_walking(markers.time, frame_markers, pelvis, settings)
        except DirectionError as exc:
            raise error(f"{markers.source or name}: {exc}") from None
    for w in caught:
        notes.append(str(w.message))
        warnings.warn(f"{name}: {w.message}", UserWarning, stacklevel=3)
    if belt > 0:
        shift = belt_shift(markers.time, direction, belt)
        frame_markers = {k: (h + shift, f + shift) for k, (h, f) in frame_markers.items()}
        pelvis = None if pelvis is None else pelvis + shift
        notes.append(f"treadmill: events on markers moved by the belt's travel, "
                     f"{belt:.3f} m/s along {np.round(direction, 3).tolist()}")
    events = detect_events(markers.time, frame_markers, pelvis,
                           heel_strike=settings.heel_strike_method,
                           toe_off=settings.toe_off_method,
                           heel_speed=settings.heel_strike_speed, direction=direction)
    return events, direction, belt
