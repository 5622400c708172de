"""The lead of the marker clock over the force plates' clock, estimated from the signals.

A laboratory that records markers and force plates must synchronise the two systems;
when the recordings still disagree by a few frames (the shared data's markers lead
their plates by 15-20 ms in five of six subjects), the lead can be read off the
signals themselves. This uses the plates as the clock reference: the plates' total
vertical force over the samples where they see the whole ground reaction. It does
not use any per-foot plate signal.

The estimate: the lead ``L`` [s] that maximises the Pearson correlation

    r(L) = corr_t( c''_z(t - L), F_z(t) )

over the given plate samples t, with ``c''_z`` the second derivative of a cubic
spline through the model's whole-body CoM height (the vertical demand
``m (c''_z + g)`` up to a gain and an offset, to which the correlation is blind).
``r`` is evaluated on a grid of ``step`` over ``[-bound, bound]`` and the peak refined
to a fraction of a step by the parabola through the best grid point and its two
neighbours. A peak on the search bound, or a peak correlation below
``min_correlation``, is an error (:class:`SynchronyError`) naming the setting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ...errors import GrfdistError

__all__ = ["LeadEstimate", "SynchronyError", "estimate_lead"]


class SynchronyError(GrfdistError, ValueError):
    """No trustworthy lead: the message names the setting to change."""


@dataclass(frozen=True)
class LeadEstimate:
    """``lead`` [s] of the marker clock over the plates' (the demand at plate time t
    is the markers' at t - lead) and the ``correlation`` at it (Pearson r)."""

    lead: float
    correlation: float


def estimate_lead(marker_time, com, plate_time, plate_vertical, *, bound: float = 0.05,
                  step: float = 0.001, min_correlation: float = 0.9) -> LeadEstimate:
    """The lead [s] within ``[-bound, bound]`` that best aligns the CoM's vertical
    acceleration (``com`` (F, 3) m at ``marker_time`` (F,) s) with the plates' total
    vertical force ``plate_vertical`` (S,) N at ``plate_time`` (S,) s (the samples where
    the plates see the whole ground reaction); see the module docstring."""
    marker_time = np.asarray(marker_time, float)
    plate_time = np.asarray(plate_time, float)
    plate_vertical = np.asarray(plate_vertical, float)
    if not (np.isfinite(bound) and bound > 0 and np.isfinite(step) and 0 < step <= bound):
        raise SynchronyError(f"settings.marker_lead_bound {bound} s must be positive and at "
                             f"least the search step {step} s")
    if plate_time.shape != plate_vertical.shape or plate_time.size < 10:
        raise SynchronyError(f"marker_lead auto needs at least 10 plate samples with their "
                             f"times, got {plate_time.size} times and {plate_vertical.size} forces")
    inside = ((plate_time - bound >= marker_time[0]) & (plate_time + bound <= marker_time[-1]))
    if inside.sum() < 10:
        raise SynchronyError(f"marker_lead auto: fewer than 10 plate samples lie {bound} s "
                             f"(settings.marker_lead_bound) inside the marker span "
                             f"[{marker_time[0]:.3f}, {marker_time[-1]:.3f}] s")
    t, force = plate_time[inside], plate_vertical[inside]
    acceleration = CubicSpline(marker_time, np.asarray(com, float)[:, 2]).derivative(2)
    grid = np.arange(-round(bound / step), round(bound / step) + 1) * step
    r = np.array([_pearson(acceleration(t - lead), force) for lead in grid])
    if not np.isfinite(r).any():
        raise SynchronyError("marker_lead auto: the CoM acceleration or the plates' vertical "
                             "force is constant over the plate-covered samples")
    k = int(np.nanargmax(r))
    if k in (0, len(grid) - 1):
        raise SynchronyError(f"marker_lead auto: the best lead {1000 * grid[k]:+.0f} ms lies on "
                             f"the search bound (settings.marker_lead_bound {bound} s, "
                             f"r = {r[k]:.3f}); widen the bound or give marker_lead as a number")
    a, b, c = r[k - 1:k + 2]
    curvature = a - 2 * b + c
    offset = 0.5 * (a - c) / curvature if curvature < 0 else 0.0
    lead = float(grid[k] + offset * step)
    peak = float(b - 0.25 * (a - c) * offset)
    if not peak >= min_correlation:
        raise SynchronyError(f"marker_lead auto: the best alignment correlates only r = "
                             f"{peak:.3f} < settings.marker_lead_min_correlation "
                             f"{min_correlation} (lead {1000 * lead:+.1f} ms); give "
                             "marker_lead as a number")
    return LeadEstimate(lead=lead, correlation=peak)


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    da, db = a - a.mean(), b - b.mean()
    den = np.sqrt((da * da).sum() * (db * db).sum())
    return float((da * db).sum() / den) if den > 0 else float("nan")
