"""Figures of a run (PNG, matplotlib's Agg backend): normal forces, friction demand,
CoP traces on the footprints."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from ..sole import friction_demand, sole_corners  # noqa: E402
from ..problem import Problem  # noqa: E402
from ..solution import Solution  # noqa: E402

__all__ = ["plot_cop_traces", "plot_friction_demand", "plot_normal_forces", "write_figures"]


def _shade_support(ax, time: np.ndarray, mask: np.ndarray, color: str, label: str) -> None:
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    for i, (start, stop) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(time[start], time[stop - 1], color=color, alpha=0.12, lw=0,
                   label=label if i == 0 else None)


def plot_normal_forces(problem: Problem, solutions: list[Solution], path: Path) -> Path:
    """Normal force of each contact [N] over time, one panel per contact, one line per
    strategy; the contact's support phases and double support shaded."""
    n = problem.n_contacts
    fig, axes = plt.subplots(n, 1, figsize=(9, 2.2 * n + 0.8), sharex=True, squeeze=False)
    double = problem.n_support >= 2
    for k, ax in enumerate(axes[:, 0]):
        _shade_support(ax, problem.time, problem.support[:, k], "tab:green", "support")
        _shade_support(ax, problem.time, double & problem.support[:, k], "tab:blue", "multiple support")
        for sol in solutions:
            ax.plot(problem.time, sol.forces[:, k, 2], lw=1.2, label=sol.strategy)
        ax.set_ylabel(f"{problem.names[k]}: f_z [N]")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    axes[0, 0].legend(loc="upper right", fontsize=7, ncol=2)
    fig.suptitle("Normal force per contact")
    return _save(fig, path)


def plot_friction_demand(problem: Problem, solutions: list[Solution], path: Path) -> Path:
    """Friction demand (eq. 16) over time: the largest mu_k of each sample per strategy,
    against the lowest friction coefficient of the supporting contacts."""
    fig, ax = plt.subplots(figsize=(9, 3.2))
    available = np.where(problem.support, problem.friction, np.inf).min(axis=1)
    ax.plot(problem.time, available, "k--", lw=1.2, label="friction coefficient")
    for sol in solutions:
        mu = np.where(problem.support, friction_demand(sol.forces), 0.0).max(axis=1)
        ax.plot(problem.time, mu, lw=1.2, label=sol.strategy)
    ax.set_ylim(0, max(1.2 * float(problem.friction.max()), 0.1))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("max_k mu_k")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    ax.set_title("Friction demand")
    return _save(fig, path)


def _footprints(problem: Problem) -> list[np.ndarray]:
    """Corner polygons (4, 2) of every distinct supporting sole placement."""
    corners = sole_corners(problem)  # (T, N, 4, 2)
    return list(np.unique(np.round(corners[problem.support], 4), axis=0))


def plot_cop_traces(problem: Problem, solutions: list[Solution], path: Path) -> Path:
    """CoP of every supporting contact in the ground plane, on the footprints, per
    strategy (one panel each), with the ZMP of the demand."""
    n = len(solutions)
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    prints = _footprints(problem)
    corners = np.vstack(prints + [problem.zmp[:, :2]])
    low, high = corners.min(axis=0), corners.max(axis=0)
    pad = 0.15 * (high - low).max() + 0.02
    low, high = low - pad, high + pad
    for ax, sol in zip(axes.ravel(), solutions):
        for corners in prints[:400]:
            ax.add_patch(Polygon(corners, closed=True, fill=False, lw=0.6, color="0.4"))
        ax.plot(problem.zmp[:, 0], problem.zmp[:, 1], "k-", lw=0.8, alpha=0.6, label="ZMP")
        for k in range(problem.n_contacts):
            on = problem.support[:, k]
            ax.plot(sol.cops[on, k, 0], sol.cops[on, k, 1], ".", ms=1.5, label=f"CoP {problem.names[k]}")
        cops = sol.cops[problem.support][:, :2]
        outside = int((((cops < low) | (cops > high)).any(axis=1)).sum())
        title = sol.strategy + (f" ({outside} CoPs beyond the view)" if outside else "")
        ax.set_title(title, fontsize=9)
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    axes[0, 0].legend(loc="best", fontsize=7, markerscale=4)
    fig.suptitle("Centres of pressure on the footprints")
    return _save(fig, path)


def write_figures(problem: Problem, solutions: list[Solution], folder: Path) -> list[Path]:
    """All figures of a run into ``folder``; returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    return [plot_normal_forces(problem, solutions, folder / "normal_forces.png"),
            plot_friction_demand(problem, solutions, folder / "friction_demand.png"),
            plot_cop_traces(problem, solutions, folder / "cop_traces.png")]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
