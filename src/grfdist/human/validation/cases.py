"""Recorded trials as cases to solve: each scored window of each trial becomes a
:class:`PreparedTrial` (the trial with the Problem of that window), built by
:func:`load_cases`.

Support comes from the kinematic events (each stance widened by ``margin`` s) or, with
``oracle``, from the plates. The Problem's demand (total wrench) is the plates' sum or,
with ``demand="markers"``, the body-segment model of the markers (:mod:`..body.segments`),
computed once per trial and cut per window, its clock shifted by
``settings.marker_lead``: a lead in s, ``auto`` (estimated per trial from its own
signals, :mod:`..body.synchrony`) or ``subject`` (the mean of the ``auto`` leads of the
subject's *other* trials, so a trial's own plates only score it). Every trial is read
once, whatever the clock.

A trial whose files or numbers fail a check (:data:`TRIAL_ERRORS`, the marker-gap limit
inside a window, the plates' single-support load against the body weight within
``settings.mass_tolerance``) is excluded with the reason; :func:`load_cases` returns the
exclusions, the notes (warnings) and the skipped windows with the cases, never appending
to lists it was handed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..body.feet import FootGeometryError
from ..body.segments import body_demand, body_model
from ..body.synchrony import estimate_lead
from ..recordings.anthropometrics import read_sexes
from ..recordings.readers import ReaderError, read_trc
from ..recordings.settings import LabSettings
from .specs import (Exclusion, TrialSpec, ValidationError, body_mass, check_named_subjects, is_c3d,
                    read_masses, trial_specs)
from .trial import FORCES_PATTERN, Trial, TrialError, load_trial

__all__ = ["DEMANDS", "TRIAL_ERRORS", "Prepared", "PreparedTrial", "load_cases", "prepare"]

#: errors of one trial's files or contents: the trial is excluded (listed), the run goes on
#: (ValueError: any other check of the trial's numbers, e.g. too few frames to filter)
TRIAL_ERRORS = (TrialError, ReaderError, FootGeometryError, ValueError)
DEMANDS = ("plates", "markers")
SUPPORT_LABELS = {"kinematic": "kinematic events", "plates": "plates (oracle)"}


@dataclass
class PreparedTrial:
    """A loaded trial with the Problem of one window (``index``: the Problem's samples
    in the trial; ``support`` 'kinematic' or 'plates'; ``margin`` [s] the stance
    widening; ``window`` its number among the trial's scored windows; ``scored`` its
    samples to score; ``demand`` 'plates' or 'markers', where the Problem's total
    wrench came from; ``marker_lead`` [s] the markers' clock lead used for the
    markers' demand, None with the plates' demand)"""

    trial: Trial
    problem: object
    index: np.ndarray
    support: str
    margin: float = 0.0
    window: int = 0
    scored: np.ndarray | None = None
    demand: str = "plates"
    marker_lead: float | None = None
    body: object = None

    @property
    def scored_mask(self) -> np.ndarray:
        """(S,) the samples this window scores (default: its measured double support)."""
        if self.scored is None:
            return self.trial.measured_double_support[self.index]
        return self.scored

    @property
    def support_label(self) -> str:
        label = SUPPORT_LABELS[self.support]
        if self.support == "kinematic" and self.margin > 0:
            label += f", stances widened by {1000 * self.margin:g} ms"
        return label


class Prepared(NamedTuple):
    """What :func:`load_cases` returns: the ``cases`` (one per scored window), the
    ``excluded`` trials and windows, the ``notes`` (warnings, calibrated clocks) and the
    ``skipped`` windows (cut by the recording's ends, not on the plates)."""

    cases: list[PreparedTrial]
    excluded: list[Exclusion]
    notes: list[str]
    skipped: list[str]


@dataclass
class _Loaded:
    """One trial read and windowed: its spec, mass, the windows kept, and (markers'
    demand) the body model and the ``auto`` lead [s] found on its own signals."""

    spec: TrialSpec
    trial: Trial
    mass: float
    windows: list
    model: object = None
    auto_lead: float | None = None

    @property
    def where(self) -> str:
        return f"{self.spec.trial_name} (subject {self.spec.subject_name}, {self.spec.markers})"

    def exclusion(self, reason: str, window: int = -1) -> Exclusion:
        return Exclusion(self.spec.trial_name, self.spec.subject_name, str(self.spec.markers),
                         reason, window)


def _single_support_load(trial: Trial, windows) -> tuple[float, float]:
    """(mean total vertical force [N], duration [s]) over the single-support samples of
    the windows (all their samples if none is single support)."""
    parts = [w.index[w.support.sum(axis=1) == 1] for w in windows]
    idx = np.concatenate(parts) if parts else np.zeros(0, int)
    if idx.size == 0:
        idx = np.concatenate([w.index for w in windows])
    dt = float(np.median(np.diff(trial.time))) if trial.time.size > 1 else 0.0
    return float(trial.force[idx, 2].mean()), idx.size * dt


def _load(spec: TrialSpec, mass: float, support: str, settings: LabSettings, *, threshold: float,
          margin: float, windows: str, forces: str, out: Prepared) -> _Loaded | None:
    """Read one trial and keep its complete windows; None (the reason in ``out.excluded``)
    when it fails a check."""
    name, subject, file = spec.trial_name, spec.subject_name, str(spec.markers)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            if is_c3d(spec.markers):
                from ..recordings.c3d import load_trial_c3d
                trial = load_trial_c3d(spec.markers, settings=settings, mass=mass, subject=subject,
                                       threshold=threshold, name=name)
            else:
                trial = load_trial(spec.markers, spec.forces, settings=settings, mass=mass,
                                   subject=subject, threshold=threshold, forces_pattern=forces,
                                   name=name)
            found, skipped = trial.windows(support, margin, windows)
        except TRIAL_ERRORS as exc:
            out.excluded.append(Exclusion(name, subject, file, str(exc)))
            return None
    said = [str(w.message).removeprefix(f"{name}: ") for w in caught]
    said += [note for note in trial.notes if note not in said]  # notes made without a warning
    out.notes.extend(f"{name} (subject {subject}, {file}): {text}" for text in said)
    trial.condition = spec.condition
    out.skipped.extend(f"{name} (subject {subject}, {file}): {text}" for text in skipped)
    loaded = _Loaded(spec, trial, mass, [])
    for window in found:
        gaps = trial.gaps_in(window.index, settings.max_marker_gap)
        if gaps:
            out.excluded.append(loaded.exclusion("; ".join(gaps), window.number))
        else:
            loaded.windows.append(window)
    if not loaded.windows:
        if not found:
            why = "; ".join(skipped) or "no window"
            out.excluded.append(loaded.exclusion(f"no complete double support on the plates to "
                                                 f"score ({why})"))
        return None
    load, duration = _single_support_load(trial, loaded.windows)
    weight = mass * trial.gravity
    if abs(load / weight - 1.0) > settings.mass_tolerance:
        out.excluded.append(loaded.exclusion(
            f"the plates carry {load:.0f} N on average over {duration:.2f} s of single support, "
            f"{load / weight:.2f} x the body weight of {mass:g} kg ({weight:.0f} N), outside "
            f"data.settings.mass_tolerance {settings.mass_tolerance:g}; check the mass, the "
            "force units and the vertical axis of data.settings.frame (c3d_frame for a C3D)"))
        return None
    return loaded


def read_markers(path, settings: LabSettings):
    """(markers, their laboratory frame) of a trial's marker file: a ``.trc``
    (``settings.frame``) or a ``.c3d`` (``settings.c3d_frame``)."""
    if is_c3d(path):
        from ..recordings.c3d import read_c3d
        return read_c3d(path, units=settings.marker_units).markers, settings.c3d_frame
    return read_trc(path, units=settings.marker_units), settings.frame


def _covered(loaded: _Loaded) -> np.ndarray:
    return np.unique(np.concatenate([w.index for w in loaded.windows]))


def _body_model(loaded: _Loaded, settings: LabSettings, sex, out: Prepared) -> bool:
    """The body-segment model of a loaded trial and, for the ``auto`` and ``subject``
    clocks, the lead its own signals give; False (excluded) when the model fails."""
    spec = loaded.spec
    try:
        markers, frame = read_markers(spec.markers, settings)
        loaded.model = body_model(markers, settings.body_markers, frame, loaded.mass, sex,
                                  settings.marker_cutoff, settings.medial_widths)
    except TRIAL_ERRORS as exc:
        out.excluded.append(loaded.exclusion(f"body-segment demand: {exc}"))
        return False
    out.notes.extend(f"{loaded.where}: {note}" for note in loaded.model.notes)
    if settings.marker_lead in ("auto", "subject"):
        covered = _covered(loaded)
        try:
            found = estimate_lead(loaded.model.time, loaded.model.com, loaded.trial.time[covered],
                                  loaded.trial.force[covered, 2], bound=settings.marker_lead_bound,
                                  min_correlation=settings.marker_lead_min_correlation)
        except TRIAL_ERRORS as exc:
            if settings.marker_lead == "auto":
                out.excluded.append(loaded.exclusion(f"body-segment demand: {exc}"))
                return False
            return True  # the subject's clock does not need this trial's own lead
        loaded.auto_lead = found.lead
        if settings.marker_lead == "auto":
            out.notes.append(f"{loaded.where}: marker lead {1000 * found.lead:.1f} ms estimated "
                             f"from the signals (r = {found.correlation:.3f})")
    return True


def _subject_lead(loaded: _Loaded, every: list[_Loaded], out: Prepared) -> float | None:
    """``marker_lead: subject``: the mean of the ``auto`` leads [s] of the subject's other
    trials (a note says which), None (excluded) when the subject has none."""
    subject = loaded.spec.subject_name
    others = {o.spec.trial_name: o.auto_lead for o in every
              if o is not loaded and o.spec.subject_name == subject and o.auto_lead is not None}
    if not others:
        out.excluded.append(loaded.exclusion(
            f"settings.marker_lead subject: no other trial of subject {subject} with a lead "
            "estimated from its signals to calibrate this trial's clock on; marker_lead: auto "
            "aligns each trial on its own plates, or give the lead in s"))
        return None
    lead = float(np.mean(list(others.values())))
    out.notes.append(f"{loaded.where}: marker lead {1000 * lead:.1f} ms, the mean of the "
                     "subject's other trials ("
                     + ", ".join(f"{n} {1000 * v:.1f} ms" for n, v in sorted(others.items())) + ")")
    return lead


def _demand(loaded: _Loaded, lead: float):
    """The body-segment demand of a trial at its (plate) times with the markers' clock
    shifted by ``lead`` [s]; a TrialError when the shift leaves the markers' range."""
    model, trial = loaded.model, loaded.trial
    covered = _covered(loaded)
    shifted = trial.time[covered] - lead
    if shifted.size and (shifted[0] < model.time[0] - 1e-9 or shifted[-1] > model.time[-1] + 1e-9):
        raise TrialError(f"settings.marker_lead {1000 * lead:+.1f} ms takes the scored window "
                         f"[{trial.time[covered[0]]:.3f}, {trial.time[covered[-1]]:.3f}] s (plate "
                         f"clock) to [{shifted[0]:.3f}, {shifted[-1]:.3f}] s, beyond the markers' "
                         f"[{model.time[0]:.3f}, {model.time[-1]:.3f}] s")
    # samples outside the scored windows only need a value: the markers' ends are held
    return body_demand(model, np.clip(trial.time - lead, model.time[0], model.time[-1]))


def _cases(loaded: _Loaded, support: str, margin: float, demand: str, lead: float | None,
           out: Prepared) -> None:
    """The PreparedTrial of each kept window of a loaded trial, into ``out.cases``."""
    body = None
    if demand == "markers":
        try:
            body = _demand(loaded, lead)
        except TRIAL_ERRORS as exc:
            out.excluded.append(loaded.exclusion(f"body-segment demand: {exc}"))
            return
    for window in loaded.windows:
        try:
            problem = loaded.trial.problem_at(window.index, window.support, support, body)
        except (TrialError, ValueError) as exc:
            out.excluded.append(loaded.exclusion(str(exc), window.number))
            continue
        out.cases.append(PreparedTrial(loaded.trial, problem, window.index, support, margin,
                                       window.number, window.scored, demand,
                                       None if demand == "plates" else float(lead), body))


def load_cases(data_dir, oracle: bool = False, *, settings: LabSettings | None = None,
               masses: dict | None = None, threshold: float = 20.0, trials=None,
               margin: float = 0.0, windows: str = "all", forces: str = FORCES_PATTERN,
               mass: float | None = None, demand: str = "plates",
               sexes: dict | None = None, named_masses: dict | None = None,
               subject_pattern: str | None = None) -> Prepared:
    """Load the trials of ``data_dir`` (or ``trials``: marker-file paths or
    :class:`TrialSpec`) and build the Problem of each scored window (``windows``: ``all``
    complete double supports or the ``best`` one; support from kinematic events, each
    stance widened by ``margin`` s at both ends, or from the plates with ``oracle``; the
    plates' threshold ``threshold`` N). Force files follow ``forces`` (``{stem}_grf.mot``).
    Body mass [kg]: the trial's own, else ``masses[subject]`` (default: the
    ``anthropometrics.csv`` under ``data_dir``), else ``mass``. ``demand`` 'plates': the
    total wrench is the plates' sum; 'markers': the body-segment model of the markers
    (tables chosen by ``sexes`` subject -> 'male' / 'female', default from the
    ``anthropometrics.csv`` under ``data_dir``; cut-off ``settings.marker_cutoff``, clock
    ``settings.marker_lead``, joint centres without medial markers
    ``settings.medial_widths``). ``named_masses`` (``data.masses``): each key must name a
    subject of the trials or of the anthropometrics. ``subject_pattern``: the subject of a
    trial not given one, from its marker file's name (``data.subject_pattern``). Raises :class:`ValidationError` only for what stops every
    trial (no trial found, a missing mass or file of a listed trial)."""
    if demand not in DEMANDS:
        raise ValueError(f"demand must be one of {DEMANDS}, got {demand!r}")
    support = "plates" if oracle else "kinematic"
    settings = settings or LabSettings()
    specs, excluded = trial_specs(data_dir, trials, forces, subject_pattern)
    out = Prepared([], list(excluded), [], [])
    if not specs:
        listed = "".join(f"; {e.message()}" for e in out.excluded)
        raise FileNotFoundError(f"no trials (.trc with a force file {forces!r}, or .c3d) under "
                                f"{data_dir}{listed}")
    masses = read_masses(data_dir) if masses is None else masses
    check_named_subjects(named_masses, specs, set(masses) - set(named_masses or {}))
    if demand == "markers" and sexes is None:
        sexes = read_sexes(data_dir) if data_dir is not None else {}
    loaded = [_load(spec, body_mass(spec, masses, mass), support, settings, threshold=threshold,
                    margin=margin, windows=windows, forces=forces, out=out) for spec in specs]
    loaded = [item for item in loaded if item is not None]
    if demand == "markers":
        loaded = [item for item in loaded
                  if _body_model(item, settings, (sexes or {}).get(item.spec.subject_name), out)]
    for item in loaded:
        lead = settings.marker_lead if demand == "markers" else None
        if lead == "auto":
            lead = item.auto_lead
        elif lead == "subject":
            lead = _subject_lead(item, loaded, out)
            if lead is None:
                continue
        _cases(item, support, margin, demand, lead, out)
    order = {str(spec.markers): k for k, spec in enumerate(specs)}  # the trials' order
    out.excluded.sort(key=lambda e: order.get(e.file, -1))
    return out


def prepare(data_dir, oracle: bool = False, **options) -> list[PreparedTrial]:
    """The cases of :func:`load_cases` (same arguments), strictly: the first trial or
    window excluded raises :class:`ValidationError` with its reason."""
    prepared = load_cases(data_dir, oracle, **options)
    if prepared.excluded:
        raise ValidationError(prepared.excluded[0].message())
    return prepared.cases
