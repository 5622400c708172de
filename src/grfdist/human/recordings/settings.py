"""Naming and layout of a laboratory's recordings, in one settings object.

Every name that differs between laboratories lives here: the marker of each foot
landmark, the ``.mot`` column identifiers of each force plate, which plate carries
which foot, the axes of the laboratory frame and the marker units. The defaults
describe the OpenSim conversion of Schreiber & Moissenet (2019, Sci. Data 6:111);
:meth:`LabSettings.from_dict` builds the object from plain data (for example a YAML
mapping), so a recording from another laboratory loads without code changes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

from ..body.events import EVENT_METHODS
from ...errors import GrfdistError

__all__ = ["BODY_SIDE_ROLES", "BODY_TRUNK_ROLES", "FootMarkers", "LabSettings", "PlateColumns",
           "SettingsError", "WALKING_DIRECTIONS"]

#: values of :attr:`LabSettings.walking_direction` (axes of grfdist's z-up frame)
WALKING_DIRECTIONS = ("auto", "+x", "-x", "+y", "-y")


class SettingsError(GrfdistError, ValueError):
    """Invalid laboratory settings; the message names the field."""


#: foot landmark roles a FootMarkers entry may name (None: not recorded)
FOOT_ROLES = ("heel", "first_met", "second_met", "fifth_met", "toe",
              "lateral_malleolus", "medial_malleolus")


@dataclass(frozen=True)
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


@dataclass(frozen=True)
class PlateColumns:
    """``.mot`` column identifiers of one plate: force ``<force>x|y|z`` [N], centre of
    pressure ``<point>x|y|z`` [m], moment ``<torque>x|y|z`` [N m] (OpenSim stores the
    plate's free moment at the CoP there), and the foot (a key of
    :attr:`LabSettings.feet`) that stands on it."""

    force: str
    point: str
    torque: str
    foot: str


def _schreiber_foot(side: str) -> FootMarkers:
    return FootMarkers.with_prefix(f"{side}_", heel="FCC", first_met="FM1", second_met="FM2",
                                   fifth_met="FM5", lateral_malleolus="FAL",
                                   medial_malleolus="TAM")


#: landmark roles of the body-segment model (:mod:`grfdist.human.body.segments`): the trunk's
#: ``c7`` (7th cervical spinous process) and ``jugular_notch`` (suprasternal notch) ...
BODY_TRUNK_ROLES = ("c7", "jugular_notch")
#: ... and, per side (``left`` / ``right``): anterior / posterior superior iliac spines,
#: acromion, humeral epicondyles, radial / ulnar styloids, 2nd / 5th metacarpal heads,
#: femoral epicondyles, malleoli, calcaneus, 1st / 5th metatarsal heads
BODY_SIDE_ROLES = ("asis", "psis", "acromion", "elbow_lateral", "elbow_medial", "wrist_radial",
                   "wrist_ulnar", "mc2", "mc5", "knee_lateral", "knee_medial", "ankle_lateral",
                   "ankle_medial", "heel", "mt1", "mt5")


def _schreiber_body() -> dict:
    def side(p: str) -> dict:
        return {"asis": p + "IAS", "psis": p + "IPS", "acromion": p + "SAE",
                "elbow_lateral": p + "HLE", "elbow_medial": p + "HME", "wrist_radial": p + "RSP",
                "wrist_ulnar": p + "UHE", "mc2": p + "HM2", "mc5": p + "HM5",
                "knee_lateral": p + "FLE", "knee_medial": p + "FME", "ankle_lateral": p + "FAL",
                "ankle_medial": p + "TAM", "heel": p + "FCC", "mt1": p + "FM1", "mt5": p + "FM5"}
    return {"trunk": {"c7": "CV7", "jugular_notch": "SJN"}, "left": side("L_"), "right": side("R_")}


def _check_body_markers(body: Mapping) -> None:
    expected = {"trunk": BODY_TRUNK_ROLES, "left": BODY_SIDE_ROLES, "right": BODY_SIDE_ROLES}
    unknown = sorted(set(body) - set(expected))
    if unknown:
        raise SettingsError(f"body_markers: unknown part(s) {unknown}; parts: {sorted(expected)}")
    for part, roles in expected.items():
        names = body.get(part, {})
        if not isinstance(names, Mapping):
            raise SettingsError(f"body_markers[{part!r}] must map roles to marker names")
        bad = sorted(set(names) - set(roles))
        if bad:
            raise SettingsError(f"body_markers[{part!r}]: unknown role(s) {bad}; roles: {roles}")


@dataclass(frozen=True)
class LabSettings:
    """How to read one laboratory's trials.

    - ``feet``: foot name -> :class:`FootMarkers`; the names become the Problem's
      contact names (order kept).
    - ``plates``: the plates' columns and feet; ``None`` reads them from the trial's
      OpenSim ``_grf.xml`` (``force_identifier``, ``point_identifier``,
      ``torque_identifier``, ``applied_to_body``), mapping bodies with ``body_to_foot``.
    - ``frame``: the laboratory axes that become grfdist's x, y, z (z up), each
      ``"x"``, ``"-x"``, ``"y"``, ... ; OpenSim's Y-up frame (X forward, Z right)
      is ``("x", "-z", "y")``.
    - ``c3d_frame``: the same for the C3D files (this dataset's C3D lab frame is
      turned 180 degrees about the vertical from its OpenSim files: X backward,
      Y to the right, Z up, so ``("-x", "-y", "z")``).
    - ``marker_units``: length unit of the marker files (``mm``, ``cm``, ``m``); None
      (default) takes the file's ``Units`` (mm when the file gives none), a value
      overrides the file.
    - ``walking_direction``: ``auto`` (default: the pelvis's horizontal travel, or on
      a treadmill the opposite of the stance feet's motion), or ``+x``, ``-x``,
      ``+y``, ``-y`` in grfdist's z-up frame (after ``frame``). ``auto`` warns when
      the pelvis travels less than 0.3 m overground.
    - ``treadmill``: None (overground) or ``{belt_speed: auto}`` /
      ``{belt_speed: 1.2}`` [m/s]: gait events are detected on markers moved by the
      belt's travel ``v t`` along the walking direction (as if walking overground);
      foot geometry and the Problem use the recorded markers. ``auto`` is the stance
      feet's backward speed (:mod:`grfdist.human.body.treadmill`).
    - ``max_marker_gap`` [s]: the longest marker gap (frames where a foot or pelvis
      marker is not seen, filled by the cubic spline) allowed inside a scored
      window; a longer gap excludes the window with the reason. 0.1 s (10 frames at
      100 Hz) is the usual limit of spline gap filling in gait labs.
    - ``foot_length_range`` [m]: plausible foot lengths (heel to toe tip); a foot
      outside it excludes the trial (wrong units or marker names).
    - ``mass_tolerance``: the body weight ``m g`` must match the plates' mean total
      vertical force over the single-support samples of the scored windows within
      this fraction, else the trial is excluded (wrong mass or force units).
    - ``pelvis_markers``: markers whose mean is the pelvis centre (gait events).
    - ``ground_height``: height [m, z-up frame] of the walkway surface, where the
      soles are placed (the plates of this dataset report their CoPs at -2 mm).
    - ``heel_strike_method`` / ``toe_off_method``: gait-event detection from the
      markers, each one of :data:`grfdist.human.body.events.EVENT_METHODS` (see
      :mod:`grfdist.human.body.events` for the methods and why the defaults).
    - ``heel_strike_speed``: heel speed [m/s] below which a Zeni heel strike is moved
      to after the heel's forward-most instant (:mod:`grfdist.human.body.events`); None
      (default) keeps Zeni et al.'s forward-most instant. 0.3 reproduces the earlier
      default, which was calibrated on the plates of the Schreiber & Moissenet trials.
    - ``toe_extension``: toe length beyond the metatarsal heads as a fraction of the
      heel-to-metatarsal distance (used when no toe marker exists).
    - ``body_markers``: the body-segment model's landmarks (``data.demand: markers``,
      :mod:`grfdist.human.body.segments`): ``{"trunk": {role: marker}, "left": {...},
      "right": {...}}`` with the roles :data:`BODY_TRUNK_ROLES` and
      :data:`BODY_SIDE_ROLES`. In :meth:`from_dict` the roles given replace this
      dataset's defaults one by one; a role set to None is not recorded.
    - ``marker_cutoff``: cut-off [Hz] of the zero-lag Butterworth low-pass applied to
      the markers before the segment model differentiates them (default 6 Hz).
    - ``marker_lead``: time [s] by which the marker recording leads the plates'
      clock; the body demand at plate time t is the markers' at t - marker_lead
      (default 0: the files' own time stamps). ``auto`` estimates it per trial from
      the signals (:mod:`grfdist.human.body.synchrony`: the lead that best aligns the
      CoM's vertical acceleration with the plates' total vertical force over the
      plate-covered samples; the plates serve as the clock reference, never their
      per-foot signals), searched within +-``marker_lead_bound`` [s] (default
      0.05), the bound a given lead must lie within too; a best correlation below
      ``marker_lead_min_correlation`` (default 0.9) or a best lead on the bound
      excludes the trial with the reason, and so does a lead that takes a scored
      window beyond the markers' time span. ``subject`` gives each trial the mean of
      the ``auto`` leads of the *same subject's other* trials (a clock calibrated once
      per session, as a laboratory would; the scored trial's own plates are not used):
      a trial whose subject has no other trial with a lead is excluded with the reason.
    """

    feet: Mapping[str, FootMarkers] = field(default_factory=lambda: {
        "L": _schreiber_foot("L"), "R": _schreiber_foot("R")})
    plates: tuple[PlateColumns, ...] | None = None
    body_to_foot: Mapping[str, str] = field(default_factory=lambda: {"calcn_l": "L", "calcn_r": "R"})
    frame: tuple[str, str, str] = ("x", "-z", "y")
    c3d_frame: tuple[str, str, str] = ("-x", "-y", "z")
    marker_units: str | None = None
    walking_direction: str = "auto"
    treadmill: Mapping[str, Any] | None = None
    max_marker_gap: float = 0.1
    foot_length_range: tuple[float, float] = (0.1, 0.4)
    mass_tolerance: float = 0.25
    pelvis_markers: tuple[str, ...] = ("L_IAS", "R_IAS", "L_IPS", "R_IPS")
    ground_height: float = 0.0
    toe_extension: float = 0.35
    heel_strike_method: str = "zeni"
    toe_off_method: str = "acceleration"
    heel_strike_speed: float | None = None
    body_markers: Mapping[str, Mapping[str, str | None]] = field(default_factory=_schreiber_body)
    marker_cutoff: float = 6.0
    marker_lead: float | str = 0.0
    marker_lead_bound: float = 0.05
    marker_lead_min_correlation: float = 0.9

    def __post_init__(self):
        if len(self.feet) != 2:
            raise SettingsError(f"feet must name exactly two feet, got {list(self.feet)}")
        for name, markers in self.feet.items():
            if not isinstance(markers, FootMarkers):
                raise SettingsError(f"feet[{name!r}] must be FootMarkers, got {type(markers).__name__}")
            if markers.heel is None and markers.lateral_malleolus is None:
                raise SettingsError(f"feet[{name!r}] needs at least a heel or an ankle marker")
        if self.plates is not None:
            for plate in self.plates:
                if plate.foot not in self.feet:
                    raise SettingsError(f"plates: foot {plate.foot!r} of plate {plate.force!r} is "
                                        f"not one of feet {list(self.feet)}")
        for key in ("heel_strike_method", "toe_off_method"):
            if getattr(self, key) not in EVENT_METHODS:
                raise SettingsError(f"{key} must be one of {EVENT_METHODS}, "
                                    f"got {getattr(self, key)!r}")
        if self.heel_strike_speed is not None:
            if self.heel_strike_method != "zeni":
                raise SettingsError("heel_strike_speed refines the 'zeni' heel strike only; "
                                    f"heel_strike_method is {self.heel_strike_method!r}")
            if not self.heel_strike_speed > 0:
                raise SettingsError(f"heel_strike_speed must be a positive speed [m/s] or "
                                    f"None, got {self.heel_strike_speed}")
        if self.marker_units is not None and str(self.marker_units).lower() not in ("mm", "cm", "m"):
            raise SettingsError(f"marker_units must be mm, cm, m or None (the file's), "
                                f"got {self.marker_units!r}")
        if self.walking_direction not in WALKING_DIRECTIONS:
            raise SettingsError(f"walking_direction must be one of {WALKING_DIRECTIONS}, "
                                f"got {self.walking_direction!r}")
        if self.treadmill is not None:
            if not isinstance(self.treadmill, Mapping) or set(self.treadmill) != {"belt_speed"}:
                raise SettingsError("treadmill must be null or {belt_speed: auto} / "
                                    f"{{belt_speed: <m/s>}}, got {self.treadmill!r}")
            speed = self.treadmill["belt_speed"]
            if speed != "auto" and not (isinstance(speed, (int, float)) and speed > 0):
                raise SettingsError(f"treadmill.belt_speed must be 'auto' or a positive speed "
                                    f"[m/s], got {speed!r}")
        if not self.max_marker_gap >= 0:
            raise SettingsError(f"max_marker_gap must be >= 0 s, got {self.max_marker_gap}")
        low, high = self.foot_length_range
        if not 0 < low < high:
            raise SettingsError(f"foot_length_range must be [low, high] m with 0 < low < high, "
                                f"got {self.foot_length_range}")
        if not 0 < self.mass_tolerance:
            raise SettingsError(f"mass_tolerance must be a positive fraction, got {self.mass_tolerance}")
        _check_body_markers(self.body_markers)
        lead = self.marker_lead
        is_time = isinstance(lead, (int, float)) and not isinstance(lead, bool) and math.isfinite(lead)
        if not (is_time or lead in ("auto", "subject")):
            raise SettingsError(f"marker_lead must be a finite time [s], 'auto' or 'subject', "
                                f"got {lead!r}")
        bound = self.marker_lead_bound
        if not (isinstance(bound, (int, float)) and math.isfinite(bound) and 0.001 <= bound <= 1.0):
            raise SettingsError(f"marker_lead_bound must be a time in [0.001, 1] s, got {bound!r}")
        if is_time and abs(lead) > bound:
            raise SettingsError(f"marker_lead {lead!r} s lies beyond +-marker_lead_bound {bound} s; "
                                "raise marker_lead_bound if the clocks truly differ by that much")
        r_min = self.marker_lead_min_correlation
        if not (isinstance(r_min, (int, float)) and -1.0 <= r_min <= 1.0):
            raise SettingsError(f"marker_lead_min_correlation must be a correlation in [-1, 1], "
                                f"got {r_min!r}")
        if not self.marker_cutoff > 0:
            raise SettingsError(f"marker_cutoff must be a positive frequency [Hz], got {self.marker_cutoff}")
        if not 0.0 <= self.toe_extension <= 1.0:
            raise SettingsError(f"toe_extension must be a fraction in [0, 1], got {self.toe_extension}")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "LabSettings":
        """Settings from plain data: ``feet`` maps names to role -> marker dicts,
        ``plates`` is a list of dicts with keys force, point, torque, foot; other keys
        are the dataclass fields. Missing keys keep this dataset's defaults."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SettingsError(f"unknown settings key(s) {unknown}; known: {sorted(known)}")
        kwargs: dict[str, Any] = {}
        for key, value in data.items():
            if key == "feet":
                try:
                    value = {str(k): FootMarkers(**dict(v)) for k, v in value.items()}
                except TypeError as exc:
                    raise SettingsError(f"feet: {exc}; roles: {FOOT_ROLES}") from None
            elif key == "plates" and value is not None:
                try:
                    value = tuple(PlateColumns(**dict(p)) for p in value)
                except TypeError as exc:
                    raise SettingsError(f"plates: {exc}") from None
            elif key == "body_markers":
                if not isinstance(value, Mapping):
                    raise SettingsError("body_markers must map 'trunk', 'left', 'right' to roles")
                default = _schreiber_body()
                _check_body_markers(value)
                value = {part: {**default[part], **dict(value.get(part) or {})} for part in default}
            elif key in ("frame", "c3d_frame", "pelvis_markers", "foot_length_range"):
                value = tuple(value)
            kwargs[key] = value
        return cls(**kwargs)

    def replace(self, **changes) -> "LabSettings":
        return replace(self, **changes)
