"""C3D recordings through ezc3d (optional extra ``c3d``: ``pip install ezc3d``).

:func:`read_c3d` returns the markers (as :class:`~grfdist.human.recordings.readers.MarkerData`,
laboratory frame and units of the file) and every force platform as computed by
ezc3d from the analog channels and the FORCE_PLATFORM parameters: the reaction
force [N], the centre of pressure [m] and the free moment at the CoP [N m], in the
laboratory frame, at the analog rate (samples where a plate carries no load have
NaN CoP and moment; they are set to zero force, CoP and moment here, which adds
nothing to the demand).

:func:`load_trial_c3d` builds the same :class:`~grfdist.human.validation.trial.Trial` as
:func:`~grfdist.human.validation.trial.load_trial`, with the laboratory axes
``settings.c3d_frame``; platform i carries the foot of the i-th plate of
``settings.plates``, of the OpenSim ``_grf.xml`` with the C3D's name (``settings.plates``
None), or the foot its centre of pressure lies under (``plates: auto``).

A run reads a trial's C3D when its marker file is a ``.c3d`` (listed in ``data.trials``,
or found in ``data.dir`` without a ``.trc`` of the same name beside it).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .lab_frames import to_z_up
from .readers import UNIT_TO_METRES, MarkerData, without_subject_prefix
from .settings import LabSettings
from .trial_files import plates_auto
from ..validation.consistency import check_trial
from ..validation.trial import Trial, TrialError, finish_trial, plate_columns

__all__ = ["C3DPlatform", "C3DRecording", "load_trial_c3d", "read_c3d"]

_MOMENT_UNITS = {"nmm": 1e-3, "nm": 1.0, "n.mm": 1e-3, "n.m": 1.0}


def _ezc3d():
    try:
        import ezc3d
    except ImportError:
        raise ImportError("reading C3D needs the optional extra 'c3d' (pip install ezc3d)") from None
    return ezc3d


def _declared_frames(path: Path) -> int | None:
    """The frame count a C3D's header block declares (last - first + 1, words 4 and 5,
    in the byte order of the processor type its parameter block names), or None when the
    header cannot be read. ezc3d reads what a truncated file holds without saying so."""
    try:
        with open(path, "rb") as f:
            header = f.read(512)
            f.seek(max(header[0] - 1, 0) * 512 + 3)
            processor = f.read(1)
    except OSError:
        return None
    if len(header) < 512 or not processor:
        return None
    order = ">" if processor[0] == 86 else "<"  # 86: MIPS (big-endian); 84 Intel, 85 DEC
    first, last = struct.unpack(f"{order}2H", header[6:10])
    return last - first + 1 if last >= first >= 1 else None


@dataclass(frozen=True)
class C3DPlatform:
    """One force platform, laboratory frame: ``force`` (T, 3) N, ``cop`` (T, 3) m,
    ``free_moment`` (T, 3) N m (vertical component only, at the CoP)."""

    force: np.ndarray
    cop: np.ndarray
    free_moment: np.ndarray


@dataclass(frozen=True)
class C3DRecording:
    markers: MarkerData
    plates: list
    plate_time: np.ndarray  # (T,) s at the analog rate


def _param(c3d, group: str, name: str):
    try:
        return c3d["parameters"][group][name]["value"]
    except KeyError:
        raise TrialError(f"C3D: no parameter {group}:{name}") from None


def read_c3d(path, units: str | None = None) -> C3DRecording:
    """Markers and force platforms of a C3D file (see the module docstring); ``units``
    (e.g. ``settings.marker_units``) overrides the file's ``POINT:UNITS``."""
    path = Path(path)
    ezc3d = _ezc3d()
    try:
        c3d = ezc3d.c3d(str(path), extract_forceplat_data=True)
    except (OSError, RuntimeError, ValueError) as exc:  # ezc3d's reasons: empty, not a C3D, unreadable
        raise TrialError(f"{path}: not a readable C3D file ({' '.join(str(exc).split())})") from None
    declared = _declared_frames(path)
    held = np.shape(c3d["data"]["points"])[2]
    if declared is not None and declared != held:
        raise TrialError(f"{path}: its header declares {declared} frames but the file holds {held}; "
                         "it is truncated")
    labels = without_subject_prefix([str(x).strip() for x in _param(c3d, "POINT", "LABELS")])
    units = units or str(_param(c3d, "POINT", "UNITS")[0]).strip()
    rate = float(np.asarray(_param(c3d, "POINT", "RATE")).ravel()[0])
    points = np.asarray(c3d["data"]["points"], dtype=float)  # (4, M, T)
    first = int(c3d["header"]["points"]["first_frame"])
    time = (first + np.arange(points.shape[2])) / rate
    positions = {}
    for i, name in enumerate(labels):
        xyz = points[:3, i, :].T.copy()
        xyz[~np.isfinite(xyz).all(axis=1)] = np.nan
        positions.setdefault(name, xyz)
    markers = MarkerData(time=time, positions=positions, units=units, rate=rate, source=str(path))

    analog_rate = float(np.asarray(_param(c3d, "ANALOG", "RATE")).ravel()[0])
    plates = []
    n = None
    for k, pf in enumerate(c3d["data"]["platform"]):
        scale_p = UNIT_TO_METRES.get(str(pf["unit_position"]).lower())
        scale_m = _MOMENT_UNITS.get(str(pf["unit_moment"]).lower().replace(" ", ""))
        if scale_p is None or scale_m is None or str(pf["unit_force"]).upper() != "N":
            raise TrialError(f"{path}: platform {k} units {pf['unit_force']}, {pf['unit_position']}, "
                             f"{pf['unit_moment']} are not supported")
        force = np.asarray(pf["force"], dtype=float).T
        cop = np.asarray(pf["center_of_pressure"], dtype=float).T * scale_p
        free = np.asarray(pf["Tz"], dtype=float).T * scale_m
        unloaded = ~np.isfinite(cop).all(axis=1) | ~np.isfinite(free).all(axis=1)
        force = np.where(unloaded[:, None], 0.0, force)
        cop = np.where(unloaded[:, None], 0.0, cop)
        free = np.where(unloaded[:, None], 0.0, free)
        plates.append(C3DPlatform(force=force, cop=cop, free_moment=free))
        n = force.shape[0]
    if not plates:
        raise TrialError(f"{path}: no force platform")
    first_analog = int(c3d["header"]["analogs"]["first_frame"])
    plate_time = first_analog / analog_rate + np.arange(n) / analog_rate
    return C3DRecording(markers=markers, plates=plates, plate_time=plate_time)


def load_trial_c3d(c3d_path, *, settings: LabSettings | None = None, mass: float | None = None,
                   subject: str | None = None, threshold: float = 20.0,
                   gravity: float = 9.81, name: str | None = None) -> Trial:
    """A :class:`Trial` from a C3D file (markers and platforms both from the C3D), checked
    like :func:`~grfdist.human.validation.trial.load_trial`. Platform i carries the foot
    of the i-th entry of ``settings.plates`` (its column names are not used), of the
    OpenSim ``<stem>_grf.xml`` beside the file when ``settings.plates`` is None, or, with
    ``plates: auto`` or None without that file, the foot its centre of pressure lies under
    (unloaded platforms left out)."""
    settings = settings or LabSettings()
    c3d_path = Path(c3d_path)
    recording = read_c3d(c3d_path, units=settings.marker_units)
    count = len(recording.plates)
    names = [f"platform {k + 1}" for k in range(count)]
    opensim_forces = c3d_path.with_name(c3d_path.stem + "_grf.mot")  # its _grf.xml maps them
    auto = plates_auto(opensim_forces, settings)
    if auto:
        feet = [list(settings.feet)[k % len(settings.feet)] for k in range(count)]
    else:
        mapping = plate_columns(opensim_forces, settings)
        if len(mapping) != count:
            raise TrialError(f"{c3d_path}: {count} platforms but {len(mapping)} plate-to-foot "
                             "entries (data.settings.plates, in platform order); or set "
                             "data.settings.plates: auto")
        feet = [m.foot for m in mapping]
    frame = settings.c3d_frame
    forces = np.stack([to_z_up(p.force, frame) for p in recording.plates])
    cops = np.stack([to_z_up(p.cop, frame) for p in recording.plates])
    torques = np.stack([to_z_up(p.free_moment, frame) for p in recording.plates])
    trial = finish_trial(name or c3d_path.stem, subject or c3d_path.parent.name, recording.markers,
                         frame, recording.plate_time, forces, cops, torques, feet, names,
                         auto=auto, settings=settings, mass=mass,
                         threshold=threshold, gravity=gravity, forces_file=c3d_path)
    check_trial(trial, c3d_path, c3d_path, TrialError)
    trial.source = c3d_path
    return trial
