"""Naming and layout of a laboratory's recordings, in one settings object.

Every name that differs between laboratories lives here: the marker of each foot
landmark, the ``.mot`` column identifiers of each force plate, which plate carries
which foot, the axes of the laboratory frame and the marker units. A laboratory's
names come from a preset, a YAML file shipped in ``presets/`` (the default,
``schreiber2019``, describes the OpenSim conversion of Schreiber & Moissenet, 2019,
Sci. Data 6:111); the values given override the preset's. :class:`LabSettings` is a
pydantic model: ``data.settings`` of a configuration is validated into it (each field
typed and bounded, unknown keys refused), and :meth:`LabSettings.from_dict` builds it
from plain data, so a recording from another laboratory loads without code changes.
All times are in seconds.
"""

from __future__ import annotations

import math
from typing import Any, Literal, Mapping

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..body.events import EVENT_METHODS
from ..body.medial_widths import MedialWidths
from .lab_frames import frame_matrix
from .lab_presets import DEFAULT_PRESET, SettingsError, did_you_mean, over_preset, preset_names, \
    read_preset, unknown_preset
from .marker_roles import (BODY_SIDE_ROLES, BODY_TRUNK_ROLES, FOOT_ROLES, FootMarkers, PlateColumns,
                           check_body_markers)

__all__ = ["BODY_SIDE_ROLES", "BODY_TRUNK_ROLES", "DEFAULT_PRESET", "FOOT_ROLES", "FootMarkers",
           "LabSettings", "MedialWidths", "PlateColumns", "SettingsError", "WALKING_DIRECTIONS",
           "preset_names", "read_preset"]

#: values of :attr:`LabSettings.walking_direction` (axes of grfdist's z-up frame)
WALKING_DIRECTIONS = ("auto", "+x", "-x", "+y", "-y")
MIN_MARKER_CUTOFF = 1.0  #: the lowest ``marker_cutoff`` [Hz]: walking's steps are at ~2 Hz


def _is_branch(part) -> bool:
    """pydantic's names of union branches and validators in an error location."""
    return isinstance(part, str) and (part.startswith(("literal[", "function-", "tuple[", "list["))
                                      or part in ("float", "int", "str", "bool"))


def _one_line(exc: ValidationError) -> str:
    """The first error of a LabSettings validation as one line naming the field."""
    errors = exc.errors()
    err = errors[0]
    loc = ".".join(str(p) for p in err["loc"] if not _is_branch(p))
    more = f" (+{len(errors) - 1} more)" if len(errors) > 1 else ""
    if err["type"] in ("extra_forbidden", "unexpected_keyword_argument"):
        known = {"feet": FOOT_ROLES, "plates": PlateColumns.__dataclass_fields__,
                 "medial_widths": MedialWidths.model_fields}.get(
            err["loc"][0], ()) if len(err["loc"]) > 1 else LabSettings.model_fields
        return (f"unknown settings key {loc!r}{did_you_mean(err['loc'][-1], known)}{more} "
                f"(valid keys here: {', '.join(known)})")
    if err["type"] == "missing":
        return f"missing settings key {loc!r}{more}"
    got = err.get("input")
    message = err["msg"].removeprefix("Value error, ")
    said = isinstance(got, str) and repr(got) in message
    shown = "" if isinstance(got, (dict, list, tuple)) or said else f" (got {got!r})"
    return f"{loc + ': ' if loc else ''}{message}{shown}{more}"


class _OneLineErrors(type(BaseModel)):
    """Constructing ``LabSettings(...)`` in code raises :class:`SettingsError` (one line
    naming the field); validation inside a configuration keeps pydantic's located
    errors (it does not pass through here)."""

    def __call__(cls, *args, **kwargs):
        try:
            return super().__call__(*args, **kwargs)
        except ValidationError as exc:
            raise SettingsError(_one_line(exc)) from None


class LabSettings(BaseModel, metaclass=_OneLineErrors):
    """How to read one laboratory's trials (``data.settings`` of a configuration).

    - ``preset``: the shipped laboratory preset (:func:`preset_names`, YAML files in
      ``presets/``) whose values fill every field not given; default
      :data:`DEFAULT_PRESET`. None: no preset, every laboratory-specific field (feet,
      frame, c3d_frame, pelvis_markers, body_markers: they have no defaults here)
      must be given.
    - ``feet``: foot name -> :class:`FootMarkers`; the names become the Problem's
      contact names (order kept).
    - ``plates``: the plates' columns and feet; ``None`` reads them from the trial's
      OpenSim ``_grf.xml`` (``force_identifier``, ``point_identifier``,
      ``torque_identifier``, ``applied_to_body``), mapping bodies with ``body_to_foot``,
      and acts as ``auto`` for a trial without that file;
      ``auto`` takes the columns from the ``_grf.xml`` or the force file's column groups
      and puts each plate under the foot its centre of pressure lies under (reported).
    - ``frame``: the laboratory axes that become grfdist's x, y, z (z up), each
      ``"x"``, ``"-x"``, ``"y"``, ... ; OpenSim's Y-up frame (X forward, Z right)
      is ``("x", "-z", "y")``.
    - ``c3d_frame``: the same for the C3D files (this dataset's C3D lab frame is
      Z up, ``("-x", "-y", "z")`` makes x the walking direction of the trials walking
      along its -X, 7 of 12, whose OpenSim files are it turned 180 degrees about the
      vertical; the OpenSim conversion turned each trial to walk along +X, so the others'
      are not turned. Only the vertical axis matters to a validation, which finds the
      walking direction itself).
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
      soles are placed (the plates of this dataset report their CoPs at -2 mm), or
      ``auto``: the median height of the plates' centres of pressure while they carry
      load, per trial. A trial whose plates' surface lies more than
      ``MAX_GROUND_OFFSET`` (2 cm) from a given height is refused (a laboratory frame
      whose origin is not on the floor).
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
      :data:`BODY_SIDE_ROLES`. The roles given replace the preset's one by one; a
      role set to None is not recorded.
    - ``marker_cutoff``: cut-off [Hz] of the zero-lag Butterworth low-pass applied to
      the markers before the segment model differentiates them (default 6 Hz; at
      least 1 Hz: a lower one filters away walking's steps, at about 2 Hz).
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
    - ``medial_widths``: the width ratios that place a knee, ankle or elbow centre whose
      medial marker is not recorded (:class:`~grfdist.human.body.medial_widths.MedialWidths`:
      ``ankle_to_knee``, ``knee_to_pelvis``, ``elbow_to_wrist``, each in [0.2, 3]);
      the keys given replace the preset's one by one, the defaults are the shared
      laboratory's medians.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    preset: str | None = DEFAULT_PRESET
    feet: dict[str, FootMarkers]
    plates: tuple[PlateColumns, ...] | Literal["auto"] | None = None
    body_to_foot: dict[str, str] = Field(default_factory=dict)
    frame: tuple[str, str, str]
    c3d_frame: tuple[str, str, str]
    marker_units: str | None = None
    walking_direction: Literal[WALKING_DIRECTIONS] = "auto"
    treadmill: dict[str, Any] | None = None
    max_marker_gap: float = Field(0.1, ge=0.0)  # s (inf: no limit)
    foot_length_range: tuple[float, float] = (0.1, 0.4)  # m
    mass_tolerance: float = Field(0.25, gt=0.0, le=1.0)
    pelvis_markers: tuple[str, ...]
    ground_height: float | Literal["auto"] = 0.0  # m
    toe_extension: float = Field(0.35, ge=0.0, le=1.0)
    heel_strike_method: Literal[EVENT_METHODS] = "zeni"
    toe_off_method: Literal[EVENT_METHODS] = "acceleration"
    heel_strike_speed: float | None = Field(None, gt=0.0, allow_inf_nan=False)  # m/s
    body_markers: dict[str, dict[str, str | None]]
    marker_cutoff: float = Field(6.0, ge=MIN_MARKER_CUTOFF, allow_inf_nan=False)  # Hz
    marker_lead: float | Literal["auto", "subject"] = 0.0  # s
    marker_lead_bound: float = Field(0.05, ge=0.001, le=1.0)  # s
    marker_lead_min_correlation: float = Field(0.9, ge=-1.0, le=1.0)
    medial_widths: MedialWidths = Field(default_factory=MedialWidths)

    @model_validator(mode="before")
    @classmethod
    def _fill_from_preset(cls, values):
        return over_preset(values) if isinstance(values, Mapping) else values

    @field_validator("max_marker_gap", "mass_tolerance", "ground_height", "toe_extension",
                     "heel_strike_speed", "marker_cutoff", "marker_lead_bound",
                     "marker_lead_min_correlation", mode="before")
    @classmethod
    def _not_a_boolean(cls, value):
        if isinstance(value, bool):
            raise ValueError("expected a number, got a boolean")
        return value

    @field_validator("preset")
    @classmethod
    def _shipped(cls, name):
        if name is not None and name not in preset_names():
            raise ValueError(unknown_preset(name))
        return name

    @field_validator("feet")
    @classmethod
    def _two_feet(cls, feet):
        if len(feet) != 2:
            raise ValueError(f"must name exactly two feet, got {list(feet)}")
        for name, markers in feet.items():
            if markers.heel is None and markers.lateral_malleolus is None:
                raise ValueError(f"foot {name!r} needs at least a heel or an ankle "
                                 "(lateral_malleolus) marker")
        return feet

    @field_validator("frame", "c3d_frame", mode="before")
    @classmethod
    def _three_axes(cls, axes):
        if isinstance(axes, (list, tuple)) and len(axes) != 3:
            raise ValueError(f"must name three axes such as [x, -z, y], got {len(axes)}")
        return axes

    @field_validator("frame", "c3d_frame")
    @classmethod
    def _a_rotation(cls, axes):
        try:
            frame_matrix(axes)
        except ValueError as exc:
            raise ValueError(str(exc)) from None
        return axes

    @field_validator("marker_units")
    @classmethod
    def _a_length_unit(cls, units):
        if units is not None and units.lower() not in ("mm", "cm", "m"):
            raise ValueError("must be mm, cm, m or null (the file's)")
        return units

    @field_validator("treadmill")
    @classmethod
    def _a_belt(cls, treadmill):
        if treadmill is None:
            return None
        unknown = [key for key in treadmill if key != "belt_speed"]
        if unknown:
            raise ValueError(f"unknown key {unknown[0]!r}{did_you_mean(unknown[0], ['belt_speed'])}; "
                             "treadmill is null or {belt_speed: auto} / {belt_speed: <m/s>}")
        if "belt_speed" not in treadmill:
            raise ValueError("treadmill needs belt_speed: auto or a speed [m/s]")
        speed = treadmill["belt_speed"]
        is_speed = (isinstance(speed, (int, float)) and not isinstance(speed, bool)
                    and math.isfinite(speed) and speed > 0)
        if not (speed == "auto" or is_speed):
            raise ValueError(f"treadmill.belt_speed must be 'auto' or a positive speed [m/s], "
                             f"got {speed!r}")
        return treadmill

    @field_validator("ground_height")
    @classmethod
    def _a_height(cls, height):
        if height != "auto" and not math.isfinite(height):
            raise ValueError("must be a finite height [m] or auto")
        return height

    @field_validator("foot_length_range")
    @classmethod
    def _increasing_lengths(cls, lengths):
        low, high = lengths
        if not (math.isfinite(high) and 0 < low < high):
            raise ValueError("must be [low, high] m with 0 < low < high")
        return lengths

    @field_validator("body_markers")
    @classmethod
    def _known_roles(cls, body):
        check_body_markers(body)
        return body

    @field_validator("marker_lead", mode="before")
    @classmethod
    def _a_lead(cls, lead):
        is_time = (isinstance(lead, (int, float)) and not isinstance(lead, bool)
                   and math.isfinite(lead))
        if not (is_time or lead in ("auto", "subject")):
            raise ValueError("must be a finite time [s], 'auto' or 'subject'")
        return lead

    @model_validator(mode="after")
    def _consistent(self):
        if self.plates not in (None, "auto"):
            for plate in self.plates:
                if plate.foot not in self.feet:
                    raise ValueError(f"plates: foot {plate.foot!r} of plate {plate.force!r} is "
                                     f"not one of feet {list(self.feet)}")
        owner: dict[str, str] = {}
        for foot, roles in self.feet.items():
            for marker in {m for m in roles.as_dict().values() if m is not None}:
                if owner.setdefault(marker, foot) != foot:
                    raise ValueError(f"feet: marker {marker!r} is given to both foot "
                                     f"{owner[marker]!r} and foot {foot!r}; each foot needs its own markers")
        if self.heel_strike_speed is not None and self.heel_strike_method != "zeni":
            raise ValueError("heel_strike_speed refines the 'zeni' heel strike only; "
                             f"heel_strike_method is {self.heel_strike_method!r}")
        lead, bound = self.marker_lead, self.marker_lead_bound
        if not isinstance(lead, str) and abs(lead) > bound:
            raise ValueError(f"marker_lead {lead!r} s lies beyond +-marker_lead_bound {bound} s; "
                             "raise marker_lead_bound if the clocks truly differ by that much")
        return self

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "LabSettings":
        """Settings from plain data (for example a YAML mapping): ``feet`` maps names to
        role -> marker dicts, ``plates`` is a list of dicts with keys force, point,
        torque, foot; other keys are the fields. Missing keys keep the preset's values
        (``preset``, default :data:`DEFAULT_PRESET`), then the fields' defaults."""
        if not isinstance(data, Mapping):
            raise SettingsError(f"settings must be a mapping of keys, got {type(data).__name__}")
        try:
            return cls.model_validate(dict(data))
        except ValidationError as exc:
            raise SettingsError(_one_line(exc)) from None

    def replace(self, **changes) -> "LabSettings":
        """A validated copy with ``changes``."""
        return type(self)(**{**{name: getattr(self, name) for name in type(self).model_fields},
                             **changes})
