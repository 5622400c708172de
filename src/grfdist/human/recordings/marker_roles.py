"""Marker and column names of a laboratory's recordings: the landmark roles of each foot
(:class:`FootMarkers`), the force-file columns of each plate (:class:`PlateColumns`) and
the roles of the body-segment model (:data:`BODY_TRUNK_ROLES`, :data:`BODY_SIDE_ROLES`),
as used by :class:`~grfdist.human.recordings.settings.LabSettings`."""

from __future__ import annotations

from typing import Mapping

from pydantic import ConfigDict
from pydantic.dataclasses import dataclass

from .lab_presets import SettingsError, did_you_mean

__all__ = ["BODY_SIDE_ROLES", "BODY_TRUNK_ROLES", "FOOT_ROLES", "FootMarkers", "PlateColumns",
           "check_body_markers"]

#: foot landmark roles a FootMarkers entry may name (None: not recorded)
FOOT_ROLES = ("heel", "first_met", "second_met", "fifth_met", "toe",
              "lateral_malleolus", "medial_malleolus")

_FORBID = ConfigDict(extra="forbid")


@dataclass(frozen=True, config=_FORBID)
class FootMarkers:
    """Marker names of one foot's landmarks (None where the laboratory has none).

    ``heel``: posterior calcaneus; ``first_met`` / ``second_met`` / ``fifth_met``:
    metatarsal heads; ``toe``: toe tip; ``lateral_malleolus`` / ``medial_malleolus``.
    """

    heel: str | None = None
    first_met: str | None = None
    second_met: str | None = None
    fifth_met: str | None = None
    toe: str | None = None
    lateral_malleolus: str | None = None
    medial_malleolus: str | None = None

    @classmethod
    def with_prefix(cls, prefix: str, **names: str | None) -> "FootMarkers":
        """Markers named ``prefix + name`` for every role given in ``names``."""
        unknown = sorted(set(names) - set(FOOT_ROLES))
        if unknown:
            raise SettingsError(f"unknown foot marker role(s) {unknown}; roles: {FOOT_ROLES}")
        return cls(**{role: None if name is None else prefix + name for role, name in names.items()})

    def as_dict(self) -> dict[str, str | None]:
        return {role: getattr(self, role) for role in FOOT_ROLES}


@dataclass(frozen=True, config=_FORBID)
class PlateColumns:
    """``.mot`` column identifiers of one plate: force ``<force>x|y|z`` [N], centre of
    pressure ``<point>x|y|z`` [m], moment ``<torque>x|y|z`` [N m] (OpenSim stores the
    plate's free moment at the CoP there), and the foot (a key of
    :attr:`LabSettings.feet`) that stands on it."""

    force: str
    point: str
    torque: str
    foot: str


#: landmark roles of the body-segment model (:mod:`grfdist.human.body.segments`): the trunk's
#: ``c7`` (7th cervical spinous process) and ``jugular_notch`` (suprasternal notch) ...
BODY_TRUNK_ROLES = ("c7", "jugular_notch")
#: ... and, per side (``left`` / ``right``): anterior / posterior superior iliac spines,
#: acromion, humeral epicondyles, radial / ulnar styloids, 2nd / 5th metacarpal heads,
#: femoral epicondyles, malleoli, calcaneus, 1st / 5th metatarsal heads
BODY_SIDE_ROLES = ("asis", "psis", "acromion", "elbow_lateral", "elbow_medial", "wrist_radial",
                   "wrist_ulnar", "mc2", "mc5", "knee_lateral", "knee_medial", "ankle_lateral",
                   "ankle_medial", "heel", "mt1", "mt5")

_BODY_PARTS = {"trunk": BODY_TRUNK_ROLES, "left": BODY_SIDE_ROLES, "right": BODY_SIDE_ROLES}


def check_body_markers(body: Mapping) -> None:
    """Raise ValueError naming the first unknown part or role of a ``body_markers`` mapping."""
    for part in body:
        if part not in _BODY_PARTS:
            raise ValueError(f"unknown part {part!r}{did_you_mean(part, _BODY_PARTS)} "
                             f"(parts: {', '.join(_BODY_PARTS)})")
    for part, roles in _BODY_PARTS.items():
        for role in body.get(part, {}):
            if role not in roles:
                raise ValueError(f"{part}: unknown role {role!r}{did_you_mean(role, roles)} "
                                 f"(roles: {', '.join(roles)})")
