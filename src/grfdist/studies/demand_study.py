"""Studies of the demand from markers (``data.demand: markers``) against the plates.

- :func:`compare_demands`: per strategy, the scores with the plates' and the markers'
  demand side by side (suffixes ``_plates`` / ``_markers``);
- :func:`cutoff_effect`: the markers' scores for several low-pass cut-offs;
- :func:`lead_scores` and :func:`leave_one_subject_out_lead`: the markers' clock taken
  to lead the plates' by a time (``LabSettings.marker_lead``), and the lead chosen on
  the other subjects' trials for each subject in turn (a calibration of the clocks on
  some trials, scored on held-out ones);
- :func:`rocker_fitted_to_markers` and :func:`phase_prior_fitted_to_markers`:
  ``rocker_lever`` (all its parameters, or only its phase prior) fitted to the
  markers' demand, one subject held out at a time.

Scores: per foot over the measured double support (``vertical_rmse_bw_mean`` ...) and
of the predicted total over the Problem's window (:data:`TOTAL`), means over trials.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from ..problem import Problem, line_of_action_point

from .fitting import IN_SAMPLE, loso, loso_phase_prior
from ..human.body.segments import low_pass
from ..human.recordings.settings import LabSettings
from ..human.validation import evaluate, load_cases, prepare

__all__ = ["CLOCKS", "PER_FOOT", "TOTAL", "clock_comparison", "compare_demands",
           "cutoff_effect", "lead_scores", "leave_one_subject_out_cutoff",
           "leave_one_subject_out_lead", "phase_prior_fitted_to_markers", "rocker_fitted_to_markers",
           "split_error_sources"]

PER_FOOT = ["vertical_rmse_bw_mean", "ap_rmse_bw_mean", "ml_rmse_bw_mean", "cop_error_mm_mean"]
TOTAL = ["total_vertical_rmse_bw_mean", "total_ap_rmse_bw_mean", "total_ml_rmse_bw_mean",
         "zmp_error_mm_mean"]


def _summary(data, strategies, settings: LabSettings, demand: str, trials=None):
    return evaluate(prepare(data, settings=settings, demand=demand, trials=trials), strategies)


def compare_demands(data, strategies=None, settings: LabSettings | None = None) -> pd.DataFrame:
    """One row per strategy, sorted by the markers' per-foot vertical RMSE."""
    settings = settings or LabSettings()
    tables = {d: _summary(data, strategies, settings, d).summary.set_index("strategy")
              for d in ("plates", "markers")}
    cols = PER_FOOT + TOTAL
    both = tables["plates"][cols].add_suffix("_plates").join(
        tables["markers"][cols].add_suffix("_markers"))
    return both.sort_values("vertical_rmse_bw_mean_markers").reset_index()


def _best_row(summary: pd.DataFrame) -> dict:
    best = summary.sort_values("vertical_rmse_bw_mean").iloc[0]
    return {**{c: best[c] for c in TOTAL}, "best_strategy": best["strategy"],
            "best_vertical_rmse_bw_mean": best["vertical_rmse_bw_mean"]}


def cutoff_effect(data, cutoffs, strategies=None, settings: LabSettings | None = None
                  ) -> pd.DataFrame:
    """Per cut-off [Hz]: the total's scores and the best strategy's per-foot scores."""
    settings = settings or LabSettings()
    return pd.DataFrame([
        {"cutoff_hz": c, **_best_row(_summary(data, strategies, settings.replace(
            marker_cutoff=c), "markers").summary)} for c in cutoffs])


def lead_scores(data, leads, strategies=None, settings: LabSettings | None = None,
                trials=None) -> pd.DataFrame:
    """The per-trial ``vertical`` rows of the markers' validation for every lead [s]
    (column ``lead``): the table :func:`leave_one_subject_out_lead` chooses from
    (``trials``: marker files, None: every trial of ``data``)."""
    return _vertical_rows(data, strategies, settings or LabSettings(), "marker_lead", leads,
                          "lead", trials)


def _vertical_rows(data, strategies, settings: LabSettings, setting: str, values, column: str,
                   trials) -> pd.DataFrame:
    """The per-trial ``vertical`` rows of the markers' validation with ``settings``'
    ``setting`` set to each of ``values``, that value in ``column``."""
    tables = []
    for value in values:
        rows = _summary(data, strategies, settings.replace(**{setting: value}),
                        "markers", trials).validation
        tables.append(rows[rows.component == "vertical"].assign(**{column: value}))
    return pd.concat(tables, ignore_index=True)


def _held_out_rows(rows: pd.DataFrame, criterion: str, column: str = "lead") -> pd.DataFrame:
    """Per subject, its rows at the value of ``column`` minimising the mean
    ``criterion`` over the *other* subjects' trials."""
    per_value = rows.drop_duplicates([column, "trial"])
    held = []
    for subject in sorted(rows["subject"].unique()):
        others = per_value[per_value["subject"] != subject]
        value = others.groupby(column)[criterion].mean().idxmin()
        held.append(rows[(rows["subject"] == subject) & (rows[column] == value)])
    return pd.concat(held, ignore_index=True)


def leave_one_subject_out_lead(rows: pd.DataFrame, criterion: str = "total_vertical_rmse_bw"
                               ) -> pd.DataFrame:
    """For each subject: the lead minimising the mean ``criterion`` over the *other*
    subjects' trials, and the held-out subject's scores with it (per strategy).
    Returns one row per subject and strategy: lead_ms, value (per-foot vertical RMSE)
    and the total's scores."""
    out = []
    for (subject, strategy), group in _held_out_rows(rows, criterion).groupby(
            ["subject", "strategy"]):
        out.append({"subject": subject, "strategy": strategy,
                    "lead_ms": 1000 * group["lead"].iloc[0],
                    "vertical_rmse_bw": group["value"].mean(),
                    **{c: group[c].mean() for c in TOTAL_ROWS}})
    return pd.DataFrame(out)


#: the total's scores in the per-trial rows of a validation
TOTAL_ROWS = ["total_vertical_rmse_bw", "total_ap_rmse_bw", "total_ml_rmse_bw", "zmp_error_mm"]
#: the clocks of :func:`clock_comparison`
CLOCKS = ("lead 0", "held-out fixed lead", "subject", "auto")


def clock_comparison(data, leads, strategies=None, settings: LabSettings | None = None,
                     criterion: str = "total_vertical_rmse_bw", trials=None
                     ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The markers' scores with four clocks side by side: the files' own (``lead 0``),
    one lead for each subject chosen among ``leads`` [s] on the other subjects'
    ``criterion`` (``held-out fixed lead``, :func:`leave_one_subject_out_lead`),
    ``marker_lead: subject`` (each trial's lead from its subject's other trials) and
    ``marker_lead: auto`` per trial (:mod:`.synchrony`). Returns (one row per clock and
    strategy: per-foot ``vertical_rmse_bw`` and the total's scores, means over trials;
    one row per trial: the lead of each clock [ms]); ``trials`` as in :func:`lead_scores`."""
    settings = settings or LabSettings()
    rows = lead_scores(data, sorted(set(leads) | {0.0}), strategies, settings, trials)
    clocks = {"lead 0": rows[rows["lead"] == 0.0],
              "held-out fixed lead": _held_out_rows(rows, criterion)}
    for clock in ("subject", "auto"):  # a trial the clock cannot calibrate scores NaN
        prepared = load_cases(data, settings=settings.replace(marker_lead=clock),
                              demand="markers", trials=trials)
        table = evaluate(prepared.cases, strategies, excluded=prepared.excluded).validation
        lead = {item.trial.name: item.marker_lead for item in prepared.cases}  # s, as used
        clocks[clock] = table[table.component == "vertical"].assign(
            lead=lambda t: t["trial"].map(lead).astype(float))
    scores, per_trial = [], {}
    for clock, table in clocks.items():
        for strategy, group in table.groupby("strategy", sort=False):
            scores.append({"clock": clock, "strategy": strategy,
                           "vertical_rmse_bw": group["value"].mean(),
                           **{c: group[c].mean() for c in TOTAL_ROWS}})
        per_trial[f"{clock} [ms]"] = 1000.0 * table.drop_duplicates("trial").set_index(
            "trial")["lead"]
    leads_table = pd.DataFrame(per_trial).rename_axis("trial").reset_index()
    return pd.DataFrame(scores), leads_table


def leave_one_subject_out_cutoff(data, cutoffs, strategies=None,
                                 settings: LabSettings | None = None,
                                 criterion: str = "total_vertical_rmse_bw", trials=None
                                 ) -> pd.DataFrame:
    """The markers' low-pass cut-off [Hz] chosen for each subject among ``cutoffs`` on
    the other subjects' ``criterion`` (a score of the total against the plates' sum,
    never a per-foot one), with ``settings``' clock, and the held-out subject's
    scores with it: one row per subject and strategy (``cutoff_hz``, per-foot
    ``vertical_rmse_bw`` and the total's scores, means over the subject's trials)."""
    rows = _vertical_rows(data, strategies, settings or LabSettings(), "marker_cutoff", cutoffs,
                          "cutoff_hz", trials)
    held = _held_out_rows(rows, criterion, "cutoff_hz")
    return pd.DataFrame([
        {"subject": subject, "strategy": strategy, "cutoff_hz": group["cutoff_hz"].iloc[0],
         "vertical_rmse_bw": group["value"].mean(), **{c: group[c].mean() for c in TOTAL_ROWS}}
        for (subject, strategy), group in held.groupby(["subject", "strategy"])])


def rocker_fitted_to_markers(data, settings: LabSettings | None = None, trials=None
                             ) -> pd.DataFrame:
    """``rocker_lever``'s parameters fitted to the markers' demand (``settings``' clock;
    default ``marker_lead: auto``) on all subjects but one and scored on that one
    (:func:`.fitting.loso`): one row per fold, ``held_out``, the parameters,
    ``train_vertical`` and the held-out trials' mean per-foot ``vertical`` and ``ap``
    RMSE [% BW] over double support; the last row (:data:`.fitting.IN_SAMPLE`) is the
    fit to every trial, scored in-sample."""
    settings = settings or LabSettings(marker_lead="auto")
    return _fold_table(loso(prepare(data, settings=settings, trials=trials, demand="markers")))


def phase_prior_fitted_to_markers(data, settings: LabSettings | None = None, trials=None,
                                  base: dict | None = None, grid: dict | None = None
                                  ) -> pd.DataFrame:
    """``rocker_lever``'s phase prior (``phase_weight``, ``phase_start``, ``phase_end``;
    the other parameters ``base``, default the shipped ones) fitted to the markers'
    demand on all subjects but one and scored on that one
    (:func:`.fitting.loso_phase_prior`; ``grid`` default :data:`.fitting.PHASE_GRID`);
    the table of :func:`rocker_fitted_to_markers`."""
    settings = settings or LabSettings(marker_lead="auto")
    prepared = prepare(data, settings=settings, trials=trials, demand="markers")
    return _fold_table(loso_phase_prior(prepared, base, grid))


def _fold_table(fit) -> pd.DataFrame:
    """One row per fold of a :class:`.fitting.LosoResult`: its parameters and
    ``train_vertical``, the held-out trials' mean ``vertical`` and ``ap``, ``in_sample``."""
    held = fit.scores.groupby("held_out", sort=False)[["vertical", "ap"]].mean().reset_index()
    table = fit.folds.merge(held, on="held_out")
    return table.assign(in_sample=table.held_out == IN_SAMPLE)


def split_error_sources(data, strategies=None, settings: LabSettings | None = None,
                        trials=None) -> pd.DataFrame:
    """Where the per-foot vertical error of the markers' demand comes from: one row per
    window, every number over its measured double support (DS) and in % BW unless
    said (per-foot values: the RMSE of each foot's vertical force, mean of the feet).

    - ``plates:<strategy>``: the plates' total, the markers' feet and events (the
      plates-demand score: the strategy's own error);
    - ``true_fractions``: the markers' total vertical force split with the plates'
      per-foot fractions ``f_k / sum_j f_j`` (the error the total alone causes);
    - ``markers:<strategy>``: the markers' demand through the strategy;
    - ``plates_lowpass:<strategy>``: the plates' total wrench low-passed like the
      markers (``settings.marker_cutoff``, over the Problem's window): the error left
      by the bandwidth of the marker chain alone, were its model and clock perfect;
    - ``total_vertical_ds``: RMSE of the markers' total vertical force;
    - ``zmp_ds_mm``: mean horizontal distance of the markers' ZMP to the plates'
      combined CoP; ``zmp_ds_plates_force_mm``: the same with the plates' total force
      and the markers' CoM and ``Ldot_G`` in ``M_O = c x F + Ldot_G`` (what is left
      when the force is right); ``zmp_ds_ap_bias_mm``: the signed mean along the
      walking heading; ``zmp_ds_lowpass_mm``: the low-passed plates' ZMP against the
      plates' (the bandwidth's share), ``zmp_ds_markers_to_lowpass_mm``: the markers'
      ZMP against the low-passed plates' (the model's and the clock's share);
    - ``lead_ms``: the markers' clock lead used; ``ds_duration_s``: the scored double
      support [s] (its samples times the median sampling interval).

    ``trials``: marker files (None: every trial of ``data``)."""
    settings = settings or LabSettings()
    plates = {(p.trial.name, p.window): p for p in prepare(data, settings=settings, trials=trials)}
    markers = prepare(data, settings=settings, demand="markers", trials=trials)
    smooth = {key: dataclasses.replace(p, problem=_low_passed(p, settings.marker_cutoff))
              for key, p in plates.items()}
    tables = {d: evaluate(list(items), strategies).validation
              for d, items in (("plates", plates.values()), ("markers", markers),
                               ("plates_lowpass", smooth.values()))}
    vertical = {d: t[t.component == "vertical"].set_index(["trial", "window", "strategy"])["value"]
                for d, t in tables.items()}
    labels = list(dict.fromkeys(tables["markers"]["strategy"]))
    rows = []
    for item in markers:
        trial, ds = item.trial, item.scored_mask
        base = plates[(trial.name, item.window)].problem
        weight = trial.mass * trial.gravity
        force = item.problem.force[ds]
        measured = trial.measured.forces[item.index][ds][:, :, 2]
        shares = measured / measured.sum(axis=1, keepdims=True)
        plates_force = base.force[ds]
        moment = np.cross(item.problem.com[ds], plates_force) + item.problem.angmom_rate[ds]
        height = item.problem.ground_height[ds]
        zmp_error = item.problem.zmp[ds, :2] - base.zmp[ds, :2]
        held = line_of_action_point(plates_force, moment, height)[:, :2] - base.zmp[ds, :2]
        heading = item.problem.heading_yaw[ds]
        smooth_zmp = smooth[(trial.name, item.window)].problem.zmp[ds, :2]
        row = {"trial": trial.name, "subject": trial.subject, "window": item.window,
               "lead_ms": 1000.0 * (item.marker_lead or 0.0),
               "ds_duration_s": float(ds.sum() * np.median(np.diff(item.problem.time))),
               "total_vertical_ds": _rmse_bw(force[:, 2], plates_force[:, 2], weight),
               "zmp_ds_mm": _distance_mm(zmp_error, 0.0),
               "zmp_ds_plates_force_mm": _distance_mm(held, 0.0),
               "zmp_ds_ap_bias_mm": 1000.0 * float(np.mean(
                   zmp_error[:, 0] * np.cos(heading) + zmp_error[:, 1] * np.sin(heading))),
               "zmp_ds_lowpass_mm": _distance_mm(smooth_zmp, base.zmp[ds, :2]),
               "zmp_ds_markers_to_lowpass_mm": _distance_mm(item.problem.zmp[ds, :2], smooth_zmp),
               "true_fractions": float(np.mean([
                   _rmse_bw(shares[:, k] * force[:, 2], measured[:, k], weight)
                   for k in range(measured.shape[1])]))}
        for label in labels:
            for demand in ("plates", "plates_lowpass", "markers"):
                row[f"{demand}:{label}"] = vertical[demand].get((trial.name, item.window, label),
                                                                np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def _low_passed(item, cutoff: float) -> Problem:
    """The window's Problem with the plates' total wrench through :func:`.segments.low_pass`."""
    problem, trial = item.problem, item.trial
    rate = 1.0 / float(np.median(np.diff(trial.time)))
    return Problem.from_wrench(
        force=low_pass(problem.force, rate, cutoff), moment=low_pass(problem.moment, rate, cutoff),
        contact_positions=problem.contact_positions, support=problem.support,
        half_length=problem.half_length, half_width=problem.half_width,
        friction=problem.friction, contact_rotation=problem.contact_rotation,
        ankle_offset=problem.ankle_offset, gravity=problem.gravity, names=problem.names,
        time=problem.time, mass=trial.mass)


def _distance_mm(a: np.ndarray, b) -> float:
    """Mean horizontal distance [mm] of the points ``a`` and ``b`` (S, 2) [m]."""
    return 1000.0 * float(np.linalg.norm(a - b, axis=1).mean())


def _rmse_bw(pred: np.ndarray, meas: np.ndarray, weight: float) -> float:
    return 100.0 * float(np.sqrt(np.mean((pred - meas) ** 2))) / weight
