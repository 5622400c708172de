"""Writers of small ``.trc`` / ``.mot`` files for the recorded-data tests, and copies of
a shared trial (Schreiber & Moissenet 2019) changed the way another laboratory's
files differ: other names, a treadmill, gaps, wrong units."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from grfdist.human import read_mot, read_trc
from grfdist.human.validation import default_data_dir

DATA = default_data_dir()
SHARED = None if DATA is None else DATA / "schreiber2019"


def write_trc(path: Path, time, markers: dict, units: str = "mm", doubled_tabs: bool = False,
              rate: float = 100.0) -> Path:
    """A .trc of ``markers`` (name -> (T, 3), NaN for a gap: an empty cell);
    ``doubled_tabs`` pads the header lines with empty cells."""
    names = list(markers)
    sep = "\t\t" if doubled_tabs else "\t"
    keys = ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
            "OrigDataStartFrame", "OrigNumFrames"]
    values = [f"{rate:g}", f"{rate:g}", str(len(time)), str(len(names)), units, f"{rate:g}", "1",
              str(len(time))]
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{path.name}", sep.join(keys), sep.join(values),
             "Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t",
             "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))), ""]
    for i, t in enumerate(time):
        cells = [str(i + 1), f"{t:.5f}"]
        for name in names:
            cells += ["" if not np.isfinite(v) else f"{v:.6f}" for v in markers[name][i]]
        lines.append("\t".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


def write_mot(path: Path, table: pd.DataFrame) -> Path:
    """An OpenSim storage file of ``table`` (first column ``time``)."""
    header = [path.stem, "version=1", f"nRows={len(table)}", f"nColumns={table.shape[1]}",
              "inDegrees=no", "endheader", "\t".join(table.columns)]
    body = ["\t".join(f"{v:.8f}" for v in row) for row in table.to_numpy()]
    path.write_text("\n".join(header + body) + "\n")
    return path


def shared_trial(name: str) -> tuple[Path, Path, Path]:
    """(trc, mot, xml) of a shared trial, e.g. ``2014001_C4_05``."""
    base = SHARED / name.split("_")[0] / name
    return base.with_suffix(".trc"), Path(f"{base}_grf.mot"), Path(f"{base}_grf.xml")


def copy_trial(name: str, folder: Path, *, stem: str | None = None, forces: str = "{stem}_grf.mot",
               rename=None, belt: float = 0.0, drop=(), gap=None, units: str | None = None,
               scale: float = 1.0, doubled_tabs: bool = False, xml: bool = True,
               columns=None) -> Path:
    """A copy of shared trial ``name`` in ``folder``, written anew: markers renamed by
    ``rename`` (old -> new, others kept), ``belt`` [m/s] of treadmill travel taken off
    every marker and plate CoP along the walking direction (OpenSim X), markers in
    ``drop`` removed, ``gap`` = (marker, t0, t1) blanked, coordinates times ``scale``
    with ``units`` declared. Returns the marker file; the force file follows
    ``forces`` (its columns renamed by ``columns``, old -> new) and the plate mapping
    (_grf.xml) is copied beside it when ``xml``."""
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
