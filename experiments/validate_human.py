"""Validate every registered strategy against measured human double support.

    python experiments/validate_human.py --data /work/shared/gait --out results/human
    python experiments/validate_human.py --data DIR --out OUT --loso    # + leave-one-subject-out fit
    python experiments/validate_human.py --data DIR --out OUT --events  # + event-method pairs

Writes, under OUT: the kinematic-support validation with the default event methods
(validation.csv, validation_summary.csv, validation_summary.md, one figure per
trial, events.csv: marker events vs plate events); the same with Zeni's heel strike
and toe off under OUT/zeni, with the earlier default (Zeni heel strike moved to heel
speed < 0.3 m/s, a threshold calibrated on these trials) under OUT/heel_speed_0.3,
with every kinematic stance widened by 20 ms at both ends under OUT/margin_20ms, and
with the plates' support mask under OUT/oracle (an oracle: it uses the plates to say
when a foot is on the ground); whole_window.csv in each of them (rocker_lever over
every sample of the Problem, where a mask that is too wide shows); event_shift.csv
(the default events moved 10 .. 60 ms to the costly side); with --loso the
leave-one-subject-out fit of ``rocker_lever`` for each of the five (loso_*.csv, loso_params_*.csv, loso.md); with
--events the comparison of every pair of event methods (event_methods.csv / .md).

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from grfdist import get_strategy
from grfdist.human.events import EVENT_METHODS, GaitEvent
from grfdist.human.settings import LabSettings
from grfdist.experiment.recorded import write_validation
from grfdist.experiment.tables import markdown_table
from grfdist.human.validation import (CITATION, PreparedTrial, default_data_dir, evaluate,
                                      event_errors, prepare)

#: rocker_lever parameters fitted to vertical force, with their bounds
VERTICAL_PARAMS = {"trailing_cop": (0.4, 1.0), "leading_cop_start": (0.0, 0.5),
                   "leading_cop_gain": (0.0, 0.5)}
#: pivot height [m] fitted to the antero-posterior force
PIVOT_BOUNDS = (0.4, 2.5)
COLUMNS = ["strategy", "trials", "vertical_rmse_bw_mean", "vertical_rmse_bw_median",
           "vertical_rmse_bw_max", "ap_rmse_bw_mean", "ml_rmse_bw_mean", "vertical_r_mean",
           "cop_error_mm_mean", "free_moment_rmse_mean", "failed_trials"]


def _mean_score(prepared, params: dict, component: str) -> float:
    result = evaluate(prepared, [("rocker_lever", params)])
    rows = result.validation[result.validation.component == component]["value"]
    return float(rows.mean()) if rows.notna().all() else 1e3


def fit_rocker(prepared) -> dict:
    """rocker_lever parameters minimising the mean vertical RMSE (CoP priors, bounded
    Nelder-Mead from the literature-like start 0.70 / 0.10 / 0.15), then the mean
    antero-posterior RMSE (pivot height, bounded scalar search)."""
    names = list(VERTICAL_PARAMS)
    lo = np.array([VERTICAL_PARAMS[n][0] for n in names])
    hi = np.array([VERTICAL_PARAMS[n][1] for n in names])

    def vertical(x):
        x = np.clip(x, lo, hi)
        if x[1] + x[2] > 1.0:
            return 1e3
        return _mean_score(prepared, dict(zip(names, map(float, x))), "vertical")

    best = minimize(vertical, x0=[0.70, 0.10, 0.15], method="Nelder-Mead",
                    options={"xatol": 2e-3, "fatol": 1e-3, "maxiter": 200})
    params = dict(zip(names, map(float, np.round(np.clip(best.x, lo, hi), 3))))
    heights = np.linspace(*PIVOT_BOUNDS, 22)
    ap = [_mean_score(prepared, dict(params, pivot_height=float(h)), "ap") for h in heights]
    params["pivot_height"] = float(np.round(heights[int(np.argmin(ap))], 2))
    return params


IN_SAMPLE = "(all: in-sample)"


def loso(prepared) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Leave-one-subject-out: per subject, fit on the other subjects' trials and score
    the held-out trials; also the in-sample fit on all trials. Returns (per-trial
    scores, parameters per fold with ``train_vertical``, the fold's mean vertical
    RMSE over its own training trials)."""
    subjects = sorted({p.trial.subject for p in prepared})
    folds, scores = [], []
    for subject in subjects + [IN_SAMPLE]:
        train = [p for p in prepared if p.trial.subject != subject]
        test = [p for p in prepared if p.trial.subject == subject] or prepared
        params = fit_rocker(train)
        folds.append(dict(held_out=subject, **params,
                          train_vertical=_mean_score(train, params, "vertical")))
        result = evaluate(test, [("rocker_lever", params)])
        table = result.validation.pivot_table(index="trial", columns="component", values="value")
        table["held_out"] = subject
        scores.append(table.reset_index())
    return pd.concat(scores, ignore_index=True), pd.DataFrame(folds)


def _loso_markdown(scores: pd.DataFrame, folds: pd.DataFrame, support: str) -> str:
    held = scores[scores.held_out != IN_SAMPLE]
    ins = scores[scores.held_out == IN_SAMPLE]
    lines = [f"# rocker_lever: leave-one-subject-out fit (support: {support})", "",
             f"Data: {CITATION}", "",
             "Parameters per fold (fitted on the other subjects):", "",
             markdown_table(folds), "",
             "| scores over the trials | vertical % BW mean | median | max | AP % BW mean | "
             "ML % BW mean | CoP mm mean |", "|---|---|---|---|---|---|---|"]
    for label, t in (("held-out (LOSO)", held), ("in-sample (fit on all)", ins)):
        lines.append(f"| {label} | {t.vertical.mean():.2f} | {t.vertical.median():.2f} | "
                     f"{t.vertical.max():.2f} | {t.ap.mean():.2f} | {t.ml.mean():.2f} | "
                     f"{t.cop.mean():.1f} |")
    return "\n".join(lines) + "\n"


def compare_event_methods(data_dir, out: Path) -> str:
    """Every pair (heel-strike method, toe-off method) of
    :data:`grfdist.human.events.EVENT_METHODS`: marker-minus-plate event errors, every
    strategy's in-sample scores (default parameters) and the leave-one-subject-out
    fit of ``rocker_lever``; then the choice of the pair *inside* each fold (the pair
    whose fit has the lowest mean vertical RMSE over that fold's training subjects)
    scored on the held-out subject, an estimate of the whole select-then-fit procedure
    on a new subject. Writes OUT/event_methods.csv, event_methods.md; returns the text."""
    rows, per_pair = [], {}
    for hs, to in itertools.product(EVENT_METHODS, EVENT_METHODS):
        prepared = prepare(data_dir, settings=LabSettings(heel_strike_method=hs, toe_off_method=to))
        errors = event_errors(prepared).groupby("event")["error_ms"]
        summary = evaluate(prepared).summary.set_index("strategy")["vertical_rmse_bw_mean"]
        scores, folds = loso(prepared)
        per_pair[(hs, to)] = (scores, folds)
        held = scores[scores.held_out != IN_SAMPLE].vertical
        row = {"heel_strike": hs, "toe_off": to}
        for kind, group in errors:
            row[f"{kind}_ms_mean"], row[f"{kind}_ms_sd"] = group.mean(), group.std()
            row[f"{kind}_ms_min"], row[f"{kind}_ms_max"] = group.min(), group.max()
        row.update({"rocker_lever_loso_held_out": held.mean(),
                    "rocker_lever_loso_held_out_max": held.max(),
                    "rocker_lever_fit_in_sample":
                        scores[scores.held_out == IN_SAMPLE].vertical.mean()})
        row.update({f"{name}_defaults": value for name, value in summary.items()})
        rows.append(row)
        print(f"  events {hs} / {to}: rocker_lever held-out {held.mean():.2f} % BW")
    table = pd.DataFrame(rows)
    table.to_csv(out / "event_methods.csv", index=False)

    subjects = [s for s in per_pair[next(iter(per_pair))][1].held_out if s != IN_SAMPLE]
    chosen = []
    for subject in subjects:
        def train_score(pair):
            folds = per_pair[pair][1]
            return float(folds.loc[folds.held_out == subject, "train_vertical"].iloc[0])
        pair = min(per_pair, key=train_score)
        scores = per_pair[pair][0]
        held = scores[scores.held_out == subject]
        chosen.append({"held_out": subject, "heel_strike": pair[0], "toe_off": pair[1],
                       "train_vertical": train_score(pair),
                       "held_out_vertical": float(held.vertical.mean()),
                       "held_out_trials": len(held)})
    chosen = pd.DataFrame(chosen)
    nested = (chosen.held_out_vertical * chosen.held_out_trials).sum() / chosen.held_out_trials.sum()
    short = table[["heel_strike", "toe_off", "heel_strike_ms_mean", "heel_strike_ms_sd",
                   "heel_strike_ms_min", "heel_strike_ms_max", "toe_off_ms_mean", "toe_off_ms_sd",
                   "toe_off_ms_min", "toe_off_ms_max", "rocker_lever_fit_in_sample",
                   "rocker_lever_loso_held_out", "rocker_lever_loso_held_out_max"]
                  + [c for c in table.columns if c.endswith("_defaults")]]
    text = "\n".join([
        "# Gait-event methods: marker events and strategy scores", "", f"Data: {CITATION}", "",
        "Event errors: marker event minus plate onset / release (20 N) [ms]. Scores: mean "
        "vertical RMSE [% BW] over the 12 trials; `*_defaults` every strategy with its "
        "default parameters (rocker_lever's were fitted to these trials with the plates' "
        "support: in-sample); `rocker_lever_loso_held_out` its leave-one-subject-out fit.",
        "", markdown_table(short), "",
        "Pair chosen inside each fold (lowest training-subject score of the fold's fit), "
        "scored on the held-out subject:", "", markdown_table(chosen), "",
        f"Mean held-out vertical RMSE of the select-then-fit procedure: {nested:.2f} % BW "
        "(per trial)."]) + "\n"
    (out / "event_methods.md").write_text(text)
    return text


def whole_window(prepared, strategy: str = "rocker_lever") -> pd.DataFrame:
    """Per trial, ``strategy``'s vertical error over *all* the Problem's samples, not
    only the measured double support that the validation scores: the single-support
    samples next to it are where a support mask that is too wide shows (a foot in the
    mask whose plate reads nothing). Columns: ``vertical_all`` and ``vertical_outside``
    (RMSE [% BW] per foot, mean of the feet, over every sample / over the samples
    outside the measured double support), ``phantom_max`` [% BW] the largest vertical
    force given to a foot whose plate carries less than the threshold."""
    rows = []
    for item in prepared:
        trial, problem, idx = item.trial, item.problem, item.index
        predicted = get_strategy(strategy).solve(problem).forces[..., 2]
        measured = trial.measured.forces[idx, :, 2]
        weight = trial.mass * trial.gravity
        outside = ~trial.measured_double_support[idx]
        unloaded = ~trial.plate_loaded[idx]
        def foot_rmse(mask):
            if not mask.any():
                return np.nan
            err = predicted[mask] - measured[mask]
            return 100.0 * float(np.mean(np.sqrt(np.mean(err ** 2, axis=0)))) / weight
        rows.append({"trial": trial.name, "vertical_all": foot_rmse(np.ones(len(idx), bool)),
                     "vertical_outside": foot_rmse(outside),
                     "phantom_max": 100.0 * float(np.max(predicted[unloaded], initial=0.0)) / weight})
    return pd.DataFrame(rows)


#: event shifts [s] of the sensitivity table: heel strikes later, toe offs earlier
SHIFTS = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06)


def shift_sensitivity(prepared, strategies=("rocker_lever", "pseudo_inverse")) -> pd.DataFrame:
    """Mean vertical RMSE [% BW] (default parameters) when every kinematic heel strike
    comes ``shift`` s later, or every toe off ``shift`` s earlier, than detected: how
    much the support mask may err on the costly side before the split suffers."""
    rows = []
    for kind in ("heel_strike", "toe_off"):
        for shift in SHIFTS:
            sign = 1.0 if kind == "heel_strike" else -1.0
            moved = []
            for item in prepared:
                events = [GaitEvent(e.foot, e.kind, e.time + sign * shift if e.kind == kind else e.time)
                          for e in item.trial.events]
                trial = dataclasses.replace(item.trial, events=events)
                problem, idx = trial.problem("kinematic", item.margin)
                moved.append(PreparedTrial(trial, problem, idx, "kinematic", item.margin))
            summary = evaluate(moved, list(strategies)).summary.set_index("strategy")
            rows.append({"event": kind, "shift_ms": round(1000 * sign * shift),
                         **{name: summary.loc[name, "vertical_rmse_bw_mean"] for name in strategies}})
    return pd.DataFrame(rows)


#: stance widening [s] of the margin table: about the largest late heel strike of the
#: earlier default events on these trials (heel speed refinement: +1 +- 12.5 ms, max 23 ms)
MARGIN = 0.02


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=default_data_dir())
    parser.add_argument("--out", type=Path, default=Path("results/human"))
    parser.add_argument("--loso", action="store_true", help="leave-one-subject-out fit of rocker_lever")
    parser.add_argument("--events", action="store_true",
                        help="compare every pair of gait-event methods (with a LOSO choice)")
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)
    if args.data is None:
        parser.error("no gait data folder found; pass --data or set GRFDIST_GAIT_DATA")
    pd.set_option("display.width", 200)
    pd.set_option("display.max_columns", 20)

    notes: list[str] = []
    zeni = LabSettings(heel_strike_method="zeni", toe_off_method="zeni")
    calibrated = LabSettings(heel_strike_method="zeni", toe_off_method="zeni", heel_strike_speed=0.3)
    defaults = LabSettings()
    runs = [("kinematic", f" (heel strike: {defaults.heel_strike_method}, toe off: "
             f"{defaults.toe_off_method})", prepare(args.data, notes=notes), args.out),
            ("kinematic_zeni", " (heel strike and toe off: Zeni)",
             prepare(args.data, settings=zeni), args.out / "zeni"),
            ("kinematic_heel_speed", " (Zeni, heel strike moved to heel speed < 0.3 m/s: "
             "calibrated on these trials, the earlier default)",
             prepare(args.data, settings=calibrated), args.out / "heel_speed_0.3"),
            (f"kinematic_margin_{int(1000 * MARGIN)}ms", "", prepare(args.data, margin=MARGIN),
             args.out / f"margin_{int(1000 * MARGIN)}ms"),
            ("oracle", "", prepare(args.data, oracle=True), args.out / "oracle")]
    for _, extra, prepared, out in runs:
        result = evaluate(prepared)
        result.citation = CITATION
        write_validation(result, out, figures=not args.no_figures)
        print(f"\n== support: {prepared[0].support_label}{extra}; {len(prepared)} trials; "
              f"written to {out}")
        print(result.summary[COLUMNS].to_string(index=False, float_format=lambda v: f"{v:.3g}"))
        for note in result.notes:
            print("  note:", note)
    print("\n== rocker_lever over the whole Problem window (not only measured double support)")
    for tag, _, prepared, out in runs:
        table = whole_window(prepared)
        table.to_csv(out / "whole_window.csv", index=False)
        print(f"  {tag:28s} vertical RMSE all samples {table.vertical_all.mean():.2f} % BW, "
              f"outside double support {table.vertical_outside.mean():.2f} % BW, largest load "
              f"on an unloaded plate's foot {table.phantom_max.max():.1f} % BW")
    sensitivity = shift_sensitivity(runs[0][2])
    sensitivity.to_csv(args.out / "event_shift.csv", index=False)
    print("\n== default events moved to the costly side (heel strike later, toe off earlier): "
          "mean vertical RMSE [% BW]")
    print(sensitivity.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
    for tag, _, prepared, out in runs[:3]:
        events = event_errors(prepared)
        events.to_csv(out / "events.csv", index=False)
        print(f"\n== {tag}: marker events minus plate events [ms]")
        print(events.groupby("event")["error_ms"].describe().round(1).to_string())
    for note in sorted(set(n.split(": ", 1)[1] for n in notes)):
        print("  note:", note)

    if args.loso:
        texts = []
        for tag, extra, prepared, _ in runs:
            scores, folds = loso(prepared)
            scores.to_csv(args.out / f"loso_{tag}.csv", index=False)
            folds.to_csv(args.out / f"loso_params_{tag}.csv", index=False)
            texts.append(_loso_markdown(scores, folds, prepared[0].support_label + extra))
        text = "\n".join(texts)
        (args.out / "loso.md").write_text(text)
        print("\n" + text)
    if args.events:
        print("\n" + compare_event_methods(args.data, args.out))
    print(f"\nData: {CITATION}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
