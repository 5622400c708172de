"""The foreign-lab study: every strategy and the kinematic events on the shared trials
recorded the way other laboratories record (foot markers placed off, a heel marker
higher or lower, toe markers at the tip or over the heads, no metatarsal markers,
60 / 120 Hz, marker noise, markers low-passed before export, a treadmill belt), held
out by subject.

    python experiments/foreign_lab.py --data /work/shared/gait/schreiber2019 [--out results/foreign_lab]
                                      [--no-fit] [--strategies rocker_lever min_norm ...]

Library code: ``grfdist.studies.foreign_lab`` (the variants: ``VARIANTS``). With the
fits (default) ``rocker_lever (fitted)`` has its CoP priors fitted on five subjects'
unmodified trials (``grfdist.studies.fitting.fit_rocker``) and scores the sixth's
variant trials, ``rocker_anchored (fitted)`` likewise its rocker gains
(``grfdist.studies.foreign_lab.fit_anchored``); the other strategies run with their
shipped parameters. Writes
``sensitivity.csv`` (one row per variant and strategy, and the events' row per
variant) and prints the tables: vertical RMSE [% BW] over the measured double support
and over the cycle, events' mean errors [ms].

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import warnings
from pathlib import Path

import pandas as pd

from grfdist.human.validation import CITATION, default_data_dir, read_masses
from grfdist.studies.fitting import fit_rocker
from grfdist.studies.foreign_lab import STRATEGIES, fit_anchored, pivot, sensitivity


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=default_data_dir())
    parser.add_argument("--out", type=Path, default=Path("results/foreign_lab"))
    parser.add_argument("--no-fit", action="store_true", help="no held-out fits")
    parser.add_argument("--strategies", nargs="+", default=STRATEGIES)
    args = parser.parse_args(argv)
    if args.data is None:
        parser.error("--data: the schreiber2019 folder")
    args.out.mkdir(parents=True, exist_ok=True)
    pd.set_option("display.width", 250)
    fits = None if args.no_fit else {"rocker_lever (fitted)": ("rocker_lever", fit_rocker),
                                     "rocker_anchored (fitted)": ("rocker_anchored", fit_anchored)}
    with warnings.catch_warnings(), tempfile.TemporaryDirectory() as tmp:
        warnings.simplefilter("ignore")
        table = sensitivity(args.data, Path(tmp), read_masses(args.data), args.strategies, fits,
                            log=lambda name: print(f"  {name}", file=sys.stderr, flush=True))
    table.to_csv(args.out / "sensitivity.csv", index=False)
    for title, value in (("double support", "vertical_mean"), ("whole cycle", "cycle_vertical_mean")):
        print(f"\n== vertical RMSE [% BW] over the {title}, mean over windows (held out by subject)")
        print(pivot(table, value).to_string(float_format=lambda v: f"{v:.2f}"))
    events = table[table.strategy == "events (kinematic)"]
    print("\n== kinematic events minus plate events [ms]")
    print(events[["variant", "windows", "excluded_trials", "heel_strike_mean_ms", "heel_strike_abs_ms",
                  "toe_off_mean_ms", "toe_off_abs_ms"]].to_string(index=False, float_format=lambda v: f"{v:.1f}"))
    print(f"\nData: {CITATION}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
