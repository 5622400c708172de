"""The whole chain from kinematics: the demand from the markers' body-segment model
(grfdist.human.segments) against the demand from the plates, per strategy, and the
effect of the markers' low-pass cut-off.

    python experiments/marker_demand.py --data /work/shared/gait [--out results/marker_demand]
    python experiments/marker_demand.py --cutoffs 4 6 8 10 12 --strategies rocker_lever kajita_ratio

Prints (and with --out writes as CSV): per strategy the per-foot scores in double
support with each demand and the scores of the predicted total over the Problem's
window (vertical, AP, ML force RMSE in % BW, ZMP error against the plates' combined CoP
in mm); then, for each cut-off, the total's scores and the best per-foot vertical RMSE;
then a diagnostic of the two clocks (markers taken to lead the plates by 0 .. 20 ms,
``LabSettings.marker_lead``; it looks at the plates, so it is not a score of the chain).
Support from kinematic events in both cases; the plates only score.

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from grfdist.experiment.tables import markdown_table
from grfdist.human.settings import LabSettings
from grfdist.human.validation import CITATION, default_data_dir, evaluate, prepare

PER_FOOT = ["vertical_rmse_bw_mean", "ap_rmse_bw_mean", "ml_rmse_bw_mean", "cop_error_mm_mean"]
TOTAL = ["total_vertical_rmse_bw_mean", "total_ap_rmse_bw_mean", "total_ml_rmse_bw_mean",
         "zmp_error_mm_mean"]


def compare_demands(data: Path, strategies, cutoff: float) -> pd.DataFrame:
    """One row per strategy: per-foot and total scores with the plates' and the
    markers' demand side by side (suffixes ``_plates`` / ``_markers``)."""
    settings = LabSettings(marker_cutoff=cutoff)
    tables = {}
    for demand in ("plates", "markers"):
        prepared = prepare(data, settings=settings, demand=demand)
        tables[demand] = evaluate(prepared, strategies).summary.set_index("strategy")
    cols = PER_FOOT + TOTAL
    both = tables["plates"][cols].add_suffix("_plates").join(
        tables["markers"][cols].add_suffix("_markers"))
    return both.sort_values("vertical_rmse_bw_mean_markers").reset_index()


def cutoff_effect(data: Path, strategies, cutoffs) -> pd.DataFrame:
    """Per cut-off [Hz]: the markers' total scores and the best strategy per foot."""
    rows = []
    for cutoff in cutoffs:
        prepared = prepare(data, settings=LabSettings(marker_cutoff=cutoff), demand="markers")
        summary = evaluate(prepared, strategies).summary
        best = summary.sort_values("vertical_rmse_bw_mean").iloc[0]
        rows.append({"cutoff_hz": cutoff, **{c: best[c] for c in TOTAL},
                     "best_strategy": best["strategy"],
                     "best_vertical_rmse_bw_mean": best["vertical_rmse_bw_mean"]})
    return pd.DataFrame(rows)


def lead_effect(data: Path, strategies, leads, cutoff: float) -> pd.DataFrame:
    """A diagnostic of the clocks: the markers' scores when their motion is taken to lead
    the plates by ``leads`` [s] (``LabSettings.marker_lead``); chosen against the plates,
    so not part of the chain's scores."""
    rows = []
    for lead in leads:
        settings = LabSettings(marker_cutoff=cutoff, marker_lead=lead)
        summary = evaluate(prepare(data, settings=settings, demand="markers"), strategies).summary
        best = summary.sort_values("vertical_rmse_bw_mean").iloc[0]
        rows.append({"lead_ms": 1000 * lead, **{c: best[c] for c in TOTAL},
                     "best_strategy": best["strategy"],
                     "best_vertical_rmse_bw_mean": best["vertical_rmse_bw_mean"]})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, default=None, help="gait data folder")
    parser.add_argument("--out", type=Path, default=None, help="folder for the CSV tables")
    parser.add_argument("--cutoff", type=float, default=LabSettings().marker_cutoff,
                        help="cut-off [Hz] of the side-by-side comparison")
    parser.add_argument("--cutoffs", type=float, nargs="+", default=[4, 6, 8, 10, 12])
    parser.add_argument("--strategies", nargs="+", default=None, help="default: all")
    parser.add_argument("--leads", type=float, nargs="*", default=[0.0, 0.01, 0.015, 0.02],
                        help="marker clock leads [s] of the diagnostic (none: skip it)")
    args = parser.parse_args(argv)
    data = args.data or default_data_dir()
    if data is None:
        print("no gait data folder: give --data or set GRFDIST_GAIT_DATA", file=sys.stderr)
        return 2
    import warnings
    warnings.simplefilter("ignore", UserWarning)  # the fallbacks are listed in the run notes
    side = compare_demands(data, args.strategies, args.cutoff)
    sweep = cutoff_effect(data, args.strategies, args.cutoffs)
    print(f"Data: {CITATION}\n")
    print(f"Plates demand against markers demand (cut-off {args.cutoff:g} Hz); per-foot "
          "scores over the measured double support, totals over the Problem's window:\n")
    print(markdown_table(side.round(2)))
    print("\nCut-off of the markers' low-pass:\n")
    print(markdown_table(sweep.round(2)))
    if args.leads:
        leads = lead_effect(data, args.strategies, args.leads, args.cutoff)
        print("\nDiagnostic, chosen against the plates (not the chain's score): markers "
              "taken to lead the plates' clock:\n")
        print(markdown_table(leads.round(2)))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        side.to_csv(args.out / "demand_comparison.csv", index=False)
        sweep.to_csv(args.out / "cutoff_effect.csv", index=False)
        if args.leads:
            leads.to_csv(args.out / "lead_diagnostic.csv", index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
