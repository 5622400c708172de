"""How well rocker_lever's fit on the shared trials transfers: other marker sets,
other speeds, other subjects, a treadmill.

    python experiments/transfer_human.py --data /work/shared/gait/schreiber2019 [--out results/transfer]

- marker sets: every trial scored with reduced foot marker sets (settings only; a toe-tip
  marker is synthesised, since the shared lab has none: 0.35 of the heel-to-second-head
  distance ahead of the second head, flat, ``grfdist.human.body.feet.toe_tip_estimate``),
  per-trial difference to the full set;
- cross-speed folds: rocker_lever fitted on the C4 (preferred speed) trials and scored
  on C5 (fast), and back (fit: ``grfdist.studies.fitting.fit_rocker``);
- leave-one-subject-out (``grfdist.studies.fitting.loso``);
- treadmill: every trial with a belt travel of 1.2 m/s taken off every marker and
  plate CoP (a treadmill recording of the same steps), scored with
  ``treadmill: {belt_speed: 1.2}`` and ``{belt_speed: auto}`` against overground, and
  with 1.6 m/s (the pelvis drifts backwards), ``auto``.

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import pandas as pd

from grfdist.studies.fitting import IN_SAMPLE, loso
from grfdist.studies.transfer import copy_trials, cross_speed, marker_sets, treadmill
from grfdist.human.validation import CITATION, prepare, read_masses


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="the schreiber2019 folder")
    parser.add_argument("--out", type=Path, default=Path("results/transfer"))
    parser.add_argument("--skip-fits", action="store_true", help="no cross-speed / LOSO fits")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    pd.set_option("display.width", 220)
    fmt = lambda v: f"{v:.3f}"  # noqa: E731
    masses = read_masses(args.data)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        copies = copy_trials(args.data, tmp / "markers")
        sets = marker_sets(copies, masses)
        sets.to_csv(args.out / "marker_sets.csv", index=False)
        print("== reduced foot marker sets (vertical RMSE % BW, default parameters)")
        print(sets.to_string(index=False, float_format=fmt))
        tm = treadmill(args.data, tmp, masses)
        tm.to_csv(args.out / "treadmill.csv", index=False)
        print("\n== synthetic treadmill (1.2 m/s belt) vs overground")
        print(tm.to_string(index=False, float_format=fmt))
    if not args.skip_fits:
        prepared = prepare(args.data, masses=masses)
        speeds = cross_speed(prepared)
        speeds.to_csv(args.out / "cross_speed.csv", index=False)
        print("\n== cross-speed folds: rocker_lever fitted on one speed, scored on the other")
        print(speeds.to_string(index=False, float_format=fmt))
        scores, folds = loso(prepared)
        held = scores[scores.held_out != IN_SAMPLE]
        print(f"\n== leave-one-subject-out: held-out vertical RMSE mean {held.vertical.mean():.3f}, "
              f"max {held.vertical.max():.3f} % BW over {len(held)} trials")
        folds.to_csv(args.out / "loso_params.csv", index=False)
    print(f"\nData: {CITATION}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
