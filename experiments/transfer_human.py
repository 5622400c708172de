"""How well rocker_lever's fit on the shared trials transfers: other marker sets,
other speeds, other subjects, a treadmill.

    python experiments/transfer_human.py --data /work/shared/gait/schreiber2019 [--out results/transfer]

- marker sets: every trial scored with reduced foot marker sets (settings only; a toe-tip
  marker is synthesised, since the shared lab has none: 0.35 of the heel-to-second-head
  distance ahead of the second head, flat, ``grfdist.human.feet.toe_tip_estimate``),
  per-trial difference to the full set;
- cross-speed folds: rocker_lever fitted on the C4 (preferred speed) trials and scored
  on C5 (fast), and back (fit: ``grfdist.human.fitting.fit_rocker``);
- leave-one-subject-out (``grfdist.human.fitting.loso``);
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

import numpy as np
import pandas as pd

from grfdist.human import frame_matrix, read_mot, read_trc
from grfdist.human.feet import toe_tip_estimate
from grfdist.human.fitting import IN_SAMPLE, fit_rocker, loso
from grfdist.human.settings import FootMarkers, LabSettings
from grfdist.human.validation import CITATION, evaluate, prepare, read_masses
from grfdist.human.writers import write_mot, write_trc

STRATEGIES = ["rocker_lever", "pseudo_inverse", "min_norm"]
TOE = "TOE_EST"
FRAME = LabSettings().frame

#: foot marker sets (roles -> shared marker suffix) scored against the full set
MARKER_SETS = {
    "full (FCC FM1 FM2 FM5 FAL TAM)": dict(heel="FCC", first_met="FM1", second_met="FM2",
                                           fifth_met="FM5", lateral_malleolus="FAL",
                                           medial_malleolus="TAM"),
    "no FM1, no TAM": dict(heel="FCC", second_met="FM2", fifth_met="FM5", lateral_malleolus="FAL"),
    "heel + FM5 + toe (est.) + FAL": dict(heel="FCC", fifth_met="FM5", toe=TOE, lateral_malleolus="FAL"),
    "no FM2 (FCC FM1 FM5 FAL TAM)": dict(heel="FCC", first_met="FM1", fifth_met="FM5",
                                         lateral_malleolus="FAL", medial_malleolus="TAM"),
    "heel + FM5 + FAL": dict(heel="FCC", fifth_met="FM5", lateral_malleolus="FAL"),
    "heel + toe (est.) + FAL": dict(heel="FCC", toe=TOE, lateral_malleolus="FAL"),
}


def toe_tip(heel: np.ndarray, second: np.ndarray) -> np.ndarray:
    """A toe-tip marker in the files' OpenSim frame (Y up) and units, from
    :func:`grfdist.human.feet.toe_tip_estimate` (flat toes ahead of the second head)."""
    r = frame_matrix(FRAME)
    return toe_tip_estimate(heel @ r.T, second @ r.T) @ r


def copy_trials(data: Path, out: Path, belt: float = 0.0) -> Path:
    """Copies of every trial under ``out`` with the synthetic toe markers, and with
    ``belt`` [m/s] of treadmill travel taken off the markers' and CoPs' X."""
    for trc in sorted(data.rglob("*.trc")):
        mot = trc.with_name(trc.stem + "_grf.mot")
        if not mot.is_file():
            continue
        markers = read_trc(trc)
        travel = 1000.0 * belt * (markers.time - markers.time[0])
        positions = {}
        for name, xyz in markers.positions.items():
            xyz = xyz.copy()
            xyz[:, 0] -= travel
            positions[name] = xyz
        for side in "LR":
            positions[f"{side}_{TOE}"] = toe_tip(positions[f"{side}_FCC"], positions[f"{side}_FM2"])
        folder = out / trc.parent.name
        folder.mkdir(parents=True, exist_ok=True)
        write_trc(folder / trc.name, markers.time, positions, units=markers.units)
        table = read_mot(mot)
        if belt:
            for column in [c for c in table.columns if c.endswith("_px")]:
                table[column] -= belt * (table["time"] - markers.time[0])
        write_mot(folder / mot.name, table)
        (folder / mot.with_suffix(".xml").name).write_text(mot.with_suffix(".xml").read_text())
    return out


def vertical(result) -> pd.DataFrame:
    rows = result.validation[result.validation.component == "vertical"]
    return rows.pivot_table(index="trial", columns="strategy", values="value")


def marker_sets(folder: Path, masses: dict) -> pd.DataFrame:
    tables = {}
    for label, roles in MARKER_SETS.items():
        settings = LabSettings(feet={side: FootMarkers.with_prefix(f"{side}_", **roles)
                                     for side in "LR"})
        tables[label] = vertical(evaluate(prepare(folder, settings=settings, masses=masses),
                                          STRATEGIES))
    full = tables[next(iter(MARKER_SETS))]
    rows = []
    for label, table in tables.items():
        for strategy in STRATEGIES:
            diff = (table[strategy] - full[strategy]).abs()
            rows.append({"marker set": label, "strategy": strategy,
                         "vertical_mean": table[strategy].mean(),
                         "vertical_max": table[strategy].max(),
                         "max_abs_diff_to_full": diff.max(), "mean_abs_diff_to_full": diff.mean()})
    return pd.DataFrame(rows)


def cross_speed(prepared) -> pd.DataFrame:
    rows = []
    for train, test in (("C4", "C5"), ("C5", "C4")):
        fit = fit_rocker([p for p in prepared if p.trial.name.split("_")[1] == train])
        held = [p for p in prepared if p.trial.name.split("_")[1] == test]
        fitted = vertical(evaluate(held, [("rocker_lever", fit)]))
        default = vertical(evaluate(held, ["rocker_lever"]))
        rows.append({"fit on": train, "scored on": test, **fit,
                     "held_out_vertical_mean": fitted.iloc[:, 0].mean(),
                     "held_out_vertical_max": fitted.iloc[:, 0].max(),
                     "default_params_vertical_mean": default.iloc[:, 0].mean()})
    return pd.DataFrame(rows)


def treadmill(data: Path, tmp: Path, masses: dict) -> pd.DataFrame:
    """Belts of 1.2 m/s (scored with the speed given and ``auto``) and 1.6 m/s (faster
    than every subject: the pelvis drifts backwards; ``auto``)."""
    overground = vertical(evaluate(prepare(data, masses=masses), STRATEGIES))
    rows = []
    for travel, speed in ((1.2, 1.2), (1.2, "auto"), (1.6, "auto")):
        belt = tmp / f"treadmill_{travel}"
        if not belt.is_dir():
            copy_trials(data, belt, belt=travel)
        settings = LabSettings(treadmill={"belt_speed": speed})
        notes: list[str] = []
        prepared = prepare(belt, settings=settings, masses=masses, notes=notes)
        table = vertical(evaluate(prepared, STRATEGIES))
        speeds = [p.trial.belt_speed for p in prepared]
        for strategy in STRATEGIES:
            diff = (table[strategy] - overground[strategy]).abs()
            rows.append({"belt": travel, "belt_speed": speed, "strategy": strategy,
                         "vertical_mean": table[strategy].mean(),
                         "overground_mean": overground[strategy].mean(),
                         "max_abs_diff": diff.max(),
                         "belt_speed_found": f"{min(speeds):.3f}-{max(speeds):.3f}"})
    return pd.DataFrame(rows)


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
