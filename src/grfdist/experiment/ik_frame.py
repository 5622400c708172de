"""The frame of a trial's inverse kinematics: the axes of the OpenSim model's ground that
become grfdist's x, y, z (a spec of :mod:`grfdist.human.recordings.lab_frames`), so that
each strategy's loads are written in the frame the coordinates were computed in.

``data.inverse_dynamics.frame``: a spec such as ``[x, -z, y]`` (OpenSim's Y-up ground),
or ``auto`` (default): the proper signed axis permutation ``R`` (``v_grfdist = R
v_ground``) that takes the coordinates' pelvis translation (``pelvis_tx``, ``pelvis_ty``,
``pelvis_tz`` [m]) nearest to the centre of the trial's pelvis markers (RMS distance over
the coordinates' samples), among the 24. A laboratory that rotated its markers to
OpenSim's Y-up frame before the inverse kinematics, or walked along -x, is found so; the
markers' own frame (``settings.frame`` / ``c3d_frame``) wins a near tie. ``auto`` refuses a
trial when no frame brings the two within :data:`MAX_PELVIS_DISTANCE`, or when two frames
fit alike (a pelvis that stays near the ground origin): give the frame then. Without
pelvis translation columns or pelvis markers, ``auto`` takes the markers' frame and says
so. A frame given is checked the same way and refused when the pelvis does not match.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..errors import GrfdistError
from ..human.recordings.lab_frames import frame_matrix, to_z_up

__all__ = ["MAX_PELVIS_DISTANCE", "IKFrameError", "candidate_frames", "coordinates_frame"]

#: m, largest RMS distance between the coordinates' pelvis and the pelvis markers' centre
MAX_PELVIS_DISTANCE = 0.25
#: a second frame within this factor of the best one's distance makes ``auto`` ambiguous
TIE_FACTOR = 2.0
PELVIS = ("pelvis_tx", "pelvis_ty", "pelvis_tz")


class IKFrameError(GrfdistError, ValueError):
    """The inverse kinematics' frame does not fit the trial's markers (the message names
    the trial, the files and the setting)."""


def candidate_frames() -> list[tuple[str, str, str]]:
    """The 24 proper signed axis permutations as frame specs."""
    found = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            matrix = np.zeros((3, 3))
            matrix[range(3), perm] = signs
            if np.linalg.det(matrix) > 0:
                found.append(tuple(("-" if s < 0 else "") + "xyz"[a] for s, a in zip(signs, perm)))
    return found


def _spec_text(spec) -> str:
    return "[" + ", ".join(spec) + "]"


def _pelvis_markers(trial, settings):
    """(time (F,), centre (F, 3) m in grfdist's frame, the markers' frame) of the trial's
    pelvis markers; None when the trial has no marker file or no pelvis marker."""
    source = getattr(trial, "source", None)
    if source is None:
        return None
    from ..human.validation.cases import read_markers
    markers, frame = read_markers(source, settings)
    parts = [markers.positions[m] for m in settings.pelvis_markers if m in markers.positions]
    if not parts:
        return None
    centre = to_z_up(np.nanmean(parts, axis=0), frame, markers.scale_to_metres())
    return markers.time, centre, tuple(frame)


def coordinates_frame(trial, settings, coordinates: Path, given) -> tuple[tuple[str, str, str], str | None]:
    """(frame spec, note or None) of the trial's coordinates file: ``given`` (a spec, or
    ``auto`` / None) checked or found against the pelvis markers (module docstring)."""
    from ..human.recordings.readers import read_mot

    table = read_mot(coordinates)
    pelvis = _pelvis_markers(trial, settings)
    default = tuple(pelvis[2]) if pelvis else tuple(settings.frame)
    if pelvis is None or not all(c in table.columns for c in PELVIS):
        if given not in (None, "auto"):
            return tuple(given), None
        what = ("no pelvis markers (data.settings.pelvis_markers)" if pelvis is None
                else f"no {', '.join(PELVIS)} columns in {coordinates.name}")
        return default, (f"{trial.name}: data.inverse_dynamics.frame auto: {what}; the loads are "
                         f"written in the markers' frame {_spec_text(default)}")
    time, centre = pelvis[0], pelvis[1]
    ik_time = table["time"].to_numpy()
    inside = (ik_time >= time[0]) & (ik_time <= time[-1])
    seen = np.isfinite(centre).all(axis=1)
    target = np.column_stack([np.interp(ik_time[inside], time[seen], centre[seen, k]) for k in range(3)])
    ground = table[list(PELVIS)].to_numpy()[inside]

    def distance(spec) -> float:
        return float(np.sqrt(np.mean(np.sum((ground @ frame_matrix(spec).T - target) ** 2, axis=1))))

    where = f"trial {trial.name} ({coordinates}, markers {getattr(trial, 'source', '')})"
    if given not in (None, "auto"):
        d = distance(given)
        if d > MAX_PELVIS_DISTANCE:
            best = min(candidate_frames(), key=distance)
            raise IKFrameError(
                f"{where}: with data.inverse_dynamics.frame {_spec_text(given)} the coordinates' "
                f"pelvis lies {d:.2f} m (RMS) from the pelvis markers; the loads would be written "
                f"in another frame than the coordinates'. {_spec_text(best)} brings them within "
                f"{distance(best):.2f} m (or set frame: auto)")
        return tuple(given), None
    scored = sorted(candidate_frames(), key=distance)
    best, second = scored[0], scored[1]
    d_best, d_second = distance(best), distance(second)
    if d_best > MAX_PELVIS_DISTANCE:
        raise IKFrameError(
            f"{where}: no frame brings the coordinates' pelvis within {MAX_PELVIS_DISTANCE:g} m "
            f"of the pelvis markers (best {_spec_text(best)}, {d_best:.2f} m RMS): the coordinates "
            "belong to another trial or another clock; check data.inverse_dynamics.coordinates")
    if d_second < TIE_FACTOR * max(d_best, 1e-3):
        if distance(default) < TIE_FACTOR * max(d_best, 1e-3):
            return default, None
        raise IKFrameError(
            f"{where}: frames {_spec_text(best)} and {_spec_text(second)} fit the coordinates' "
            f"pelvis alike ({d_best:.2f} and {d_second:.2f} m RMS); give data.inverse_dynamics.frame")
    note = None if best == default else (
        f"{trial.name}: data.inverse_dynamics.frame auto: the coordinates' ground is "
        f"{_spec_text(best)} (pelvis within {d_best:.3f} m RMS of the markers'), not the markers' "
        f"frame {_spec_text(default)}; the loads are written in it")
    return best, note
