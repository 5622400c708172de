"""Physical axis ranges for figures: a curve or a point set is drawn in a fixed range,
and the samples beyond it are marked on the edge and counted in the legend, so one
diverging strategy cannot flatten the others (works on matplotlib Axes, no backend)."""

from __future__ import annotations

import numpy as np

__all__ = ["BODY_WEIGHT_RANGE", "MAX_LINE_POINTS", "MAX_SCATTER_POINTS", "body_weight_range", "envelope_indices",
           "off_scale_label", "plot_in_range", "scatter_in_box", "thin_indices"]

#: range of a vertical contact force in body weights: a little pull, a little above a
#: walking peak (human walking peaks near 1.2 to 1.5 body weights)
BODY_WEIGHT_RANGE = (-0.2, 1.6)

#: points a line is drawn through at most (a figure is about 1200 pixels wide); longer
#: curves are drawn through the minimum and maximum of each of MAX_LINE_POINTS / 2 runs
#: of samples, so peaks stay visible
MAX_LINE_POINTS = 4000
#: points of a scatter (or of the off-scale markers) drawn at most; more are thinned evenly
MAX_SCATTER_POINTS = 20000


def envelope_indices(y: np.ndarray, max_points: int = MAX_LINE_POINTS) -> np.ndarray:
    """Increasing indices of at most about ``max_points`` samples of ``y`` that keep its
    envelope: all of them when there are few enough, else the smallest and the largest
    value of each of ``max_points / 2`` consecutive runs (NaN ignored unless a run is all
    NaN; its gap is then kept) plus the samples after the last whole run."""
    y = np.asarray(y, float)
    n = y.size
    if n <= max_points:
        return np.arange(n)
    run = int(np.ceil(2 * n / max_points))
    whole = n // run * run
    runs = y[:whole].reshape(-1, run)
    base = np.arange(0, whole, run)
    lowest = np.where(np.isnan(runs), np.inf, runs).argmin(axis=1)
    highest = np.where(np.isnan(runs), -np.inf, runs).argmax(axis=1)
    return np.unique(np.concatenate([base + lowest, base + highest, np.arange(whole, n)]))


def thin_indices(n: int, max_points: int = MAX_SCATTER_POINTS) -> np.ndarray:
    """At most ``max_points`` evenly spaced indices of ``n`` items (all when few enough)."""
    return np.arange(n) if n <= max_points else np.linspace(0, n - 1, max_points).round().astype(int)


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
    their sign; NaN is not drawn. Long curves are drawn through their envelope
    (:func:`envelope_indices`) and their off-scale markers thinned; the count is always
    of every sample. Returns the count."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    low, high = limits
    ax.set_ylim(low, high)
    shown = envelope_indices(y)
    (line,) = ax.plot(x[shown], y[shown], **style)
    above, below = y > high, y < low
    for mask, edge, marker in ((above, high, "^"), (below, low, "v")):
        if mask.any():
            beyond = x[mask][thin_indices(int(mask.sum()))]
            ax.plot(beyond, np.full(beyond.size, edge), linestyle="none", marker=marker, ms=4,
                    color=line.get_color(), clip_on=False)
    seen = np.ones(x.shape, bool) if x_view is None else (x >= x_view[0]) & (x <= x_view[1])
    count = int(((above | below) & seen).sum())
    line.set_label(off_scale_label(label, count))
    return count


def scatter_in_box(ax, points: np.ndarray, low: np.ndarray, high: np.ndarray, label: str,
                   **style) -> int:
    """Points (M, 2) on ``ax`` limited to the box ``low``..``high``; points outside are
    moved onto the box edge and drawn as crosses, counted in the legend label. At most
    :data:`MAX_SCATTER_POINTS` of each kind are drawn (evenly thinned); the count is of
    every point. Returns the count."""
    points = np.asarray(points, float).reshape(-1, 2)
    finite = np.isfinite(points).all(axis=1)
    points = points[finite]
    outside = ((points < low) | (points > high)).any(axis=1)
    count = int(outside.sum())
    inside = points[~outside]
    inside = inside[thin_indices(len(inside))]
    (dots,) = ax.plot(inside[:, 0], inside[:, 1], ".", ms=1.5, label=off_scale_label(label, count), **style)
    if count:
        edge = np.clip(points[outside], low, high)
        edge = edge[thin_indices(len(edge))]
        ax.plot(edge[:, 0], edge[:, 1], "x", ms=3, color=dots.get_color(), clip_on=False)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    return count
