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

from ..recordings.lab_frames import to_z_up
from ..recordings.readers import MarkerData
from ..recordings.trial_files import check_foot_markers  # noqa: F401 (its home before)
from ..recordings.settings import LabSettings
from .windows import runs

__all__ = ["MarkerGap", "check_foot_markers", "event_forefoot", "marker_gaps", "sample_marker"]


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
