"""Validation of every strategy against measured human double support.

Data: Schreiber C. & Moissenet F. (2019), *A multimodal dataset of human gait at
different walking speeds established on injury-free adult participants*, Scientific
Data 6:111, doi:10.1038/s41597-019-0124-4 (OpenSim conversion: one plate per foot).

:func:`validate` turns each trial of a folder into a Problem (feet from markers,
support from kinematic events, or from the plates with ``oracle=True``), solves it
with each strategy, checks equilibrium with :func:`grfdist.equilibrium_residual`
and scores the split over the measured double support (:mod:`.scoring`).
The files of a validation run are written by :mod:`grfdist.experiment.recorded`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..equilibrium import equilibrium_residual
from ..registry import available_strategies, get_strategy
from ..solution import Status
from .anthropometrics import read_sexes
from .readers import read_trc
from .scoring import COMPONENTS, score_split, score_total
from .segments import SegmentError, body_demand, body_model
from .settings import LabSettings
from .trial import Trial, load_trial, trial_condition

__all__ = ["CITATION", "SUMMARY_COLUMNS", "TOTAL_SUMMARY_COLUMNS", "PreparedTrial", "ValidationResult", "default_data_dir",
           "evaluate", "event_errors", "find_trials", "prepare", "read_masses", "summarise", "validate"]

CITATION = ("Schreiber C. & Moissenet F. (2019). A multimodal dataset of human gait at "
            "different walking speeds established on injury-free adult participants. "
            "Scientific Data 6:111, doi:10.1038/s41597-019-0124-4.")

SUMMARY_COLUMNS = ["strategy", "trials", "vertical_rmse_bw_mean", "vertical_rmse_bw_max",
                   "ap_rmse_bw_mean", "ml_rmse_bw_mean", "vertical_r_mean", "cop_error_mm_mean"]
EXTRA_SUMMARY_COLUMNS = ["support", "vertical_rmse_bw_median", "ap_rmse_bw_median",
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


@dataclass
class ValidationResult:
    """``validation`` (one row per strategy x trial x component), ``summary`` (one row
    per strategy), ``traces`` per trial for the figures, ``notes`` (warnings),
    ``solutions`` (trial, label) -> (problem, solution) when kept."""

    validation: pd.DataFrame
    summary: pd.DataFrame
    traces: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    solutions: dict = field(default_factory=dict)


def default_data_dir() -> Path | None:
    """The gait data folder: ``$GRFDIST_GAIT_DATA`` when set (None if it does not
    exist), else ``../shared/gait`` next to the repository, else
    ``/work/shared/gait``; None when none exists."""
    import os
    env = os.environ.get("GRFDIST_GAIT_DATA")
    if env:
        return Path(env) if Path(env).is_dir() else None
    candidates = [Path(__file__).resolve().parents[3].parent / "shared" / "gait",
                  Path("/work/shared/gait")]
    return next((c for c in candidates if c.is_dir()), None)


def find_trials(data_dir) -> list[Path]:
    """Every ``.trc`` under ``data_dir`` that has a ``<name>_grf.mot`` next to it, sorted."""
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise FileNotFoundError(f"data folder {data_dir} does not exist")
    return sorted(p for p in data_dir.rglob("*.trc") if p.with_name(p.stem + "_grf.mot").exists())


def read_masses(data_dir) -> dict[str, float]:
    """subject -> mass [kg] from every ``anthropometrics.csv`` under ``data_dir``
    (columns ``subjectID`` and ``mass``)."""
    masses: dict[str, float] = {}
    for path in Path(data_dir).rglob("anthropometrics.csv"):
        table = pd.read_csv(path)
        for col in ("subjectID", "mass"):
            if col not in table.columns:
                raise ValueError(f"{path}: no column {col!r}")
        masses.update({str(s): float(m) for s, m in zip(table["subjectID"], table["mass"])})
    return masses


def _strategy_list(strategies) -> list[tuple[str, dict]]:
    if strategies is None:
        return [(name, {}) for name in available_strategies()]
    out = []
    for item in strategies:
        if isinstance(item, str):
            out.append((item, {}))
        else:
            name, params = item
            out.append((name, dict(params)))
    return out


def _label(name: str, params: dict) -> str:
    if not params:
        return name
    return name + "(" + ", ".join(f"{k}={v}" for k, v in sorted(params.items())) + ")"


def _total_scores(trial: Trial, solution, problem, idx) -> dict:
    """The predicted total wrench (sum over the feet) against the plates' sum over the
    Problem's whole window (:func:`.scoring.score_total`)."""
    force = solution.forces.sum(axis=1)
    moment = (np.cross(solution.cops, solution.forces) + solution.moments).sum(axis=1)
    return score_total(force, moment, trial.force[idx], trial.moment[idx], problem.heading_yaw,
                       trial.mass * trial.gravity, problem.ground_height)


def _score_rows(trial: Trial, label: str, support: str, solution, problem, idx,
                demand: str = "plates") -> list[dict]:
    """The component rows of one strategy on one trial (each row also carries the
    scores of the predicted total, :data:`TOTAL_SCORES`)."""
    window = trial.measured_double_support[idx]
    residual = equilibrium_residual(problem, solution)
    heading = problem.heading_yaw[window]
    meas = trial.measured
    scores = score_split(solution.forces[window], solution.cops[window],
                         solution.moments[window, :, 2], meas.forces[idx][window],
                         meas.cops[idx][window], meas.free_moments[idx][window], heading,
                         trial.mass * trial.gravity)
    base = {"strategy": label, "support": support, "demand": demand, "trial": trial.name,
            "subject": trial.subject, "condition": trial_condition(trial.name),
            "samples": int(window.sum()), **_total_scores(trial, solution, problem, idx),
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
        rows.append(row)
    return rows


def _failed_rows(trial: Trial, label: str, support: str, error: str,
                 demand: str = "plates") -> list[dict]:
    return [{"strategy": label, "support": support, "demand": demand, "trial": trial.name,
             "subject": trial.subject, "condition": trial_condition(trial.name),
             "component": comp, "value": np.nan, "r": np.nan, "error": error}
            for comp in COMPONENTS + ("cop", "free_moment")]


def summarise(validation: pd.DataFrame) -> pd.DataFrame:
    """One row per strategy: mean / median / max over trials (columns
    :data:`SUMMARY_COLUMNS` then :data:`EXTRA_SUMMARY_COLUMNS`)."""
    rows = []
    for label, group in validation.groupby("strategy", sort=False):
        by = {c: g.set_index("trial") for c, g in group.groupby("component")}
        ok = by["vertical"]["value"].notna()
        row = {"strategy": label, "support": group["support"].iloc[0], "trials": int(ok.sum()),
               "failed_trials": int((~ok).sum())}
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
    """A loaded trial with its Problem (``index``: the Problem's samples in the trial;
    ``support`` 'kinematic' or 'plates'; ``margin`` [s] the stance widening; ``demand``
    'plates' or 'markers', where the Problem's total wrench came from)."""

    trial: Trial
    problem: object
    index: np.ndarray
    support: str
    margin: float = 0.0
    demand: str = "plates"

    @property
    def support_label(self) -> str:
        label = SUPPORT_LABELS[self.support]
        if self.support == "kinematic" and self.margin > 0:
            label += f", stances widened by {1000 * self.margin:g} ms"
        return label


def prepare(data_dir, oracle: bool = False, *, settings: LabSettings | None = None,
            masses: dict | None = None, threshold: float = 20.0, trials=None,
            notes: list | None = None, margin: float = 0.0, demand: str = "plates",
            sexes: dict | None = None) -> list[PreparedTrial]:
    """Load the trials of ``data_dir`` (or the ``trials`` paths) and build their
    Problems (support from kinematic events, each stance widened by ``margin`` s at
    both ends, or from the plates with ``oracle``). ``demand`` 'plates': the total
    wrench is the plates' sum; 'markers': it comes from the body-segment model of the
    markers (:mod:`.segments`, tables chosen by ``sexes`` subject -> 'male' / 'female',
    default from ``anthropometrics.csv``; cut-off ``settings.marker_cutoff``, clock
    offset ``settings.marker_lead``).
    Warnings (missing markers, fallbacks, estimated segments) go to ``notes``."""
    if demand not in DEMANDS:
        raise ValueError(f"demand must be one of {DEMANDS}, got {demand!r}")
    support = "plates" if oracle else "kinematic"
    settings = settings or LabSettings()
    if demand == "markers" and sexes is None:
        sexes = read_sexes(data_dir) if data_dir is not None else {}
    paths = [Path(p) for p in trials] if trials is not None else find_trials(data_dir)
    if not paths:
        raise FileNotFoundError(f"no trials (.trc with a _grf.mot) under {data_dir}")
    masses = read_masses(data_dir) if masses is None else masses
    out = []
    for path in paths:
        subject = path.parent.name
        if subject not in masses:
            raise ValueError(f"no mass for subject {subject!r} (trial {path.name}); "
                             "give masses= or an anthropometrics.csv")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            trial = load_trial(path, settings=settings, mass=masses[subject], subject=subject,
                               threshold=threshold)
        if notes is not None:
            notes += [f"{path.stem}: {w.message}" for w in caught]
        body = None
        if demand == "markers":
            markers = read_trc(path, default_units=settings.marker_units)
            try:
                model = body_model(markers, settings.body_markers, settings.frame,
                                   masses[subject], sexes.get(subject), settings.marker_cutoff)
            except SegmentError as exc:
                raise SegmentError(f"{path.name}: {exc}") from None
            times = np.clip(trial.time - settings.marker_lead, model.time[0], model.time[-1])
            body = body_demand(model, times)
            if notes is not None:
                notes += [f"{path.stem}: {note}" for note in model.notes]
        problem, idx = trial.problem(support, margin, body=body)
        out.append(PreparedTrial(trial, problem, idx, support, margin, demand))
    return out


def evaluate(prepared: list[PreparedTrial], strategies=None,
             keep_solutions: bool = False) -> ValidationResult:
    """Solve and score every prepared trial with ``strategies`` (None: every
    registered one; else names or (name, params) pairs). ``keep_solutions`` keeps
    ``(problem, solution)`` per (trial, strategy label) in ``result.solutions``."""
    rows: list[dict] = []
    traces: dict = {}
    notes: list[str] = []
    solutions: dict = {}
    for item in prepared:
        trial, problem, idx, support = item.trial, item.problem, item.index, item.support_label
        trace = {"time": problem.time, "measured": trial.measured.forces[idx, :, 2],
                 "window": trial.measured_double_support[idx], "feet": trial.feet,
                 "weight": trial.mass * trial.gravity, "predicted": {},
                 "total_plates": trial.force[idx, 2], "total_demand": problem.force[:, 2],
                 "demand": item.demand}
        for name, params in _strategy_list(strategies):
            label = _label(name, params)
            try:
                solution = get_strategy(name, **params).solve(problem)
            except Exception as exc:  # one failing strategy must not stop the others
                rows += _failed_rows(trial, label, support, f"{type(exc).__name__}: {exc}",
                                     item.demand)
                notes.append(f"{trial.name}: {label} failed: {exc}")
                continue
            rows += _score_rows(trial, label, support, solution, problem, idx, item.demand)
            trace["predicted"][label] = solution.forces[..., 2]
            if keep_solutions:
                solutions[(trial.name, label)] = (problem, solution)
        traces[trial.name] = trace
    validation = pd.DataFrame(rows)
    return ValidationResult(validation, summarise(validation), traces, notes, solutions)


def validate(data_dir, strategies=None, oracle: bool = False, *,
             settings: LabSettings | None = None, masses: dict | None = None,
             threshold: float = 20.0, trials=None, margin: float = 0.0,
             demand: str = "plates", keep_solutions: bool = False) -> ValidationResult:
    """Run ``strategies`` (None: every registered one; else names or (name, params)
    pairs) over the trials of ``data_dir`` (or the ``trials`` paths given).

    ``oracle=False``: support from kinematic events; ``oracle=True``: support mask
    from the plates (labelled ``plates (oracle)``). ``margin`` [s] widens each
    kinematic stance at both ends (labelled in the ``support`` column). ``masses``
    subject -> kg defaults to the ``anthropometrics.csv`` found under ``data_dir``.
    ``demand``: 'plates' (the plates' sum) or 'markers' (the body-segment model).
    """
    notes: list[str] = []
    prepared = prepare(data_dir, oracle, settings=settings, masses=masses,
                       threshold=threshold, trials=trials, notes=notes, margin=margin,
                       demand=demand)
    result = evaluate(prepared, strategies, keep_solutions)
    result.notes = notes + result.notes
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
