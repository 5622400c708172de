"""Validate every registered strategy against measured human double support.

    python experiments/validate_human.py --data /work/shared/gait --out results/human
    python experiments/validate_human.py --data DIR --out OUT --loso   # + leave-one-subject-out fit

Writes, under OUT: the kinematic-support validation (validation.csv,
validation_summary.csv, validation_summary.md, one figure per trial, events.csv:
marker events vs plate events); the same with Zeni's unrefined heel strikes under
OUT/zeni, with every kinematic stance widened by 20 ms at both ends under
OUT/margin_20ms, and with the plates' support mask under OUT/oracle (an oracle: it
uses the plates to say when a foot is on the ground); with --loso the
leave-one-subject-out fit of ``rocker_lever`` for each of the four (loso_*.csv,
loso_params_*.csv, loso.md).

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from grfdist.human.settings import LabSettings
from grfdist.human.validation import (CITATION, default_data_dir, evaluate, event_errors,
                                      markdown_table, prepare, write_validation)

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


def loso(prepared) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Leave-one-subject-out: per subject, fit on the other subjects' trials and score
    the held-out trials; also the in-sample fit on all trials. Returns (per-trial
    scores, parameters per fold)."""
    subjects = sorted({p.trial.subject for p in prepared})
    folds, scores = [], []
    for subject in subjects + ["(all: in-sample)"]:
        train = [p for p in prepared if p.trial.subject != subject]
        test = [p for p in prepared if p.trial.subject == subject] or prepared
        params = fit_rocker(train)
        folds.append(dict(held_out=subject, **params))
        result = evaluate(test, [("rocker_lever", params)])
        table = result.validation.pivot_table(index="trial", columns="component", values="value")
        table["held_out"] = subject
        scores.append(table.reset_index())
    return pd.concat(scores, ignore_index=True), pd.DataFrame(folds)


def _loso_markdown(scores: pd.DataFrame, folds: pd.DataFrame, support: str) -> str:
    held = scores[scores.held_out != "(all: in-sample)"]
    ins = scores[scores.held_out == "(all: in-sample)"]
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


#: stance widening [s] of the second kinematic table: about the largest heel-strike
#: error of the marker events on these trials (events.csv; SD 12.5 ms, max 23 ms)
MARGIN = 0.02


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=default_data_dir())
    parser.add_argument("--out", type=Path, default=Path("results/human"))
    parser.add_argument("--loso", action="store_true", help="leave-one-subject-out fit of rocker_lever")
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)
    if args.data is None:
        parser.error("no gait data folder found; pass --data or set GRFDIST_GAIT_DATA")
    pd.set_option("display.width", 200)
    pd.set_option("display.max_columns", 20)

    notes: list[str] = []
    zeni = LabSettings(heel_strike_speed=None)
    runs = [("kinematic", "", prepare(args.data, notes=notes), args.out),
            ("kinematic_zeni", " (heel strike: Zeni's forward-most heel, no refinement)",
             prepare(args.data, settings=zeni), args.out / "zeni"),
            (f"kinematic_margin_{int(1000 * MARGIN)}ms", "", prepare(args.data, margin=MARGIN),
             args.out / f"margin_{int(1000 * MARGIN)}ms"),
            ("oracle", "", prepare(args.data, oracle=True), args.out / "oracle")]
    for _, extra, prepared, out in runs:
        result = evaluate(prepared)
        write_validation(result, out, figures=not args.no_figures)
        print(f"\n== support: {prepared[0].support_label}{extra}; {len(prepared)} trials; "
              f"written to {out}")
        print(result.summary[COLUMNS].to_string(index=False, float_format=lambda v: f"{v:.3g}"))
        for note in result.notes:
            print("  note:", note)
    for tag, _, prepared, out in runs[:2]:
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
    print(f"\nData: {CITATION}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
