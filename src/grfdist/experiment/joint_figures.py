"""The joint-moment figure of a recorded trial: the sagittal ankle, knee and hip moments
[N m/kg] of both legs from OpenSim's inverse dynamics, with the measured loads (black)
and each strategy's loads overlaid (:mod:`.joint_moments`)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["joint_moment_figure"]


def joint_moment_figure(name: str, demand: str, moments: dict, mass: float, path: Path,
                        citation: str | None = None) -> Path:
    """Save the figure of ``moments`` (label -> generalised-force table, ``measured`` the
    reference) to ``path``; returns ``path``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .inverse_dynamics import JOINTS

    fig, axes = plt.subplots(3, 2, figsize=(10, 9), sharex=True)
    for col, side in enumerate(("r", "l")):
        for row, joint in enumerate(JOINTS[side]):
            ax = axes[row, col]
            for label, table in moments.items():
                style = dict(color="k", lw=2.0) if label == "measured" else dict(lw=1.0)
                ax.plot(table["time"], table[joint] / mass, label=label, **style)
            ax.set_title(joint.removesuffix("_moment"), fontsize=9)
            ax.set_ylabel("moment [N m/kg]")
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=6, ncol=2)
    fig.suptitle(f"{name}: sagittal joint moments, demand from the {demand}")
    if citation:
        fig.text(0.01, 0.005, f"Data: {citation}", fontsize=6, wrap=True)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
