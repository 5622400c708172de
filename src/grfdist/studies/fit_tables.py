"""Markdown pages of rocker_lever's fit studies on recorded gait
(:mod:`grfdist.studies.fitting`, :mod:`grfdist.studies.event_studies`): the
leave-one-subject-out fit and the comparison of gait-event methods."""

from __future__ import annotations

from .fitting import IN_SAMPLE, LosoResult
from .event_studies import EventMethodComparison
from ..human.validation import CITATION
from ..experiment.tables import markdown_table

__all__ = ["event_methods_markdown", "loso_markdown"]

#: columns of the event-method table shown in Markdown (then every ``*_defaults``)
EVENT_COLUMNS = ["heel_strike", "toe_off", "heel_strike_ms_mean", "heel_strike_ms_sd",
                 "heel_strike_ms_min", "heel_strike_ms_max", "toe_off_ms_mean", "toe_off_ms_sd",
                 "toe_off_ms_min", "toe_off_ms_max", "rocker_lever_fit_in_sample",
                 "rocker_lever_loso_held_out", "rocker_lever_loso_held_out_max"]


def loso_markdown(result: LosoResult, support: str) -> str:
    """The parameters per fold and the held-out / in-sample scores of one
    leave-one-subject-out fit (``support``: the support label shown in the title)."""
    scores, folds = result
    held = scores[scores.held_out != IN_SAMPLE]
    ins = scores[scores.held_out == IN_SAMPLE]
    lines = [f"# rocker_lever: leave-one-subject-out fit (support: {support})", "",
             f"Data: {CITATION}", "",
             "Parameters per fold (fitted on the other subjects):", "",
             markdown_table(folds), "",
             "| scores over the trials | vertical % BW mean | median | max | AP % BW mean | "
             "ML % BW mean | CoP mm mean |", "|---|---|---|---|---|---|---|"]
    for label, t in (("held-out (LOSO)", held), ("in-sample (fit on all)", ins)):
        lines.append(f"| {label} | {t.vertical.mean():.2f} | {t.vertical.median():.2f} | "
                     f"{t.vertical.max():.2f} | {t.ap.mean():.2f} | {t.ml.mean():.2f} | "
                     f"{t.cop.mean():.1f} |")
    return "\n".join(lines) + "\n"


def event_methods_markdown(comparison: EventMethodComparison) -> str:
    """Event errors and scores per pair of gait-event methods, the pair chosen inside
    each fold and the held-out score of that select-then-fit procedure."""
    table = comparison.table
    short = table[EVENT_COLUMNS + [c for c in table.columns if c.endswith("_defaults")]]
    return "\n".join([
        "# Gait-event methods: marker events and strategy scores", "", f"Data: {CITATION}", "",
        "Event errors: marker event minus plate onset / release (20 N) [ms]. Scores: mean "
        "vertical RMSE [% BW] over the scored trials; `*_defaults` every strategy with its "
        "default parameters (rocker_lever's were fitted to these trials with the plates' "
        "support: in-sample); `rocker_lever_loso_held_out` its leave-one-subject-out fit.",
        "", markdown_table(short), "",
        "Pair chosen inside each fold (lowest training-subject score of the fold's fit), "
        "scored on the held-out subject:", "", markdown_table(comparison.chosen), "",
        f"Mean held-out vertical RMSE of the select-then-fit procedure: "
        f"{comparison.select_then_fit:.2f} % BW (per trial)."]) + "\n"
