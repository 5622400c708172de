"""Physical axis ranges for figures: a curve or a point set is drawn in a fixed range,
and the samples beyond it are marked on the edge and counted in the legend, so one
diverging strategy cannot flatten the others (works on matplotlib Axes, no backend)."""

from __future__ import annotations

import numpy as np

__all__ = ["BODY_WEIGHT_RANGE", "body_weight_range", "off_scale_label", "plot_in_range", "scatter_in_box"]

#: range of a vertical contact force in body weights: a little pull, a little above a
#: walking peak (human walking peaks near 1.2 to 1.5 body weights)
BODY_WEIGHT_RANGE = (-0.2, 1.6)


def body_weight_range(weight: float, peak: float = 0.0, low: float = BODY_WEIGHT_RANGE[0],
                      high: float = BODY_WEIGHT_RANGE[1]) -> tuple[float, float]:
    """``(low, high) * weight`` [N or body weights with ``weight=1``], widened to
    ``1.1 peak`` when a physical peak (the demand's or the measurement's) is higher."""
    return low * weight, max(high * weight, 1.1 * peak)


def off_scale_label(label: str, count: int) -> str:
    """``label`` with the number of samples drawn on the edge, if any."""
    return f"{label} ({count} off scale)" if count else label


def plot_in_range(ax, x: np.ndarray, y: np.ndarray, limits: tuple[float, float], label: str,
                  x_view: tuple[float, float] | None = None, **style) -> int:
    """Line ``y(x)`` on ``ax`` with y limits ``limits``; samples above (below) are also
    drawn as triangles on the upper (lower) edge, and those inside ``x_view`` (default:
    all) are counted in the legend label. Non-finite values count as beyond the edge of
    their sign; NaN is not drawn. Returns the count."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    low, high = limits
    ax.set_ylim(low, high)
    (line,) = ax.plot(x, y, **style)
    above, below = y > high, y < low
    for mask, edge, marker in ((above, high, "^"), (below, low, "v")):
        if mask.any():
            ax.plot(x[mask], np.full(int(mask.sum()), edge), linestyle="none", marker=marker, ms=4,
                    color=line.get_color(), clip_on=False)
    seen = np.ones(x.shape, bool) if x_view is None else (x >= x_view[0]) & (x <= x_view[1])
    count = int(((above | below) & seen).sum())
    line.set_label(off_scale_label(label, count))
    return count


def scatter_in_box(ax, points: np.ndarray, low: np.ndarray, high: np.ndarray, label: str,
                   **style) -> int:
    """Points (M, 2) on ``ax`` limited to the box ``low``..``high``; points outside are
    moved onto the box edge and drawn as crosses, counted in the legend label. Returns
    the count."""
    points = np.asarray(points, float).reshape(-1, 2)
    finite = np.isfinite(points).all(axis=1)
    points = points[finite]
    outside = ((points < low) | (points > high)).any(axis=1)
    count = int(outside.sum())
    (dots,) = ax.plot(points[~outside, 0], points[~outside, 1], ".", ms=1.5,
                      label=off_scale_label(label, count), **style)
    if count:
        edge = np.clip(points[outside], low, high)
        ax.plot(edge[:, 0], edge[:, 1], "x", ms=3, color=dots.get_color(), clip_on=False)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    return count
