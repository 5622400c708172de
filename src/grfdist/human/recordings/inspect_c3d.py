"""What ``grfdist inspect`` says of a ``.c3d`` file: its markers (described as a ``.trc``'s)
and its force platforms (peak vertical load, loaded time, the foot whose markers lie
nearest the platform's centre of pressure while it is loaded)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .inspect_files import nearest_foot
from .readers import UNIT_TO_METRES

__all__ = ["describe_c3d"]

#: N, a platform carries a foot above this (as ``data.threshold``)
LOADED = 20.0


def describe_c3d(path: Path, out: list[str], describe_markers) -> dict | None:
    """The marker description (``describe_markers(path, out, markers)``) of a C3D with its
    ``platforms`` described in ``out``; None (said in ``out``) when it cannot be read."""
    try:
        from .c3d import read_c3d
        recording = read_c3d(path)
    except (ImportError, ValueError, OSError) as exc:
        out.append(f"skipped {path}: {exc}")
        return None
    first = len(out)
    info = describe_markers(path, out, recording.markers)
    out[first] += f" (C3D: markers and {len(recording.plates)} force platform(s))"
    markers = recording.markers
    scale = UNIT_TO_METRES.get((info["units"] or markers.units).lower(), 1e-3)
    rate = 1.0 / float(np.median(np.diff(recording.plate_time))) if recording.plate_time.size > 1 else 0.0
    heights = []
    for k, plate in enumerate(recording.plates):
        axis = int(np.argmax(np.abs(plate.force).mean(axis=0)))
        load = np.abs(plate.force[:, axis])
        loaded = load > LOADED
        if loaded.any():
            heights.append(float(np.median(plate.cop[loaded, axis])))
        foot = nearest_foot(plate.cop[loaded], recording.plate_time[loaded], info, scale)
        out.append(f"  platform {k + 1}: {rate:.0f} Hz, vertical ({'xyz'[axis]}) load up to "
                   f"{load.max():.0f} N, loaded {loaded.sum() / rate if rate else 0:.2f} s; "
                   + (f"foot {foot[0]} (its CoP is {foot[1]:.2f} m from its markers)" if foot
                      else "never loaded" if not loaded.any() else "foot ?"))
    info["platforms"] = len(recording.plates)
    info["plate_heights"] = heights
    return info
