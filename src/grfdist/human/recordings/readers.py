"""Readers of OpenSim text files: ``.mot`` / ``.sto`` (force plates), ``.trc``
(markers) and the ExternalLoads ``_grf.xml`` (which plate loads which body).

The readers return the files' numbers as they are (laboratory frame and units);
:mod:`grfdist.human.recordings.lab_frames` converts them. Errors name the file and the line.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...errors import GrfdistError

if TYPE_CHECKING:  # imported by read_mot only: it is slow to import
    import pandas as pd

__all__ = ["MarkerData", "ReaderError", "read_external_loads", "read_mot", "read_mot_arrays", "read_trc",
           "sample_rate", "without_subject_prefix"]

#: trc length units and their size in metres
UNIT_TO_METRES = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


class ReaderError(GrfdistError, ValueError):
    """A file that cannot be read; the message names the file and what is wrong."""


def _data_lines(lines: list[str], first: int) -> list[tuple[int, str]]:
    """(1-based line number, text) of the non-blank lines from index ``first`` on."""
    return [(i + 1, line) for i, line in enumerate(lines[first:], start=first) if line.strip()]


def _plain_cells(line: str, expected: int, allow_empty: bool) -> list[str] | None:
    """The cells of a row whose whitespace-separated words are exactly its ``expected``
    cells (what :func:`_row_cells` returns for it, found without looking at each cell);
    None when the row needs that closer look (gaps, padding, a count that is off)."""
    words = line.split()
    if len(words) != expected:
        return None
    if allow_empty and "\t" in line and (" " in line or line.rstrip("\t").count("\t") != expected - 1):
        return None  # a tab-separated row may hold an empty cell that whitespace hides
    return words


def _row_cells(path, number: int, line: str, expected: int, what: str,
               allow_empty: bool) -> list[str]:
    """The ``expected`` cells of one data row. Tab-separated cells are kept in place
    (an empty cell is a gap when ``allow_empty``, else an error); a row that is not
    tab-separated, or whose tabs are doubled as padding, is split on whitespace when
    that gives exactly ``expected`` cells. Any other count is an error: a short row
    would shift every column after its missing cell."""
    text = line.rstrip("\r\n")
    cells = text.split("\t") if "\t" in text else text.split()
    if len(cells) > expected and not any(c.strip() for c in cells[expected:]):
        cells = cells[:expected]
    if len(cells) == expected and (allow_empty or all(c.strip() for c in cells)):
        return cells
    words = text.split()
    if len(words) == expected:
        return words
    if len(cells) == expected:
        col = next(i for i, c in enumerate(cells) if not c.strip())
        raise ReaderError(f"{path}: line {number}: empty cell in column {col + 1} ({what})")
    raise ReaderError(f"{path}: line {number}: {len(words)} values where the header gives "
                      f"{expected} ({what}); a row must match its header")


def read_mot(path) -> pd.DataFrame:
    """An OpenSim storage file (``.mot``/``.sto``) as a DataFrame, one column per label
    (:func:`read_mot_arrays` gives the labels and values without pandas).

    Format: header lines up to a line ``endheader``, then one line of column labels
    (tabs or spaces; the first is ``time``), then rows of numbers, each with exactly
    one value per label (checked row by row: errors name the file and the line).
    """
    import pandas as pd
    labels, values = read_mot_arrays(path)
    return pd.DataFrame(values, columns=labels)


def read_mot_arrays(path) -> tuple[list[str], np.ndarray]:
    """The column labels and the (rows, labels) values of an OpenSim storage file, read
    and checked as by :func:`read_mot`."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except UnicodeDecodeError:
        raise ReaderError(f"{path}: not a text file") from None
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise ReaderError(f"{path}: no 'endheader' line; not an OpenSim storage file") from None
    if end + 1 >= len(lines):
        raise ReaderError(f"{path}: no column labels after 'endheader' (line {end + 1})")
    labels = lines[end + 1].split()
    if not labels:
        raise ReaderError(f"{path}: line {end + 2}: no column labels")
    if labels[0].lower() != "time":
        raise ReaderError(f"{path}: line {end + 2}: first column is {labels[0]!r}, expected 'time'")
    repeated = sorted({x for x in labels if labels.count(x) > 1})
    if repeated:
        raise ReaderError(f"{path}: line {end + 2}: repeated column label(s) {repeated}")
    rows = _data_lines(lines, end + 2)
    if not rows:
        raise ReaderError(f"{path}: no data rows after line {end + 2}")
    _check_declared_counts(path, lines[:end], len(rows), len(labels))
    what = f"{len(labels)} columns labelled on line {end + 2}"
    values = np.empty((len(rows), len(labels)))
    for r, (number, line) in enumerate(rows):
        cells = _plain_cells(line, len(labels), False) or \
            _row_cells(path, number, line, len(labels), what, allow_empty=False)
        try:
            values[r] = list(map(float, cells))
        except ValueError:
            bad = next(i for i, c in enumerate(cells) if not _is_number(c))
            raise ReaderError(f"{path}: line {number}: {cells[bad].strip()!r} in column "
                              f"{labels[bad]!r} is not a number") from None
    if not np.isfinite(values).all():
        r, c = np.argwhere(~np.isfinite(values))[0]
        raise ReaderError(f"{path}: line {rows[r][0]}: non-finite value in column {labels[c]!r}")
    steps = np.diff(values[:, 0]) > 0
    if not steps.all():
        r = int(np.argmin(steps)) + 1
        raise ReaderError(f"{path}: line {rows[r][0]}: time {values[r, 0]:g} s does not follow "
                          f"{values[r - 1, 0]:g} s (line {rows[r - 1][0]}); the time column must "
                          "increase strictly")
    return labels, values


def _check_declared_counts(path, header: list[str], n_rows: int, n_columns: int) -> None:
    """The ``nRows`` / ``nColumns`` a storage file's header declares (when it does) must
    be the rows and columns it holds: a file cut at a line boundary (a copy interrupted,
    a disk full) reads as a shorter trial otherwise."""
    for number, line in enumerate(header, start=1):
        key, sep, value = line.partition("=")
        key, value = key.strip().lower(), value.strip()
        if not sep or not value.isdigit() or key not in ("nrows", "ncolumns"):
            continue
        held = n_rows if key == "nrows" else n_columns
        if int(value) != held:
            what = "data rows" if key == "nrows" else "labelled columns"
            raise ReaderError(f"{path}: line {number}: the header declares {line.strip()} but the "
                              f"file holds {held} {what}; it is truncated or was edited")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


@dataclass(frozen=True)
class MarkerData:
    """Marker trajectories: ``time`` (T,) s, ``positions[name]`` (T, 3) in the file's
    frame and ``units`` (a gap in the file is NaN), ``rate`` the frame rate [Hz],
    ``source`` the file they came from (named in errors)."""

    time: np.ndarray
    positions: dict
    units: str
    rate: float
    source: str = ""

    @property
    def names(self) -> list[str]:
        return list(self.positions)

    def scale_to_metres(self) -> float:
        try:
            return UNIT_TO_METRES[self.units.lower()]
        except KeyError:
            where = f"{self.source}: " if self.source else ""
            raise ReaderError(f"{where}marker units {self.units!r} are not one of "
                              f"{sorted(UNIT_TO_METRES)}; set data.settings.marker_units "
                              "to override the file") from None


def _trc_header(path, keys_line: str, values_line: str) -> dict[str, str]:
    """Header keys (line 2) paired with their values (line 3). Empty cells (doubled
    tabs) are dropped from both lines first; if the two lines then differ in length
    the cells are paired in place, and if that is impossible too it is an error."""
    keys = [k.strip() for k in keys_line.split("\t")]
    values = [v.strip() for v in values_line.split("\t")]
    packed_keys, packed_values = [k for k in keys if k], [v for v in values if v]
    if len(packed_keys) == len(packed_values):
        return dict(zip(packed_keys, packed_values))
    if len(keys) == len(values):
        return {k: v for k, v in zip(keys, values) if k}
    raise ReaderError(f"{path}: lines 2-3: {len(packed_keys)} header keys "
                      f"{packed_keys} but {len(packed_values)} values {packed_values}")


#: largest relative difference of a header's DataRate from its time column's median step
RATE_TOLERANCE = 0.01


def sample_rate(time) -> float:
    """The sampling rate [Hz] of a time column: from its mean step when that agrees with
    the median step within 10 % (a time column rounded to a few decimals: 600 Hz, not
    the 588.2 Hz of its median rounded step), else from the median step (gaps); within
    0.5 % of a whole number of Hz, that number. NaN for fewer than two samples."""
    time = np.asarray(time, float)
    time = time[np.isfinite(time)]
    if time.size < 2:
        return float("nan")
    median = float(np.median(np.diff(time)))
    mean = float(time[-1] - time[0]) / (time.size - 1)
    if median <= 0 or mean <= 0:
        return float("nan")
    rate = 1.0 / mean if abs(mean / median - 1.0) < 0.1 else 1.0 / median
    return float(round(rate)) if abs(rate - round(rate)) <= 0.005 * rate else rate


def _checked_rate(path, rate: float, time: np.ndarray) -> float:
    """The frame rate [Hz]: the header's, which must agree within :data:`RATE_TOLERANCE`
    with the time column's (:func:`sample_rate`; that alone when the header has none)."""
    found = sample_rate(time)
    if not math.isfinite(found):
        if len(time) > 1:
            raise ReaderError(f"{path}: the time column does not increase")
        return rate
    if not math.isfinite(rate):
        return found
    if abs(rate / found - 1.0) > RATE_TOLERANCE:
        raise ReaderError(f"{path}: the header's DataRate {rate:g} Hz contradicts the time column "
                          f"({found:.6g} Hz from its steps); correct DataRate or the time column")
    return rate


def without_subject_prefix(names: list[str]) -> list[str]:
    """Marker names without the ``<subject>:`` prefix that Vicon Nexus puts before every
    label (``P01:LHEE`` -> ``LHEE``), when all the names carry the same one, so that one
    ``settings.feet`` serves every subject; other names are kept as they are."""
    heads = {name.split(":", 1)[0] for name in names if ":" in name}
    if len(heads) != 1 or not all(":" in name for name in names):
        return list(names)
    stripped = [name.split(":", 1)[1] for name in names]
    return stripped if all(stripped) and len(set(stripped)) == len(stripped) else list(names)


def _trc_names(path, line: str, header: dict) -> list[str]:
    """The marker names of a ``.trc`` file's line 4 (after ``Frame#`` and ``Time``),
    without a common ``<subject>:`` prefix, checked against ``NumMarkers``."""
    cells = [c.strip() for c in line.split("\t")]
    lowered = [c.lower() for c in cells]
    if "time" not in lowered:
        raise ReaderError(f"{path}: line 4: no 'Time' column label (Frame#, Time, marker names)")
    names = [c for c in cells[lowered.index("time") + 1:] if c]
    if not names:
        raise ReaderError(f"{path}: line 4: no marker names")
    repeated = sorted({x for x in names if names.count(x) > 1})
    if repeated:
        raise ReaderError(f"{path}: line 4: repeated marker name(s) {repeated}")
    names = without_subject_prefix(names)
    declared = header.get("NumMarkers")
    if declared and declared.isdigit() and int(declared) != len(names):
        raise ReaderError(f"{path}: line 4 names {len(names)} markers but NumMarkers "
                          f"(line 3) is {declared}")
    return names


def read_trc(path, default_units: str = "mm", units: str | None = None) -> MarkerData:
    """A ``.trc`` marker file.

    Layout: line 1 ``PathFileType``; line 2 header keys (``DataRate``, ``Units``, ...);
    line 3 their values; line 4 ``Frame#``, ``Time`` and one name per marker (each
    spanning three columns X, Y, Z); line 5 the ``X1 Y1 Z1 ...`` labels; then data rows
    of ``2 + 3 n`` cells. Empty cells or doubled tabs in the header lines are
    tolerated; a data cell left empty (a marker not seen in that frame) becomes NaN;
    a row with fewer cells than the header needs is an error naming its line. A
    ``<subject>:`` prefix common to every marker name is dropped
    (:func:`without_subject_prefix`).
    ``units`` (e.g. from the settings) overrides the file's ``Units``;
    ``default_units`` applies when the file gives none.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except UnicodeDecodeError:
        hint = ("; a run reads .trc marker files (a C3D loads with "
                "grfdist.human.recordings.c3d.load_trial_c3d)") if path.suffix.lower() == ".c3d" else ""
        raise ReaderError(f"{path}: not a text file{hint}") from None
    if len(lines) < 6:
        raise ReaderError(f"{path}: too short for a .trc file ({len(lines)} lines)")
    header = _trc_header(path, lines[1], lines[2])
    file_units = header.get("Units", "")
    units = units or file_units or default_units
    if units.lower() not in UNIT_TO_METRES:
        raise ReaderError(f"{path}: line 3: marker units {units!r} are not one of "
                          f"{sorted(UNIT_TO_METRES)}; set data.settings.marker_units to "
                          "override the file")
    try:
        rate = float(header.get("DataRate", "nan"))
    except ValueError:
        raise ReaderError(f"{path}: line 3: DataRate {header.get('DataRate')!r} is not a number") from None
    names = _trc_names(path, lines[3], header)
    expected = 2 + 3 * len(names)
    what = f"Frame#, Time and X Y Z of the {len(names)} markers named on line 4"
    rows = []
    for number, line in _data_lines(lines, 5):
        row = _plain_cells(line, expected, True) or \
            _row_cells(path, number, line, expected, what, allow_empty=True)
        try:
            try:
                rows.append(list(map(float, row[1:])))
            except ValueError:  # an empty cell (a gap), or not a number
                rows.append([float(c) if c.strip() else math.nan for c in row[1:]])
        except ValueError:
            bad = next(i for i, c in enumerate(row[1:]) if c.strip() and not _is_number(c))
            label = "Time" if bad == 0 else names[(bad - 1) // 3]
            raise ReaderError(f"{path}: line {number}: {row[1 + bad].strip()!r} "
                              f"({label}) is not a number") from None
    if not rows:
        raise ReaderError(f"{path}: no data rows after line 5")
    frames = header.get("NumFrames", "")
    if frames.isdigit() and int(frames) != len(rows):
        raise ReaderError(f"{path}: line 3: NumFrames is {frames} but the file holds {len(rows)} "
                          "frames; it is truncated or was edited")
    data = np.array(rows)
    _check_coordinates(path, lines, data, names, units)
    time = data[:, 0]
    bad = ~np.isfinite(time)
    bad[1:] |= ~(np.diff(time) > 0)
    if bad.any():
        number = _data_lines(lines, 5)[int(np.argmax(bad))][0]
        raise ReaderError(f"{path}: line {number}: the Time column must be finite and "
                          "increase strictly")
    rate = _checked_rate(path, rate, time)
    positions = {name: data[:, 1 + 3 * i:4 + 3 * i] for i, name in enumerate(names)}
    return MarkerData(time=time, positions=positions, units=units, rate=rate, source=str(path))


#: the largest marker coordinate [m] accepted: beyond it a value is a corrupt cell (far
#: enough that millimetres declared as metres reach the foot-length check and its hint)
MAX_MARKER_COORDINATE = 1e6


def _check_coordinates(path, lines, data: np.ndarray, names: list[str], units: str) -> None:
    """An infinite marker coordinate (NaN and empty cells are gaps) or one beyond
    :data:`MAX_MARKER_COORDINATE` metres from the lab's origin is an error naming its
    line and marker."""
    coords = data[:, 1:] * UNIT_TO_METRES[units.lower()]
    bad = np.isinf(coords) | (np.abs(np.nan_to_num(coords)) > MAX_MARKER_COORDINATE)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        number = _data_lines(lines, 5)[int(r)][0]
        value = data[r, 1 + c]
        what = "is infinite" if np.isinf(value) else f"= {value:g} {units} lies beyond {MAX_MARKER_COORDINATE:g} m"
        raise ReaderError(f"{path}: line {number}: marker {names[c // 3]} {'XYZ'[c % 3]} {what}: "
                          "not a position in the lab (a corrupt cell)")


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
