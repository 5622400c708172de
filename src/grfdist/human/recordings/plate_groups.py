"""The plates of a force file, from its column names: groups ``<prefix>x|y|z`` sorted
into force, point and torque by the prefix's last name token, paired by the rest of the
prefix (``ground_force_1_v`` / ``_p`` / ``_m``, ``FP1_Force`` / ``FP1_COP`` /
``FP1_Moment``...)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field

__all__ = ["Plate", "plate_groups"]

_KIND = {"force": ("v", "f", "force", "grf"), "point": ("p", "cop", "point"),
         "torque": ("m", "t", "torque", "moment")}


@dataclass
class Plate:
    """Column prefixes of one plate (``force``, ``point``, ``torque``: each
    ``<prefix>x|y|z``) and what inspecting it found."""

    key: str
    force: str | None = None
    point: str | None = None
    torque: str | None = None
    foot: str | None = None
    why: str = ""
    loads: dict = field(default_factory=dict)


def plate_groups(columns) -> list[Plate]:
    """The plates of a force file's columns: groups ``<prefix>x|y|z``, each a force,
    point or torque by its last name token (``v``/``force``, ``p``/``cop``,
    ``m``/``torque``/``moment``), paired by the rest of the prefix."""
    columns = list(columns)
    prefixes = sorted({c[:-1] for c in columns if c[-1:].lower() in "xyz" and
                       all(c[:-1] + a in columns for a in "xyz")},
                      key=lambda prefix: columns.index(prefix + "x"))
    plates: dict[str, Plate] = {}
    for prefix in prefixes:
        tokens = [t for t in re.split(r"[_.\s]+", prefix.lower()) if t]
        kind = next((k for k, words in _KIND.items() if tokens and tokens[-1] in words), None)
        if kind is None and any(t in ("torque", "moment") for t in tokens):
            kind = "torque"
        if kind is None:
            continue
        rest = [t for t in tokens if t not in ("v", "p", "m", "f", "t", "cop", "point", "torque",
                                               "moment", "force", "grf")]
        key = "_".join(rest) or "plate"
        plate = plates.setdefault(key, Plate(key))
        if getattr(plate, kind) is None:
            setattr(plate, kind, prefix)
    return [p for p in plates.values() if p.force and p.point and p.torque]
