"""What a trial's files are, read without the validation pipeline (no pandas or scipy,
so ``grfdist check`` stays quick): the force file of a marker file
(:func:`forces_path`), the plates' columns and feet (:func:`plate_columns`), the column
labels of a storage file (:func:`storage_labels`) and the feet's markers in a marker file
(:func:`check_foot_markers`). Errors are raised as the caller's class ``error``."""

from __future__ import annotations

from pathlib import Path

from ...errors import GrfdistError
from .readers import MarkerData, ReaderError, read_external_loads
from .settings import LabSettings, PlateColumns

__all__ = ["FORCES_PATTERN", "RecordingFilesError", "auto_plates", "check_foot_markers", "forces_path",
           "plate_columns", "plates_auto", "plates_per_foot", "storage_labels"]

#: lines read at most to find a storage file's column labels
_HEADER_LINES = 1000


class RecordingFilesError(GrfdistError, ValueError):
    """A trial's files that do not fit its settings (the message names file and setting)."""


def plate_columns(mot_path, settings: LabSettings,
                  error: type[Exception] = RecordingFilesError) -> tuple[PlateColumns, ...]:
    """The plates of a trial: from ``settings.plates`` or else the OpenSim ``_grf.xml``
    next to the ``.mot`` (same name, ``.xml``), bodies mapped by ``settings.body_to_foot``;
    without that file, as ``plates: auto`` (:func:`plates_auto`)."""
    if plates_auto(mot_path, settings):
        return auto_plates(mot_path, settings, error)
    if settings.plates is not None:
        return settings.plates
    xml = Path(mot_path).with_suffix(".xml")
    plates = []
    for ef in read_external_loads(xml):
        if ef.body not in settings.body_to_foot:
            raise error(f"{xml}: body {ef.body!r} is not in settings.body_to_foot "
                             f"{dict(settings.body_to_foot)}")
        plates.append(PlateColumns(ef.force_identifier, ef.point_identifier,
                                   ef.torque_identifier, settings.body_to_foot[ef.body]))
    return tuple(plates)


def plates_auto(mot_path, settings: LabSettings) -> bool:
    """Whether the trial's plates go under the feet by their centres of pressure:
    ``settings.plates`` is ``auto``, or None with no ``_grf.xml`` beside the force file
    ``mot_path`` (same name, ``.xml``) to map them."""
    return settings.plates == "auto" or (settings.plates is None
                                         and not Path(mot_path).with_suffix(".xml").exists())


#: default name of a trial's force file, from its marker file's stem
FORCES_PATTERN = "{stem}_grf.mot"


def forces_path(trc_path, pattern: str = FORCES_PATTERN,
                error: type[Exception] = RecordingFilesError) -> Path:
    """The force file of the marker file ``trc_path``: ``pattern`` with ``{stem}`` (the
    marker file's name without suffix) and ``{subject}`` (its folder's name), relative
    to the marker file's folder."""
    trc_path = Path(trc_path)
    try:
        name = pattern.format(stem=trc_path.stem, subject=trc_path.parent.name)
    except (KeyError, IndexError, ValueError) as exc:
        raise error(f"data.forces {pattern!r}: only {{stem}} and {{subject}} can be "
                         f"filled in ({exc})") from None
    return trc_path.parent / name


def check_foot_markers(name: str, markers: MarkerData, settings: LabSettings, error) -> None:
    """Each foot's heel (or lateral malleolus) and one forefoot marker must be in the
    file; the error names the setting and lists the file's markers."""
    have = set(markers.positions)
    source = markers.source or name
    for foot, roles in settings.feet.items():
        named = roles.as_dict()
        needs = [("heel", "lateral_malleolus"), ("second_met", "first_met", "fifth_met", "toe")]
        for group in needs:
            if not any(named[r] and named[r] in have for r in group):
                given = {r: named[r] for r in group if named[r]}
                raise error(
                    f"{source}: foot {foot}: none of the markers "
                    + (", ".join(f"data.settings.feet.{foot}.{r} = {m!r}" for r, m in given.items())
                       or f"for {'/'.join(group)} (none set in data.settings.feet.{foot})")
                    + f" is in the file; its markers are {sorted(have)}")


def auto_plates(mot_path, settings: LabSettings,
                error: type[Exception] = RecordingFilesError) -> tuple[PlateColumns, ...]:
    """``plates: auto``: the plates' columns from the ``_grf.xml`` beside the force file,
    else from its column groups (``<prefix>x|y|z``), at least one per foot, each given
    provisionally to the feet in turn (the trial then puts each under the foot its
    centre of pressure lies under, and leaves out the plates that carry no load)."""
    xml = Path(mot_path).with_suffix(".xml")
    if xml.exists():
        columns = [(e.force_identifier, e.point_identifier, e.torque_identifier)
                   for e in read_external_loads(xml)]
    else:
        from .plate_groups import plate_groups
        columns = [(p.force, p.point, p.torque) for p in plate_groups(storage_labels(mot_path))]
    feet = list(settings.feet)
    if len(columns) < len(feet):
        raise error(f"{mot_path}: data.settings.plates auto needs a plate per foot; found "
                    f"{len(columns)} plate(s) for feet {feet}: give data.settings.plates")
    return tuple(PlateColumns(*c, feet[i % len(feet)]) for i, c in enumerate(columns))


def plates_per_foot(source, plates, feet, error: type[Exception] = RecordingFilesError) -> None:
    """Every foot of ``feet`` must stand on at least one of ``plates`` (a foot on several
    plates, e.g. a walkway of four, is the sum of them); the error names ``source``."""
    counts = {foot: sum(p.foot == foot for p in plates) for foot in feet}
    if not all(counts.values()):
        raise error(f"{source}: each foot needs a plate (force channel); the plates give "
                    f"{counts} (data.settings.plates, the _grf.xml, or plates: auto)")


def storage_labels(path) -> list[str]:
    """The column labels of an OpenSim storage file (the line after ``endheader``),
    reading no further."""
    with open(path, encoding="utf-8", errors="replace") as handle:
        for _ in range(_HEADER_LINES):
            line = handle.readline()
            if not line:
                break
            if line.strip().lower() == "endheader":
                return handle.readline().split()
    raise ReaderError(f"{path}: no 'endheader' line; not an OpenSim storage file")
