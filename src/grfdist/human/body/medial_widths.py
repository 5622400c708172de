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
The defaults are the medians measured on the shared data (Schreiber & Moissenet 2019):
per trial the median over the frames of each width, then the median of the ratios
over the 10 trials (ankle), 20 legs (knee) and 24 arms (elbow) with both markers
recorded. A laboratory whose marker placement, marker size or population differs
measures its own the same way (``data.settings.medial_widths``; docs: gait-lab).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, field_validator

__all__ = ["MAX_WIDTH_RATIO", "MIN_WIDTH_RATIO", "MedialWidths"]

#: plausible bounds of a width ratio: narrower than a fifth or wider than three times
#: its reference width is a wrong marker or a wrong unit, not a body
MIN_WIDTH_RATIO, MAX_WIDTH_RATIO = 0.2, 3.0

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
