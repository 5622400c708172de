"""What ``grfdist check`` verifies of a ``data`` section before any scoring, so that it
refuses what ``grfdist run`` would refuse from the configuration and the files' headers
alone: the folder, the listed files (each once), the masses (the anthropometrics table,
``data.masses`` keys, a mass for every trial), and of each trial its marker file
(header rate against the time column, the feet's markers) and its force file's plate
columns; with ``data.inverse_dynamics``, each trial's model and coordinates. A trial failing a check of its own files is what a run would exclude; only
when every trial fails is the configuration refused."""

from __future__ import annotations

from .results import RunError

__all__ = ["check_data"]

def check_data(cfg) -> list[str]:
    """The exclusions a run of ``cfg.data`` would make, read from headers; a RunError
    (``data: ...``) for what stops the whole run."""
    from ..human.recordings.readers import ReaderError
    from ..human.recordings.specs import body_mass, check_named_subjects, trial_specs
    data = cfg.data
    try:
        folder = data.folder()
        if not folder.is_dir():
            raise ValueError(f"data.dir {folder} is not a folder")
        specs, excluded = trial_specs(folder, data.trial_specs(folder), data.forces,
                                      data.subject_pattern)
        if not specs:
            raise ValueError(f"no trials (.trc with a force file {data.forces!r}, or .c3d) under "
                             f"{folder}")
        masses = data.subject_masses(folder)
        check_named_subjects(data.masses, specs, set(masses) - set(data.masses))
        for spec in specs:
            body_mass(spec, masses, data.mass)
    except (ValueError, OSError) as exc:
        raise RunError(f"data: {exc}") from None
    notes = [e.message() for e in excluded]
    for spec in specs:
        try:
            _check_files(spec, data)
        except (ReaderError, ValueError, OSError) as exc:
            notes.append(f"trial {spec.markers.stem} (subject {spec.subject_name}, {spec.markers}) "
                         f"would be excluded: {exc}")
    if len(notes) - len(excluded) == len(specs):
        raise RunError("data: no trial would be scored: " + "; ".join(notes))
    if data.inverse_dynamics is not None:  # the models and coordinates, as a run checks them
        from types import SimpleNamespace
        from .recorded import _check_inverse_dynamics
        trials = [SimpleNamespace(trial=SimpleNamespace(subject=spec.subject_name, name=spec.markers.stem))
                  for spec in specs]
        _check_inverse_dynamics(cfg, trials, folder)
    return notes


def _check_files(spec, data) -> None:
    from ..human.recordings.readers import read_trc
    from ..human.recordings.trial_files import (RecordingFilesError, check_foot_markers, forces_path,
                                                plate_columns, plates_auto, plates_per_foot,
                                                storage_labels)
    from ..human.recordings.specs import is_c3d
    settings = data.lab_settings()
    if is_c3d(spec.markers):  # markers and platforms in one file: the run reads it whole
        from ..human.recordings.c3d import read_c3d
        check_foot_markers(spec.markers.stem, read_c3d(spec.markers).markers, settings,
                           RecordingFilesError)
        return
    markers = read_trc(spec.markers, units=settings.marker_units)
    check_foot_markers(spec.markers.stem, markers, settings, RecordingFilesError)
    mot = spec.forces if spec.forces is not None else forces_path(spec.markers, data.forces)
    plates = plate_columns(mot, settings)
    if not plates_auto(mot, settings):  # auto: the run puts the plates under the feet
        plates_per_foot(mot, plates, settings.feet)
    labels = set(storage_labels(mot))
    for plate in plates:
        for prefix in (plate.force, plate.point, plate.torque):
            missing = [prefix + axis for axis in "xyz" if prefix + axis not in labels]
            if missing:
                raise RecordingFilesError(f"{mot}: no column(s) {missing} (plate of foot "
                                          f"{plate.foot}; data.settings.plates or the _grf.xml)")
