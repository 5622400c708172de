"""Writers of small ``.trc`` / ``.mot`` files for the recorded-data tests, and copies of
a shared trial (Schreiber & Moissenet 2019) changed the way another laboratory's
files differ: other names, a treadmill, gaps, wrong units."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from grfdist.human import frame_matrix, read_mot, read_trc
from grfdist.human.recordings import writers
from grfdist.human.body.feet import toe_tip_estimate
from grfdist.human.recordings.settings import LabSettings
from grfdist.human.validation import default_data_dir

DATA = default_data_dir()
SHARED = None if DATA is None else DATA / "schreiber2019"


def write_trc(path: Path, time, markers: dict, units: str = "mm", doubled_tabs: bool = False) -> Path:
    """A .trc of ``markers`` (name -> (T, 3), NaN for a gap: an empty cell);
    ``doubled_tabs`` pads the header lines 2-3 with empty cells."""
    writers.write_trc(path, time, markers, units=units)
    if doubled_tabs:
        lines = path.read_text().splitlines()
        lines[1], lines[2] = lines[1].replace("\t", "\t\t"), lines[2].replace("\t", "\t\t")
        path.write_text("\n".join(lines) + "\n")
    return path


write_mot = writers.write_mot


def shared_trial(name: str) -> tuple[Path, Path, Path]:
    """(trc, mot, xml) of a shared trial, e.g. ``2014001_C4_05``."""
    base = SHARED / name.split("_")[0] / name
    return base.with_suffix(".trc"), Path(f"{base}_grf.mot"), Path(f"{base}_grf.xml")


def copy_trial(name: str, folder: Path, *, stem: str | None = None, forces: str = "{stem}_grf.mot",
               rename=None, belt: float = 0.0, drop=(), gap=None, units: str | None = None,
               scale: float = 1.0, doubled_tabs: bool = False, xml: bool = True,
               columns=None, toe: str | None = None) -> Path:
    """A copy of shared trial ``name`` in ``folder``, written anew: markers renamed by
    ``rename`` (old -> new, others kept), ``belt`` [m/s] of treadmill travel taken off
    every marker and plate CoP along the walking direction (OpenSim X), markers in
    ``drop`` removed, ``gap`` = (marker, t0, t1) blanked, coordinates times ``scale``
    with ``units`` declared. Returns the marker file; the force file follows
    ``forces`` (its columns renamed by ``columns``, old -> new) and the plate mapping
    (_grf.xml) is copied beside it when ``xml``. ``toe``: add toe-tip markers
    ``<side>_<toe>`` (:func:`grfdist.human.body.feet.toe_tip_estimate`)."""
    trc, mot, shared_xml = shared_trial(name)
    markers = read_trc(trc)
    stem = stem or name
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    travel = 1000.0 * belt * (markers.time - markers.time[0])
    for marker, xyz in markers.positions.items():
        if marker in drop:
            continue
        xyz = xyz.copy()
        xyz[:, 0] -= travel
        if gap is not None and marker == gap[0]:
            xyz[(markers.time >= gap[1]) & (markers.time <= gap[2])] = np.nan
        out[(rename or {}).get(marker, marker)] = xyz * scale
    if toe:
        r = frame_matrix(LabSettings().frame)
        for side in "LR":
            heel, second = markers.positions[f"{side}_FCC"], markers.positions[f"{side}_FM2"]
            out[f"{side}_{toe}"] = toe_tip_estimate(heel @ r.T, second @ r.T) @ r * scale
    path = write_trc(folder / f"{stem}.trc", markers.time, out, units=units or markers.units,
                     doubled_tabs=doubled_tabs)
    table = read_mot(mot)
    if belt:
        shift = belt * (table["time"] - markers.time[0])
        for column in [c for c in table.columns if c.endswith("_px")]:
            table[column] = table[column] - shift
    mot_out = folder / forces.format(stem=stem, subject=folder.name)
    mot_out.parent.mkdir(parents=True, exist_ok=True)
    write_mot(mot_out, table.rename(columns=columns or {}))
    if xml:
        mot_out.with_suffix(".xml").write_text(shared_xml.read_text())
    return path


#: the strategies of the recorded-data tests' runs
RUN_STRATEGIES = [{"name": "rocker_lever"}, {"name": "pseudo_inverse"}]


def run_recorded(data: dict, tmp_path: Path, write: bool = False, strategies=None):
    """The validation run of a ``data`` section (no figures) into ``tmp_path / "out"``."""
    from grfdist.experiment.config import load_config
    from grfdist.experiment.recorded import run_validation
    cfg, _ = load_config({"name": "recorded", "data": data,
                          "strategies": strategies or RUN_STRATEGIES, "output": {"figures": False}})
    return run_validation(cfg, out_dir=tmp_path / "out", write=write)


def vertical_scores(result, strategy: str = "rocker_lever", index=("trial",)) -> pd.Series:
    """The per-foot vertical RMSE [% BW] of ``strategy`` per window, indexed by ``index``."""
    rows = result.validation
    rows = rows[(rows.component == "vertical") & (rows.strategy == strategy)]
    return rows.set_index(list(index))["value"]
