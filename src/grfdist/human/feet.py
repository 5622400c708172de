"""Foot geometry from markers only: sole rectangle, yaw, ankle reference point.

All inputs are marker trajectories in grfdist's frame (z up, metres), already
sampled at the analysis times. Nothing here reads a force plate.

Sole rectangle (the Problem's sole model), per foot:

- long axis ``u``: horizontal direction from the heel marker to the second
  metatarsal head (fallbacks in order: mean of first and fifth metatarsal heads,
  toe tip, first or fifth metatarsal head alone); yaw ``psi = atan2(u_y, u_x)``.
- length ``L = d_hm (1 + e)`` with ``d_hm`` the median 3-D heel-to-forefoot marker
  distance (invariant to foot pitch) and ``e`` the toe extension (settings; 0.35:
  the metatarsal heads sit at about 74 % of foot length from the heel). With a toe
  marker ``L`` is the median heel-to-toe distance instead.
- width ``W``: median 3-D distance between the first and fifth metatarsal heads
  (the widest part of the forefoot); with one of them missing ``W = 0.38 L`` (adult
  foot width-to-length ratio).
- placement per sample: the rear edge at the heel marker's horizontal projection
  while the heel is the lower of heel and forefoot relative to their lowest heights
  (heel-strike to foot-flat), otherwise the front edge at forefoot + toe length
  (heel rise: the foot pivots about the metatarsal heads). Centre = rear + u L/2,
  on the walkway plane ``z = ground_height``.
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

__all__ = ["FootGeometry", "FootGeometryError", "foot_geometry"]

#: foot width / foot length of adult feet, used when a metatarsal head is missing
WIDTH_TO_LENGTH = 0.38
#: a foot is flat while heel and forefoot are within this height of their minima [m]
FLAT_TOLERANCE = 0.010


class FootGeometryError(ValueError):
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


def foot_geometry(name: str, markers: dict, *, toe_extension: float = 0.35,
                  ground_height: float = 0.0) -> FootGeometry:
    """Sole rectangle, yaw and ankle offset of foot ``name`` from ``markers``, a dict
    role -> (T, 3) array (roles of :class:`~grfdist.human.settings.FootMarkers`; a
    missing role is absent or None). See the module docstring for the rules."""
    get = {role: np.asarray(v, dtype=float) for role, v in markers.items() if v is not None}
    notes: list[str] = []

    def note(text: str) -> None:
        notes.append(text)
        warnings.warn(f"foot {name}: {text}", UserWarning, stacklevel=3)

    heel = get.get("heel")
    if heel is None:
        raise FootGeometryError(f"foot {name}: no heel marker; a sole needs the heel")
    forefoot_choices = (
        ("second_met", lambda: get["second_met"]),
        ("mean of first_met and fifth_met", lambda: 0.5 * (get["first_met"] + get["fifth_met"])),
        ("toe", lambda: get["toe"]),
        ("first_met", lambda: get["first_met"]),
        ("fifth_met", lambda: get["fifth_met"]),
    )
    forefoot = None
    for label, pick in forefoot_choices:
        try:
            forefoot = pick()
        except KeyError:
            continue
        if label != "second_met":
            note(f"no second metatarsal marker; long axis from heel to {label}")
        break
    if forefoot is None:
        raise FootGeometryError(f"foot {name}: no forefoot marker (second_met, first_met, "
                                "fifth_met or toe); a sole needs one")

    axis = forefoot[:, :2] - heel[:, :2]
    norm = np.linalg.norm(axis, axis=1)
    if not (norm > 1e-3).all():
        k = int(np.argmax(~(norm > 1e-3)))
        raise FootGeometryError(f"foot {name}: heel and forefoot markers coincide (or are "
                                f"missing) in horizontal projection at sample {k}")
    u = axis / norm[:, None]
    yaw = np.arctan2(u[:, 1], u[:, 0])

    d_hf = _median_distance(heel, forefoot)
    if "toe" in get:
        length = _median_distance(heel, get["toe"])
        toe_length = max(length - d_hf, 0.0)
    else:
        toe_length = toe_extension * d_hf
        length = d_hf + toe_length
    if "first_met" in get and "fifth_met" in get:
        width = _median_distance(get["first_met"], get["fifth_met"])
    else:
        width = WIDTH_TO_LENGTH * length
        note(f"first or fifth metatarsal marker missing; sole width {width:.3f} m = "
             f"{WIDTH_TO_LENGTH} x length")

    heel_rise = heel[:, 2] - np.nanmin(heel[:, 2])
    fore_rise = forefoot[:, 2] - np.nanmin(forefoot[:, 2])
    heel_down = heel_rise <= fore_rise
    rear = np.where(heel_down[:, None], heel[:, :2],
                    forefoot[:, :2] + u * (toe_length - length))
    centre_xy = rear + u * (length / 2)
    centre = np.column_stack([centre_xy, np.full(len(centre_xy), float(ground_height))])

    lateral = get.get("lateral_malleolus")
    medial = get.get("medial_malleolus")
    if lateral is not None and medial is not None:
        ankle = 0.5 * (lateral + medial)
    elif lateral is not None or medial is not None:
        one = lateral if lateral is not None else medial
        missing = "medial" if lateral is not None else "lateral"
        note(f"no {missing} malleolus marker; ankle = the other malleolus moved onto the "
             "foot's long axis")
        rel = one[:, :2] - heel[:, :2]
        along = (rel * u).sum(axis=1)
        ankle = np.column_stack([heel[:, :2] + u * along[:, None], one[:, 2]])
    else:
        note("no malleolus marker; ankle point above the sole centre at 0.08 m")
        ankle = centre + np.array([0.0, 0.0, 0.08])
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
