"""Width ratios that place a joint centre whose medial marker is missing (a laboratory setting).

A knee, ankle or elbow centre is the midpoint of its lateral and medial markers. A marker
set without the medial one (Plug-in Gait has no medial epicondyles; some labs drop the
medial malleolus) places the centre at the lateral marker moved medially by half an
estimated marker width ``w``, estimated from another width of the same subject:

- ``ankle_to_knee``: ``w_ankle = r w_knee``, malleolar over femoral epicondylar width;
- ``knee_to_pelvis``: ``w_knee = r w_ASIS``, femoral epicondylar over inter-ASIS width;
- ``elbow_to_wrist``: ``w_elbow = r w_wrist``, humeral epicondylar over radial-ulnar
  styloid width.

The widths are distances between marker centres [m] (skin markers, so they include the
markers' radius and soft tissue: they are a laboratory's, not an anatomical atlas's).
The defaults are medians of the shared data (Schreiber & Moissenet 2019) over the 10
trials (ankle), 20 legs (knee) and 24 arms (elbow) with both markers recorded. Measured
again with :func:`trial_width_ratios` (per leg or arm the ratio of the trial's median
widths, then the median over them: ``experiments/medial_widths.py``) the shared data give
0.70, 0.52 and 1.08; the ankle's 0.71 is kept, so that every earlier number stays. A
laboratory whose marker placement, marker size or population differs measures its own
the same way and sets them (``data.settings.medial_widths``; docs: gait-lab).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

__all__ = ["MAX_WIDTH_RATIO", "MIN_WIDTH_RATIO", "MedialWidths", "RATIO_MARKERS", "trial_width_ratios"]

#: plausible bounds of a width ratio: narrower than a fifth or wider than three times
#: its reference width is a wrong marker or a wrong unit, not a body
MIN_WIDTH_RATIO, MAX_WIDTH_RATIO = 0.2, 3.0

#: per ratio: the markers (``part.role`` of ``LabSettings.body_markers``, ``{side}`` the
#: leg's or arm's) of the estimated width and of the width it is estimated from
RATIO_MARKERS = {
    "ankle_to_knee": (("{side}.ankle_lateral", "{side}.ankle_medial"),
                      ("{side}.knee_lateral", "{side}.knee_medial")),
    "knee_to_pelvis": (("{side}.knee_lateral", "{side}.knee_medial"), ("left.asis", "right.asis")),
    "elbow_to_wrist": (("{side}.elbow_lateral", "{side}.elbow_medial"),
                       ("{side}.wrist_radial", "{side}.wrist_ulnar")),
}

_RATIO = dict(ge=MIN_WIDTH_RATIO, le=MAX_WIDTH_RATIO, allow_inf_nan=False)


class MedialWidths(BaseModel):
    """The three width ratios (dimensionless, each within
    [:data:`MIN_WIDTH_RATIO`, :data:`MAX_WIDTH_RATIO`]; module docstring): ankle to knee
    (default 0.71), knee to pelvis (0.52), elbow to wrist (1.08)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    ankle_to_knee: float = Field(0.71, **_RATIO)
    knee_to_pelvis: float = Field(0.52, **_RATIO)
    elbow_to_wrist: float = Field(1.08, **_RATIO)

    @field_validator("ankle_to_knee", "knee_to_pelvis", "elbow_to_wrist", mode="before")
    @classmethod
    def _a_number(cls, value):
        if isinstance(value, bool):
            raise ValueError("expected a number (a width ratio), got a boolean")
        if not isinstance(value, (int, float)):
            raise ValueError("expected a number (a width ratio)")
        return value


def _median_width(positions: Mapping, body_markers: Mapping, side: str, ends) -> float:
    """Median over the frames seen of the distance between the markers ``ends``
    (``part.role``); NaN when one is not recorded or never seen."""
    names = []
    for end in ends:
        part, role = end.format(side=side).split(".")
        names.append(body_markers.get(part, {}).get(role))
    if not all(name in positions for name in names):
        return float("nan")
    a, b = (np.asarray(positions[name], float) for name in names)
    distance = np.linalg.norm(a - b, axis=1)
    return float(np.nanmedian(distance)) if np.isfinite(distance).any() else float("nan")


def trial_width_ratios(positions: Mapping, body_markers: Mapping) -> dict[str, list[float]]:
    """Per ratio of :class:`MedialWidths`, the ratios ``median_t |a - b| / median_t |c - d|``
    of one trial (markers of :data:`RATIO_MARKERS`), one per side (left, right) whose four
    markers are all recorded, from ``positions`` (marker name -> (F, 3) in any length unit
    and frame: the ratio has neither) and ``body_markers`` (:attr:`LabSettings.body_markers`).
    The laboratory's setting is the median of these over its legs or arms."""
    out: dict[str, list[float]] = {key: [] for key in RATIO_MARKERS}
    for side in ("left", "right"):
        for key, (width, reference) in RATIO_MARKERS.items():
            top = _median_width(positions, body_markers, side, width)
            bottom = _median_width(positions, body_markers, side, reference)
            if np.isfinite(top) and np.isfinite(bottom) and bottom > 0:
                out[key].append(top / bottom)
    return out
