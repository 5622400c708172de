"""Walking direction and treadmill belt travel, from markers only.

Overground, the walking direction ``d`` is the pelvis's horizontal travel over the
trial, normalised. On a treadmill the pelvis stays put (or drifts backwards), so
that rule reverses ``d`` and swaps every heel strike with a toe off; instead the
stance feet, which the belt carries backwards, give it: ``d = -v_s / |v_s|`` with
``v_s`` the median horizontal velocity of the foot centres (mean of heel and
forefoot) over the frames where a foot is flat on the ground (heel and forefoot
both within :data:`FLAT_HEIGHT` of their 5th-percentile heights). The belt speed
(``belt_speed: auto``) is ``-v_s . d``.

Events on a treadmill are detected on markers moved by the belt's travel,
``x'(t) = x(t) + v (t - t_0) d``: the recording as if walked overground.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..recordings.settings import LabSettings
from ...errors import GrfdistError

__all__ = ["DirectionError", "FLAT_HEIGHT", "MIN_PELVIS_TRAVEL", "belt_shift", "resolve_walking",
           "stance_velocity"]

#: a foot counts as flat while heel and forefoot are within this of their low heights [m]
FLAT_HEIGHT = 0.02
#: below this pelvis travel [m] an ``auto`` overground direction is doubtful (warning)
MIN_PELVIS_TRAVEL = 0.3
#: below this stance-foot speed [m/s] a treadmill's belt cannot be seen in the markers
MIN_BELT_SPEED = 0.2

_AXIS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}


class DirectionError(GrfdistError, ValueError):
    """The markers do not tell the walking direction or the belt speed."""


def stance_velocity(time: np.ndarray, feet: dict) -> np.ndarray:
    """(2,) median horizontal velocity [m/s] of the flat feet's centres; ``feet`` maps
    names to (heel (T, 3), forefoot (T, 3)) [m, z up] at ``time`` (T,) s."""
    velocities = []
    for heel, fore in feet.values():
        heel, fore = np.asarray(heel, float), np.asarray(fore, float)
        flat = ((heel[:, 2] - np.nanpercentile(heel[:, 2], 5) <= FLAT_HEIGHT)
                & (fore[:, 2] - np.nanpercentile(fore[:, 2], 5) <= FLAT_HEIGHT))
        centre = 0.5 * (heel[:, :2] + fore[:, :2])
        velocity = np.gradient(centre, time, axis=0)
        velocities.append(velocity[flat & np.isfinite(velocity).all(axis=1)])
    stacked = np.concatenate(velocities) if velocities else np.zeros((0, 2))
    if stacked.size == 0:
        return np.zeros(2)
    return np.median(stacked, axis=0)


def _check_against_pelvis(direction, time, feet: dict, pelvis, given: str, where: str) -> None:
    """An overground ``walking_direction`` more than 45 degrees off the pelvis's travel
    (of at least MIN_PELVIS_TRAVEL) is refused."""
    centre = (np.mean([h for h, _ in feet.values()], axis=0) if pelvis is None
              else np.asarray(pelvis, float))
    seen = np.isfinite(centre[:, :2]).all(axis=1)
    if seen.sum() < 2:
        return
    travel = centre[seen][-1, :2] - centre[seen][0, :2]
    distance = float(np.linalg.norm(travel))
    if distance >= MIN_PELVIS_TRAVEL and travel @ direction < np.cos(np.pi / 4) * distance:
        along = np.round(travel / distance, 2).tolist()
        raise DirectionError(f"{where}data.settings.walking_direction {given} contradicts the "
                             f"pelvis, which travels {distance:.2f} m along {along}; set it to "
                             "auto or to the axis of that travel (on a treadmill set "
                             "data.settings.treadmill)")


def resolve_walking(time: np.ndarray, feet: dict, pelvis: np.ndarray | None,
                    settings: LabSettings, label: str = "") -> tuple[np.ndarray, float]:
    """(walking direction (2,) unit vector, belt speed [m/s], 0 overground) of a
    trial, from ``settings.walking_direction`` and ``settings.treadmill``; ``feet`` as
    in :func:`stance_velocity`, ``pelvis`` (T, 3) or None (mean of the heels)."""
    where = f"{label}: " if label else ""
    treadmill = settings.treadmill
    if settings.walking_direction != "auto":
        direction = np.array(_AXIS[settings.walking_direction])
        if treadmill is None:
            _check_against_pelvis(direction, time, feet, pelvis, settings.walking_direction, where)
    elif treadmill is not None:
        v = stance_velocity(time, feet)
        speed = float(np.linalg.norm(v))
        if speed < MIN_BELT_SPEED:
            raise DirectionError(
                f"{where}treadmill: the flat feet move at {speed:.2f} m/s, too slow to show "
                "the belt; set data.settings.walking_direction (+x, -x, +y, -y) and "
                "data.settings.treadmill.belt_speed [m/s]")
        direction = -v / speed
    else:
        centre = (np.mean([h for h, _ in feet.values()], axis=0) if pelvis is None
                  else np.asarray(pelvis, float))
        seen = np.isfinite(centre[:, :2]).all(axis=1)
        if seen.sum() < 2:
            raise DirectionError(f"{where}no pelvis position to tell the walking direction; "
                                 "set data.settings.walking_direction")
        travel = centre[seen][-1, :2] - centre[seen][0, :2]
        distance = float(np.linalg.norm(travel))
        if distance < 1e-6:
            raise DirectionError(f"{where}the pelvis does not travel; set "
                                 "data.settings.walking_direction (and treadmill for a treadmill)")
        if distance < MIN_PELVIS_TRAVEL:
            warnings.warn(f"{where}the pelvis travels only {distance:.2f} m, so the walking "
                          "direction from it is doubtful; on a treadmill set "
                          "data.settings.treadmill, else data.settings.walking_direction",
                          UserWarning, stacklevel=2)
        direction = travel / distance
    if treadmill is None:
        return direction, 0.0
    speed = treadmill["belt_speed"]
    if speed == "auto":
        speed = -float(stance_velocity(time, feet) @ direction)
        if speed < MIN_BELT_SPEED:
            raise DirectionError(
                f"{where}treadmill: the flat feet move backwards at {speed:.2f} m/s along the "
                f"walking direction {np.round(direction, 2).tolist()}; set "
                "data.settings.treadmill.belt_speed [m/s] (or check walking_direction)")
    return direction, float(speed)


def belt_shift(time: np.ndarray, direction: np.ndarray, speed: float) -> np.ndarray:
    """(T, 3) displacement ``v (t - t_0) d`` that undoes the belt's travel [m]."""
    time = np.asarray(time, float)
    shift = np.zeros((time.size, 3))
    shift[:, :2] = speed * (time - time[0])[:, None] * np.asarray(direction)[None, :]
    return shift
