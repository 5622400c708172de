"""The validation of strategies against measured human double support: every case
(:mod:`.cases`: a scored window of a trial as a Problem) is solved by the one solve loop
every run shares (:func:`grfdist.comparison.solve_each`: failures isolated, labels kept),
its equilibrium checked with :func:`grfdist.equilibrium_residual` and each split scored
against the plates over the measured double support (:mod:`.rows`, :mod:`.scoring`);
the summary's means are over windows. A run that scores nothing fails. The files of a
validation run are written by :mod:`grfdist.experiment.recorded`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pandas as pd

from ...comparison import solve_each, strategy_entries
from ...metrics import DEFAULT_LOAD_SHARE
from .cases import PreparedTrial, load_cases
from .rows import _condition, failed_rows, score_rows, summarise
from .specs import ValidationError

__all__ = ["ValidationResult", "case_keys", "evaluate", "event_errors", "validate"]


@dataclass
class ValidationResult:
    """``validation`` (one row per strategy x window x component; excluded trials as
    rows with an ``error``), ``summary`` (one row per strategy, :func:`.rows.summarise`
    of ``validation``, computed when first read: a fit that scores thousands of
    parameter sets reads only ``validation``), ``traces`` per scored
    window for the figures, ``notes`` (warnings, skipped windows), ``excluded``
    (:class:`~.specs.Exclusion`), ``citation`` of the data (None: none given),
    ``solutions`` (window key, label) -> (problem, solution) when kept (the key as in
    ``traces``: :func:`case_keys`), ``cases`` the scored windows."""

    validation: pd.DataFrame
    traces: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    excluded: list = field(default_factory=list)
    citation: str | None = None
    skipped: list = field(default_factory=list)
    solutions: dict = field(default_factory=dict)
    cases: list = field(default_factory=list)

    @cached_property
    def summary(self) -> pd.DataFrame:
        return summarise(self.validation)

    def case_solutions(self):
        """``(case, key, {label: solution})`` of every scored window in order, from the kept
        ``solutions`` (empty where none was kept or every strategy failed)."""
        for case, key in zip(self.cases, case_keys(self.cases)):
            yield case, key, {label: s for (k, label), (_, s) in self.solutions.items() if k == key}


def case_keys(cases: list[PreparedTrial]) -> list[str]:
    """The name of each case in traces, figures and files: the trial's name, or
    ``<trial>_ds<k>`` when the trial has several scored windows."""
    several = {c.trial.name for c in cases if c.window > 0}
    return [f"{c.trial.name}_ds{c.window}" if c.trial.name in several else c.trial.name
            for c in cases]


def _trace(case: PreparedTrial) -> dict:
    """What the trial figure draws of a case (the predictions are added per strategy)."""
    trial, idx = case.trial, case.index
    return {"time": case.problem.time, "measured": trial.measured.forces[idx, :, 2],
            "window": case.scored_mask, "feet": trial.feet, "weight": trial.mass * trial.gravity,
            "predicted": {}, "total_plates": trial.force[idx, 2],
            "total_demand": case.problem.force[:, 2], "demand": case.demand}


def evaluate(prepared: list[PreparedTrial], strategies=None, excluded: list | None = None,
             keep_solutions: bool = False, load_share: float = DEFAULT_LOAD_SHARE) -> ValidationResult:
    """Solve and score every prepared window with ``strategies`` (None: every registered
    one; else :func:`grfdist.comparison.strategy_entries` items: names, (name, params)
    pairs, (name, params, label) triples); ``excluded`` trials become rows with their
    reason in ``error``; ``load_share``: the share of the measured total normal force from
    which a predicted foot's CoP is scored. ``keep_solutions`` keeps ``(problem,
    solution)`` per (window key, strategy label) in ``result.solutions``."""
    entries = strategy_entries(strategies)
    rows: list[dict] = []
    traces: dict = {}
    notes: list[str] = []
    solutions: dict = {}
    for case, key in zip(prepared, case_keys(prepared)):
        trial = case.trial
        trace = traces[key] = _trace(case)
        solved = solve_each(case.problem, entries)
        for label, error in {**solved.skipped, **solved.failed}.items():
            rows += failed_rows(trial.name, trial.subject, _condition(trial), label,
                                case.support_label, error, case.window, case.demand)
            notes.append(f"{trial.name} (subject {trial.subject}): {label} "
                         f"{'skipped' if label in solved.skipped else 'failed'}: {error}")
        for solution in solved.solutions:
            rows += score_rows(case, solution.strategy, solution, load_share)
            trace["predicted"][solution.strategy] = solution.forces[..., 2]
            if keep_solutions:
                solutions[(key, solution.strategy)] = (case.problem, solution)
    support = prepared[0].support_label if prepared else ""
    demand = prepared[0].demand if prepared else "plates"
    for exc in excluded or []:
        for entry in entries:
            rows += failed_rows(exc.trial, exc.subject, "", entry.label, support,
                                f"excluded: {exc.reason}", exc.window, demand)
    validation = pd.DataFrame(rows)
    return ValidationResult(validation, traces, notes,
                            list(excluded or []), solutions=solutions, cases=list(prepared))


def validate(data_dir, strategies=None, oracle: bool = False, *, citation: str | None = None,
             keep_solutions: bool = False, load_share: float = DEFAULT_LOAD_SHARE,
             **options) -> ValidationResult:
    """Run ``strategies`` (as in :func:`evaluate`) over the trials of ``data_dir`` (or
    ``trials=``: paths or :class:`~.specs.TrialSpec`); ``options`` are those of
    :func:`.cases.load_cases` (settings, masses, threshold, trials, margin, windows,
    forces, mass, demand, sexes).

    ``oracle=False``: support from kinematic events; ``oracle=True``: support mask
    from the plates (labelled ``plates (oracle)``). Trials that fail a check are
    excluded and listed (``excluded``, rows with an ``error``); a run that scores no
    window raises :class:`~.specs.ValidationError` listing why. ``keep_solutions``
    keeps each split (``result.solutions``)."""
    prepared = load_cases(data_dir, oracle, **options)
    if not prepared.cases:
        raise ValidationError("no trial scored: " + "; ".join(e.message() for e in prepared.excluded))
    result = evaluate(prepared.cases, strategies, prepared.excluded, keep_solutions, load_share)
    result.notes = prepared.notes + [e.message() for e in prepared.excluded] + result.notes
    result.citation = citation
    result.skipped = prepared.skipped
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
