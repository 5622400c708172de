"""The clock of double-support transitions, shared by the rules that use time within
double support (:mod:`.smooth_transition`, the phase prior of :mod:`.rocker_lever`).

A transition runs from an observed heel strike to the matching toe off
(:mod:`grfdist.support_phases`; events at the first sample of the new state). Per sample of
a transition: ``t = time - heel_strike`` [s], the duration ``D = toe_off -
heel_strike`` [s], ``x = 2 t / D`` in [0, 2) (Ren et al.'s ``t / T`` with ``T = D / 2``),
the leading foot (the one that landed) and the trailing foot (the one that lifts
off). Every other double-support sample carries the reason it is not one
(:data:`REASONS`):

- ``1`` no heel strike observed: the phase starts with the trajectory or both feet
  landed together;
- ``2`` no toe off observed: the phase ends with the trajectory or both feet lift off
  together;
- ``3`` neither event observed;
- ``4`` the landing foot lifts off again (no matching toe off).

``0`` marks a transition sample and ``-1`` a sample outside double support. Real time
stamps are required (strictly increasing, in seconds): a Problem built without them
numbers the samples 0, 1, 2 s, which a rule of time would take literally.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..problem import Problem
from ..support_phases import ScheduleError, support_schedule
from ..strategy import StrategyError

__all__ = ["REASONS", "PhaseClock", "check_time_stamps", "phase_clock", "transition_clock"]

#: codes of a sample's reason (-1: not double support)
REASONS = ("transition", "no_heel_strike", "no_toe_off", "no_events", "landing_foot_lifts")


class PhaseClock(NamedTuple):
    """Per-sample timing of the transitions, arrays of length T (NaN or -1 outside
    transitions), and why a double-support sample is not one (:data:`REASONS`)."""

    x: np.ndarray  # 2 t / D
    t: np.ndarray  # s, time since the heel strike
    half_duration: np.ndarray  # s, D / 2
    leading: np.ndarray  # contact index
    trailing: np.ndarray  # contact index
    reference: np.ndarray  # sample index of the heel strike
    reason: np.ndarray  # int8, index into REASONS; -1 outside double support


def phase_clock(problem: Problem, schedule) -> PhaseClock:
    """Time since heel strike and half duration of every transition sample of
    ``schedule`` (:class:`grfdist.support_phases.SupportSchedule` of ``problem``), and the
    reason code of every other double-support sample. Loops over phases, not samples."""
    n_t = problem.n_samples
    time = problem.time
    clock = PhaseClock(
        x=np.full(n_t, np.nan), t=np.full(n_t, np.nan), half_duration=np.full(n_t, np.nan),
        leading=np.full(n_t, -1), trailing=np.full(n_t, -1), reference=np.full(n_t, -1),
        reason=np.full(n_t, -1, dtype=np.int8))
    for phase in schedule.phases:
        rows = slice(phase.start, phase.stop)
        if not phase.consistent:
            clock.reason[rows] = REASONS.index("landing_foot_lifts")
            continue
        if not phase.complete:
            missing = ("no_events" if phase.heel_strike is None and phase.toe_off is None
                       else "no_heel_strike" if phase.heel_strike is None else "no_toe_off")
            clock.reason[rows] = REASONS.index(missing)
            continue
        t = time[rows] - phase.heel_strike
        clock.t[rows] = t
        clock.half_duration[rows] = phase.duration / 2.0
        clock.x[rows] = 2.0 * t / phase.duration
        clock.leading[rows] = phase.leading
        clock.trailing[rows] = phase.trailing
        clock.reference[rows] = phase.start
        clock.reason[rows] = REASONS.index("transition")
    return clock


def transition_clock(problem: Problem, rule: str) -> tuple:
    """``(schedule, clock)`` of ``problem``'s support mask, after
    :func:`check_time_stamps`; errors name ``rule``."""
    check_time_stamps(problem.time, rule)
    try:
        schedule = support_schedule(problem.support, problem.time)
    except ScheduleError as exc:
        raise StrategyError(f"{rule}: {exc}") from None
    return schedule, phase_clock(problem, schedule)


def check_time_stamps(time, rule: str) -> None:
    """Clear errors, naming ``rule``, for time stamps a clock of transitions cannot use."""
    time = np.asarray(time, dtype=float)
    if time.ndim != 1:
        raise StrategyError(f"{rule} needs time stamps of shape (T,), got {time.shape}")
    bad = ~np.isfinite(time)
    if bad.any():
        raise StrategyError(f"{rule} needs finite time stamps; problem.time is "
                            f"not finite at sample {int(np.argmax(bad))}")
    steps = np.diff(time)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise StrategyError(f"{rule} needs strictly increasing time stamps [s]; "
                            f"problem.time does not increase at sample {k} "
                            f"({time[k - 1]:.9g} s then {time[k]:.9g} s)")
