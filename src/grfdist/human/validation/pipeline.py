"""Validation of every strategy against measured human double support.

Data: Schreiber C. & Moissenet F. (2019), *A multimodal dataset of human gait at
different walking speeds established on injury-free adult participants*, Scientific
Data 6:111, doi:10.1038/s41597-019-0124-4 (OpenSim conversion: one plate per foot).

:func:`validate` turns each scored window of each trial of a folder (or of a list of
:class:`TrialSpec`) into a Problem (feet from markers, support from kinematic events,
or from the plates with ``oracle=True``), solves it with each strategy, checks
equilibrium with :func:`grfdist.equilibrium_residual` and scores the split over the
measured double support (:mod:`.scoring`); the summary's means are over windows.
A trial whose files or numbers fail a check (:data:`TRIAL_ERRORS`, the marker-gap
limit inside a window, the body weight against the plates' load in single support
within ``settings.mass_tolerance``) is excluded with the reason (:class:`Exclusion`)
and the others are scored; a run that scores nothing fails. The Problem's demand (total
wrench) is the plates' sum or, with ``demand="markers"``, the body-segment model of the
markers (:mod:`.segments`), computed once per trial and cut per window; every row also
scores the predicted total against the plates' sum (:func:`.scoring.score_total`).
The files of a validation run are written by :mod:`grfdist.experiment.recorded`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ...equilibrium import equilibrium_residual
from ...registry import available_strategies, get_strategy
from ...solution import Status
from ..recordings.anthropometrics import read_sexes
from ..body.feet import FootGeometryError
from ..recordings.readers import ReaderError, read_trc
from .scoring import COMPONENTS, score_split, score_total
from ..body.segments import body_demand, body_model
from ..body.synchrony import estimate_lead
from ..recordings.settings import LabSettings
from .trial import FORCES_PATTERN, Trial, TrialError, forces_path, load_trial, trial_condition
from ...errors import GrfdistError

__all__ = ["CITATION", "SUMMARY_COLUMNS", "TOTAL_SUMMARY_COLUMNS", "Exclusion", "PreparedTrial",
           "TrialSpec", "ValidationError", "ValidationResult", "default_data_dir", "evaluate", "event_errors", "find_trials",
           "prepare", "read_masses", "summarise", "validate"]

#: errors of one trial's files or contents: the trial is excluded (listed), the run goes on
#: (ValueError: any other check of the trial's numbers, e.g. too few frames to filter)
TRIAL_ERRORS = (TrialError, ReaderError, FootGeometryError, ValueError)

#: the citation of the shared dataset (``configs/human_validation.yaml`` sets it as
#: ``data.citation``; results of other data carry their own or none)
CITATION = ("Schreiber C. & Moissenet F. (2019). A multimodal dataset of human gait at "
            "different walking speeds established on injury-free adult participants. "
            "Scientific Data 6:111, doi:10.1038/s41597-019-0124-4.")

SUMMARY_COLUMNS = ["strategy", "trials", "vertical_rmse_bw_mean", "vertical_rmse_bw_max",
                   "ap_rmse_bw_mean", "ml_rmse_bw_mean", "vertical_r_mean", "cop_error_mm_mean"]
EXTRA_SUMMARY_COLUMNS = ["support", "windows", "vertical_rmse_bw_median", "ap_rmse_bw_median",
                         "ap_rmse_bw_max", "ml_rmse_bw_median", "ml_rmse_bw_max", "ap_r_mean",
                         "ml_r_mean", "cop_error_mm_median", "cop_error_mm_max",
                         "free_moment_rmse_mean", "failed_trials", "max_force_residual",
                         "max_moment_residual", "non_ok_samples"]
#: scores of the predicted total over the Problem's window and where the demand came from
TOTAL_SUMMARY_COLUMNS = ["demand", "total_vertical_rmse_bw_mean", "total_ap_rmse_bw_mean",
                         "total_ml_rmse_bw_mean", "zmp_error_mm_mean"]
TOTAL_SCORES = ["total_vertical_rmse_bw", "total_ap_rmse_bw", "total_ml_rmse_bw", "zmp_error_mm"]
DEMANDS = ("plates", "markers")

SUPPORT_LABELS = {"kinematic": "kinematic events", "plates": "plates (oracle)"}


class ValidationError(GrfdistError, ValueError):
    """A validation that cannot run (no trial scored, a missing mass, a missing force
    file of a listed trial); the message names the file, trial and subject."""


@dataclass(frozen=True)
class TrialSpec:
    """One trial to score: its ``markers`` file, ``forces`` file (None: from the
    force-file pattern), ``subject`` (None: the marker file's folder name), body
    ``mass`` [kg] (None: from the masses), ``condition`` (None: from the name)."""

    markers: Path
    forces: Path | None = None
    subject: str | None = None
    mass: float | None = None
    condition: str | None = None

    @property
    def subject_name(self) -> str:
        return self.subject if self.subject is not None else self.markers.parent.name


@dataclass(frozen=True)
class Exclusion:
    """A trial (or one window of it, ``window`` >= 0) left out of the scores, and why."""

    trial: str
    subject: str
    file: str
    reason: str
    window: int = -1

    def message(self) -> str:
        part = f" window {self.window}" if self.window >= 0 else ""
        return f"excluded trial {self.trial}{part} (subject {self.subject}, {self.file}): {self.reason}"


@dataclass
class ValidationResult:
    """``validation`` (one row per strategy x window x component; excluded trials as
    rows with an ``error``), ``summary`` (one row per strategy), ``traces`` per scored
    window for the figures, ``notes`` (warnings, skipped windows), ``excluded``
    (:class:`Exclusion`), ``citation`` of the data (None: none given), ``solutions``
    (window key, label) -> (problem, solution) when kept (the key as in ``traces``:
    the trial's name, ``<trial>_ds<k>`` when it has several windows)."""

    validation: pd.DataFrame
    summary: pd.DataFrame
    traces: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    excluded: list = field(default_factory=list)
    citation: str | None = None
    skipped: list = field(default_factory=list)
    solutions: dict = field(default_factory=dict)


def default_data_dir() -> Path | None:
    """The gait data folder: ``$GRFDIST_GAIT_DATA`` when set (None if it does not
    exist), else ``../shared/gait`` next to the repository, else
    ``/work/shared/gait``; None when none exists."""
    import os
    env = os.environ.get("GRFDIST_GAIT_DATA")
    if env:
        return Path(env) if Path(env).is_dir() else None
    candidates = [Path(__file__).resolve().parents[4].parent / "shared" / "gait",
                  Path("/work/shared/gait")]
    return next((c for c in candidates if c.is_dir()), None)


def find_trials(data_dir, forces: str = FORCES_PATTERN,
                excluded: list | None = None) -> list[Path]:
    """Every ``.trc`` under ``data_dir`` whose force file (``forces`` pattern, e.g.
    ``{stem}_grf.mot``) exists, sorted; a marker file without one is appended to
    ``excluded`` (an :class:`Exclusion`) when given."""
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise FileNotFoundError(f"data folder {data_dir} does not exist")
    found = []
    for path in sorted(data_dir.rglob("*.trc")):
        mot = forces_path(path, forces)
        if mot.is_file():
            found.append(path)
        elif excluded is not None:
            excluded.append(Exclusion(path.stem, path.parent.name, str(path),
                                      f"no force file {mot} (data.forces is {forces!r})"))
    return found


def read_masses(data_dir, file=None, subject_column: str = "subjectID",
                mass_column: str = "mass") -> dict[str, float]:
    """subject -> mass [kg] from the anthropometrics table ``file`` (relative to
    ``data_dir`` unless absolute; it must exist) or, with ``file`` None, from every
    ``anthropometrics.csv`` under ``data_dir`` (none: no masses)."""
    if file is not None:
        path = Path(file) if Path(file).is_absolute() else Path(data_dir) / file
        if not path.is_file():
            raise ValidationError(f"data.anthropometrics.file {path} does not exist")
        paths = [path]
    else:
        paths = sorted(Path(data_dir).rglob("anthropometrics.csv")) if Path(data_dir).is_dir() else []
    masses: dict[str, float] = {}
    for path in paths:
        table = pd.read_csv(path, sep=None, engine="python")
        for col, key in ((subject_column, "subject_column"), (mass_column, "mass_column")):
            if col not in table.columns:
                raise ValidationError(f"{path}: no column {col!r} (data.anthropometrics.{key}); "
                                      f"its columns are {list(table.columns)}")
        for subject, mass in zip(table[subject_column], table[mass_column]):
            try:
                masses[str(subject)] = float(mass)
            except (TypeError, ValueError):
                raise ValidationError(f"{path}: mass {mass!r} of subject {subject} is not a "
                                      "number") from None
    return masses


def _strategy_list(strategies) -> list[tuple[str, dict, str]]:
    """``(name, params, label)`` of each entry: a name, a (name, params) pair or a
    (name, params, label) triple; the label defaults to :func:`_label`."""
    if strategies is None:
        return [(name, {}, name) for name in available_strategies()]
    out = []
    for item in strategies:
        if isinstance(item, str):
            out.append((item, {}, item))
            continue
        name, params, *label = item
        out.append((name, dict(params), label[0] if label and label[0] else _label(name, params)))
    return out


def _label(name: str, params: dict) -> str:
    if not params:
        return name
    return name + "(" + ", ".join(f"{k}={v}" for k, v in sorted(params.items())) + ")"


def _condition(trial: Trial) -> str:
    return trial.condition if trial.condition is not None else trial_condition(trial.name)


def _total_scores(trial: Trial, solution, problem, idx) -> dict:
    """The predicted total wrench (sum over the feet) against the plates' sum over the
    Problem's whole window (:func:`.scoring.score_total`)."""
    force = solution.forces.sum(axis=1)
    moment = (np.cross(solution.cops, solution.forces) + solution.moments).sum(axis=1)
    return score_total(force, moment, trial.force[idx], trial.moment[idx], problem.heading_yaw,
                       trial.mass * trial.gravity, problem.ground_height)


def _score_rows(trial: Trial, label: str, support: str, solution, problem, idx,
                number: int = 0, scored: np.ndarray | None = None,
                demand: str = "plates", lead: float | None = None) -> list[dict]:
    """The component rows of one strategy on one window of a trial (``scored``: its
    samples to score; None: every measured double-support sample of ``idx``); each row
    also carries the scores of the predicted total, :data:`TOTAL_SCORES`, and the
    markers' clock lead ``marker_lead_ms`` (NaN with the plates' demand)."""
    window = trial.measured_double_support[idx] if scored is None else scored
    residual = equilibrium_residual(problem, solution)
    heading = problem.heading_yaw[window]
    meas = trial.measured
    scores = score_split(solution.forces[window], solution.cops[window],
                         solution.moments[window, :, 2], meas.forces[idx][window],
                         meas.cops[idx][window], meas.free_moments[idx][window], heading,
                         trial.mass * trial.gravity)
    base = {"strategy": label, "support": support, "demand": demand, "trial": trial.name,
            "subject": trial.subject, "condition": _condition(trial), "window": number,
            "samples": int(window.sum()), **_total_scores(trial, solution, problem, idx),
            "marker_lead_ms": np.nan if lead is None else 1000.0 * lead,
            "max_force_residual": float(np.abs(residual[:, :3]).max()),
            "max_moment_residual": float(np.abs(residual[:, 3:]).max()),
            "non_ok_samples": int((solution.status[window] != Status.OK).sum()), "error": ""}
    rows = []
    for comp in COMPONENTS:
        row = dict(base, component=comp, unit="% BW",
                   value=float(np.mean([s.rmse_bw[comp] for s in scores])),
                   r=float(np.mean([s.r[comp] for s in scores])))
        for foot, s in zip(trial.feet, scores):
            row[f"value_{foot}"] = s.rmse_bw[comp]
            row[f"r_{foot}"] = s.r[comp]
        rows.append(row)
    for comp, unit, attr in (("cop", "mm", "cop_error_mm"), ("free_moment", "N m", "free_moment_rmse")):
        row = dict(base, component=comp, unit=unit,
                   value=float(np.mean([getattr(s, attr) for s in scores])), r=np.nan)
        for foot, s in zip(trial.feet, scores):
            row[f"value_{foot}"] = getattr(s, attr)
            if comp == "cop":  # the share of the window's samples that score the CoP
                row[f"cop_scored_fraction_{foot}"] = s.cop_samples / s.samples if s.samples else np.nan
        rows.append(row)
    return rows


def _failed_rows(trial: str, subject: str, condition: str, label: str, support: str,
                 error: str, number: int = 0, demand: str = "plates") -> list[dict]:
    return [{"strategy": label, "support": support, "demand": demand, "trial": trial,
             "subject": subject,
             "condition": condition, "window": number, "component": comp, "value": np.nan,
             "r": np.nan, "error": error}
            for comp in COMPONENTS + ("cop", "free_moment")]


def summarise(validation: pd.DataFrame) -> pd.DataFrame:
    """One row per strategy: mean / median / max over the scored windows (one per
    trial on the shared data); ``trials`` counts the trials, ``windows`` the windows,
    ``failed_trials`` the trials with no score (failed or excluded) (columns
    :data:`SUMMARY_COLUMNS`, :data:`EXTRA_SUMMARY_COLUMNS`, :data:`TOTAL_SUMMARY_COLUMNS`)."""
    rows = []
    for label, group in validation.groupby("strategy", sort=False):
        by = {c: g.set_index("trial") for c, g in group.groupby("component")}
        vertical = by["vertical"]
        ok = vertical["value"].notna()
        scored = set(vertical.index[ok])
        row = {"strategy": label, "support": group["support"].iloc[0], "trials": len(scored),
               "windows": int(ok.sum()),
               "failed_trials": len(set(vertical.index[~ok]) - scored)}
        for comp in COMPONENTS:
            v = by[comp]["value"]
            row[f"{comp}_rmse_bw_mean"] = v.mean()
            row[f"{comp}_rmse_bw_median"] = v.median()
            row[f"{comp}_rmse_bw_max"] = v.max()
            row[f"{comp}_r_mean"] = by[comp]["r"].mean()
        cop = by["cop"]["value"]
        row.update(cop_error_mm_mean=cop.mean(), cop_error_mm_median=cop.median(),
                   cop_error_mm_max=cop.max(),
                   free_moment_rmse_mean=by["free_moment"]["value"].mean(),
                   max_force_residual=by["vertical"].get("max_force_residual", pd.Series()).max(),
                   max_moment_residual=by["vertical"].get("max_moment_residual", pd.Series()).max(),
                   non_ok_samples=by["vertical"].get("non_ok_samples", pd.Series()).sum())
        row["demand"] = group["demand"].iloc[0] if "demand" in group else "plates"
        for key in TOTAL_SCORES:
            row[key + "_mean"] = by["vertical"].get(key, pd.Series(dtype=float)).mean()
        rows.append(row)
    table = pd.DataFrame(rows)
    columns = SUMMARY_COLUMNS + EXTRA_SUMMARY_COLUMNS + TOTAL_SUMMARY_COLUMNS
    if table.empty:
        return pd.DataFrame(columns=columns)
    return table[columns].sort_values(
        "vertical_rmse_bw_mean", na_position="last").reset_index(drop=True)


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


def _specs(data_dir, trials, forces: str, excluded: list) -> list[TrialSpec]:
    if trials is None:
        return [TrialSpec(p) for p in find_trials(data_dir, forces, excluded)]
    specs = []
    for item in trials:
        spec = item if isinstance(item, TrialSpec) else TrialSpec(Path(item))
        mot = spec.forces if spec.forces is not None else forces_path(spec.markers, forces)
        for label, path in (("marker file", spec.markers), ("force file", mot)):
            if not Path(path).is_file():
                raise ValidationError(f"trial {spec.markers.stem} (subject {spec.subject_name}): "
                                      f"{label} {path} does not exist (markers {spec.markers}, "
                                      f"forces {mot}; data.forces is {forces!r})")
        specs.append(spec)
    return specs


def _mass(spec: TrialSpec, masses: dict, mass: float | None) -> float:
    for value in (spec.mass, masses.get(spec.subject_name), mass):
        if value is not None:
            if not float(value) > 0:
                raise ValidationError(f"trial {spec.markers.stem} (subject {spec.subject_name}): "
                                      f"body mass {value} kg is not positive")
            return float(value)
    raise ValidationError(f"no body mass for subject {spec.subject_name!r} (trial "
                          f"{spec.markers.stem}, {spec.markers}): set data.mass, "
                          f"data.masses.{spec.subject_name}, the trial's mass, or "
                          "data.anthropometrics")


def _single_support_load(trial: Trial, windows) -> tuple[float, float]:
    """(mean total vertical force [N], duration [s]) over the single-support samples of
    the windows (all their samples if none is single support)."""
    parts = [w.index[w.support.sum(axis=1) == 1] for w in windows]
    idx = np.concatenate(parts) if parts else np.zeros(0, int)
    if idx.size == 0:
        idx = np.concatenate([w.index for w in windows])
    dt = float(np.median(np.diff(trial.time))) if trial.time.size > 1 else 0.0
    return float(trial.force[idx, 2].mean()), idx.size * dt


def _body(spec: TrialSpec, trial: Trial, mass: float, settings: LabSettings, sex, notes: list,
          covered: np.ndarray):
    """(body-segment demand of one trial at the trial's (plate) times, the lead [s]) with
    the markers' clock shifted by ``settings.marker_lead`` (:mod:`.segments`); ``auto``
    estimates the lead over the plate-covered samples ``covered`` (:mod:`.synchrony`)."""
    markers = read_trc(spec.markers, units=settings.marker_units)
    model = body_model(markers, settings.body_markers, settings.frame, mass, sex,
                       settings.marker_cutoff)
    where = f"{spec.markers.stem} (subject {spec.subject_name}, {spec.markers})"
    lead = settings.marker_lead
    if lead == "auto":
        found = estimate_lead(model.time, model.com, trial.time[covered], trial.force[covered, 2],
                              bound=settings.marker_lead_bound,
                              min_correlation=settings.marker_lead_min_correlation)
        lead = found.lead
        notes.append(f"{where}: marker lead {1000 * lead:.1f} ms estimated from the signals "
                     f"(r = {found.correlation:.3f})")
    shifted = trial.time[covered] - lead
    if shifted.size and (shifted[0] < model.time[0] - 1e-9 or shifted[-1] > model.time[-1] + 1e-9):
        raise TrialError(f"settings.marker_lead {1000 * lead:+.1f} ms takes the scored window "
                         f"[{trial.time[covered[0]]:.3f}, {trial.time[covered[-1]]:.3f}] s (plate "
                         f"clock) to [{shifted[0]:.3f}, {shifted[-1]:.3f}] s, beyond the markers' "
                         f"[{model.time[0]:.3f}, {model.time[-1]:.3f}] s")
    # samples outside the scored windows only need a value: the markers' ends are held
    times = np.clip(trial.time - lead, model.time[0], model.time[-1])
    notes += [f"{where}: {note}" for note in model.notes]
    return body_demand(model, times), float(lead)


def _prepare_one(spec: TrialSpec, mass: float, support: str, *, settings, threshold,
                 margin, windows: str, forces: str, notes: list, excluded: list,
                 skipped_windows: list | None = None, demand: str = "plates",
                 sex: str | None = None):
    """The PreparedTrials of one trial's scored windows (``demand`` 'markers': the body
    demand computed once for the trial, cut per window); problems are appended to
    ``excluded``, warnings to ``notes`` and the skipped windows to ``skipped_windows``."""
    settings = settings or LabSettings()
    name, subject, file = spec.markers.stem, spec.subject_name, str(spec.markers)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            trial = load_trial(spec.markers, spec.forces, settings=settings, mass=mass,
                               subject=subject, threshold=threshold, forces_pattern=forces)
            found, skipped = trial.windows(support, margin, windows)
        except TRIAL_ERRORS as exc:
            excluded.append(Exclusion(name, subject, file, str(exc)))
            return []
    notes += [f"{name} (subject {subject}, {file}): {str(w.message).removeprefix(f'{name}: ')}"
              for w in caught]
    trial.condition = spec.condition
    if skipped_windows is not None:
        skipped_windows += [f"{name} (subject {subject}, {file}): {text}" for text in skipped]
    kept = []
    for window in found:
        gaps = trial.gaps_in(window.index, settings.max_marker_gap)
        if gaps:
            excluded.append(Exclusion(name, subject, file, "; ".join(gaps), window.number))
        else:
            kept.append(window)
    if not kept:
        if found:
            return []
        why = "; ".join(skipped) or "no window"
        excluded.append(Exclusion(name, subject, file, f"no complete double support on the "
                                  f"plates to score ({why})"))
        return []
    load, duration = _single_support_load(trial, kept)
    weight = mass * trial.gravity
    if abs(load / weight - 1.0) > settings.mass_tolerance:
        excluded.append(Exclusion(name, subject, file, (
            f"the plates carry {load:.0f} N on average over {duration:.2f} s of single support, "
            f"{load / weight:.2f} x the body weight of {mass:g} kg ({weight:.0f} N), outside "
            f"data.settings.mass_tolerance {settings.mass_tolerance:g}; check the mass and the "
            "force units")))
        return []
    body, lead = None, None
    if demand == "markers":
        covered = np.unique(np.concatenate([w.index for w in kept]))
        try:
            body, lead = _body(spec, trial, mass, settings, sex, notes, covered)
        except TRIAL_ERRORS as exc:
            excluded.append(Exclusion(name, subject, file, f"body-segment demand: {exc}"))
            return []
    out = []
    for window in kept:
        try:
            problem = trial.problem_at(window.index, window.support, support, body)
        except (TrialError, ValueError) as exc:
            excluded.append(Exclusion(name, subject, file, str(exc), window.number))
            continue
        out.append(PreparedTrial(trial, problem, window.index, support, margin, window.number,
                                 window.scored, demand, lead))
    return out


def prepare(data_dir, oracle: bool = False, *, settings: LabSettings | None = None,
            masses: dict | None = None, threshold: float = 20.0, trials=None,
            notes: list | None = None, margin: float = 0.0, windows: str = "all",
            forces: str = FORCES_PATTERN, mass: float | None = None,
            excluded: list | None = None, skipped: list | None = None, demand: str = "plates",
            sexes: dict | None = None) -> list[PreparedTrial]:
    """Load the trials of ``data_dir`` (or ``trials``: marker-file paths or
    :class:`TrialSpec`) and build the Problem of each scored window (``windows``:
    ``all`` complete double supports or the ``best`` one; support from kinematic
    events, each stance widened by ``margin`` s at both ends, or from the plates with
    ``oracle``). Force files follow ``forces`` (``{stem}_grf.mot``). Body mass: the
    trial's own, else ``masses[subject]`` (default: the ``anthropometrics.csv`` under
    ``data_dir``), else ``mass``. A trial whose files or contents fail a check is
    appended to ``excluded`` (:class:`Exclusion`; raised when ``excluded`` is None);
    warnings go to ``notes``, the skipped windows (cut by the recording's ends, not
    on the plates) to ``skipped``. ``demand`` 'plates': the total wrench is the
    plates' sum; 'markers': it comes from the body-segment model of the markers
    (:mod:`.segments`, tables chosen by ``sexes`` subject -> 'male' / 'female', default
    from the ``anthropometrics.csv`` under ``data_dir``; cut-off
    ``settings.marker_cutoff``, clock offset ``settings.marker_lead``)."""
    if demand not in DEMANDS:
        raise ValueError(f"demand must be one of {DEMANDS}, got {demand!r}")
    support = "plates" if oracle else "kinematic"
    if demand == "markers" and sexes is None:
        sexes = read_sexes(data_dir) if data_dir is not None else {}
    strict = excluded is None
    excluded = [] if excluded is None else excluded
    notes = [] if notes is None else notes
    specs = _specs(data_dir, trials, forces, excluded)
    if not specs:
        listed = "".join(f"; {e.message()}" for e in excluded)
        raise FileNotFoundError(f"no trials (.trc with a force file {forces!r}) under "
                                f"{data_dir}{listed}")
    masses = read_masses(data_dir) if masses is None else masses
    settings = settings or LabSettings()
    common = dict(threshold=threshold, margin=margin, windows=windows, forces=forces,
                  demand=demand)
    leads, missing = {}, {}
    if demand == "markers" and settings.marker_lead == "subject":
        leads, missing = _subject_clocks(specs, masses, mass, support, settings, sexes, common)
    out = []
    for k, spec in enumerate(specs):
        before = len(excluded)
        if k in missing:
            excluded.append(missing[k])
        else:
            out += _prepare_one(
                spec, _mass(spec, masses, mass), support,
                settings=settings.replace(marker_lead=leads[k][0]) if k in leads else settings,
                notes=notes, excluded=excluded, skipped_windows=skipped,
                sex=(sexes or {}).get(spec.subject_name), **common)
            if k in leads and len(excluded) == before:
                notes.append(leads[k][1])
        if strict and len(excluded) > before:
            raise ValidationError(excluded[before].message())
    return out


def _subject_clocks(specs, masses, mass, support, settings, sexes, common
                    ) -> tuple[dict, dict]:
    """``marker_lead: subject``: ``(leads, missing)``, by index into ``specs``: the mean
    of the ``auto`` leads [s] of the same subject's other trials with its note, or the
    :class:`Exclusion` of a trial whose subject has none. The calibration pass's own
    exclusions and notes are dropped: each trial is prepared again with its lead and
    fails there for its own reasons."""
    found = {}
    for k, spec in enumerate(specs):
        items = _prepare_one(spec, _mass(spec, masses, mass), support,
                             settings=settings.replace(marker_lead="auto"), notes=[],
                             excluded=[], sex=(sexes or {}).get(spec.subject_name), **common)
        if items:
            found[k] = items[0].marker_lead
    leads, missing = {}, {}
    for k, spec in enumerate(specs):
        others = {specs[j].markers.stem: lead for j, lead in found.items()
                  if j != k and specs[j].subject_name == spec.subject_name}
        name, file = spec.markers.stem, str(spec.markers)
        if not others:
            missing[k] = Exclusion(name, spec.subject_name, file, (
                f"settings.marker_lead subject: no other trial of subject {spec.subject_name} "
                "with a lead estimated from its signals to calibrate this trial's clock on; "
                "marker_lead: auto aligns each trial on its own plates, or give the lead in s"))
            continue
        lead = float(np.mean(list(others.values())))
        leads[k] = (lead, f"{name} (subject {spec.subject_name}, {file}): marker lead "
                          f"{1000 * lead:.1f} ms, the mean of the subject's other trials ("
                    + ", ".join(f"{n} {1000 * v:.1f} ms" for n, v in sorted(others.items())) + ")")
    return leads, missing


def evaluate(prepared: list[PreparedTrial], strategies=None,
             excluded: list | None = None, keep_solutions: bool = False) -> ValidationResult:
    """Solve and score every prepared window with ``strategies`` (None: every
    registered one; else names, (name, params) pairs or (name, params, label) triples);
    ``excluded`` trials become rows with their reason in ``error``. ``keep_solutions``
    keeps ``(problem, solution)`` per (window key, strategy label) in ``result.solutions``."""
    rows: list[dict] = []
    traces: dict = {}
    notes: list[str] = []
    solutions: dict = {}
    several = {p.trial.name for p in prepared if p.window > 0}
    for item in prepared:
        trial, problem, idx, support = item.trial, item.problem, item.index, item.support_label
        trace = {"time": problem.time, "measured": trial.measured.forces[idx, :, 2],
                 "window": item.scored_mask, "feet": trial.feet,
                 "weight": trial.mass * trial.gravity, "predicted": {},
                 "total_plates": trial.force[idx, 2], "total_demand": problem.force[:, 2],
                 "demand": item.demand}
        key = f"{trial.name}_ds{item.window}" if trial.name in several else trial.name
        for name, params, label in _strategy_list(strategies):
            try:
                solution = get_strategy(name, **params).solve(problem)
            except Exception as exc:  # one failing strategy must not stop the others
                rows += _failed_rows(trial.name, trial.subject, _condition(trial), label, support,
                                     f"{type(exc).__name__}: {exc}", item.window, item.demand)
                notes.append(f"{trial.name} (subject {trial.subject}): {label} failed: {exc}")
                continue
            rows += _score_rows(trial, label, support, solution, problem, idx, item.window,
                                item.scored_mask, item.demand, item.marker_lead)
            trace["predicted"][label] = solution.forces[..., 2]
            if keep_solutions:
                solutions[(key, label)] = (problem, solution)
        traces[key] = trace
    support = prepared[0].support_label if prepared else ""
    demand = prepared[0].demand if prepared else "plates"
    for exc in excluded or []:
        for _, _, label in _strategy_list(strategies):
            rows += _failed_rows(exc.trial, exc.subject, "", label, support,
                                 f"excluded: {exc.reason}", exc.window, demand)
    validation = pd.DataFrame(rows)
    return ValidationResult(validation, summarise(validation), traces, notes,
                            list(excluded or []), solutions=solutions)


def validate(data_dir, strategies=None, oracle: bool = False, *,
             settings: LabSettings | None = None, masses: dict | None = None,
             threshold: float = 20.0, trials=None, margin: float = 0.0,
             windows: str = "all", forces: str = FORCES_PATTERN, mass: float | None = None,
             citation: str | None = None, demand: str = "plates",
             keep_solutions: bool = False, sexes: dict | None = None) -> ValidationResult:
    """Run ``strategies`` (None: every registered one; else names or (name, params)
    pairs) over the trials of ``data_dir`` (or the ``trials`` given: paths or
    :class:`TrialSpec`); see :func:`prepare` for the other arguments.

    ``oracle=False``: support from kinematic events; ``oracle=True``: support mask
    from the plates (labelled ``plates (oracle)``). ``margin`` [s] widens each
    kinematic stance at both ends (labelled in the ``support`` column). Trials that
    fail a check are excluded and listed (``excluded``, rows with an ``error``); a
    run that scores no window raises :class:`ValidationError` listing why.
    ``demand``: 'plates' (the plates' sum) or 'markers' (the body-segment model);
    ``keep_solutions`` keeps each split for export (``result.solutions``); ``sexes``
    as in :func:`prepare`.
    """
    notes: list[str] = []
    excluded: list[Exclusion] = []
    skipped: list[str] = []
    prepared = prepare(data_dir, oracle, settings=settings, masses=masses,
                       threshold=threshold, trials=trials, notes=notes, margin=margin,
                       windows=windows, forces=forces, mass=mass, excluded=excluded,
                       skipped=skipped, demand=demand, sexes=sexes)
    if not prepared:
        raise ValidationError("no trial scored: " + "; ".join(e.message() for e in excluded))
    result = evaluate(prepared, strategies, excluded, keep_solutions)
    result.notes = notes + [e.message() for e in excluded] + result.notes
    result.citation = citation
    result.skipped = skipped
    return result


def event_errors(prepared: list[PreparedTrial]) -> pd.DataFrame:
    """Kinematic event minus plate event [ms] per trial and foot: heel strike vs the
    first sample the foot's plates exceed the threshold, toe off vs the last one
    (plate events at the edges of the recording are skipped). A diagnostic of the
    marker-based events; the plates are not used to place them."""
    rows = []
    for item in prepared:
        trial = item.trial
        for k, foot in enumerate(trial.feet):
            on = np.flatnonzero(trial.plate_loaded[:, k])
            if on.size == 0:
                continue
            for kind, t_plate in (("heel_strike", trial.time[on[0]]), ("toe_off", trial.time[on[-1]])):
                # a plate loaded at the start (or the end) of the recording has no event
                # the markers could see: a heel strike needs the swing before it
                if t_plate - trial.time[0] < 0.1 or trial.time[-1] - t_plate < 0.02:
                    continue
                times = [e.time for e in trial.events if e.foot == foot and e.kind == kind]
                nearest = min(times, key=lambda x: abs(x - t_plate)) if times else np.nan
                if abs(nearest - t_plate) > 0.15:
                    nearest = np.nan
                rows.append({"trial": trial.name, "subject": trial.subject, "foot": foot,
                             "event": kind, "plate_time": t_plate, "kinematic_time": nearest,
                             "error_ms": 1000.0 * (nearest - t_plate)})
    return pd.DataFrame(rows)
