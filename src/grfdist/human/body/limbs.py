"""The limbs of the body-segment model (:mod:`.segments`): arm, forearm, hand, thigh,
shank and foot of one side, from their joint centres.

Elbow centre = mid-epicondyles, wrist centre = mid-styloids, hand to the midpoint of the
2nd and 5th metacarpal heads; knee centre = mid-epicondyles, ankle centre = mid-malleoli,
foot from the ankle centre to the midpoint of the 1st and 5th metatarsal heads (x from the
calcaneus to that midpoint, y normal to the plane of the three markers). Without its
medial marker a centre is the lateral marker moved medially by half an estimated width
``w`` (:func:`medial_estimate`), along a direction made perpendicular to the segment:

- elbow: ``w = r_elbow w_wrist`` (radial-ulnar styloid width) along the pelvis's z axis;
- knee: ``w = r_knee w_ASIS`` (inter-ASIS width) along the pelvis's z axis;
- ankle: ``w = r_ankle w_knee`` (the knee's epicondylar width, measured or estimated)
  along the knee's lateral-to-medial direction;

with the ratios ``r`` of :class:`.medial_widths.MedialWidths` (``data.settings.medial_widths``).
"""

from __future__ import annotations

import numpy as np

from .geometry import frame_from_yz, median_length, perpendicular, unit
from .medial_widths import MedialWidths

__all__ = ["add_limbs", "medial_estimate"]


def medial_estimate(lateral: np.ndarray, towards: np.ndarray, axis_end: np.ndarray, width: float):
    """A joint centre without its medial marker: the lateral marker (F, 3) moved by half of
    ``width`` [m] along ``towards`` made perpendicular to the segment's axis (from the
    lateral marker to ``axis_end``); returns the centre and that unit medial direction."""
    medial = unit(perpendicular(towards, unit(axis_end - lateral)))
    return lateral + 0.5 * width * medial, medial


def add_limbs(segments, side: str, need, has, from_trunk, hip: np.ndarray, z_pelvis: np.ndarray,
              width: float, widths: MedialWidths, notes: list) -> None:
    """Add the arm, forearm, hand, thigh, shank and foot of ``side`` (module docstring)
    to ``segments`` (``segments.add(key, segment, rotation, origin, length)``);
    ``need(key)``: the (F, 3) marker of ``"side.role"``; ``has(role)``: that marker is
    there; ``from_trunk``: the shoulder regression of :mod:`.segments`; ``hip`` (F, 3) m;
    ``z_pelvis`` (F, 3) and ``width`` [m] (pelvis z axis, inter-ASIS width) and the
    ratios ``widths`` place the centres without a medial marker (a note each)."""
    right = 1.0 if side == "right" else -1.0
    q = lambda role: need(f"{side}.{role}")  # noqa: E731
    shoulder = from_trunk(q("acromion"), "shoulder")
    wrist = 0.5 * (q("wrist_radial") + q("wrist_ulnar"))
    if has("elbow_medial"):
        elbow = 0.5 * (q("elbow_lateral") + q("elbow_medial"))
        epicondyles = right * (q("elbow_lateral") - q("elbow_medial"))
    else:
        elbow_width = widths.elbow_to_wrist * median_length(q("wrist_radial"), q("wrist_ulnar"))
        elbow, elbow_medial = medial_estimate(q("elbow_lateral"), -right * z_pelvis, shoulder, elbow_width)
        epicondyles = -right * elbow_medial
        notes.append(f"{side} elbow centre estimated: no medial epicondyle marker; lateral "
                     f"epicondyle moved {500 * elbow_width:.0f} mm medially")
    knuckles = 0.5 * (q("mc2") + q("mc5"))
    knee_lat = q("knee_lateral")
    if has("knee_medial"):
        knee_width = median_length(knee_lat, q("knee_medial"))
        knee_medial = unit(q("knee_medial") - knee_lat)
        knee = 0.5 * (knee_lat + q("knee_medial"))
    else:
        knee_width = widths.knee_to_pelvis * width
        knee, knee_medial = medial_estimate(knee_lat, -right * z_pelvis, hip, knee_width)
        notes.append(f"{side} knee centre estimated: no medial epicondyle marker; lateral "
                     f"epicondyle moved {500 * knee_width:.0f} mm medially")
    if has("ankle_medial"):
        ankle = 0.5 * (q("ankle_lateral") + q("ankle_medial"))
        malleoli = right * (q("ankle_lateral") - q("ankle_medial"))
    else:
        ankle_width = widths.ankle_to_knee * knee_width
        ankle, medial = medial_estimate(q("ankle_lateral"), knee_medial, knee, ankle_width)
        malleoli = -right * medial
        notes.append(f"{side} ankle centre estimated: no medial malleolus marker; lateral "
                     f"malleolus moved {500 * ankle_width:.0f} mm medially")
    metatarsals = 0.5 * (q("mt1") + q("mt5"))
    limbs = {
        "arm": (shoulder, elbow, epicondyles),
        "forearm": (elbow, wrist, right * (q("wrist_radial") - q("wrist_ulnar"))),
        "hand": (wrist, knuckles, right * (q("mc2") - q("mc5"))),
        "thigh": (hip, knee, -right * knee_medial),
        "shank": (knee, ankle, malleoli),
    }
    for seg, (prox, dist, z_hint) in limbs.items():
        segments.add(f"{side}_{seg}", seg, frame_from_yz(prox - dist, z_hint), prox, median_length(prox, dist))
    forward = metatarsals - q("heel")
    z_hint = right * (q("mt5") - q("mt1"))
    y_f = unit(np.cross(z_hint, forward))
    x_f = unit(np.cross(y_f, z_hint))
    segments.add(f"{side}_foot", "foot", np.stack([x_f, y_f, np.cross(x_f, y_f)], axis=-1),
                 ankle, median_length(ankle, metatarsals))
