"""Support-schedule analysis: contact events and double-support phases from a support mask.

Event convention (sampled masks): an event happens *at the first sample of the new
state*. Contact k touches down (heel strike) at sample i when it supports at i and not
at i - 1; it lifts off (toe off) at sample i when it supports at i - 1 and not at i.
The event time is ``time[i]`` [s]. A contact that supports at sample 0 has no observed
touchdown (it may have landed earlier); one that supports at the last sample has no
observed lift-off.

A double-support phase is a maximal run of consecutive samples ``start:stop`` in which
exactly two contacts, always the same pair, support. Its roles:

- **leading** foot: the member of the pair that touched down at ``start`` (its heel
  strike opens the phase, at ``heel_strike = time[start]``);
- **trailing** foot: the member that lifts off at ``stop`` (``toe_off = time[stop]``),
  i.e. it carries load before the phase and leaves after it.

When only one of the two events is observed the other role follows from it (the
other member of the pair). When neither is observed (a phase cut by both ends of the
trajectory, or one entered or left through more than two supporting contacts) the
roles are unknown (``-1``). A phase whose landing foot is also the foot that lifts
off (a touch-and-go of the leading foot) keeps the landing foot as leading and is
marked ``consistent = False``.

Phases are found with array operations; the only Python loop runs over phases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import GrfdistError
from .problem import support_mask

__all__ = ["DoubleSupportPhase", "ScheduleError", "SupportSchedule", "support_schedule"]


class ScheduleError(GrfdistError, ValueError):
    """Invalid support mask or time stamps (the message names the field and sample)."""


@dataclass(frozen=True)
class DoubleSupportPhase:
    """One double-support phase: samples ``start:stop`` (stop exclusive).

    ``pair``: the two supporting contact indices (ascending). ``leading`` / ``trailing``:
    contact indices, -1 when unknown. ``heel_strike`` / ``toe_off`` [s]: event times,
    None when the event is not observed (``cut_start`` / ``cut_end``: the phase touches
    the first / last sample of the trajectory).
    """

    start: int
    stop: int
    pair: tuple[int, int]
    leading: int
    trailing: int
    heel_strike: float | None
    toe_off: float | None
    cut_start: bool
    cut_end: bool
    consistent: bool = True

    @property
    def n_samples(self) -> int:
        return self.stop - self.start

    @property
    def complete(self) -> bool:
        """Both events observed."""
        return self.heel_strike is not None and self.toe_off is not None

    @property
    def duration(self) -> float | None:
        """``toe_off - heel_strike`` [s] when both events are observed, else None."""
        return self.toe_off - self.heel_strike if self.complete else None


@dataclass(frozen=True, eq=False)
class SupportSchedule:
    """Contact events and double-support phases of a support mask (T, N)."""

    time: np.ndarray  # (T,) s
    support: np.ndarray  # (T, N) bool
    touchdown: np.ndarray  # (T, N) bool, True at the first sample of each observed stance
    liftoff: np.ndarray  # (T, N) bool, True at the first sample of each observed swing
    phases: tuple[DoubleSupportPhase, ...]

    @property
    def phase_of_sample(self) -> np.ndarray:
        """(T,) index into :attr:`phases` of every sample, -1 outside double support."""
        index = np.full(self.time.shape[0], -1, dtype=int)
        for p, phase in enumerate(self.phases):
            index[phase.start:phase.stop] = p
        return index

    def touchdown_times(self, contact: int) -> np.ndarray:
        """Observed touchdown (heel strike) times of ``contact`` [s]."""
        return self.time[self.touchdown[:, contact]]

    def liftoff_times(self, contact: int) -> np.ndarray:
        """Observed lift-off (toe off) times of ``contact`` [s]."""
        return self.time[self.liftoff[:, contact]]


def support_schedule(support, time) -> SupportSchedule:
    """Analyse ``support`` (T, N) bool (or 0/1) with time stamps ``time`` (T,) [s],
    strictly increasing. See the module docstring for the conventions."""
    support = _check_support(support)
    time = _check_time(time, support.shape[0])
    t = support.shape[0]
    previous = np.vstack([support[:1], support[:-1]])  # sample 0: no observed change
    touchdown = support & ~previous
    liftoff = ~support & previous

    double = support.sum(axis=1) == 2
    # identify the supporting pair of each double-support sample by a code, so that a
    # change of pair (possible with N > 2) splits the run
    n = support.shape[1]
    if n > 62:
        raise ScheduleError(f"support: at most 62 contacts can be analysed, got {n}")
    weights = 2 ** np.arange(n, dtype=np.int64)
    code = np.where(double, support.astype(np.int64) @ weights, -1)
    change = np.flatnonzero(np.diff(code) != 0) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [t]])
    keep = code[starts] >= 0

    phases = []
    for start, stop in zip(starts[keep], stops[keep]):
        phases.append(_phase(int(start), int(stop), support, touchdown, liftoff, time))
    touchdown.setflags(write=False)
    liftoff.setflags(write=False)
    return SupportSchedule(time=time, support=support, touchdown=touchdown, liftoff=liftoff,
                           phases=tuple(phases))


def _phase(start, stop, support, touchdown, liftoff, time) -> DoubleSupportPhase:
    t = support.shape[0]
    pair = tuple(int(k) for k in np.flatnonzero(support[start]))
    cut_start, cut_end = start == 0, stop == t
    landed = [k for k in pair if touchdown[start, k]] if not cut_start else []
    lifted = [k for k in pair if liftoff[stop, k]] if not cut_end else []
    leading = landed[0] if len(landed) == 1 else -1
    trailing = lifted[0] if len(lifted) == 1 else -1
    consistent = True
    if leading >= 0 and trailing >= 0 and leading == trailing:
        consistent = False  # the landing foot leaves again; it stays the leading one
        trailing = pair[1] if leading == pair[0] else pair[0]
    elif leading >= 0:
        trailing = pair[1] if leading == pair[0] else pair[0]
    elif trailing >= 0:
        leading = pair[1] if trailing == pair[0] else pair[0]
    return DoubleSupportPhase(
        start=start, stop=stop, pair=pair, leading=leading, trailing=trailing,
        heel_strike=float(time[start]) if len(landed) == 1 else None,
        toe_off=float(time[stop]) if len(lifted) == 1 else None,
        cut_start=cut_start, cut_end=cut_end, consistent=consistent)


def _check_support(support) -> np.ndarray:
    arr = np.asarray(support)
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ScheduleError(f"support must have shape (T, N) with T, N >= 1, got {arr.shape}")
    return support_mask(arr, ScheduleError)


def _check_time(time, t: int) -> np.ndarray:
    try:
        arr = np.array(time, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ScheduleError(f"time must be numeric with shape (T,) = ({t},): {exc}") from None
    if arr.shape != (t,):
        raise ScheduleError(f"time must have shape (T,) = ({t},), got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ScheduleError(f"time has a non-finite value at sample {int(np.argmax(bad))}")
    steps = np.diff(arr)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0)) + 1
        raise ScheduleError(f"time must increase strictly; it does not at sample {k} "
                            f"(time[{k - 1}] = {arr[k - 1]:.9g} s, time[{k}] = {arr[k]:.9g} s)")
    arr.setflags(write=False)
    return arr
