"""What a validation scores: the trials of a folder or a list (:class:`TrialSpec`), their
body masses, the exclusions (:class:`Exclusion`: a trial or window left out, and why) and
the citation of the shared dataset.

Data of the default settings: Schreiber C. & Moissenet F. (2019), *A multimodal dataset
of human gait at different walking speeds established on injury-free adult participants*,
Scientific Data 6:111, doi:10.1038/s41597-019-0124-4 (OpenSim conversion: one plate per foot).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from ...errors import GrfdistError
from .trial_files import FORCES_PATTERN, forces_path

__all__ = ["CITATION", "Exclusion", "TrialSpec", "ValidationError", "body_mass", "default_data_dir",
           "check_named_subjects", "find_trials", "is_c3d", "read_masses", "scan_trials",
           "trial_specs", "unique_names"]

#: the citation of the shared dataset (``configs/human_validation.yaml`` sets it as
#: ``data.citation``; results of other data carry their own or none)
CITATION = ("Schreiber C. & Moissenet F. (2019). A multimodal dataset of human gait at "
            "different walking speeds established on injury-free adult participants. "
            "Scientific Data 6:111, doi:10.1038/s41597-019-0124-4.")

class ValidationError(GrfdistError, ValueError):
    """A validation that cannot run (no trial scored, a missing mass, a missing force
    file of a listed trial); the message names the file, trial and subject."""


@dataclass(frozen=True)
class TrialSpec:
    """One trial to score: its ``markers`` file, ``forces`` file (None: from the
    force-file pattern), ``subject`` (None: the marker file's folder name), body
    ``mass`` [kg] (None: from the masses), ``condition`` (None: from the name), ``name``
    (None: the marker file's stem; :func:`unique_names` sets it where stems repeat)."""

    markers: Path
    forces: Path | None = None
    subject: str | None = None
    mass: float | None = None
    condition: str | None = None
    name: str | None = None

    @property
    def subject_name(self) -> str:
        return self.subject if self.subject is not None else self.markers.parent.name

    @property
    def trial_name(self) -> str:
        """The trial's name in every table and file: ``name``, else the marker file's stem."""
        return self.name if self.name is not None else self.markers.stem


def unique_names(specs: list[TrialSpec]) -> list[TrialSpec]:
    """``specs`` with a distinct :attr:`TrialSpec.trial_name` each: a marker-file stem that
    several trials share (``S1/walk01.trc``, ``S2/walk01.trc``) becomes
    ``<subject>_<stem>``, or the path's folders and stem joined by ``_`` when that repeats
    too; unique stems are kept as they are."""
    from collections import Counter
    from dataclasses import replace
    stems = Counter(s.trial_name for s in specs)
    named = [s if stems[s.trial_name] == 1 else replace(s, name=f"{s.subject_name}_{s.trial_name}")
             for s in specs]
    again = Counter(s.trial_name for s in named)
    if all(n == 1 for n in again.values()):
        return named
    import os
    root = os.path.commonpath([str(Path(s.markers).resolve().parent) for s in specs])
    return [s if again[s.trial_name] == 1 else
            replace(s, name="_".join(Path(s.markers).resolve().relative_to(root).with_suffix("").parts))
            for s in named]


@dataclass(frozen=True)
class Exclusion:
    """A trial (or one window of it, ``window`` >= 0) left out of the scores, and why."""

    trial: str
    subject: str
    file: str
    reason: str
    window: int = -1

    def message(self) -> str:
        part = f" window {self.window}" if self.window >= 0 else ""
        return f"excluded trial {self.trial}{part} (subject {self.subject}, {self.file}): {self.reason}"


def default_data_dir() -> Path | None:
    """The gait data folder: ``$GRFDIST_GAIT_DATA`` when set (None if it does not
    exist), else ``../shared/gait`` next to the repository, else
    ``/work/shared/gait``; None when none exists."""
    import os
    env = os.environ.get("GRFDIST_GAIT_DATA")
    if env:
        return Path(env) if Path(env).is_dir() else None
    candidates = [Path(__file__).resolve().parents[4].parent / "shared" / "gait",
                  Path("/work/shared/gait")]
    return next((c for c in candidates if c.is_dir()), None)


def find_trials(data_dir, forces: str = FORCES_PATTERN) -> list[Path]:
    """Every ``.trc`` under ``data_dir`` whose force file (``forces`` pattern, e.g.
    ``{stem}_grf.mot``) exists and every ``.c3d`` without a ``.trc`` beside it, sorted
    (:func:`scan_trials` also says which have no force file)."""
    return scan_trials(data_dir, forces)[0]


def scan_trials(data_dir, forces: str = FORCES_PATTERN) -> tuple[list[Path], list[Exclusion]]:
    """``(found, excluded)``: the ``.trc`` files under ``data_dir`` with a force file, and
    the ``.c3d`` files (markers and plates in one) without a ``.trc`` of the same name
    beside them, sorted; an :class:`Exclusion` for each marker file without a force file."""
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise FileNotFoundError(f"data folder {data_dir} does not exist")
    found, excluded = [], []
    for path in sorted(data_dir.rglob("*")):
        suffix = path.suffix.lower()
        if suffix == ".c3d" and path.is_file():
            if not any(path.with_suffix(s).is_file() for s in (".trc", ".TRC")):
                found.append(path)
            continue
        if suffix != ".trc" or not path.is_file():
            continue
        mot = forces_path(path, forces)
        if mot.is_file():
            found.append(path)
        else:
            excluded.append(Exclusion(path.stem, path.parent.name, str(path),
                                      f"no force file {mot} (data.forces is {forces!r})"))
    return found, excluded


def is_c3d(path) -> bool:
    """Whether a trial's marker file is a C3D (its plates are in it too)."""
    return Path(path).suffix.lower() == ".c3d"


def read_masses(data_dir, file=None, subject_column: str = "subjectID",
                mass_column: str = "mass") -> dict[str, float]:
    """subject -> mass [kg] from the anthropometrics table ``file`` (relative to
    ``data_dir`` unless absolute; it must exist) or, with ``file`` None, from every
    ``anthropometrics.csv`` under ``data_dir`` (none: no masses)."""
    if file is not None:
        path = Path(file) if Path(file).is_absolute() else Path(data_dir) / file
        if not path.is_file():
            raise ValidationError(f"data.anthropometrics.file {path} does not exist")
        paths = [path]
    else:
        paths = sorted(Path(data_dir).rglob("anthropometrics.csv")) if Path(data_dir).is_dir() else []
    masses: dict[str, float] = {}
    where: dict[str, Path] = {}
    for path in paths:
        columns, rows = _read_table(path)
        for col, key in ((subject_column, "subject_column"), (mass_column, "mass_column")):
            if col not in columns:
                raise ValidationError(f"{path}: no column {col!r} (data.anthropometrics.{key}); "
                                      f"its columns are {columns}")
        table = {c: [row.get(c) for row in rows] for c in (subject_column, mass_column)}
        for subject, mass in zip(table[subject_column], table[mass_column]):
            subject = str(subject).strip()
            try:
                value = float(_decimal_point(mass))
            except (TypeError, ValueError):
                raise ValidationError(f"{path}: mass {mass!r} of subject {subject} is not a "
                                      "number") from None
            if not math.isfinite(value) or value <= 0:
                raise ValidationError(f"{path}: mass {mass!r} of subject {subject} is not a "
                                      "positive finite number of kg")
            if subject in masses and masses[subject] != value:
                raise ValidationError(f"{path}: subject {subject} has two masses, {masses[subject]:g} "
                                      f"and {value:g} kg (in {where[subject]} and {path}); keep one, or "
                                      f"set data.masses.{subject}")
            masses[subject], where[subject] = value, path
    return masses


def _decimal_point(text):
    """``67,5`` (a decimal comma, as many tables separated by ``;`` write it) as ``67.5``;
    other text as it is."""
    if isinstance(text, str) and text.count(",") == 1 and "." not in text:
        return text.replace(",", ".")
    return text


def _read_table(path: Path) -> tuple[list[str], list[dict]]:
    """(columns, rows) of a comma, semicolon or tab separated table; every cell is text
    (subject ids keep their leading zeros)."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ValidationError(f"{path}: not a text table (not UTF-8)") from None
    if "\x00" in text:
        raise ValidationError(f"{path}: is a binary file, not a table")
    first = text.splitlines()[0] if text.strip() else ""
    delimiter = max(",;\t", key=first.count) if first else ","
    reader = csv.DictReader(text.splitlines(), delimiter=delimiter)
    columns = [c.strip() for c in reader.fieldnames or []]
    repeated = sorted({c for c in columns if c and columns.count(c) > 1})
    if repeated:  # a DictReader would keep the last one's cells without a word
        raise ValidationError(f"{path}: column(s) {repeated} appear twice in its header; keep one")
    rows = [{(k or "").strip(): (v or "").strip() if isinstance(v, str) else v
             for k, v in row.items()} for row in reader]
    return columns, [r for r in rows if any(r.values())]


def check_named_subjects(named, specs: list[TrialSpec], known=(), what: str = "data.masses") -> None:
    """Every key of ``named`` (e.g. ``data.masses``) must name a subject of the trials
    ``specs`` or of ``known``; else a :class:`ValidationError` with the closest name."""
    import difflib
    subjects = sorted({s.subject_name for s in specs} | {str(k) for k in known})
    for key in named or {}:
        if str(key) not in subjects:
            close = difflib.get_close_matches(str(key), subjects, n=1, cutoff=0.5)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ValidationError(f"{what}.{key}: no trial of subject {key!r}{hint} (subjects: "
                                  f"{', '.join(subjects[:12])}{', ...' if len(subjects) > 12 else ''})")


def check_distinct(specs: list[TrialSpec]) -> None:
    """The same marker file listed twice would count its rows twice."""
    seen: dict[Path, int] = {}
    for k, spec in enumerate(specs):
        try:
            key = Path(spec.markers).resolve()
        except OSError:
            key = Path(spec.markers)
        if key in seen:
            raise ValidationError(f"trial {spec.markers.stem}: {spec.markers} is listed twice "
                                  f"(data.trials {seen[key]} and {k}); list each trial once")
        seen[key] = k


def subjects_from_names(specs: list[TrialSpec], pattern: str | None) -> list[TrialSpec]:
    """``specs`` whose subject is not given, with the subject found in the marker file's
    stem by the regular expression ``pattern`` (``data.subject_pattern``: its group
    ``subject``, else its first group, else the whole match; e.g. ``^(P\\d+)_`` for
    ``P07_walk03.trc``); None keeps the folder's name. A stem it does not match is a
    :class:`ValidationError` naming the file and the pattern."""
    if pattern is None:
        return specs
    import re
    from dataclasses import replace
    try:
        regex = re.compile(pattern)
    except re.error as exc:
        raise ValidationError(f"data.subject_pattern {pattern!r} is not a regular expression: {exc}") from None
    named = []
    for spec in specs:
        if spec.subject is not None:
            named.append(spec)
            continue
        match = regex.search(spec.markers.stem)
        if match is None:
            raise ValidationError(f"trial {spec.markers.stem} ({spec.markers}): data.subject_pattern "
                                  f"{pattern!r} does not match the marker file's name; give the "
                                  "trial's subject in data.trials or correct the pattern")
        groups = match.groupdict().get("subject") or (match.group(1) if regex.groups else match.group(0))
        named.append(replace(spec, subject=groups))
    return named


def trial_specs(data_dir, trials, forces: str = FORCES_PATTERN,
                subject_pattern: str | None = None) -> tuple[list[TrialSpec], list[Exclusion]]:
    """``(specs, excluded)``: the listed ``trials`` (paths or :class:`TrialSpec`; each file
    must exist, else :class:`ValidationError` naming both files) or, with ``trials`` None,
    every trial under ``data_dir`` with its force file (the others excluded); subjects
    not given from ``subject_pattern`` (:func:`subjects_from_names`)."""
    if trials is None:
        found, excluded = scan_trials(data_dir, forces)
        specs = subjects_from_names([TrialSpec(p) for p in found], subject_pattern)
        return unique_names(specs), excluded
    specs = []
    for item in trials:
        spec = item if isinstance(item, TrialSpec) else TrialSpec(Path(item))
        if is_c3d(spec.markers):
            if spec.forces is not None:
                raise ValidationError(f"trial {spec.markers.stem} (subject {spec.subject_name}): "
                                      f"a C3D holds its own plates; drop forces {spec.forces}")
            if not Path(spec.markers).is_file():
                raise ValidationError(f"trial {spec.markers.stem} (subject {spec.subject_name}): "
                                      f"C3D file {spec.markers} does not exist")
            specs.append(spec)
            continue
        mot = spec.forces if spec.forces is not None else forces_path(spec.markers, forces)
        for label, path in (("marker file", spec.markers), ("force file", mot)):
            if not Path(path).is_file():
                raise ValidationError(f"trial {spec.markers.stem} (subject {spec.subject_name}): "
                                      f"{label} {path} does not exist (markers {spec.markers}, "
                                      f"forces {mot}; data.forces is {forces!r})")
        specs.append(spec)
    check_distinct(specs)
    return unique_names(subjects_from_names(specs, subject_pattern)), []


def body_mass(spec: TrialSpec, masses: dict, mass: float | None) -> float:
    """The body mass [kg] of a trial: its own, else ``masses[subject]``, else ``mass``."""
    for value in (spec.mass, masses.get(spec.subject_name), mass):
        if value is not None:
            if not float(value) > 0:
                raise ValidationError(f"trial {spec.markers.stem} (subject {spec.subject_name}): "
                                      f"body mass {value} kg is not positive")
            return float(value)
    raise ValidationError(f"no body mass for subject {spec.subject_name!r} (trial "
                          f"{spec.markers.stem}, {spec.markers}): set data.mass, "
                          f"data.masses.{spec.subject_name}, the trial's mass, or "
                          "data.anthropometrics")
