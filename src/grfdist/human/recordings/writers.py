"""Writers of OpenSim text files: ``.trc`` (markers) and ``.mot`` (force plates), in
the layout :mod:`grfdist.human.recordings.readers` reads (tab-separated, one row per frame,
an empty cell where a marker is not seen)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["write_mot", "write_trc"]


def write_trc(path, time, markers: dict, units: str = "mm", rate: float | None = None) -> Path:
    """A ``.trc`` of ``markers`` (name -> (T, 3) in ``units``; NaN: not seen) at
    ``time`` (T,) s; ``rate`` [Hz] defaults to the median frame interval's."""
    path = Path(path)
    time = np.asarray(time, dtype=float)
    if rate is None:
        rate = 1.0 / float(np.median(np.diff(time))) if time.size > 1 else 100.0
    names = list(markers)
    keys = ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
            "OrigDataStartFrame", "OrigNumFrames"]
    values = [f"{rate:g}", f"{rate:g}", str(time.size), str(len(names)), units, f"{rate:g}", "1",
              str(time.size)]
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{path.name}", "\t".join(keys), "\t".join(values),
             "Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t",
             "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))), ""]
    columns = [np.asarray(markers[n], dtype=float) for n in names]
    for i, t in enumerate(time):
        cells = [str(i + 1), f"{t:.6f}"]
        for xyz in columns:
            cells += ["" if not np.isfinite(v) else f"{v:.6f}" for v in xyz[i]]
        lines.append("\t".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


def write_mot(path, table: pd.DataFrame) -> Path:
    """An OpenSim storage file of ``table`` (first column ``time``)."""
    path = Path(path)
    header = [path.stem, "version=1", f"nRows={len(table)}", f"nColumns={table.shape[1]}",
              "inDegrees=no", "endheader", "\t".join(table.columns)]
    body = ["\t".join(f"{v:.8f}" for v in row) for row in table.to_numpy()]
    path.write_text("\n".join(header + body) + "\n")
    return path
