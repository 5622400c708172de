"""Fitting ``rocker_lever``'s six parameters to measured double support, and the
leave-one-subject-out (LOSO) check of that fit.

What is fitted (fractions of sole length from the rear edge, see
:mod:`grfdist.strategies.rocker_lever`): the CoP priors ``trailing_cop``,
``leading_cop_start`` and ``leading_cop_gain`` to the vertical force (or, with
``priors_to="cop"``, to the CoP), then ``pivot_height`` [m], ``shear_exchange`` and
``exchange_ap_weight`` to the antero-posterior force.

Objective: the mean over trials of the per-trial RMSE [% body weight; CoP in mm] of the
component (vertical or CoP, then antero-posterior; mean of the two feet over the measured
double support, :mod:`grfdist.human.validation.scoring`) of ``rocker_lever`` against the plates.
The three priors are searched by Nelder-Mead from ``(0.70, 0.10, 0.15)`` inside
:data:`VERTICAL_PARAMS` (a point outside is clipped; ``leading_cop_start +
leading_cop_gain > 1`` or a failed trial scores :data:`PENALTY`) and rounded to
0.001; the antero-posterior three start from the best pivot height of
:data:`PIVOT_GRID` (0.4 .. 3.0 m in 0.1 m steps) with no exchange, then a Nelder-Mead
search inside :data:`SHEAR_PARAMS` with the priors held, rounded to 0.01.

The shipped defaults of ``rocker_lever`` are the rounded fit to the 12 trials of
Schreiber & Moissenet (2019) with the plates' support mask.

The phase prior (``phase_weight`` w, ``phase_start`` tau_0, ``phase_end`` tau_1, the
blend of the ZMP share with a ramp of the time within double support) is fitted
separately, with the other parameters held (:func:`fit_phase_prior`): the point of
:data:`PHASE_GRID` with the least mean per-trial vertical RMSE [% BW]. Every grid point
is scored on every trial once (:func:`phase_prior_scores`), so the leave-one-subject-
out folds (:func:`loso_phase_prior`) only choose among rows already computed. On the
plates' demand the fit is w = 0 (the ZMP is sharp); on the markers' it is not.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from ..human.validation import PreparedTrial, evaluate

__all__ = ["COMPONENTS", "IN_SAMPLE", "LosoResult", "PENALTY", "PHASE_GRID", "PIVOT_GRID", "START",
           "SHEAR_PARAMS", "VERTICAL_PARAMS", "fit_contraction", "fit_phase_prior", "fit_rocker", "fit_shear", "loso", "loso_phase_prior",
           "mean_score", "phase_grid", "phase_prior_scores"]

STRATEGY = "rocker_lever"
#: rocker_lever parameters fitted to the vertical force, with their bounds
VERTICAL_PARAMS = {"trailing_cop": (0.4, 1.0), "leading_cop_start": (0.0, 0.5),
                   "leading_cop_gain": (0.0, 0.5)}
#: start of the Nelder-Mead search, in the order of :data:`VERTICAL_PARAMS`
START = (0.70, 0.10, 0.15)
#: first steps of that search (Nelder-Mead's own: 5 % of each start value)
PRIOR_STEPS = (0.035, 0.005, 0.0075)
#: pivot heights [m] tried against the antero-posterior force (the start of the search)
PIVOT_GRID = np.linspace(0.4, 3.0, 27)
#: rocker_lever parameters fitted to the antero-posterior force, with their bounds
SHEAR_PARAMS = {"pivot_height": (0.4, 5.0), "shear_exchange": (-1.0, 1.0),
                "exchange_ap_weight": (-5.0, 5.0)}
#: first steps of that search over (1 / pivot_height [1/m], shear_exchange,
#: exchange_ap_weight) (a zero start would make Nelder-Mead's own steps tiny)
SHEAR_STEPS = (0.2, 0.2, -1.0)
#: objective value [% BW] of parameters that are not allowed or make a trial fail
PENALTY = 1e3
#: ``held_out`` label of the fold fitted and scored on every trial
IN_SAMPLE = "(all: in-sample)"
#: values tried for the phase prior (``phase_weight`` 0, no prior, is tried once)
PHASE_GRID = {"phase_weight": np.round(np.linspace(0.1, 1.0, 10), 3),
              "phase_start": np.round(np.linspace(0.0, 0.5, 11), 3),
              "phase_end": np.round(np.linspace(0.5, 1.0, 11), 3)}
#: score components of a per-trial row [% BW; cop in mm, free_moment in N m]
COMPONENTS = ("vertical", "ap", "ml", "cop", "free_moment")


def mean_score(prepared: list[PreparedTrial], params: dict, component: str = "vertical",
               strategy: str = STRATEGY) -> float:
    """Mean over ``prepared`` of ``strategy``'s (rocker_lever or a rule built on it, with
    ``params``) per-trial RMSE of ``component`` ('vertical', 'ap', 'ml' [% BW], 'cop' [mm]
    or 'free_moment' [N m]); :data:`PENALTY` when a trial fails or scores NaN."""
    result = evaluate(prepared, [(strategy, params)])
    values = result.validation[result.validation.component == component]["value"]
    return float(values.mean()) if values.notna().all() else PENALTY


def fit_rocker(prepared: list[PreparedTrial], priors_to: str = "vertical") -> dict[str, float]:
    """rocker_lever's parameters fitted to ``prepared`` (see the module docstring):
    ``{trailing_cop, leading_cop_start, leading_cop_gain, pivot_height, shear_exchange,
    exchange_ap_weight}``, ready for ``get_strategy("rocker_lever", **params)``.
    ``priors_to``: the score component the CoP priors are fitted to, ``vertical`` (the
    shipped defaults) or ``cop`` (the CoP error [mm]: the variant that serves joint
    moments, the labelled variant of ``configs/human_joint_moments.yaml``)."""
    if not prepared:
        raise ValueError("fit_rocker: no trials to fit on")
    if priors_to not in ("vertical", "cop"):
        raise ValueError(f"fit_rocker: priors_to must be 'vertical' or 'cop', got {priors_to!r}")
    names = list(VERTICAL_PARAMS)
    lo = np.array([VERTICAL_PARAMS[n][0] for n in names])
    hi = np.array([VERTICAL_PARAMS[n][1] for n in names])

    def score(x):
        x = np.clip(x, lo, hi)
        if x[1] + x[2] > 1.0:
            return PENALTY
        return mean_score(prepared, dict(zip(names, map(float, x))), priors_to)

    simplex = np.array([START] + [np.add(START, step) for step in np.diag(PRIOR_STEPS)])
    best = minimize(score, x0=list(START), method="Nelder-Mead",
                    options={"xatol": 2e-3, "fatol": 1e-3, "maxiter": 200, "initial_simplex": simplex})
    params = dict(zip(names, map(float, np.round(np.clip(best.x, lo, hi), 3))))
    params.update(fit_shear(prepared, params))
    return params


def fit_shear(prepared: list[PreparedTrial], params: dict, strategy: str = STRATEGY) -> dict[str, float]:
    """rocker_lever's antero-posterior parameters ``{pivot_height, shear_exchange,
    exchange_ap_weight}`` fitted to ``prepared`` with the CoP priors ``params`` held: the
    best point of :data:`PIVOT_GRID` with no exchange, then a Nelder-Mead search on the
    mean per-trial antero-posterior RMSE [% BW] over ``(1 / pivot_height, shear_exchange,
    exchange_ap_weight)`` (the force is linear in those three, so the objective is convex
    in them), inside :data:`SHEAR_PARAMS`; rounded to 0.01."""
    names = list(SHEAR_PARAMS)
    lo = np.array([SHEAR_PARAMS[n][0] for n in names])
    hi = np.array([SHEAR_PARAMS[n][1] for n in names])
    neutral = {"shear_exchange": 0.0, "exchange_ap_weight": 0.0}
    ap = [mean_score(prepared, dict(params, pivot_height=float(h), **neutral), "ap", strategy)
          for h in PIVOT_GRID]
    start = [1.0 / float(PIVOT_GRID[int(np.argmin(ap))]), 0.0, 0.0]

    def values(x):  # (pivot_height, shear_exchange, exchange_ap_weight) of a search point
        return np.clip([1.0 / max(x[0], 1e-9), x[1], x[2]], lo, hi)

    def antero_posterior(x):
        return mean_score(prepared, dict(params, **dict(zip(names, map(float, values(x))))), "ap", strategy)

    simplex = np.array([start] + [np.add(start, step) for step in np.diag(SHEAR_STEPS)])
    best = minimize(antero_posterior, x0=start, method="Nelder-Mead",
                    options={"xatol": 1e-4, "fatol": 1e-6, "maxiter": 600, "initial_simplex": simplex})
    return dict(zip(names, map(float, np.round(values(best.x), 2))))


def fit_contraction(prepared: list[PreparedTrial], params: dict, strategy: str = STRATEGY) -> float:
    """``cop_contraction`` (fraction of sole length, in [0, 0.3], rounded to 0.01) of
    ``strategy`` with ``params`` held: the least mean per-trial CoP error [mm]. It moves
    the CoPs towards each other and keeps the shares, so the vertical force is unchanged."""
    from scipy.optimize import minimize_scalar

    best = minimize_scalar(lambda c: mean_score(prepared, dict(params, cop_contraction=float(c)), "cop", strategy),
                           bounds=(0.0, 0.3), method="bounded", options={"xatol": 2e-3})
    return float(np.round(best.x, 2))


class LosoResult(NamedTuple):
    """``scores``: one row per (fold, scored trial), columns ``trial``, the components
    (``vertical``, ``ap``, ``ml`` [% BW], ``cop`` [mm], ``free_moment`` [N m]) and
    ``held_out``; ``folds``: one row per fold, ``held_out``, the fitted parameters and
    ``train_vertical`` (the fit's mean vertical RMSE [% BW] over its training trials)."""

    scores: pd.DataFrame
    folds: pd.DataFrame


def loso(prepared: list[PreparedTrial]) -> LosoResult:
    """Leave-one-subject-out: for each subject (sorted), fit on the other subjects'
    trials and score that subject's trials; then the fold :data:`IN_SAMPLE`, fitted
    and scored on every trial."""
    subjects = sorted({p.trial.subject for p in prepared})
    if len(subjects) < 2:
        raise ValueError(f"loso needs trials of at least two subjects, got {subjects}")
    folds, scores = [], []
    for subject in subjects + [IN_SAMPLE]:
        train = [p for p in prepared if p.trial.subject != subject]
        test = [p for p in prepared if p.trial.subject == subject] or prepared
        params = fit_rocker(train)
        folds.append(dict(held_out=subject, **params,
                          train_vertical=mean_score(train, params, "vertical")))
        result = evaluate(test, [(STRATEGY, params)])
        table = result.validation.pivot_table(index="trial", columns="component", values="value")
        table["held_out"] = subject
        scores.append(table.reset_index())
    return LosoResult(pd.concat(scores, ignore_index=True), pd.DataFrame(folds))


def phase_grid(grid: dict | None = None) -> list[dict[str, float]]:
    """The points of ``grid`` (default :data:`PHASE_GRID`) with ``phase_start <
    phase_end``, after the point ``phase_weight = 0`` (no prior; its ramp is unused)."""
    grid = PHASE_GRID if grid is None else grid
    points = [{"phase_weight": 0.0}]
    for w in grid["phase_weight"]:
        for start in grid["phase_start"]:
            for end in grid["phase_end"]:
                if w > 0 and start < end:
                    points.append({"phase_weight": float(w), "phase_start": float(start),
                                   "phase_end": float(end)})
    return points


def phase_prior_scores(prepared: list[PreparedTrial], base: dict | None = None,
                       grid: dict | None = None) -> pd.DataFrame:
    """rocker_lever (``base`` parameters, default the shipped ones) with every point of
    :func:`phase_grid` on every trial: one row per (``point``, trial window), columns
    ``point`` (index into the grid), the phase parameters, ``trial``, ``subject``,
    ``window`` and :data:`COMPONENTS` (NaN where the trial failed)."""
    base = dict(base or {})
    keys = [(p.trial.name, p.window) for p in prepared]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ValueError(f"phase_prior_scores: trial {twice[0][0]} window {twice[0][1]} is "
                         "given more than once")
    rows = []
    for index, point in enumerate(phase_grid(grid)):
        table = evaluate(prepared, [(STRATEGY, {**base, **point})]).validation
        wide = table.set_index(["trial", "subject", "window", "component"])["value"] \
            .unstack("component").reset_index()
        wide = wide.reindex(columns=["trial", "subject", "window", *COMPONENTS])
        rows.append(wide.assign(point=index, **{k: point.get(k, np.nan)
                                                for k in ("phase_weight", "phase_start", "phase_end")}))
    return pd.concat(rows, ignore_index=True)


def _best_point(scores: pd.DataFrame) -> int:
    """Grid point with the least mean vertical RMSE over ``scores``' rows (a point with
    a failed trial scores :data:`PENALTY`; ties go to the first point)."""
    mean = scores.groupby("point")["vertical"].agg(lambda v: v.mean() if v.notna().all() else PENALTY)
    return int(mean.idxmin())


def _phase_params(scores: pd.DataFrame, point: int) -> dict[str, float]:
    row = scores[scores.point == point].iloc[0]
    return {k: float(row[k]) for k in ("phase_weight", "phase_start", "phase_end") if pd.notna(row[k])}


def fit_phase_prior(prepared: list[PreparedTrial], base: dict | None = None,
                    grid: dict | None = None) -> dict[str, float]:
    """The phase prior of rocker_lever (``base`` held) fitted to ``prepared``:
    ``{phase_weight[, phase_start, phase_end]}``, the grid point of least mean vertical RMSE."""
    if not prepared:
        raise ValueError("fit_phase_prior: no trials to fit on")
    scores = phase_prior_scores(prepared, base, grid)
    return _phase_params(scores, _best_point(scores))


def loso_phase_prior(prepared: list[PreparedTrial], base: dict | None = None,
                     grid: dict | None = None) -> LosoResult:
    """:func:`loso` for the phase prior: each subject's trials scored with the grid point
    chosen on the other subjects' trials, then the fold :data:`IN_SAMPLE`. ``folds``
    has the chosen phase parameters and ``train_vertical``."""
    subjects = sorted({p.trial.subject for p in prepared})
    if len(subjects) < 2:
        raise ValueError(f"loso_phase_prior needs trials of at least two subjects, got {subjects}")
    scores = phase_prior_scores(prepared, base, grid)
    folds, held = [], []
    for subject in subjects + [IN_SAMPLE]:
        train = scores[scores.subject != subject]
        point = _best_point(train)
        test = scores[(scores.point == point) & ((scores.subject == subject) | (subject == IN_SAMPLE))]
        folds.append(dict(held_out=subject, **_phase_params(scores, point),
                          train_vertical=float(train[train.point == point]["vertical"].mean())))
        held.append(test[["trial", *COMPONENTS]].assign(held_out=subject))
    return LosoResult(pd.concat(held, ignore_index=True), pd.DataFrame(folds))
