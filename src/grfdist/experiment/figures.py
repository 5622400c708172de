"""Figures of a run (PNG, matplotlib's Agg backend): normal forces, friction demand,
CoP traces on the footprints. Each is drawn in a physical range (:mod:`.axes`): samples
beyond it sit on the edge and are counted in the legend. Long runs are drawn decimated
(curves through their envelope, scatters thinned); counts are of every sample."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from ..sole import friction_demand, sole_corners, sole_normals  # noqa: E402
from ..metrics import DEFAULT_LOAD_SHARE, loaded_contacts  # noqa: E402
from ..problem import Problem  # noqa: E402
from ..solution import Solution  # noqa: E402
from .axes import (MAX_LINE_POINTS, body_weight_range, envelope_indices, plot_in_range,  # noqa: E402
                   scatter_in_box, thin_indices)

__all__ = ["cop_traces_figure", "friction_demand_figure", "normal_forces_figure", "plot_cop_traces",
           "plot_friction_demand", "plot_normal_forces", "write_figures"]


def _shade_support(ax, time: np.ndarray, mask: np.ndarray, color: str, label: str) -> None:
    """Full-height bands over the runs of ``mask`` (first to last sample of each), drawn
    as one collection however many runs there are."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    starts, stops = time[edges[::2]], time[edges[1::2] - 1]
    if starts.size:
        ax.broken_barh(np.column_stack([starts, stops - starts]), (0.0, 1.0),
                       transform=ax.get_xaxis_transform(), color=color, alpha=0.12, lw=0, label=label)


def normal_forces_figure(problem: Problem, solutions: list[Solution]):
    """Normal force of each contact [N] over time, one panel per contact, one line per
    strategy; the contact's support phases and double support shaded. Range: -0.2 to
    1.6 body weights (widened to 1.1 x the demand's peak normal force when higher)."""
    n = problem.n_contacts
    fig, axes = plt.subplots(n, 1, figsize=(10.5, 2.2 * n + 0.8), sharex=True, squeeze=False)
    double = problem.n_support >= 2
    limits = body_weight_range(_body_weight(problem), float(problem.force[:, 2].max()))
    for k, ax in enumerate(axes[:, 0]):
        _shade_support(ax, problem.time, problem.support[:, k], "tab:green", "support")
        _shade_support(ax, problem.time, double & problem.support[:, k], "tab:blue", "multiple support")
        for sol in solutions:
            plot_in_range(ax, problem.time, sol.forces[:, k, 2], limits, sol.strategy, lw=1.2)
        ax.set_ylabel(f"{problem.names[k]}: f_z [N]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Normal force per contact")
    return fig


def plot_normal_forces(problem: Problem, solutions: list[Solution], path: Path) -> Path:
    """:func:`normal_forces_figure` saved to ``path``."""
    return _save(normal_forces_figure(problem, solutions), path)


def friction_demand_figure(problem: Problem, solutions: list[Solution],
                           load_share: float = DEFAULT_LOAD_SHARE):
    """Friction demand (eq. 16) over time, the quantity the summary defines: per strategy
    the largest mu_k of each sample's *loaded* contacts (:func:`grfdist.metrics.loaded_contacts`,
    ``load_share``) as a line, and the samples where a light (supporting, not loaded)
    contact needs more than that drawn apart as small dots, counted in the legend; against
    the lowest friction coefficient of the supporting contacts. Range: 0 to 1.2 x the
    largest friction coefficient (at least 0.1)."""
    fig, ax = plt.subplots(figsize=(10.5, 3.2))
    available = np.where(problem.support, problem.friction, np.inf).min(axis=1)
    shown = envelope_indices(available)
    ax.plot(problem.time[shown], available[shown], "k--", lw=1.2, label="friction coefficient")
    limits = (0.0, max(1.2 * float(problem.friction.max()), 0.1))
    for sol in solutions:
        mu_k = friction_demand(sol.forces, sole_normals(problem))
        loaded = loaded_contacts(problem, sol.forces, load_share)
        light = problem.support & ~loaded
        mu = np.where(loaded, mu_k, -np.inf).max(axis=1)
        mu = np.where(mu == -np.inf, np.nan, mu)  # no loaded contact: not drawn
        plot_in_range(ax, problem.time, mu, limits, sol.strategy, lw=1.2)
        light_mu = np.where(light, mu_k, -np.inf).max(axis=1)
        apart = light.any(axis=1) & (light_mu > np.nan_to_num(mu, nan=-np.inf))
        if apart.any():
            ax.plot(problem.time[apart], np.clip(light_mu[apart], *limits), linestyle="none",
                    marker=".", ms=2, alpha=0.5, color=ax.lines[-1].get_color() if ax.lines else None,
                    clip_on=False, label=f"{sol.strategy}: light contacts above ({int(apart.sum())} samples)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("max_k mu_k (loaded)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6)
    ax.set_title(f"Friction demand of loaded contacts (f_n >= {load_share:.3g} of the total); "
                 "light contacts drawn apart")
    return fig


def plot_friction_demand(problem: Problem, solutions: list[Solution], path: Path,
                         load_share: float = DEFAULT_LOAD_SHARE) -> Path:
    """:func:`friction_demand_figure` saved to ``path``."""
    return _save(friction_demand_figure(problem, solutions, load_share), path)


def _body_weight(problem: Problem) -> float:
    """m g [N]; without a known mass, the demand's mean normal force."""
    if problem.mass is not None:
        return float(problem.mass * problem.gravity)
    return float(np.mean(problem.force[:, 2]))


def _footprints(problem: Problem) -> list[np.ndarray]:
    """Corner polygons (4, 2) of every distinct supporting sole placement."""
    corners = sole_corners(problem)  # (T, N, 4, 2)
    return list(np.unique(np.round(corners[problem.support], 4), axis=0))


def cop_traces_figure(problem: Problem, solutions: list[Solution]):
    """CoP of every supporting contact in the ground plane, on the footprints, per
    strategy (one panel each), with the ZMP of the demand. Range: the footprints and the
    ZMP plus a margin; CoPs beyond it are drawn on the edge as crosses."""
    n = len(solutions)
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    prints = _footprints(problem)
    corners = np.vstack(prints + [problem.zmp[:, :2]])
    low, high = corners.min(axis=0), corners.max(axis=0)
    pad = 0.15 * (high - low).max() + 0.02
    low, high = low - pad, high + pad
    zmp = problem.zmp[thin_indices(problem.n_samples, MAX_LINE_POINTS), :2]
    for ax, sol in zip(axes.ravel(), solutions):
        ax.add_collection(PolyCollection(prints[:400], closed=True, facecolors="none", linewidths=0.6,
                                         edgecolors="0.4"), autolim=False)
        ax.plot(zmp[:, 0], zmp[:, 1], "k-", lw=0.8, alpha=0.6, label="ZMP")
        for k in range(problem.n_contacts):
            on = problem.support[:, k]
            scatter_in_box(ax, sol.cops[on, k, :2], low, high, f"CoP {problem.names[k]}")
        ax.set_title(sol.strategy, fontsize=9)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=6, markerscale=4)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle("Centres of pressure on the footprints")
    return fig


def plot_cop_traces(problem: Problem, solutions: list[Solution], path: Path) -> Path:
    """:func:`cop_traces_figure` saved to ``path``."""
    return _save(cop_traces_figure(problem, solutions), path)


def write_figures(problem: Problem, solutions: list[Solution], folder: Path,
                  load_share: float = DEFAULT_LOAD_SHARE) -> list[Path]:
    """All figures of a run into ``folder`` (friction demand over the contacts loaded by
    ``load_share``, as the summary); returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    return [plot_normal_forces(problem, solutions, folder / "normal_forces.png"),
            plot_friction_demand(problem, solutions, folder / "friction_demand.png", load_share),
            plot_cop_traces(problem, solutions, folder / "cop_traces.png")]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
