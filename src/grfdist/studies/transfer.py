"""Transfer studies of the rocker_lever fit (the library side of
``experiments/transfer_human.py``): the shared trials scored with reduced foot marker
sets, cross-speed folds, and synthetic treadmill copies of the trials.

- :func:`copy_trials`: copies of every trial with a synthetic toe-tip marker (the
  shared lab has none: :func:`grfdist.human.body.feet.toe_tip_estimate`, flat, 0.35 of the
  heel-to-second-head distance ahead of the second head), optionally with a belt travel
  [m/s] taken off every marker and plate CoP (a treadmill recording of the same steps);
- :func:`marker_sets`: every trial scored with each of :data:`MARKER_SETS` (settings
  only), per-trial difference to the full set;
- :func:`cross_speed`: rocker_lever fitted on C4 (preferred speed) and scored on C5
  (fast), and back (:func:`grfdist.studies.fitting.fit_rocker`);
- :func:`treadmill`: belts of 1.2 m/s (speed given and ``auto``) and 1.6 m/s (``auto``)
  against overground.
Scores are vertical RMSE in % body weight.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..human.body.feet import toe_tip_estimate
from .fitting import fit_rocker
from ..human.recordings.lab_frames import frame_matrix
from ..human.recordings.readers import read_mot, read_trc
from ..human.recordings.settings import FootMarkers, LabSettings
from ..human.validation import evaluate, prepare
from ..human.recordings.writers import write_mot, write_trc

__all__ = ["MARKER_SETS", "STRATEGIES", "copy_trials", "cross_speed", "marker_sets", "toe_tip",
           "treadmill", "vertical"]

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
    :func:`grfdist.human.body.feet.toe_tip_estimate` (flat toes ahead of the second head)."""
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
        prepared = prepare(belt, settings=settings, masses=masses)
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
