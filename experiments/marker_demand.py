"""The whole chain from kinematics: the demand from the markers' body-segment model
(grfdist.human.body.segments) against the demand from the plates, per strategy, and the
effect of the markers' low-pass cut-off.

    python experiments/marker_demand.py --data /work/shared/gait [--out results/marker_demand]
    python experiments/marker_demand.py --cutoffs 4 6 8 10 12 --strategies rocker_lever kajita_ratio

Prints (and with --out writes as CSV): per strategy the per-foot scores in double
support with each demand (the markers' clock ``--clock``, default the files' stamps) and the scores of the predicted total over the Problem's
window (vertical, AP, ML force RMSE in % BW, ZMP error against the plates' combined CoP
in mm); for each cut-off, the total's scores and the best per-foot vertical RMSE; then
the two clocks: the markers taken to lead the plates by 0 .. 25 ms
(``LabSettings.marker_lead``; a diagnostic that looks at the plates) and that lead
chosen on five subjects and scored on the sixth, for each subject in turn; the clocks
side by side (lead 0, that held-out lead, ``marker_lead: subject`` from the subject's
other trials, ``marker_lead: auto`` estimated per trial against the plates' total
vertical force) with the lead of each trial; the cut-off
chosen on five subjects' total vertical RMSE (clock auto) and scored on the sixth;
and where the per-foot error comes from over double support (``--sources-clock`` sets
the clock of that table: the plates' total with the markers' feet, the markers' total split with
the plates' true per-foot fractions, the plates' wrench through the markers'
low-pass, the markers' demand; the total vertical and ZMP errors in double support);
with --rocker-loso, rocker_lever fitted to the markers' demand (clock --fit-clock), one subject
held out at a time; with --phase-loso, likewise its phase prior alone (phase_weight,
phase_start, phase_end; the other parameters as shipped). Support from kinematic events
throughout; the plates only score.

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import pandas as pd

from grfdist.experiment.tables import markdown_table
from grfdist.studies.demand_study import (clock_comparison, compare_demands, cutoff_effect,
                                        lead_scores, leave_one_subject_out_cutoff,
                                        leave_one_subject_out_lead, phase_prior_fitted_to_markers,
                                        rocker_fitted_to_markers, split_error_sources)
from grfdist.human.recordings.settings import LabSettings, SettingsError
from grfdist.human.validation import CITATION, default_data_dir


def _show(title: str, table: pd.DataFrame) -> None:
    print(f"\n{title}\n")
    print(markdown_table(table.round(2)))


def _clock(text: str):
    """A ``marker_lead`` from the command line: 'auto', 'subject' or a lead [s]."""
    if text in ("auto", "subject"):
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a clock is 'auto', 'subject' or a lead in seconds, "
                                         f"got {text!r}") from None


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, default=None, help="gait data folder")
    parser.add_argument("--out", type=Path, default=None, help="folder for the CSV tables")
    parser.add_argument("--cutoff", type=float, default=LabSettings().marker_cutoff,
                        help="cut-off [Hz] of the side-by-side comparison")
    parser.add_argument("--cutoffs", type=float, nargs="+", default=[4, 6, 8, 10, 12])
    parser.add_argument("--clock", default="0", type=_clock,
                        help="marker_lead of the side-by-side and cut-off tables: 'auto', "
                             "'subject' or a lead [s] (default 0: the files' stamps)")
    parser.add_argument("--strategies", nargs="+", default=None, help="default: all")
    parser.add_argument("--leads", type=float, nargs="*",
                        default=[0.0, 0.005, 0.01, 0.015, 0.02, 0.025],
                        help="marker clock leads [s] (none: skip the clock study)")
    parser.add_argument("--loso-cutoffs", type=float, nargs="*", default=[4, 6, 8, 10, 12, 15],
                        help="cut-offs [Hz] to choose from on five subjects' total vertical "
                             "RMSE, scored on the sixth, with marker_lead auto (none: skip)")
    parser.add_argument("--sources-clock", default="auto", type=_clock,
                        help="marker_lead of the error-source table: 'auto', 'subject' or a lead [s]")
    parser.add_argument("--rocker-loso", action="store_true",
                        help="fit rocker_lever to the markers' demand, leave one subject out")
    parser.add_argument("--fit-clock", default="auto", type=_clock,
                        help="marker_lead of --rocker-loso and --phase-loso: 'auto', 'subject' or a "
                             "lead [s]")
    parser.add_argument("--phase-loso", action="store_true",
                        help="fit rocker_lever's phase prior to the markers' demand, leave one "
                             "subject out")
    args = parser.parse_args(argv)
    data = args.data or default_data_dir()
    if data is None:
        print("no gait data folder: give --data or set GRFDIST_GAIT_DATA", file=sys.stderr)
        return 2
    warnings.simplefilter("ignore", UserWarning)  # fallbacks are in the validation notes
    try:  # every clock and cut-off is checked before any work
        settings = LabSettings(marker_cutoff=args.cutoff)
        for clock in (args.clock, args.sources_clock, args.fit_clock):
            settings.replace(marker_lead=clock)
    except SettingsError as exc:
        parser.error(str(exc))
    compared = settings.replace(marker_lead=args.clock)
    tables = {"demand_comparison": compare_demands(data, args.strategies, compared),
              "cutoff_effect": cutoff_effect(data, args.cutoffs, args.strategies, compared)}
    print(f"Data: {CITATION}")
    _show(f"Plates demand against markers demand (cut-off {args.cutoff:g} Hz, clock {args.clock}); per-foot "
          "scores over the measured double support, totals over the Problem's window:",
          tables["demand_comparison"])
    _show(f"Cut-off of the markers' low-pass (clock {args.clock}; totals; best strategy per foot):",
          tables["cutoff_effect"])
    if args.leads:
        rows = lead_scores(data, args.leads, args.strategies, settings)
        by_lead = rows.groupby(["lead", "strategy"])[["value", "total_vertical_rmse_bw",
                                                      "zmp_error_mm"]].mean().reset_index()
        best = by_lead.loc[by_lead.groupby("lead")["value"].idxmin()]
        tables["lead_diagnostic"] = best.rename(columns={"value": "best_vertical_rmse_bw"}).assign(
            lead=lambda t: 1000 * t["lead"]).rename(columns={"lead": "lead_ms"})
        _show("Diagnostic, chosen against the plates: markers taken to lead the plates' "
              "clock by `lead_ms` (best strategy per foot):", tables["lead_diagnostic"])
        loso = leave_one_subject_out_lead(rows)
        tables["lead_loso"] = loso
        overall = loso.groupby("strategy")[["vertical_rmse_bw", "total_vertical_rmse_bw",
                                            "zmp_error_mm"]].mean().sort_values("vertical_rmse_bw")
        _show("Lead chosen on the other five subjects (total vertical RMSE), scored on the "
              "held-out one; leads per subject: " + ", ".join(
                  f"{s} {v:g} ms" for s, v in loso.groupby("subject")["lead_ms"].first().items()),
              overall.reset_index())
        tables["lead_loso_summary"] = overall.reset_index()
        clocks, leads = clock_comparison(data, args.leads, args.strategies, settings)
        tables["clock_comparison"], tables["clock_leads"] = clocks, leads
        scored = clocks.dropna(subset=["vertical_rmse_bw"])
        best = scored.loc[scored.groupby("clock", sort=False)["vertical_rmse_bw"].idxmin()]
        rocker = clocks[clocks.strategy == "rocker_lever"].set_index("clock")["vertical_rmse_bw"]
        _show("Clocks side by side (per foot: best strategy, and rocker_lever):",
              best.assign(rocker_lever_vertical_rmse_bw=best["clock"].map(rocker)))
        _show("Lead per trial [ms] of each clock:", leads)
    if args.loso_cutoffs:
        loso = leave_one_subject_out_cutoff(data, args.loso_cutoffs, args.strategies,
                                            settings.replace(marker_lead="auto"))
        tables["cutoff_loso"] = loso
        chosen = ", ".join(f"{s} {v:g} Hz" for s, v in
                           loso.groupby("subject")["cutoff_hz"].first().items())
        _show("Cut-off chosen on the other five subjects (total vertical RMSE, marker_lead "
              f"auto), scored on the held-out one; chosen: {chosen}:",
              loso.groupby("strategy")[["vertical_rmse_bw", "total_vertical_rmse_bw",
                                        "total_ap_rmse_bw", "total_ml_rmse_bw", "zmp_error_mm"]]
              .mean().sort_values("vertical_rmse_bw").reset_index())
    clock = args.sources_clock
    sources = split_error_sources(data, args.strategies, settings.replace(marker_lead=clock))
    tables["error_sources"] = sources
    _show(f"Where the per-foot vertical error comes from (marker_lead {clock}; over double "
          "support, % BW, ZMP in mm; means over trials):",
          sources.drop(columns=["trial", "subject", "window"]).mean().rename("mean")
          .rename_axis("quantity").reset_index())
    fits = {"rocker_loso": ("rocker_lever", rocker_fitted_to_markers, args.rocker_loso),
            "phase_loso": ("rocker_lever's phase prior", phase_prior_fitted_to_markers,
                           args.phase_loso)}
    for key, (what, fit, wanted) in fits.items():
        if not wanted:
            continue
        tables[key] = fitted = fit(data, settings.replace(marker_lead=args.fit_clock))
        _show(f"{what} fitted to the markers' demand (clock {args.fit_clock}) on the other "
              "subjects, scored on the held-out one: mean "
              f"{fitted[~fitted.in_sample].vertical.mean():.2f} % BW vertical (last row: "
              "in-sample)", fitted)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        for name, table in tables.items():
            table.to_csv(args.out / f"{name}.csv", index=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
