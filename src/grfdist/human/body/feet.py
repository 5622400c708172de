"""Foot geometry from markers only: sole rectangle, yaw, ankle reference point.

All inputs are marker trajectories in grfdist's frame (z up, metres), already
sampled at the analysis times. Nothing here reads a force plate.

Sole rectangle (the Problem's sole model), per foot. The sole runs from the heel
(posterior calcaneus, the rear edge, fraction 0 of the sole length) to the toe tip
(fraction 1), so a fraction of sole length (the parameters of
:class:`~grfdist.strategies.rocker_lever.RockerLever`) names the same anatomical point
whatever the marker set. Points along it (fractions of foot length ``L`` from the
heel; published foot proportions, as used for shoe lasts: first metatarsophalangeal
joint at 72.5 %, fifth at 63.5 %, foot width 38 % of ``L``): fifth metatarsal head
0.635, first 0.725, second ``1 / (1 + e)`` = 0.74 (``e`` the toe extension, settings,
0.35); the 12 shared trials of Schreiber & Moissenet (2019) measure 0.644 +- 0.020
(fifth) and 0.730 +- 0.026 (first) with ``L`` from their second heads.

- long axis ``u``: horizontal direction from the heel marker to the second
  metatarsal head (fallbacks in order: mean of first and fifth metatarsal heads
  (0.2 +- 0.7 deg from the second on the shared trials), toe tip, first or fifth
  metatarsal head alone turned towards the axis by ``asin(0.19 / 0.725)`` = 15.2 deg
  or ``asin(0.19 / 0.635)`` = 17.4 deg: half the foot width to the side at their
  distance from the heel (measured on the shared trials: 19.5 +- 1.1 deg for the
  fifth). The side offset ``b = d sin(angle)`` does not change as the heel rises, so
  each sample turns by ``asin(b / rho)`` with ``rho`` the horizontal heel-to-head
  distance. Turning needs the foot's medial side: the other foot's heel (walking feet
  pass medially), passed as ``medial``; without it the axis is not turned (noted).
  Yaw ``psi = atan2(u_y, u_x)``.
- length ``L``: the median heel-to-toe-tip distance with a toe-tip marker, else the
  median 3-D heel-to-landmark distance (invariant to foot pitch) divided by that
  landmark's fraction: second head ``d (1 + e)``; mean of first and fifth heads
  ``d / 0.653`` (the mean of their along-axis fractions, ``sqrt(f^2 - 0.19^2)``; the
  shared trials measure 0.656 +- 0.019); first ``d / 0.725``; fifth ``d / 0.635``.
- width ``W``: median 3-D distance between the first and fifth metatarsal heads
  (the widest part of the forefoot); with one of them missing ``W = 0.38 L`` (adult
  foot width-to-length ratio).
- placement per sample: the rear edge at the heel marker's horizontal projection
  while the heel is the lower of heel and forefoot relative to their lowest heights
  (heel-strike to foot-flat), otherwise placed from the forefoot landmark (heel
  rise: the foot pivots about the metatarsal heads): the rear edge at the landmark
  minus its median sole-frame offset from the heel (on the axis: its distance).
  Centre = rear + u L/2, on the walkway plane ``z = ground_height``.
- ankle reference point: midpoint of the malleoli; without the medial malleolus the
  lateral one moved onto the foot's long axis (same along-axis position and height).
  The ankle offset is its median position in the sole frame over the samples where
  the foot is flat (both heel and forefoot within 10 mm of their lowest heights).

Missing markers degrade with a :class:`UserWarning` naming the marker and the
fallback; a foot with neither a heel nor a forefoot marker is an error.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ...errors import GrfdistError

__all__ = ["FootGeometry", "FootGeometryError", "foot_geometry", "toe_tip_estimate"]

#: foot width / foot length of adult feet, used when a metatarsal head is missing
WIDTH_TO_LENGTH = 0.38
#: fraction of foot length from the heel of the first and fifth metatarsal heads
FIRST_MET_FRACTION = 0.725
FIFTH_MET_FRACTION = 0.635


def _along(fraction: float) -> float:
    """Along-axis fraction of a head at ``fraction`` of L from the heel and half the
    foot width to the side."""
    return float(np.sqrt(fraction ** 2 - (WIDTH_TO_LENGTH / 2) ** 2))


#: along-axis fraction of the mean of the first and fifth heads (0.653)
MID_MET_FRACTION = 0.5 * (_along(FIRST_MET_FRACTION) + _along(FIFTH_MET_FRACTION))
#: angle [rad] between heel->first (fifth) head and the long axis
FIRST_MET_ANGLE = float(np.arcsin(WIDTH_TO_LENGTH / 2 / FIRST_MET_FRACTION))
FIFTH_MET_ANGLE = float(np.arcsin(WIDTH_TO_LENGTH / 2 / FIFTH_MET_FRACTION))
#: a foot is flat while heel and forefoot are within this height of their minima [m]
FLAT_TOLERANCE = 0.010


class FootGeometryError(GrfdistError, ValueError):
    """The markers do not define a foot; the message names the foot and markers."""


@dataclass(frozen=True)
class FootGeometry:
    """One foot: ``centre`` (T, 3) sole centre [m], ``yaw`` (T,) [rad], ``half_length``,
    ``half_width`` [m], ``ankle_offset`` (3,) [m] in the sole frame (z = ankle height),
    ``heel`` / ``forefoot`` (T, 3) the markers used, ``notes`` the fallbacks taken."""

    centre: np.ndarray
    yaw: np.ndarray
    half_length: float
    half_width: float
    ankle_offset: np.ndarray
    heel: np.ndarray
    forefoot: np.ndarray
    notes: tuple[str, ...] = ()


def _median_distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.nanmedian(np.linalg.norm(a - b, axis=1)))


def toe_tip_estimate(heel: np.ndarray, second_met: np.ndarray, toe_extension: float = 0.35) -> np.ndarray:
    """(T, 3) a toe tip where a marker set has none [m, z up]: ``toe_extension`` times
    the median heel-to-second-head distance ahead of the second head, along the
    horizontal heel-to-head direction, at the head's height (the toes stay flat while
    the heel rises: the foot pivots at the metatarsophalangeal joints). The sole of
    :func:`foot_geometry` ends there when a foot has no toe marker."""
    heel, second_met = np.asarray(heel, float), np.asarray(second_met, float)
    d = _median_distance(heel, second_met)
    horizontal = second_met - heel
    horizontal[:, 2] = 0.0
    horizontal /= np.linalg.norm(horizontal, axis=1, keepdims=True)
    return second_met + toe_extension * d * horizontal


def _lateral_sign(heel: np.ndarray, u: np.ndarray, medial: np.ndarray | None) -> int:
    """+1 if the foot's lateral side is to the left of ``u`` (medial reference to the
    right), -1 if to the right, 0 without a reference."""
    if medial is None:
        return 0
    rel = np.asarray(medial, float)[:, :2] - heel[:, :2]
    cross = u[:, 0] * rel[:, 1] - u[:, 1] * rel[:, 0]  # > 0: reference to the left
    value = np.nanmedian(cross)
    return 0 if not np.isfinite(value) or value == 0 else (-1 if value > 0 else 1)


def foot_geometry(name: str, markers: dict, *, toe_extension: float = 0.35,
                  ground_height: float = 0.0, medial: np.ndarray | None = None) -> FootGeometry:
    """Sole rectangle, yaw and ankle offset of foot ``name`` from ``markers``, a dict
    role -> (T, 3) array (roles of :class:`~grfdist.human.recordings.settings.FootMarkers`; a
    missing role is absent or None). ``medial`` (T, 3): a point on the foot's medial
    side (the other foot's heel), used to turn an axis drawn to the first or fifth
    metatarsal head alone. See the module docstring for the rules."""
    get = {role: np.asarray(v, dtype=float) for role, v in markers.items() if v is not None}
    notes: list[str] = []

    def note(*texts: str) -> None:
        for text in texts:
            notes.append(text)
            warnings.warn(f"foot {name}: {text}", UserWarning, stacklevel=3)

    heel = get.get("heel")
    if heel is None:
        raise FootGeometryError(f"foot {name}: no heel marker; a sole needs the heel")
    label, forefoot, fraction, angle = _axis_landmark(name, get, toe_extension)
    if label != "second_met":
        note(f"no second metatarsal marker; long axis from heel to {label}")
    u, angle, said = _long_axis(name, heel, forefoot, label, angle, medial)
    note(*said)
    yaw = np.arctan2(u[:, 1], u[:, 0])
    length, width, toe_length, said = _sole_size(get, heel, forefoot, label, fraction)
    note(*said)

    heel_rise = heel[:, 2] - np.nanmin(heel[:, 2])
    fore_rise = forefoot[:, 2] - np.nanmin(forefoot[:, 2])
    rear = _rear_edge(heel, forefoot, u, heel_rise <= fore_rise, angle, toe_length - length)
    centre_xy = rear + u * (length / 2)
    centre = np.column_stack([centre_xy, np.full(len(centre_xy), float(ground_height))])
    ankle, said = _ankle_point(get, heel, u, centre)
    note(*said)
    flat = (heel_rise <= FLAT_TOLERANCE) & (fore_rise <= FLAT_TOLERANCE)
    if not flat.any():
        flat = np.ones_like(flat)
    rel = ankle[flat] - centre[flat]
    c, s = np.cos(yaw[flat]), np.sin(yaw[flat])
    local = np.column_stack([c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1], rel[:, 2]])
    ankle_offset = np.nanmedian(local, axis=0)
    for label, value in (("length", length), ("width", width)):
        if not (np.isfinite(value) and value > 0):
            raise FootGeometryError(f"foot {name}: sole {label} from markers is {value}")
    if not np.isfinite(centre).all() or not np.isfinite(yaw).all():
        k = int(np.argmax(~np.isfinite(centre).all(axis=1) | ~np.isfinite(yaw)))
        raise FootGeometryError(f"foot {name}: a marker gap leaves the sole undefined at sample {k}")
    return FootGeometry(centre=centre, yaw=yaw, half_length=length / 2, half_width=width / 2,
                        ankle_offset=ankle_offset, heel=heel, forefoot=forefoot, notes=tuple(notes))


def _axis_landmark(name: str, get: dict, toe_extension: float):
    """(label, landmark (T, 3) [m], its fraction of L from the heel, its angle off the
    long axis [rad], signed towards the lateral side) of the first forefoot landmark
    present: second head (fraction ``1 / (1 + e)``), mean of first and fifth heads,
    toe tip (1), first head (-:data:`FIRST_MET_ANGLE`), fifth head (:data:`FIFTH_MET_ANGLE`)."""
    second_fraction = 1.0 / (1.0 + toe_extension)
    choices = []
    if "second_met" in get:
        choices.append(("second_met", get["second_met"], second_fraction, 0.0))
    if "first_met" in get and "fifth_met" in get:
        choices.append(("mean of first_met and fifth_met",
                        0.5 * (get["first_met"] + get["fifth_met"]), MID_MET_FRACTION, 0.0))
    if "toe" in get:
        choices.append(("toe", get["toe"], 1.0, 0.0))
    if "first_met" in get:
        choices.append(("first_met", get["first_met"], FIRST_MET_FRACTION, -FIRST_MET_ANGLE))
    if "fifth_met" in get:
        choices.append(("fifth_met", get["fifth_met"], FIFTH_MET_FRACTION, FIFTH_MET_ANGLE))
    if not choices:
        raise FootGeometryError(f"foot {name}: no forefoot marker (second_met, first_met, "
                                "fifth_met or toe); a sole needs one")
    return choices[0]


def _long_axis(name: str, heel: np.ndarray, forefoot: np.ndarray, label: str, angle: float,
               medial: np.ndarray | None) -> tuple[np.ndarray, float, list[str]]:
    """(u (T, 2) horizontal unit long axis, the angle still applied [rad], notes): the
    heel-to-landmark direction, turned by ``-side asin(b / rho)`` for an off-axis
    landmark (``b = d sin(angle)``, ``d`` the median 3-D heel-to-landmark distance,
    ``rho`` the horizontal one per sample, ``side`` from :func:`_lateral_sign`); not
    turned (angle 0) without a ``medial`` reference."""
    notes = []
    axis = forefoot[:, :2] - heel[:, :2]
    norm = np.linalg.norm(axis, axis=1)
    if not (norm > 1e-3).all():
        k = int(np.argmax(~(norm > 1e-3)))
        raise FootGeometryError(f"foot {name}: heel and forefoot markers coincide (or are "
                                f"missing) in horizontal projection at sample {k}")
    u = axis / norm[:, None]
    if angle:
        side = _lateral_sign(heel, u, medial)
        if side == 0:
            notes.append(f"axis from heel to {label} not turned to the foot's long axis: no medial "
                         "reference (the other foot)")
            angle = 0.0
        else:
            # the landmark lies lateral (fifth) or medial (first) of the axis by
            # b = d sin(angle), the same however the foot pitches: turn u back by
            # asin(b / rho), rho the horizontal heel-to-landmark distance
            offset = _median_distance(heel, forefoot) * np.sin(angle)
            turn = -side * np.arcsin(np.clip(offset / norm, -1.0, 1.0))
            c, s_ = np.cos(turn), np.sin(turn)
            u = np.column_stack([c * u[:, 0] - s_ * u[:, 1], s_ * u[:, 0] + c * u[:, 1]])
            notes.append(f"long axis turned {np.degrees(abs(angle)):.1f} deg from heel-to-{label}")
    return u, angle, notes


def _sole_size(get: dict, heel: np.ndarray, forefoot: np.ndarray, label: str,
               fraction: float) -> tuple[float, float, float, list[str]]:
    """(length L, width W, toe length ``max(L - d, 0)``, notes) [m]: L the median
    heel-to-toe distance, else ``d / fraction`` (``d`` the median heel-to-landmark
    distance); W the median first-to-fifth head distance, else ``0.38 L``."""
    notes = []
    d_hf = _median_distance(heel, forefoot)
    if "toe" in get:
        length = _median_distance(heel, get["toe"])
    else:
        length = d_hf / fraction
        if label != "second_met":
            notes.append(f"no toe marker; foot length {length:.3f} m = heel-to-{label} distance / "
                         f"{fraction:.3f}")
    toe_length = max(length - d_hf, 0.0)
    if "first_met" in get and "fifth_met" in get:
        width = _median_distance(get["first_met"], get["fifth_met"])
    else:
        width = WIDTH_TO_LENGTH * length
        notes.append(f"first or fifth metatarsal marker missing; sole width {width:.3f} m = "
                     f"{WIDTH_TO_LENGTH} x length")
    return length, width, toe_length, notes


def _rear_edge(heel: np.ndarray, forefoot: np.ndarray, u: np.ndarray, heel_down: np.ndarray,
               angle: float, toe_minus_length: float) -> np.ndarray:
    """(T, 2) the sole's rear edge [m]: the heel while ``heel_down``, else the landmark
    minus its offset from the heel: ``a u + b n`` (``n`` the left normal; a, b its
    median sole-frame offsets while the heel is down) for an off-axis landmark, else
    ``(L - toe length) u`` along the axis (``toe_minus_length`` = toe length - L)."""
    if angle:
        n = np.column_stack([-u[:, 1], u[:, 0]])
        rel = forefoot[:, :2] - heel[:, :2]
        pick = heel_down if heel_down.any() else np.ones_like(heel_down)
        a_off = np.nanmedian((rel * u).sum(axis=1)[pick])
        b_off = np.nanmedian((rel * n).sum(axis=1)[pick])
        from_forefoot = forefoot[:, :2] - a_off * u - b_off * n
    else:
        from_forefoot = forefoot[:, :2] + u * toe_minus_length
    return np.where(heel_down[:, None], heel[:, :2], from_forefoot)


def _ankle_point(get: dict, heel: np.ndarray, u: np.ndarray,
                 centre: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """((T, 3) ankle reference point [m], notes): the malleoli's midpoint; one malleolus
    moved onto the long axis (same along-axis position from the heel, same height);
    without either, 0.08 m above the sole centre."""
    lateral = get.get("lateral_malleolus")
    medial = get.get("medial_malleolus")
    if lateral is not None and medial is not None:
        return 0.5 * (lateral + medial), []
    if lateral is not None or medial is not None:
        one = lateral if lateral is not None else medial
        missing = "medial" if lateral is not None else "lateral"
        rel = one[:, :2] - heel[:, :2]
        along = (rel * u).sum(axis=1)
        return np.column_stack([heel[:, :2] + u * along[:, None], one[:, 2]]), [
            f"no {missing} malleolus marker; ankle = the other malleolus moved onto the foot's long axis"]
    return centre + np.array([0.0, 0.0, 0.08]), [
        "no malleolus marker; ankle point above the sole centre at 0.08 m"]
