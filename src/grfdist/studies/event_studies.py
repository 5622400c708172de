"""Studies of the kinematic support mask behind rocker_lever's validation: scores
over the whole Problem window, sensitivity to late heel strikes and early toe offs,
and the comparison of the gait-event methods (each pair fitted leave-one-subject-out
with :mod:`.fitting`).

All scores are RMSE in % body weight (:mod:`grfdist.human.validation.scoring`); times in s,
event errors in ms. Nothing here writes files.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..registry import get_strategy
from ..human.body.events import EVENT_METHODS, GaitEvent
from .fitting import IN_SAMPLE, LosoResult, loso
from ..human.recordings.settings import LabSettings
from ..human.validation import PreparedTrial, evaluate, event_errors, prepare

__all__ = ["SHIFTS", "EventMethodComparison", "compare_event_methods", "event_method_pairs",
           "select_then_fit", "shift_events", "shift_sensitivity", "whole_window"]

#: event shifts [s] of :func:`shift_sensitivity`: heel strikes later, toe offs earlier
SHIFTS = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06)


def whole_window(prepared: list[PreparedTrial], strategy: str = "rocker_lever") -> pd.DataFrame:
    """Per trial, ``strategy``'s (default parameters) vertical error over *all* the
    Problem's samples, not only the measured double support that the validation
    scores: the single-support samples next to it are where a support mask that is
    too wide shows (a foot in the mask whose plate reads nothing). Columns ``trial``,
    ``vertical_all`` and ``vertical_outside`` (RMSE [% BW] per foot, mean of the feet,
    over every sample / over the samples outside the measured double support; NaN when
    there is none), ``phantom_max`` [% BW] the largest vertical force given to a foot
    whose plate carries no more than the threshold."""
    rows = []
    for item in prepared:
        trial, idx = item.trial, item.index
        predicted = get_strategy(strategy).solve(item.problem).forces[..., 2]
        measured = trial.measured.forces[idx, :, 2]
        weight = trial.mass * trial.gravity

        def foot_rmse(mask):
            if not mask.any():
                return np.nan
            err = predicted[mask] - measured[mask]
            return 100.0 * float(np.mean(np.sqrt(np.mean(err ** 2, axis=0)))) / weight

        unloaded = ~trial.plate_loaded[idx]
        rows.append({"trial": trial.name, "vertical_all": foot_rmse(np.ones(len(idx), bool)),
                     "vertical_outside": foot_rmse(~trial.measured_double_support[idx]),
                     "phantom_max": 100.0 * float(np.max(predicted[unloaded], initial=0.0)) / weight})
    return pd.DataFrame(rows)


def shift_events(item: PreparedTrial, kind: str, shift: float) -> PreparedTrial:
    """``item`` with every kinematic event of ``kind`` ('heel_strike' or 'toe_off')
    moved by ``shift`` s (positive: later) and its Problem rebuilt (same margin)."""
    if kind not in ("heel_strike", "toe_off"):
        raise ValueError(f"event kind must be 'heel_strike' or 'toe_off', got {kind!r}")
    if item.support != "kinematic":
        raise ValueError(f"trial {item.trial.name}: events do not set the {item.support!r} "
                         "support; shifting them needs kinematic support")
    events = [GaitEvent(e.foot, e.kind, e.time + shift if e.kind == kind else e.time)
              for e in item.trial.events]
    trial = dataclasses.replace(item.trial, events=events)
    problem, idx = trial.problem("kinematic", item.margin)
    return PreparedTrial(trial, problem, idx, "kinematic", item.margin)


def shift_sensitivity(prepared: list[PreparedTrial], strategies=("rocker_lever", "pseudo_inverse"),
                      shifts=SHIFTS) -> pd.DataFrame:
    """Mean vertical RMSE [% BW] of each of ``strategies`` (default parameters) when
    every kinematic heel strike comes ``shift`` s later, or every toe off ``shift`` s
    earlier, than detected: how much the support mask may err on the costly side
    before the split suffers. One row per (event, shift): ``event``, ``shift_ms``
    (signed: toe-off rows negative), then one column per strategy."""
    rows = []
    for kind, sign in (("heel_strike", 1.0), ("toe_off", -1.0)):
        for shift in shifts:
            moved = [shift_events(item, kind, sign * shift) for item in prepared]
            summary = evaluate(moved, list(strategies)).summary.set_index("strategy")
            rows.append({"event": kind, "shift_ms": round(1000 * sign * shift),
                         **{name: summary.loc[name, "vertical_rmse_bw_mean"] for name in strategies}})
    return pd.DataFrame(rows)


def event_method_pairs(data_dir, methods=EVENT_METHODS) -> dict[tuple[str, str], list[PreparedTrial]]:
    """(heel-strike method, toe-off method) -> the trials of ``data_dir`` prepared with
    that pair (kinematic support), for every pair of ``methods``."""
    return {(hs, to): prepare(data_dir, settings=LabSettings(heel_strike_method=hs, toe_off_method=to))
            for hs, to in itertools.product(methods, methods)}


def select_then_fit(fits: dict[tuple[str, str], LosoResult]) -> pd.DataFrame:
    """For each held-out subject, the event pair whose fold fit has the lowest mean
    vertical RMSE over that fold's *training* subjects, and that fit's score on the
    held-out subject: an estimate of the whole choose-events-then-fit procedure on a
    new subject. Columns ``held_out``, ``heel_strike``, ``toe_off``,
    ``train_vertical``, ``held_out_vertical`` [% BW, mean over the held-out trials],
    ``held_out_trials``."""
    first = next(iter(fits.values())).folds
    rows = []
    for subject in [s for s in first.held_out if s != IN_SAMPLE]:
        def train_score(pair):
            folds = fits[pair].folds
            return float(folds.loc[folds.held_out == subject, "train_vertical"].iloc[0])
        pair = min(fits, key=train_score)
        scores = fits[pair].scores
        held = scores[scores.held_out == subject]
        rows.append({"held_out": subject, "heel_strike": pair[0], "toe_off": pair[1],
                     "train_vertical": train_score(pair),
                     "held_out_vertical": float(held.vertical.mean()),
                     "held_out_trials": len(held)})
    return pd.DataFrame(rows)


class EventMethodComparison(NamedTuple):
    """``table``: one row per event pair (``heel_strike``, ``toe_off``; marker-minus-plate
    event errors ``{event}_ms_{mean,sd,min,max}``; ``rocker_lever_loso_held_out`` /
    ``_max`` and ``rocker_lever_fit_in_sample`` [% BW]; ``{strategy}_defaults`` every
    strategy's mean vertical RMSE with default parameters); ``chosen``: the
    :func:`select_then_fit` table; ``select_then_fit``: its held-out vertical RMSE
    [% BW], mean over the held-out trials."""

    table: pd.DataFrame
    chosen: pd.DataFrame
    select_then_fit: float


def compare_event_methods(pairs: dict[tuple[str, str], list[PreparedTrial]]) -> EventMethodComparison:
    """Every event pair of ``pairs`` (from :func:`event_method_pairs`): marker event
    errors, every strategy's in-sample scores (default parameters) and the
    leave-one-subject-out fit of rocker_lever; then :func:`select_then_fit`."""
    rows, fits = [], {}
    for (hs, to), prepared in pairs.items():
        errors = event_errors(prepared).groupby("event")["error_ms"]
        summary = evaluate(prepared).summary.set_index("strategy")["vertical_rmse_bw_mean"]
        fits[(hs, to)] = fit = loso(prepared)
        held = fit.scores[fit.scores.held_out != IN_SAMPLE].vertical
        row = {"heel_strike": hs, "toe_off": to}
        for kind, group in errors:
            row[f"{kind}_ms_mean"], row[f"{kind}_ms_sd"] = group.mean(), group.std()
            row[f"{kind}_ms_min"], row[f"{kind}_ms_max"] = group.min(), group.max()
        row.update({"rocker_lever_loso_held_out": held.mean(),
                    "rocker_lever_loso_held_out_max": held.max(),
                    "rocker_lever_fit_in_sample":
                        fit.scores[fit.scores.held_out == IN_SAMPLE].vertical.mean()})
        row.update({f"{name}_defaults": value for name, value in summary.items()})
        rows.append(row)
    chosen = select_then_fit(fits)
    nested = float((chosen.held_out_vertical * chosen.held_out_trials).sum()
                   / chosen.held_out_trials.sum())
    return EventMethodComparison(pd.DataFrame(rows), chosen, nested)
