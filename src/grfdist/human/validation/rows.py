"""The rows of a validation: each strategy's scores on each case (one row per strategy,
window and component: vertical, ap, ml force RMSE in % body weight, the CoP error in mm,
the free moment RMSE in N m, per foot and pooled; :mod:`.scoring` defines them), the rows
of a failed strategy or an excluded trial (the reason in ``error``), and the summary over
the windows (:func:`summarise`: mean / median / max per strategy)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ...equilibrium import equilibrium_residual
from ...metrics import DEFAULT_LOAD_SHARE
from ...solution import Status
from .scoring import COMPONENTS, score_cycle, score_split, score_total
from .trial import Trial, trial_condition

__all__ = ["CYCLE_SUMMARY_COLUMNS", "EXTRA_SUMMARY_COLUMNS", "SUMMARY_COLUMNS",
           "TOTAL_SCORES", "TOTAL_SUMMARY_COLUMNS",
           "failed_rows", "score_rows", "summarise"]

SUMMARY_COLUMNS = ["strategy", "trials", "vertical_rmse_bw_mean", "vertical_rmse_bw_max",
                   "ap_rmse_bw_mean", "ml_rmse_bw_mean", "vertical_r_mean", "cop_error_mm_mean"]
EXTRA_SUMMARY_COLUMNS = ["support", "windows", "vertical_rmse_bw_median", "ap_rmse_bw_median",
                         "ap_rmse_bw_max", "ml_rmse_bw_median", "ml_rmse_bw_max", "ap_r_mean",
                         "ml_r_mean", "cop_error_mm_median", "cop_error_mm_max",
                         "free_moment_rmse_mean", "failed_trials", "max_force_residual",
                         "max_moment_residual", "non_ok_samples"]
#: scores of the predicted total over the Problem's window and where the demand came from
TOTAL_SUMMARY_COLUMNS = ["demand", "total_vertical_rmse_bw_mean", "total_ap_rmse_bw_mean",
                         "total_ml_rmse_bw_mean", "zmp_error_mm_mean"]
#: whole-cycle scores: per-foot RMSE over the window's plate-covered stance (:func:`.scoring.score_cycle`)
CYCLE_SUMMARY_COLUMNS = ["cycle_vertical_rmse_bw_mean", "cycle_ap_rmse_bw_mean",
                         "cycle_ml_rmse_bw_mean"]
TOTAL_SCORES = ["total_vertical_rmse_bw", "total_ap_rmse_bw", "total_ml_rmse_bw", "zmp_error_mm"]


def _condition(trial: Trial) -> str:
    return trial.condition if trial.condition is not None else trial_condition(trial.name)


def _total_scores(trial: Trial, solution, problem, idx) -> dict:
    """The predicted total wrench (sum over the feet) against the plates' sum over the
    Problem's whole window (:func:`.scoring.score_total`)."""
    force = solution.forces.sum(axis=1)
    moment = (np.cross(solution.cops, solution.forces) + solution.moments).sum(axis=1)
    return score_total(force, moment, trial.force[idx], trial.moment[idx], problem.heading_yaw,
                       trial.mass * trial.gravity, problem.ground_height)


def score_rows(case, label: str, solution, load_share: float = DEFAULT_LOAD_SHARE) -> list[dict]:
    """The component rows of one strategy's ``solution`` on one case (a
    :class:`~.cases.PreparedTrial`), scored over its ``scored_mask`` (by default the
    measured double support; ``load_share``: see :func:`.scoring.score_split`); each row
    also carries the scores of the predicted total, :data:`TOTAL_SCORES`, and the
    markers' clock lead ``marker_lead_ms`` (NaN with the plates' demand)."""
    trial, problem, idx = case.trial, case.problem, case.index
    window = case.scored_mask
    residual = equilibrium_residual(problem, solution)
    heading = problem.heading_yaw[window]
    meas = trial.measured
    scores = score_split(solution.forces[window], solution.cops[window],
                         solution.moments[window, :, 2], meas.forces[idx][window],
                         meas.cops[idx][window], meas.free_moments[idx][window], heading,
                         trial.mass * trial.gravity, load_share)
    support, number, demand, lead = case.support_label, case.window, case.demand, case.marker_lead
    base = {"strategy": label, "support": support, "demand": demand, "trial": trial.name,
            "subject": trial.subject, "condition": _condition(trial), "window": number,
            "samples": int(window.sum()), **_total_scores(trial, solution, problem, idx),
            "marker_lead_ms": np.nan if lead is None else 1000.0 * lead,
            "max_force_residual": float(np.abs(residual[:, :3]).max()),
            "max_moment_residual": float(np.abs(residual[:, 3:]).max()),
            "non_ok_samples": int((solution.status[window] != Status.OK).sum()), "error": ""}
    stance = trial.plate_loaded[idx].any(axis=1)  # the window's plate-covered stance
    cycle = score_cycle(solution.forces[stance], meas.forces[idx][stance],
                        problem.heading_yaw[stance], trial.mass * trial.gravity)
    rows = []
    for comp in COMPONENTS:
        row = dict(base, component=comp, unit="% BW",
                   value=float(np.mean([s.rmse_bw[comp] for s in scores])),
                   r=float(np.mean([s.r[comp] for s in scores])),
                   cycle_value=float(np.mean([c[comp] for c in cycle])),
                   cycle_samples=int(stance.sum()))
        for foot, s, c in zip(trial.feet, scores, cycle):
            row[f"value_{foot}"] = s.rmse_bw[comp]
            row[f"r_{foot}"] = s.r[comp]
            row[f"cycle_value_{foot}"] = c[comp]
        rows.append(row)
    for comp, unit, attr in (("cop", "mm", "cop_error_mm"), ("free_moment", "N m", "free_moment_rmse")):
        row = dict(base, component=comp, unit=unit,
                   value=float(np.mean([getattr(s, attr) for s in scores])), r=np.nan)
        for foot, s in zip(trial.feet, scores):
            row[f"value_{foot}"] = getattr(s, attr)
            if comp == "cop":  # the share of the window's samples that score the CoP
                row[f"cop_scored_fraction_{foot}"] = s.cop_samples / s.samples if s.samples else np.nan
        rows.append(row)
    return rows


def failed_rows(trial: str, subject: str, condition: str, label: str, support: str,
                 error: str, number: int = 0, demand: str = "plates") -> list[dict]:
    return [{"strategy": label, "support": support, "demand": demand, "trial": trial,
             "subject": subject,
             "condition": condition, "window": number, "component": comp, "value": np.nan,
             "r": np.nan, "error": error}
            for comp in COMPONENTS + ("cop", "free_moment")]


def summarise(validation: pd.DataFrame) -> pd.DataFrame:
    """One row per strategy: mean / median / max over the scored windows (one per
    trial on the shared data); ``trials`` counts the trials, ``windows`` the windows,
    ``failed_trials`` the trials with no score (failed or excluded) (columns
    :data:`SUMMARY_COLUMNS`, :data:`EXTRA_SUMMARY_COLUMNS`, :data:`TOTAL_SUMMARY_COLUMNS`,
    :data:`CYCLE_SUMMARY_COLUMNS`)."""
    rows = []
    for label, group in validation.groupby("strategy", sort=False):
        by = {c: g.set_index("trial") for c, g in group.groupby("component")}
        vertical = by["vertical"]
        ok = vertical["value"].notna()
        scored = set(vertical.index[ok])
        row = {"strategy": label, "support": group["support"].iloc[0], "trials": len(scored),
               "windows": int(ok.sum()),
               "failed_trials": len(set(vertical.index[~ok]) - scored)}
        for comp in COMPONENTS:
            v = by[comp]["value"]
            row[f"{comp}_rmse_bw_mean"] = v.mean()
            row[f"{comp}_rmse_bw_median"] = v.median()
            row[f"{comp}_rmse_bw_max"] = v.max()
            row[f"{comp}_r_mean"] = by[comp]["r"].mean()
        cop = by["cop"]["value"]
        row.update(cop_error_mm_mean=cop.mean(), cop_error_mm_median=cop.median(),
                   cop_error_mm_max=cop.max(),
                   free_moment_rmse_mean=by["free_moment"]["value"].mean(),
                   max_force_residual=by["vertical"].get("max_force_residual", pd.Series()).max(),
                   max_moment_residual=by["vertical"].get("max_moment_residual", pd.Series()).max(),
                   non_ok_samples=by["vertical"].get("non_ok_samples", pd.Series()).sum())
        row["demand"] = group["demand"].iloc[0] if "demand" in group else "plates"
        for comp in COMPONENTS:
            row[f"cycle_{comp}_rmse_bw_mean"] = by[comp].get("cycle_value", pd.Series(dtype=float)).mean()
        for key in TOTAL_SCORES:
            row[key + "_mean"] = by["vertical"].get(key, pd.Series(dtype=float)).mean()
        rows.append(row)
    table = pd.DataFrame(rows)
    columns = SUMMARY_COLUMNS + EXTRA_SUMMARY_COLUMNS + TOTAL_SUMMARY_COLUMNS + CYCLE_SUMMARY_COLUMNS
    if table.empty:
        return pd.DataFrame(columns=columns)
    return table[columns].sort_values(
        "vertical_rmse_bw_mean", na_position="last").reset_index(drop=True)
