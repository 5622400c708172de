"""A recorded walking trial as a grfdist :class:`~grfdist.problem.Problem`, with the
measured per-foot wrenches to compare against.

Demand: the sum of all plates' wrenches in grfdist's frame,
``F = sum_i f_i`` [N] and ``M_O = sum_i (p_i x f_i + tau_i)`` [N m] with ``p_i`` the
plate's CoP and ``tau_i`` its free moment (at the CoP).

Contacts: the two feet, geometry from markers only (:mod:`grfdist.human.body.feet`);
support from kinematic gait events (:mod:`grfdist.human.body.events`, methods
``settings.heel_strike_method`` and ``settings.toe_off_method``), or, in the
*oracle* mode ``support="plates"`` (reported separately), from the plates
(foot in support while its plates carry more than ``threshold`` N).

Resampling: markers (100 Hz here) are interpolated with a cubic spline to the plate
samples (1000 Hz); plate samples outside the marker time span are dropped. The
plates are not filtered or decimated. Marker gaps (frames not seen) are filled by
the same spline and recorded (:class:`MarkerGap`) so that a window with a gap longer
than ``settings.max_marker_gap`` can be left out.

Checks of :func:`load_trial` / :func:`build_trial` (a :class:`TrialError` naming the
file and the setting): each foot on at least one plate, the feet's heel and forefoot
markers in the file, each foot's length within ``settings.foot_length_range``; and that the
files fit together (:mod:`.consistency`: plates under their feet, feet on their sides,
the force file's loading at the trial's stances, no force beyond 10 body weights). On a
treadmill (``settings.treadmill``) the events come from markers moved by the belt's
travel (:mod:`grfdist.human.body.treadmill`).

Windows of the Problems (a kinematic double support with the single supports next
to it, cut to a loaded total; the oracle window): :mod:`.windows`.

The measured per-foot wrench (sum of the foot's plates; CoP where its horizontal
moment vanishes on the plate surface) is kept for scoring only (:mod:`.plates`).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...problem import Problem
from ..body.events import support_from_events
from ..body.feet import FootGeometry, foot_geometry
from ..recordings.readers import MarkerData, read_mot, read_trc
from ..recordings.trial_files import FORCES_PATTERN
from ..recordings.trial_files import forces_path as _forces_path
from ..recordings.trial_files import plate_columns as _plate_columns
from ..recordings.trial_files import plates_auto, plates_per_foot
from ..recordings.settings import LabSettings, PlateColumns
from ...errors import GrfdistError
from .consistency import check_trial, check_up
from .plates import (MeasuredFeet, demand_wrench, feet_of_plates, measured_feet, plate_surface, plate_wrenches,
                     within_markers)
from .trial_markers import MarkerGap, check_foot_markers, event_forefoot, gait_events, marker_gaps, sample_marker
from .windows import WINDOW_CHOICES, Window, longest_run, owned_plate_samples, runs, scored_windows, support_span

__all__ = ["FORCES_PATTERN", "MarkerGap", "MeasuredFeet", "Trial", "TrialError", "WINDOW_CHOICES",
           "Window", "build_trial", "forces_path", "load_trial", "marker_gaps", "plate_columns"]

#: friction coefficient given to both feet (shoe on a force plate); strategies that
#: use friction only flag or bound with it
FRICTION = 0.8


class TrialError(GrfdistError, ValueError):
    """A trial that cannot be turned into a Problem; the message says which part."""


@dataclass
class Trial:
    """One trial at the plate rate: ``time`` (T,) s, demand ``force``/``moment``
    (T, 3), ``measured`` per-foot wrenches, foot ``geometry``, kinematic ``events``."""

    name: str
    subject: str
    time: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    measured: MeasuredFeet
    geometry: dict
    events: list
    mass: float | None
    feet: tuple[str, ...]
    threshold: float = 20.0
    gravity: float = 9.81
    notes: list = field(default_factory=list)
    gaps: list = field(default_factory=list)
    direction: np.ndarray | None = None
    belt_speed: float = 0.0
    condition: str | None = None
    source: Path | None = None  # the marker file (None: built from data in memory)
    ground_height: float = 0.0  # m, the plane of the soles
    plate_surface: float = float("nan")  # m, the plates' median loaded CoP height

    @property
    def plate_loaded(self) -> np.ndarray:
        """(T, N) foot's plates carry more than ``threshold`` N vertically."""
        return self.measured.forces[..., 2] > self.threshold

    @property
    def measured_double_support(self) -> np.ndarray:
        """(T,) both feet's plates above ``threshold`` (the scoring window)."""
        return self.plate_loaded.all(axis=1)

    def kinematic_support(self, margin: float = 0.0) -> np.ndarray:
        """(T, N) support from the kinematic events over the whole trial, each stance
        widened by ``margin`` seconds at both ends (heel strike earlier, toe off later)."""
        support = support_from_events(self.time, self.events, self.feet)
        if margin < 0:
            raise TrialError(f"margin must be >= 0 s, got {margin}")
        if margin == 0:
            return support
        widened = support.copy()
        for k in range(support.shape[1]):
            for start, stop in runs(support[:, k]):
                t0, t1 = self.time[start] - margin, self.time[stop - 1] + margin
                widened[(self.time >= t0) & (self.time <= t1), k] = True
        return widened

    def window(self, support: str = "kinematic", margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(index (S,), support (S, N)) of the Problem's samples around the kinematic
        double support with the highest mean total vertical force (``windows='best'``),
        or the oracle window; see :mod:`.windows`. ``margin`` [s] widens the
        kinematic stances (:meth:`kinematic_support`)."""
        if support == "plates":
            return self._oracle_window()
        kin, runs = self._double_supports(support, margin)
        if not runs:
            raise TrialError(f"trial {self.name}: the kinematic events give no double support"
                             f"{self._event_hint()}")
        best = max(runs, key=lambda r: self.force[r[0]:r[1], 2].mean())
        return self._span(kin, *best)

    def windows(self, support: str = "kinematic", margin: float = 0.0,
                which: str = "all") -> tuple[list[Window], list[str]]:
        """(windows, skipped): the kinematic double supports with their single
        supports that own a plate double support (``which='all'``), or only the one of
        them with the highest mean total vertical force (``'best'``).

        Each run of samples where both feet's plates are loaded belongs to the
        kinematic double support that overlaps it most (then: whose window holds most
        of it), so that no sample is scored twice; a window scores the samples of the
        runs it owns (:attr:`Window.scored`). Skipped, with the reason: double supports
        cut by the recording's start or end (their plate samples are not scored), and
        those that own no plate double support (a foot off the plates, or the plate
        double support belongs to another one). The oracle support (``'plates'``) has
        one window."""
        if which not in WINDOW_CHOICES:
            raise TrialError(f"windows must be one of {WINDOW_CHOICES}, got {which!r}")
        if support == "plates":
            idx, mask = self.window(support, margin)
            return [Window(0, idx, mask, self.measured_double_support[idx])], []
        kin, runs = self._double_supports(support, margin)
        if not runs:
            raise TrialError(f"trial {self.name}: the kinematic events give no double support"
                             f"{self._event_hint()}")
        spans = [self._span(kin, start, stop) for start, stop in runs]
        owned = owned_plate_samples(runs, spans, kin, self.measured_double_support)
        return scored_windows(self.time, self.force, runs, spans, owned, which)

    def _oracle_window(self) -> tuple[np.ndarray, np.ndarray]:
        total_ok = self.force[:, 2] > self.threshold
        mask = self.plate_loaded.copy()
        none = ~mask.any(axis=1)
        mask[none, np.argmax(self.measured.forces[none, :, 2], axis=1)] = True
        idx = longest_run(total_ok)
        return idx, mask[idx]

    def _double_supports(self, support: str, margin: float):
        if support != "kinematic":
            raise TrialError(f"support must be 'kinematic' or 'plates', got {support!r}")
        kin = self.kinematic_support(margin)
        return kin, runs(kin.all(axis=1))

    def _event_hint(self) -> str:
        kinds = sorted({e.kind for e in self.events})
        if not self.events:
            return ": no heel strike or toe off found (check the foot markers)"
        return (f" ({len(self.events)} events: {', '.join(kinds)}); check "
                "data.settings.walking_direction, and data.settings.treadmill for a "
                "treadmill trial")

    def _span(self, kin: np.ndarray, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """The samples of the double support [start, stop) with the single supports
        next to it (:func:`.windows.support_span`), cut to a loaded total."""
        return support_span(kin, self.force[:, 2] > self.threshold, start, stop)

    def gaps_in(self, idx: np.ndarray, limit: float) -> list[str]:
        """The marker gaps longer than ``limit`` s that overlap the samples ``idx``."""
        if idx.size == 0:
            return []
        t0, t1 = self.time[idx[0]], self.time[idx[-1]]
        return [f"marker {g.marker} is missing for {g.duration:.3f} s "
                f"({g.start:.3f}-{g.stop:.3f} s) > max_marker_gap {limit:g} s"
                for g in self.gaps if g.duration > limit and g.start <= t1 and g.stop >= t0]

    def problem(self, support: str = "kinematic", margin: float = 0.0,
                body=None) -> tuple[Problem, np.ndarray]:
        """(Problem, index of its samples in the trial) for ``support`` = 'kinematic'
        (gait events from markers; ``margin`` [s] widens each stance at both ends) or
        'plates' (oracle support mask). ``body``: None takes the demand from the plates;
        a :class:`grfdist.human.body.segments.BodyDemand` sampled at :attr:`time` takes it
        from the body's motion, ``F = m (c'' - g)``, ``M_O = c x F + Ldot_G``."""
        idx, mask = self.window(support, margin)
        return self.problem_at(idx, mask, support, body), idx

    def problem_at(self, idx: np.ndarray, mask: np.ndarray, support: str = "kinematic",
                   body=None) -> Problem:
        """The Problem of the samples ``idx`` with the support mask ``mask`` (S, N);
        ``body`` as in :meth:`problem`."""
        if idx.size == 0:
            raise TrialError(f"trial {self.name}: empty {support} window")
        g = [self.geometry[f] for f in self.feet]
        contacts = dict(
            contact_positions=np.stack([geo.centre[idx] for geo in g], axis=1),
            support=mask, half_length=[geo.half_length for geo in g],
            half_width=[geo.half_width for geo in g], friction=FRICTION,
            contact_yaw=np.stack([geo.yaw[idx] for geo in g], axis=1),
            ankle_offset=[geo.ankle_offset for geo in g], gravity=self.gravity,
            names=self.feet, time=self.time[idx])
        if body is None:
            return Problem.from_wrench(force=self.force[idx], moment=self.moment[idx],
                                       mass=self.mass, **contacts)
        if len(body.com) != len(self.time):
            raise TrialError(f"trial {self.name}: the body demand has {len(body.com)} "
                             f"samples, the trial {len(self.time)}")
        return Problem.from_arrays(mass=body.mass, com=body.com[idx], com_acc=body.com_acc[idx],
                                   angmom_rate=body.angmom_rate[idx], **contacts)


def plate_columns(mot_path, settings: LabSettings) -> tuple[PlateColumns, ...]:
    """The plates of a trial (:func:`grfdist.human.recordings.trial_files.plate_columns`)."""
    return _plate_columns(mot_path, settings, TrialError)


def forces_path(trc_path, pattern: str = FORCES_PATTERN) -> Path:
    """The force file of ``trc_path`` (:func:`grfdist.human.recordings.trial_files.forces_path`)."""
    return _forces_path(trc_path, pattern, TrialError)


def load_trial(trc_path, mot_path=None, *, settings: LabSettings | None = None,
               mass: float | None = None, subject: str | None = None,
               threshold: float = 20.0, gravity: float = 9.81,
               forces_pattern: str = FORCES_PATTERN, name: str | None = None) -> Trial:
    """Read a trial: markers ``trc_path``, plates ``mot_path`` (default: the force file
    of ``forces_pattern``, e.g. ``{stem}_grf.mot``). ``mass`` [kg] expresses the scores
    in body weight. Each foot must stand on a plate (force channel; several add up). ``name``:
    the trial's name (default: the marker file's stem)."""
    settings = settings or LabSettings()
    trc_path = Path(trc_path)
    mot_path = Path(mot_path) if mot_path else forces_path(trc_path, forces_pattern)
    for label, path in (("marker file", trc_path), ("force file", mot_path)):
        if not path.is_file():
            raise TrialError(f"{label} {path} does not exist (markers {trc_path}, forces "
                             f"{mot_path}; data.forces is {forces_pattern!r})")
    markers = read_trc(trc_path, units=settings.marker_units)
    table = read_mot(mot_path)
    plates = plate_columns(mot_path, settings)
    forces, cops, torques = plate_wrenches(table, plates, settings.frame, mot_path, TrialError)
    trial = finish_trial(name or trc_path.stem, subject or trc_path.parent.name, markers,
                         settings.frame, table["time"].to_numpy(), forces, cops, torques,
                         [p.foot for p in plates], [p.force for p in plates],
                         auto=plates_auto(mot_path, settings), settings=settings, mass=mass,
                         threshold=threshold, gravity=gravity, forces_file=mot_path)
    check_trial(trial, trc_path, mot_path, TrialError)
    trial.source = trc_path
    return trial


def finish_trial(name: str, subject: str, markers: MarkerData, marker_frame, plate_time,
                 forces, cops, torques, plate_feet, plate_names, *, auto: bool,
                 settings: LabSettings, mass: float | None, threshold: float, gravity: float,
                 forces_file) -> Trial:
    """:func:`build_trial` after the plates-per-foot check; with ``auto`` (``plates:
    auto``) each plate is put under the foot its centre of pressure lies nearest to
    while it carries load, and plates that never carry more than ``threshold`` N are left
    out (both said in the trial's notes). ``plate_names`` name the plates in messages."""
    def build(feet_of_plates, keep):
        return build_trial(name, subject, markers, marker_frame, plate_time, forces[keep],
                           cops[keep], torques[keep], [feet_of_plates[i] for i in keep],
                           settings=settings, mass=mass, threshold=threshold, gravity=gravity)
    every = list(range(len(plate_feet)))
    if not auto:
        plates_per_foot(forces_file, [PlateColumns("", "", "", f) for f in plate_feet],
                        settings.feet, TrialError)
        return build(list(plate_feet), every)
    trial = build(list(plate_feet), every)
    found = feet_of_plates(trial, forces, cops, plate_time, plate_names, forces_file, TrialError)
    keep = [i for i in every if found[i] is not None]
    plates_per_foot(forces_file, [PlateColumns("", "", "", found[i]) for i in keep],
                    settings.feet, TrialError)
    if found != list(plate_feet):
        trial = build(found, keep)
    unused = [plate_names[i] for i in every if found[i] is None]
    said = "auto" if settings.plates == "auto" else "null and no _grf.xml beside the force file"
    trial.notes.append(f"data.settings.plates {said}: " + ", ".join(
        f"plate {plate_names[i]} under foot {found[i]}" for i in keep) + " (where its centre of "
        "pressure lies while it carries load)"
        + (f"; plate(s) {', '.join(unused)} never carry {threshold:g} N and are left out"
           if unused else ""))
    return trial


def build_trial(name: str, subject: str, markers: MarkerData, marker_frame, plate_time,
                forces, cops, torques, plate_feet, *, settings: LabSettings,
                mass: float | None = None, threshold: float = 20.0,
                gravity: float = 9.81) -> Trial:
    """A Trial from data already read: ``markers`` in the laboratory frame
    ``marker_frame`` (see :mod:`.frames`) and units; plates in grfdist's frame, each
    (P, T, 3): reaction ``forces`` [N], ``cops`` [m], free moments ``torques`` [N m]
    at the CoPs, sampled at ``plate_time`` [s]; ``plate_feet`` the foot of each plate."""
    time, forces, cops, torques = within_markers(name, plate_time, forces, cops, torques, markers.time,
                                                 TrialError)
    frame = marker_frame
    demand_force, demand_moment = demand_wrench(forces, cops, torques)
    check_up(demand_force, threshold, f"trial {name} ({markers.source or 'markers'})", TrialError)
    surface = plate_surface(forces, cops, threshold)
    feet = tuple(settings.feet)
    measured = measured_feet(name, forces, cops, torques, plate_feet, feet, TrialError)

    notes: list[str] = []
    height = settings.ground_height
    if height == "auto":
        if not np.isfinite(surface):
            raise TrialError(f"{name}: data.settings.ground_height auto: no plate carries "
                             f"{threshold:g} N; give the walkway's height")
        height = surface
        notes.append(f"data.settings.ground_height auto: the plates' surface at {surface:.4f} m")
    check_foot_markers(name, markers, settings, TrialError)
    scale = markers.scale_to_metres()
    geometry: dict[str, FootGeometry] = {}
    frame_markers = {}
    low, high = settings.foot_length_range
    sampled_feet = {foot_name: {role: sample_marker(markers, marker, frame, scale, time, notes)
                                for role, marker in roles.as_dict().items()}
                    for foot_name, roles in settings.feet.items()}
    for foot_name, roles in settings.feet.items():
        sampled = sampled_feet[foot_name]
        other = next(v for k, v in sampled_feet.items() if k != foot_name)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            geometry[foot_name] = foot_geometry(foot_name, sampled,
                                                toe_extension=settings.toe_extension,
                                                ground_height=height,
                                                medial=other.get("heel"))
        for w in caught:
            notes.append(str(w.message))
            warnings.warn(f"{name}: {w.message}", UserWarning, stacklevel=2)
        length = 2.0 * geometry[foot_name].half_length
        if not low <= length <= high:
            raise TrialError(
                f"{markers.source or name}: foot {foot_name} is {length:.3g} m long (heel to toe), "
                f"outside data.settings.foot_length_range [{low:g}, {high:g}] m; check the "
                f"marker units (read as {markers.units!r}; data.settings.marker_units "
                "overrides the file) and data.settings.feet")
        # events work at the marker frames (their own spline), not at the plate rate
        heel_frames = sample_marker(markers, roles.heel, frame, scale, markers.time, [])
        fore_frames = event_forefoot(roles.as_dict(), markers, frame, scale, TrialError)
        frame_markers[foot_name] = (heel_frames, fore_frames)
    events, direction, belt = gait_events(name, markers, frame, scale, frame_markers, settings, notes,
                                          TrialError)
    used = [m for roles in settings.feet.values() for m in roles.as_dict().values()]
    gaps = marker_gaps(markers, used + list(settings.pelvis_markers))

    return Trial(name=name, subject=subject, time=time, force=demand_force,
                 moment=demand_moment, measured=measured,
                 geometry=geometry, events=events, mass=mass, feet=feet, threshold=threshold,
                 gravity=gravity, notes=notes, gaps=gaps, direction=direction, belt_speed=belt,
                 ground_height=float(height), plate_surface=surface)


def trial_condition(name: str) -> str:
    """The condition code of a trial name like ``2014001_C4_05`` (``C4``), or ''."""
    match = re.search(r"_(C\d+)_", name)
    return match.group(1) if match else ""
