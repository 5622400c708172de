"""One set of metrics that judges every strategy.

Per (sample, contact): force, CoP, free moment, friction demand (eq. 16), normal-force
share ``f_z,k / sum_j f_z,j``, CoP margin to the sole edge (negative outside), ankle
torque ``tau_a = (p - a) x f + tau`` about the ankle point ``a``, admissibility flags,
and the sample's equilibrium residual norms. Per strategy: the summary row.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .sole import AdmissibilityTolerance, admissibility, cop_margin, friction_demand
from .equilibrium import equilibrium_residual
from .problem import Problem
from .solution import Solution, Status

__all__ = ["SUMMARY_COLUMNS", "contact_metrics", "summary", "summary_table"]

#: status code -> lower-case name
STATUS_NAMES = np.array([s.name.lower() for s in Status], dtype=object)

#: summary columns and their units
SUMMARY_COLUMNS = {
    "strategy": "",
    "samples": "count",
    "double_support_samples": "count (>= 2 supporting contacts)",
    "admissible_fraction": "fraction of samples with every contact admissible",
    "infeasible_samples": "count (status infeasible)",
    "singular_samples": "count (status singular)",
    "peak_mu": "max friction demand, eq. (16)",
    "mean_mu_double_support": "mean over double support of the sample's max mu",
    "peak_normal_force": "N",
    "max_force_residual": "N",
    "max_moment_residual": "N m",
    "min_cop_margin": "m (negative: CoP outside its sole)",
    "peak_ankle_torque": "N m (norm)",
    "us_per_sample": "microseconds",
}


def _ankle_torque(problem: Problem, solution: Solution) -> np.ndarray:
    """(T, N, 3) moment of each contact wrench about its ankle point [N m]."""
    lever = solution.cops - problem.ankle_points
    return np.cross(lever, solution.forces) + solution.moments


def contact_metrics(problem: Problem, solution: Solution,
                    tol: AdmissibilityTolerance = AdmissibilityTolerance()) -> pd.DataFrame:
    """Long table, one row per (sample, contact)."""
    t, n = problem.support.shape
    f, p, tau = solution.forces, solution.cops, solution.moments
    residual = equilibrium_residual(problem, solution)
    total_fz = np.where(problem.support, f[..., 2], 0.0).sum(axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(problem.support, f[..., 2] / total_fz, 0.0)
    margin = np.where(problem.support, cop_margin(problem, p), np.nan)
    ankle = _ankle_torque(problem, solution)
    flags = admissibility(problem, f, p, tol)
    columns = {
        "sample": np.repeat(np.arange(t), n),
        "time": np.repeat(problem.time, n),
        "contact": np.tile(np.array(problem.names, dtype=object), t),
        "support": problem.support.ravel(),
        "fx": f[..., 0].ravel(), "fy": f[..., 1].ravel(), "fz": f[..., 2].ravel(),
        "px": p[..., 0].ravel(), "py": p[..., 1].ravel(), "pz": p[..., 2].ravel(),
        "tau_x": tau[..., 0].ravel(), "tau_y": tau[..., 1].ravel(), "tau_z": tau[..., 2].ravel(),
        "mu": friction_demand(f).ravel(),
        "normal_share": share.ravel(),
        "cop_margin": margin.ravel(),
        "ankle_tau_x": ankle[..., 0].ravel(), "ankle_tau_y": ankle[..., 1].ravel(),
        "ankle_tau_z": ankle[..., 2].ravel(),
        "ankle_torque": np.linalg.norm(ankle, axis=-1).ravel(),
        "unilateral_ok": flags.unilateral.ravel(),
        "cop_ok": flags.cop_in_sole.ravel(),
        "friction_ok": flags.friction.ravel(),
        "status": np.repeat(STATUS_NAMES[solution.status], n),
        "force_residual": np.repeat(np.linalg.norm(residual[:, :3], axis=1), n),
        "moment_residual": np.repeat(np.linalg.norm(residual[:, 3:], axis=1), n),
    }
    return pd.DataFrame(columns)


def summary(problem: Problem, solution: Solution,
            tol: AdmissibilityTolerance = AdmissibilityTolerance()) -> dict:
    """The summary row of one strategy on one problem (columns: :data:`SUMMARY_COLUMNS`)."""
    support = problem.support
    f = solution.forces
    residual = equilibrium_residual(problem, solution)
    mu = np.where(support, friction_demand(f), 0.0)
    double = problem.n_support >= 2
    margin = np.where(support, cop_margin(problem, solution.cops), np.inf)
    ankle = np.where(support, np.linalg.norm(_ankle_torque(problem, solution), axis=-1), 0.0)
    sample_mu = mu.max(axis=1)
    return {
        "strategy": solution.strategy,
        "samples": problem.n_samples,
        "double_support_samples": int(double.sum()),
        "admissible_fraction": float(admissibility(problem, f, solution.cops, tol).all.mean()),
        "infeasible_samples": int((solution.status == Status.INFEASIBLE).sum()),
        "singular_samples": int((solution.status == Status.SINGULAR).sum()),
        "peak_mu": float(np.nanmax(sample_mu)),
        "mean_mu_double_support": float(sample_mu[double].mean()) if double.any() else float("nan"),
        "peak_normal_force": float(np.nanmax(np.where(support, f[..., 2], -np.inf))),
        "max_force_residual": float(np.nanmax(np.abs(residual[:, :3]))),
        "max_moment_residual": float(np.nanmax(np.abs(residual[:, 3:]))),
        "min_cop_margin": float(np.nanmin(margin)),
        "peak_ankle_torque": float(np.nanmax(ankle)),
        "us_per_sample": solution.us_per_sample,
    }


def summary_table(problem: Problem, solutions: list[Solution],
                  tol: AdmissibilityTolerance = AdmissibilityTolerance()) -> pd.DataFrame:
    """One summary row per solution."""
    return pd.DataFrame([summary(problem, s, tol) for s in solutions], columns=list(SUMMARY_COLUMNS))
