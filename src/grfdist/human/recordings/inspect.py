"""What a folder of recordings holds, and the ``data:`` section that reads it
(``grfdist inspect PATH...``).

For each marker file (``.trc``, or the markers of a ``.c3d``): rate, duration, units, markers, the foot landmarks
recognised in its names (:data:`LANDMARK_NAMES`; sides from an ``L``/``R``/``Left``/
``Right`` prefix or suffix), the pelvis markers, the foot length those give (a check
of the units) and the pelvis travel (under 0.3 m: a treadmill). For each force file
(``.mot``/``.sto``): rate, duration, the column groups ``<prefix>x|y|z`` sorted into
plates (force, point, torque; :func:`plate_groups`) with their vertical loads and the
guessed foot of each plate: from the OpenSim ``_grf.xml`` beside it, else from a side
token in its name, else the foot whose markers are nearest its centre of pressure
while it is loaded. Storage files without plate columns (inverse kinematics) are said and
never paired; a ``.c3d`` without a ``.trc`` beside it is a trial of its own (its
platforms described, :mod:`.inspect_c3d`). The vertical axis comes from the pelvis
markers' height over the heels (``settings.frame`` / ``c3d_frame``), the plates'
mapping is ``auto`` without a ``_grf.xml``, and a table of subjects' masses under the
folder becomes ``data.anthropometrics``. The report ends with a YAML configuration (``name`` and ``data``)
that ``grfdist run`` accepts once the body mass is filled in.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import yaml

from .readers import (UNIT_TO_METRES, ReaderError, read_external_loads, read_mot_arrays, read_trc,
                      sample_rate)
from .inspect_c3d import describe_c3d
from .inspect_files import guess_pairs, judge_forefoot, list_files, nearest_foot
from .plate_groups import Plate, plate_groups
from .settings import FOOT_ROLES, LabSettings
from ..body.treadmill import MIN_PELVIS_TRAVEL

__all__ = ["LANDMARK_NAMES", "inspect_paths", "plate_groups", "recognise_markers", "suggested_yaml"]

#: marker names (upper case, without side and punctuation) of each landmark role, in
#: the styles of Plug-in Gait (LHEE, LTOE, LANK, LMT5), the OpenSim examples (R.Heel,
#: R.Toe.Tip, R.MT5, R.Ankle), ISB / CAST (FCC, FM1, FM2, FM5, FAL, TAM) and others.
#: A bare ``TOE`` is Plug-in Gait's toe marker, which sits on the second metatarsal
#: head, not on the toe tip (``Toe.Tip``, ``HLX``).
LANDMARK_NAMES = {
    "heel": ("HEE", "HEEL", "FCC", "CAL", "CALC", "CALCANEUS"),
    "first_met": ("MT1", "FM1", "MH1", "MET1", "MTH1", "FMH", "MT1HEAD"),
    "second_met": ("MT2", "FM2", "MH2", "MET2", "MTH2", "SMH", "TOE"),
    "fifth_met": ("MT5", "FM5", "MH5", "MET5", "MTH5", "VMH", "MT5HEAD"),
    "toe": ("TOETIP", "HLX", "HALLUX", "TT", "TIP", "D1P"),
    "lateral_malleolus": ("ANK", "ANKLE", "FAL", "LMAL", "MAL", "LATMAL", "ANKLELAT", "LATANKLE"),
    "medial_malleolus": ("TAM", "MMAL", "MEDMAL", "ANKLEMED", "MEDANKLE", "MED"),
}
PELVIS_NAMES = ("ASI", "ASIS", "PSI", "PSIS", "IAS", "IPS", "SACR", "SACRUM", "SACRAL")
_SIDES = {"L": "L", "LEFT": "L", "R": "R", "RIGHT": "R"}


def _norm(text: str) -> str:
    return re.sub(r"[^A-Z0-9]", "", text.upper())


def _role(base: str) -> str | None:
    key = _norm(base)
    return next((role for role, names in LANDMARK_NAMES.items() if key in names), None)


def _split_side(name: str) -> tuple[str | None, str]:
    """(side 'L'/'R' or None, the rest) of a marker name."""
    for pattern in (r"^(LEFT|RIGHT)[._\s-]*(.+)$", r"^(L|R)[._\s-]?(.+)$",
                    r"^(.+?)[._\s-](LEFT|RIGHT|L|R)$"):
        match = re.match(pattern, name, flags=re.IGNORECASE if "LEFT" in pattern else 0)
        if match:
            a, b = match.groups()
            side, rest = (a, b) if pattern.startswith("^(L") else (b, a)
            if _role(rest) or _norm(rest) in PELVIS_NAMES:
                return _SIDES[side.upper()], rest
    return None, name


def recognise_markers(names) -> tuple[dict[str, dict[str, str]], list[str]]:
    """(foot -> role -> marker name, pelvis markers) found in ``names``."""
    feet: dict[str, dict[str, str]] = {"L": {}, "R": {}}
    pelvis = []
    for name in names:
        side, rest = _split_side(name)
        if _norm(rest) in PELVIS_NAMES or _norm(name) in PELVIS_NAMES \
                or any(_norm(name).endswith(p) for p in ("SACRAL", "SACR")):
            pelvis.append(name)
            continue
        role = _role(rest) if side else None
        if side and role and role not in feet[side]:
            feet[side][role] = name
    return feet, pelvis


def _side_token(text: str) -> str | None:
    tokens = [t for t in re.split(r"[^a-z]+", text.lower()) if t]
    sides = {("L" if t in ("l", "left") else "R") for t in tokens if t in ("l", "r", "left", "right")}
    return sides.pop() if len(sides) == 1 else None


def _pair(trc: Path, mots: list[Path]) -> Path | None:
    stem = trc.stem
    own = [m for m in mots if m.parent == trc.parent and m.stem.startswith(stem)]
    return min(own, key=lambda m: len(m.name)) if own else None


def _describe_markers(path: Path, out: list[str], markers=None) -> dict:
    markers = read_trc(path) if markers is None else markers
    feet, pelvis = recognise_markers(markers.names)
    duration = markers.time[-1] - markers.time[0]
    out.append(f"{path}: markers, {markers.rate:g} Hz, {len(markers.time)} frames, "
               f"{duration:.2f} s, units {markers.units!r}")
    out.append(f"  {len(markers.names)} markers: {', '.join(markers.names)}")
    info = {"path": path, "markers": markers, "feet": feet, "pelvis": pelvis, "units": None}
    scale = UNIT_TO_METRES.get(markers.units.lower(), 1e-3)
    for side in ("L", "R"):
        roles = feet[side]
        judge_forefoot(roles, markers.positions, scale, side, out)
        found = ", ".join(f"{r}={roles[r]}" for r in FOOT_ROLES if r in roles) or "none"
        missing = [r for r in FOOT_ROLES if r not in roles]
        out.append(f"  foot {side} landmarks: {found}" + (f" (not found: {', '.join(missing)})"
                                                          if missing else ""))
        fore = next((roles[r] for r in ("toe", "second_met", "first_met", "fifth_met") if r in roles), None)
        if "heel" in roles and fore:
            d = np.nanmedian(np.linalg.norm(markers.positions[roles["heel"]]
                                            - markers.positions[fore], axis=1))
            out.append(f"    heel to {fore}: {d:.4g} {markers.units} = {d * scale:.3f} m")
            if not 0.05 <= d * scale <= 0.4:
                guess = next((u for u, s in UNIT_TO_METRES.items() if 0.05 <= d * s <= 0.4), None)
                out.append(f"    implausible foot size: the units are probably {guess!r}, "
                           "not what the file says")
                info["units"] = guess
    out.append(f"  pelvis markers: {', '.join(pelvis) or 'none'}")
    info["up"] = up_axis(markers, feet, pelvis)
    if info["up"]:
        out.append(f"  vertical axis (pelvis above the heels): {info['up']}")
    if pelvis:
        centre = np.nanmean([markers.positions[m] for m in pelvis], axis=0)
        seen = np.isfinite(centre).all(axis=1)
        travel = centre[seen][-1] - centre[seen][0] if seen.sum() > 1 else np.zeros(3)
        horizontal = np.sort(np.abs(travel))[::-1][:2]
        distance = float(np.linalg.norm(horizontal)) * (UNIT_TO_METRES.get(info["units"] or "", 0)
                                                        or scale)
        info["travel"] = distance
        out.append(f"  pelvis travel: {distance:.2f} m"
                   + (" (less than 0.3 m: a treadmill?)" if distance < MIN_PELVIS_TRAVEL else ""))
    return info


class _Columns:
    """The columns of a storage file by label: ``table["a"]`` (T,), ``table[["a", "b"]]``
    (T, 2) (a DataFrame's indexing without pandas, which is most of a start-up)."""

    def __init__(self, labels: list[str], values: np.ndarray):
        self.columns = list(labels)
        self._index = {label: i for i, label in enumerate(labels)}
        self._values = values

    def __getitem__(self, key):
        if isinstance(key, str):
            return self._values[:, self._index[key]]
        return self._values[:, [self._index[k] for k in key]]


def _describe_forces(path: Path, out: list[str], markers: dict | None) -> dict:
    table = _Columns(*read_mot_arrays(path))
    time = table["time"]
    rate = sample_rate(time)
    out.append(f"{path}: forces, {rate:g} Hz, {time.size} samples, {time[-1] - time[0]:.2f} s")
    plates = plate_groups(table.columns)
    grouped = {p.force for p in plates} | {p.point for p in plates} | {p.torque for p in plates}
    other = [c for c in table.columns[1:] if c[:-1] not in grouped]
    xml = path.with_suffix(".xml")
    bodies = {}
    if xml.is_file():
        try:
            bodies = {ef.force_identifier: ef.body for ef in read_external_loads(xml)}
        except ReaderError as exc:
            out.append(f"  {exc}")
    vertical_axes = set()
    for plate in plates:
        f = table[[plate.force + a for a in "xyz"]]
        axis = int(np.argmax(np.abs(f).mean(axis=0)))
        vertical_axes.add("xyz"[axis])
        fz = np.abs(f[:, axis])
        loaded = fz > 20.0
        plate.loads = {"max": float(fz.max()), "mean_loaded": float(fz[loaded].mean()) if loaded.any() else 0.0,
                       "loaded_s": float(loaded.sum() / rate),
                       "height": float(np.median(table[plate.point + "xyz"[axis]][loaded]))
                       if loaded.any() else 0.0}
        if plate.force in bodies:
            body = bodies[plate.force]
            plate.foot = LabSettings().body_to_foot.get(body)
            plate.why = f"{xml.name}: applied_to_body {body}"
        elif _side_token(plate.key):
            plate.foot, plate.why = _side_token(plate.key), "side in the column names"
        elif markers is not None and loaded.any():
            plate.foot, plate.why = _nearest_foot(table, plate, loaded, markers)
        out.append(f"  plate {plate.key!r}: force {plate.force}x|y|z, point {plate.point}x|y|z, "
                   f"torque {plate.torque}x|y|z; vertical ({'xyz'[axis]}) load up to "
                   f"{plate.loads['max']:.0f} N, loaded {plate.loads['loaded_s']:.2f} s; foot "
                   f"{plate.foot or '?'}" + (f" ({plate.why})" if plate.why else ""))
    if other:
        out.append(f"  other columns: {', '.join(other)}")
    return {"path": path, "plates": plates, "xml": bool(bodies), "vertical": vertical_axes}


def _nearest_foot(table, plate: Plate, loaded, info) -> tuple[str | None, str]:
    scale = UNIT_TO_METRES.get((info["units"] or info["markers"].units).lower(), 1e-3)
    found = nearest_foot(table[[plate.point + a for a in "xyz"]][loaded], table["time"][loaded],
                         info, scale)
    if found is None:
        return None, ""
    return found[0], f"its CoP is {found[1]:.2f} m from the {found[0]} foot's markers"


def inspect_paths(paths) -> tuple[str, dict]:
    """(report text, suggested configuration) for marker, force and C3D files or folders."""
    out: list[str] = []
    files = list_files(paths, out)
    trcs = [f for f in files if f.suffix.lower() == ".trc"]
    c3ds = [f for f in files if f.suffix.lower() == ".c3d"]
    storage = [f for f in files if f.suffix.lower() in (".mot", ".sto")]
    if not trcs and not storage and not c3ds:
        raise FileNotFoundError(f"no .trc, .mot, .sto or .c3d file in {', '.join(map(str, paths))}")
    mots = [m for m in storage if _force_file(m, out)]
    marker_info = []
    for path in trcs:  # a file that cannot be read is said, the others still described
        try:
            marker_info.append(_describe_markers(path, out))
        except ReaderError as exc:  # its message names the file
            out.append(f"skipped {exc}" if str(path) in str(exc) else f"skipped {path}: {exc}")
    trc_stems = {(t.parent, t.stem) for t in trcs}
    c3d_info = [info for path in c3ds if (path.parent, path.stem) not in trc_stems
                for info in [describe_c3d(path, out, _describe_markers)] if info is not None]
    if not marker_info and not mots and not c3d_info:
        raise ReaderError("; ".join(line.removeprefix("skipped ") for line in out
                                    if line.startswith("skipped ")) or "no readable recording")
    by_trc = guess_pairs([m["path"] for m in marker_info], mots,
                         {m["path"]: _pair(m["path"], mots) for m in marker_info}, out)
    paired = {id(m): by_trc[m["path"]] for m in marker_info}
    by_mot = {paired[id(m)]: m for m in marker_info if paired[id(m)] is not None}
    force_info = [_describe_forces(p, out, by_mot.get(p)) for p in mots]
    config = _suggest(marker_info, force_info, paired, c3d_info)
    return "\n".join(out), config


def _force_file(path: Path, out: list[str]) -> bool:
    """Whether a storage file has plate columns; one without (inverse kinematics,
    coordinates) is said in ``out`` and never paired with a marker file."""
    from .trial_files import storage_labels
    try:
        labels = storage_labels(path)
    except ReaderError as exc:
        out.append(f"skipped {exc}" if str(path) in str(exc) else f"skipped {path}: {exc}")
        return False
    if plate_groups(labels):
        return True
    out.append(f"{path}: {len(labels)} columns, no force-plate column groups: not a force file "
               "(coordinates or other data; not paired with a marker file)")
    return False


def _suggest(marker_info, force_info, paired, c3d_info=()) -> dict:
    trials = [(m["path"], paired[id(m)]) for m in marker_info if paired[id(m)] is not None]
    paths = ([p for pair in trials for p in pair] + [c["path"] for c in c3d_info]
             or [m["path"] for m in marker_info])
    root = Path(_common(paths)) if paths else Path(".")
    data: dict = {"dir": str(root.resolve())}
    data["trials"] = [{"markers": str(t.resolve().relative_to(root)),
                       "forces": str(f.resolve().relative_to(root)),
                       "subject": t.parent.name} for t, f in trials]
    data["trials"] += [{"markers": str(c["path"].resolve().relative_to(root)),
                        "subject": c["path"].parent.name} for c in c3d_info]
    pattern = flat_subject_pattern([Path(t["markers"]) for t in data["trials"]])
    if pattern:  # every subject's trials in one folder: each trial's subject from its name
        import re as _re
        for t in data["trials"]:
            t["subject"] = _re.search(pattern, Path(t["markers"]).stem).group(1)
    table = suggest_anthropometrics(root, {t["subject"] for t in data["trials"]})
    if table:
        data["anthropometrics"] = table
    elif table is None:
        data["mass"] = None
    settings: dict = {}
    described = list(marker_info) + list(c3d_info)
    if described:
        first = described[0]
        feet = {side: {r: roles[r] for r in FOOT_ROLES if r in roles}
                for side, roles in first["feet"].items() if roles}
        if feet:
            settings["feet"] = feet
        if first["pelvis"]:
            settings["pelvis_markers"] = first["pelvis"]
        if first["units"]:
            settings["marker_units"] = first["units"]
        if first.get("travel", 1.0) < MIN_PELVIS_TRAVEL:
            settings["treadmill"] = {"belt_speed": "auto"}
    frame = next((UP_FRAMES[m["up"]] for m in marker_info if m.get("up")), None)
    if frame is None and force_info and "z" in force_info[0]["vertical"]:
        frame = UP_FRAMES["+z"]
    if frame is not None and frame != list(LabSettings().frame):
        settings["frame"] = frame
    c3d_frame = next((UP_FRAMES[c["up"]] for c in c3d_info if c.get("up")), None)
    if c3d_frame is not None and c3d_frame != list(LabSettings().c3d_frame):
        settings["c3d_frame"] = c3d_frame
    heights = [p.loads.get("height", 0.0) for f in force_info for p in f["plates"]]
    heights += [h for c in c3d_info for h in c.get("plate_heights", ())]
    if any(abs(h) > GROUND_NOTICE for h in heights):
        settings["ground_height"] = "auto"  # the walkway is not at the lab frame's origin
    if (force_info and not all(f["xml"] for f in force_info)) or c3d_info:
        # each trial's plates under the feet their centres of pressure lie under (plates
        # and feet change from trial to trial in most laboratories)
        settings["plates"] = "auto"
    data["settings"] = settings
    return {"name": re.sub(r"[^A-Za-z0-9_.-]", "_", root.name or "recorded"), "data": data}


def flat_subject_pattern(markers: list[Path]) -> str | None:
    """``'^([^_-]+)[_-]'`` when the marker files share one folder and their names' first
    token (before ``_`` or ``-``) takes more than one value that repeats (several trials
    of each of several subjects, ``P01_walk01``, ``P01_walk02``, ``P02_walk01``); None
    otherwise (subjects in folders, or one trial per name)."""
    import re as _re
    if len(markers) < 2 or len({m.parent for m in markers}) != 1:
        return None
    pattern = r"^([^_-]+)[_-]"
    heads = [(_re.search(pattern, m.stem) or [None, None])[1] for m in markers]
    if None in heads or len(set(heads)) < 2 or len(set(heads)) == len(heads):
        return None
    return pattern


#: m, plates' surface further than this from the frame's origin: ground_height auto
GROUND_NOTICE = 0.01

#: the vertical axis of a laboratory frame (sign and axis) -> a frame spec with it as z
UP_FRAMES = {"+z": ["x", "y", "z"], "-z": ["x", "-y", "-z"], "+y": ["x", "-z", "y"],
             "-y": ["x", "z", "-y"], "+x": ["y", "z", "x"], "-x": ["-y", "z", "-x"]}


def up_axis(markers, feet, pelvis) -> str | None:
    """The laboratory axis pointing up (``+z``, ``-y``, ...): the one along which the
    pelvis markers lie furthest above the heels; None without both."""
    heels = [markers.positions[roles["heel"]] for roles in feet.values() if "heel" in roles]
    if not heels or not pelvis:
        return None
    rise = np.nanmedian(np.nanmean([markers.positions[m] for m in pelvis], axis=0)
                        - np.nanmean(heels, axis=0), axis=0)
    if not np.isfinite(rise).all():
        return None
    k = int(np.argmax(np.abs(rise)))
    return ("+" if rise[k] > 0 else "-") + "xyz"[k]


def suggest_anthropometrics(root: Path, subjects) -> dict | None:
    """``data.anthropometrics`` for a table under ``root`` (``.csv``, ``.tsv``, ``.txt``)
    with a column holding the subjects' names and a mass column (``mass``, ``weight``,
    ``kg`` in its name); None when there is none, ``{}`` when it is the default
    ``anthropometrics.csv`` with columns subjectID and mass (read without a setting)."""
    from .specs import ValidationError, _read_table
    subjects = {str(s) for s in subjects}
    for path in sorted(p for p in root.rglob("*") if p.suffix.lower() in (".csv", ".tsv", ".txt")
                       and p.is_file() and p.stat().st_size < 2**20):
        try:
            columns, rows = _read_table(path)
        except (ValidationError, OSError):
            continue
        ids = next((c for c in columns if subjects & {str(r.get(c)) for r in rows}), None)
        mass = next((c for c in columns if any(w in c.lower() for w in ("mass", "weight", "kg"))), None)
        if ids is None or mass is None:
            continue
        if path.name == "anthropometrics.csv" and (ids, mass) == ("subjectID", "mass"):
            return {}  # read by default
        table = {"file": str(path.relative_to(root)), "subject_column": ids, "mass_column": mass}
        sex = next((c for c in columns if c.lower() in ("sex", "gender")), None)
        if sex:
            table["sex_column"] = sex
        return table
    return None


def _common(paths) -> str:
    import os
    parents = [str(Path(p).resolve().parent) for p in paths]
    return os.path.commonpath(parents)


def suggested_yaml(config: dict) -> str:
    """The configuration as YAML, with the mass marked as the field to fill in."""
    text = yaml.safe_dump(config, sort_keys=False)
    return text.replace("  mass: null\n", "  mass: null  # body mass [kg]: fill in (or data.masses)\n")
