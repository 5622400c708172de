"""Readers of OpenSim text files: ``.mot`` / ``.sto`` (force plates), ``.trc``
(markers) and the ExternalLoads ``_grf.xml`` (which plate loads which body).

The readers return the files' numbers as they are (laboratory frame and units);
:mod:`grfdist.human.frames` converts them. Errors name the file and the line.
"""

from __future__ import annotations

import io
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["MarkerData", "ReaderError", "read_external_loads", "read_mot", "read_trc"]

#: trc length units and their size in metres
UNIT_TO_METRES = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


class ReaderError(ValueError):
    """A file that cannot be read; the message names the file and what is wrong."""


def read_mot(path) -> pd.DataFrame:
    """An OpenSim storage file (``.mot``/``.sto``) as a DataFrame, one column per label.

    Format: header lines up to a line ``endheader``, then one line of tab-separated
    column labels (the first is ``time``), then rows of numbers.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise ReaderError(f"{path}: no 'endheader' line; not an OpenSim storage file") from None
    if end + 1 >= len(lines):
        raise ReaderError(f"{path}: no column labels after 'endheader'")
    labels = lines[end + 1].split()
    body = "\n".join(lines[end + 2:])
    try:
        table = pd.read_csv(io.StringIO(body), sep=r"\s+", header=None, names=labels,
                            dtype=float, engine="c")
    except (ValueError, pd.errors.ParserError) as exc:
        raise ReaderError(f"{path}: rows after line {end + 2} are not numeric with "
                          f"{len(labels)} columns: {exc}") from None
    if table.empty:
        raise ReaderError(f"{path}: no data rows")
    if labels[0].lower() != "time":
        raise ReaderError(f"{path}: first column is {labels[0]!r}, expected 'time'")
    if table.isna().any().any():
        row, col = np.argwhere(table.isna().to_numpy())[0]
        raise ReaderError(f"{path}: missing value in column {labels[col]!r} at data row {row}")
    return table


@dataclass(frozen=True)
class MarkerData:
    """Marker trajectories: ``time`` (T,) s, ``positions[name]`` (T, 3) in the file's
    frame and ``units`` (a gap in the file is NaN), ``rate`` the frame rate [Hz]."""

    time: np.ndarray
    positions: dict
    units: str
    rate: float

    @property
    def names(self) -> list[str]:
        return list(self.positions)

    def scale_to_metres(self) -> float:
        try:
            return UNIT_TO_METRES[self.units.lower()]
        except KeyError:
            raise ReaderError(f"marker units {self.units!r} are not one of "
                              f"{sorted(UNIT_TO_METRES)}") from None


def read_trc(path, default_units: str = "mm") -> MarkerData:
    """A ``.trc`` marker file.

    Layout: line 1 ``PathFileType``; line 2 header keys (``DataRate``, ``Units``, ...);
    line 3 their values; line 4 ``Frame#``, ``Time`` and one name per marker (each
    spanning three columns X, Y, Z); line 5 the ``X1 Y1 Z1 ...`` labels; then data rows.
    Empty cells (a marker not seen in that frame) become NaN.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    if len(lines) < 6:
        raise ReaderError(f"{path}: too short for a .trc file ({len(lines)} lines)")
    keys = lines[1].split("\t")
    values = lines[2].split("\t")
    header = {k.strip(): v.strip() for k, v in zip(keys, values)}
    units = header.get("Units", default_units) or default_units
    try:
        rate = float(header.get("DataRate", "nan"))
    except ValueError:
        raise ReaderError(f"{path}: DataRate {header.get('DataRate')!r} is not a number") from None
    names = [n.strip() for n in lines[3].split("\t")[2:] if n.strip()]
    if not names:
        raise ReaderError(f"{path}: no marker names on line 4")
    rows = []
    for number, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        cells = line.rstrip("\n").split("\t")
        cells += [""] * (2 + 3 * len(names) - len(cells))
        try:
            rows.append([float(c) if c.strip() else math.nan for c in cells[1:2 + 3 * len(names)]])
        except ValueError as exc:
            raise ReaderError(f"{path}: line {number} is not numeric: {exc}") from None
    data = np.array(rows)
    time = data[:, 0]
    if not np.isfinite(time).all() or (np.diff(time) <= 0).any():
        raise ReaderError(f"{path}: the Time column must be finite and increase strictly")
    if not math.isfinite(rate) and len(time) > 1:
        rate = 1.0 / float(np.median(np.diff(time)))
    positions = {name: data[:, 1 + 3 * i:4 + 3 * i] for i, name in enumerate(names)}
    return MarkerData(time=time, positions=positions, units=units, rate=rate)


@dataclass(frozen=True)
class ExternalForce:
    """One ``ExternalForce`` of an OpenSim ExternalLoads file."""

    name: str
    body: str
    force_identifier: str
    point_identifier: str
    torque_identifier: str


def read_external_loads(path) -> list[ExternalForce]:
    """The ``ExternalForce`` entries of an OpenSim ExternalLoads XML file (``_grf.xml``):
    which body (``applied_to_body``, e.g. ``calcn_r``) each plate's columns load."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise ReaderError(f"{path}: not valid XML: {exc}") from None
    forces = []
    for node in root.iter("ExternalForce"):
        def text(tag: str) -> str:
            child = node.find(tag)
            if child is None or not (child.text or "").strip():
                raise ReaderError(f"{path}: ExternalForce {node.get('name')!r} has no <{tag}>")
            return child.text.strip()
        for frame_tag in ("force_expressed_in_body", "point_expressed_in_body"):
            child = node.find(frame_tag)
            if child is not None and (child.text or "").strip() not in ("", "ground"):
                raise ReaderError(f"{path}: ExternalForce {node.get('name')!r} is expressed in "
                                  f"{child.text.strip()!r}; only 'ground' is supported")
        forces.append(ExternalForce(name=node.get("name", ""), body=text("applied_to_body"),
                                    force_identifier=text("force_identifier"),
                                    point_identifier=text("point_identifier"),
                                    torque_identifier=text("torque_identifier")))
    if not forces:
        raise ReaderError(f"{path}: no ExternalForce entries")
    return forces
