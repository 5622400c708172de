"""What ``grfdist inspect`` opens and how it pairs and reads what it finds: only regular
files of a bounded size (a FIFO, a device or a link to one is skipped, never opened), a
force file paired with a marker file by name when no ``{stem}...`` file exists, and the
roles of forefoot markers judged by their geometry."""

from __future__ import annotations

import difflib
import os
import stat
from pathlib import Path

import numpy as np

from .readers import ReaderError

__all__ = ["MAX_BYTES", "guess_pairs", "judge_forefoot", "list_files", "nearest_foot"]

#: largest file inspect reads [bytes]
MAX_BYTES = 512 * 2**20
SUFFIXES = (".trc", ".mot", ".sto", ".c3d")
#: m, a second-metatarsal marker further than this beyond the first head (beyond the
#: fifth, which sits further back: the second value) is a toe tip
TOE_BEYOND_HEADS = {"first_met": 0.03, "fifth_met": 0.065}
#: m, heel to a second-metatarsal marker beyond this (no other head to compare) is a toe tip
TOE_FROM_HEEL = 0.23


def _regular(path: Path) -> str | None:
    """None for a regular file inspect may read, else why it is skipped."""
    try:
        info = os.stat(path)  # follows links: a link to /dev/zero is a device
    except OSError as exc:
        return exc.strerror or str(exc)
    if not stat.S_ISREG(info.st_mode):
        return "not a regular file (a FIFO, device, socket or a link to one)"
    if info.st_size > MAX_BYTES:
        return f"{info.st_size / 2**20:.0f} MB, larger than the {MAX_BYTES // 2**20} MB inspect reads"
    return None


def list_files(paths, out: list[str]) -> list[Path]:
    """The marker and force files of ``paths`` (files or folders), regular ones only;
    the skipped are said in ``out``. A named path that cannot be read is an error."""
    files: list[Path] = []
    for item in map(Path, paths):
        if item.is_dir() and not item.is_symlink():
            for path in sorted(p for p in item.rglob("*") if p.suffix.lower() in SUFFIXES):
                if path.is_dir():
                    continue
                why = _regular(path)
                if why:
                    out.append(f"skipped {path}: {why}")
                else:
                    files.append(path)
        elif os.path.lexists(item):
            why = None if item.is_dir() else _regular(item)
            if item.is_dir():
                why = "a symbolic link to a folder; give the folder itself"
            if why:
                raise ReaderError(f"{item}: {why}; inspect reads only regular files")
            files.append(item)
        else:
            raise FileNotFoundError(f"{item} does not exist")
    return files


def guess_pairs(trcs: list[Path], mots: list[Path], paired: dict[Path, Path | None],
                out: list[str]) -> dict[Path, Path | None]:
    """Pair the marker files left without a force file: the only one left, else the
    closest name in the same folder (or anywhere); each guess is said in ``out``."""
    used = {m for m in paired.values() if m is not None}
    for trc in trcs:
        if paired.get(trc) is not None:
            continue
        free = [m for m in mots if m not in used]
        if not free:
            continue
        alone = len(free) == 1 and sum(paired.get(t) is None for t in trcs) == 1
        near = [m for m in free if m.parent == trc.parent] or free
        scores = {m: difflib.SequenceMatcher(None, trc.stem.lower(), m.stem.lower()).ratio() for m in near}
        best = max(scores, key=scores.get)
        if alone or scores[best] >= 0.6:
            paired[trc] = best
            used.add(best)
            how = "the only force file left" if alone else f"the closest name ({scores[best]:.2f})"
            out.append(f"guess: {trc.name} paired with {best} ({how}; the names do not follow "
                       "'{stem}_grf.mot'): check that they are one trial")
    return paired


def judge_forefoot(roles: dict[str, str], positions: dict, scale: float, side: str,
                   out: list[str]) -> None:
    """A marker recognised as the second metatarsal head that lies beyond the first /
    fifth heads (or too far from the heel) is a toe tip: ``roles`` is changed and the
    guess said in ``out``."""
    name, heel = roles.get("second_met"), roles.get("heel")
    if name is None or heel is None or "toe" in roles:
        return
    def reach(marker):
        return float(np.nanmedian(np.linalg.norm(positions[marker] - positions[heel], axis=1))) * scale
    second = reach(name)
    head = next((r for r in ("first_met", "fifth_met") if r in roles), None)
    beyond = second - reach(roles[head]) if head else None
    if (head and beyond > TOE_BEYOND_HEADS[head]) or (head is None and second > TOE_FROM_HEEL):
        del roles["second_met"]
        roles["toe"] = name
        why = (f"{beyond:.3f} m beyond the metatarsal heads" if beyond is not None
               else f"{second:.3f} m from the heel, further than a metatarsal head")
        out.append(f"  guess: foot {side} marker {name} lies {why}: taken as the toe tip "
                   f"(feet.{side}.toe), not the second metatarsal head")


def nearest_foot(cop, time, info, scale: float) -> tuple[str, float] | None:
    """(foot, median distance [m]) of the foot whose markers (``info``: a marker file's
    description, its ``markers`` and recognised ``feet``, coordinates times ``scale`` in
    m) lie nearest the centres of pressure ``cop`` (L, 3) [m] at ``time`` (L,); None
    without samples or foot markers."""
    if len(cop) == 0:
        return None
    markers = info["markers"]
    distances = {}
    for side, roles in info["feet"].items():
        names = [roles[r] for r in ("heel", "second_met", "toe", "fifth_met", "first_met") if r in roles]
        if not names:
            continue
        centre = np.nanmean([markers.positions[n] for n in names], axis=0) * scale
        at = np.column_stack([np.interp(time, markers.time, centre[:, k]) for k in range(3)])
        distances[side] = float(np.nanmedian(np.linalg.norm(at - cop, axis=1)))
    if not distances:
        return None
    side = min(distances, key=distances.get)
    return side, distances[side]
