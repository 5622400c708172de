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
leave-one-subject-out fit of ``rocker_lever`` for each of the five (loso_*.csv,
loso_params_*.csv, loso.md); with --events the comparison of every pair of event
methods (event_methods.csv / .md). Studies: grfdist.studies.fitting, grfdist.studies.event_studies.

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from grfdist.studies.fit_tables import event_methods_markdown, loso_markdown
from grfdist.experiment.recorded import write_validation
from grfdist.studies.fitting import loso
from grfdist.human.recordings.settings import LabSettings
from grfdist.studies.event_studies import compare_event_methods, event_method_pairs, shift_sensitivity, whole_window
from grfdist.human.validation import CITATION, default_data_dir, evaluate, event_errors, prepare

COLUMNS = ["strategy", "trials", "vertical_rmse_bw_mean", "vertical_rmse_bw_median",
           "vertical_rmse_bw_max", "ap_rmse_bw_mean", "ml_rmse_bw_mean", "vertical_r_mean",
           "cop_error_mm_mean", "free_moment_rmse_mean", "failed_trials"]
#: stance widening [s] of the margin run: about the largest late heel strike of the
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
    pd.set_option("display.width", 200, "display.max_columns", 20)

    notes: list[str] = []
    defaults, ms = LabSettings(), int(1000 * MARGIN)
    zeni = LabSettings(heel_strike_method="zeni", toe_off_method="zeni")
    calibrated = LabSettings(heel_strike_method="zeni", toe_off_method="zeni", heel_strike_speed=0.3)
    runs = [("kinematic", f" (heel strike: {defaults.heel_strike_method}, toe off: "
             f"{defaults.toe_off_method})", prepare(args.data, notes=notes), args.out),
            ("kinematic_zeni", " (heel strike and toe off: Zeni)",
             prepare(args.data, settings=zeni), args.out / "zeni"),
            ("kinematic_heel_speed", " (Zeni, heel strike moved to heel speed < 0.3 m/s: "
             "calibrated on these trials, the earlier default)",
             prepare(args.data, settings=calibrated), args.out / "heel_speed_0.3"),
            (f"kinematic_margin_{ms}ms", "", prepare(args.data, margin=MARGIN), args.out / f"margin_{ms}ms"),
            ("oracle", "", prepare(args.data, oracle=True), args.out / "oracle")]
    for _, extra, prepared, out in runs:
        result = evaluate(prepared)
        result.citation = CITATION
        write_validation(result, out, figures=not args.no_figures)
        print(f"\n== support: {prepared[0].support_label}{extra}; {len(prepared)} trials; written to {out}")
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
            fit = loso(prepared)
            fit.scores.to_csv(args.out / f"loso_{tag}.csv", index=False)
            fit.folds.to_csv(args.out / f"loso_params_{tag}.csv", index=False)
            texts.append(loso_markdown(fit, prepared[0].support_label + extra))
        (args.out / "loso.md").write_text("\n".join(texts))
        print("\n" + "\n".join(texts))
    if args.events:
        comparison = compare_event_methods(event_method_pairs(args.data))
        comparison.table.to_csv(args.out / "event_methods.csv", index=False)
        text = event_methods_markdown(comparison)
        (args.out / "event_methods.md").write_text(text)
        print("\n" + text)
    print(f"\nData: {CITATION}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
