"""Windows of a recorded trial's Problems (:meth:`~grfdist.human.validation.trial.Trial.windows`).

A Problem needs the demand to be the *whole* ground reaction. In the kinematic mode a
window runs over one kinematic double support together with the single supports next
to it; :meth:`Trial.windows` gives one per complete double support during which the
plates carry both feet (``all``), or the one of them with the highest mean total
vertical force (``best``), and lists the double supports cut by the recording's ends
or off the plates as skipped (:meth:`Trial.window`: the most loaded double support,
cut or not). A window runs from the later of the leaving foot's heel strike and the
arriving foot's previous toe off, to the earlier of the arriving foot's toe off and
the leaving foot's next heel strike, cut to the samples where the total vertical
force exceeds ``threshold`` (:func:`support_span`). In the oracle mode the window is
every sample where the total exceeds ``threshold``.

Each run of samples where both feet's plates are loaded belongs to one window
(:func:`owned_plate_samples`), so that no sample is scored twice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["WINDOW_CHOICES", "Window", "longest_run", "owned_plate_samples", "runs", "scored_windows",
           "support_span"]

#: values of ``windows``: every complete double support, or the one of highest load
WINDOW_CHOICES = ("all", "best")


@dataclass(frozen=True)
class Window:
    """One scored window of a trial: ``number`` (0, 1, ... in time order), ``index``
    (S,) its samples in the trial, ``support`` (S, N) the support mask, ``scored``
    (S,) the samples it scores (the plate double support it owns)."""

    number: int
    index: np.ndarray
    support: np.ndarray
    scored: np.ndarray


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, stop) of every run of True."""
    padded = np.concatenate([[False], mask, [False]]).astype(int)
    edges = np.flatnonzero(np.diff(padded))
    return list(zip(edges[::2], edges[1::2]))


def longest_run(mask: np.ndarray) -> np.ndarray:
    """The sample indices of the longest run of True (the first of equal ones); empty
    without one."""
    found = runs(mask)
    if not found:
        return np.zeros(0, dtype=int)
    start, stop = max(found, key=lambda r: r[1] - r[0])
    return np.arange(start, stop)


def support_span(kin: np.ndarray, total_ok: np.ndarray, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
    """(index (S,), support (S, N)) of the double support [start, stop) of the
    kinematic support ``kin`` (T, 2) with the single supports next to it: back while
    only the leaving foot is down, on while only the arriving one is, cut to the
    longest run of ``total_ok`` (T,) (total vertical force above the threshold)."""
    n = len(kin)
    # the foot in support before the double support leaves at its end
    before = max(start - 1, 0)
    leaving = int(np.argmax(kin[before])) if kin[before].sum() == 1 else None
    if leaving is None:
        after = min(stop, n - 1)
        arriving = int(np.argmax(kin[after])) if kin[after].sum() == 1 else 0
        leaving = 1 - arriving
    arriving = 1 - leaving
    lo = start
    while lo > 0 and kin[lo - 1, leaving] and not kin[lo - 1, arriving]:
        lo -= 1
    hi = stop
    while hi < n and kin[hi, arriving] and not kin[hi, leaving]:
        hi += 1
    span = np.zeros(n, dtype=bool)
    span[lo:hi] = True
    idx = longest_run(span & total_ok)
    return idx, kin[idx]


def owned_plate_samples(double_runs: list, spans: list, kin: np.ndarray,
                        plate_double: np.ndarray) -> list[np.ndarray]:
    """(T,) mask per kinematic double support (``double_runs`` [start, stop), their
    ``spans`` (index, support)) of the plate double-support samples it owns: each run
    of ``plate_double`` (T,) goes to the double support it overlaps most (then: whose
    window holds most of it), if it overlaps any at all."""
    n = len(kin)
    owned = [np.zeros(n, dtype=bool) for _ in double_runs]
    both = kin.all(axis=1)
    for start, stop in runs(plate_double):
        plate = np.zeros(n, dtype=bool)
        plate[start:stop] = True
        def overlap(k):
            (r0, r1), (idx, _) = double_runs[k], spans[k]
            return (int((plate & both)[r0:r1].sum()), int(plate[idx].sum()))
        owner = max(range(len(double_runs)), key=overlap)
        if overlap(owner) > (0, 0):
            owned[owner] |= plate
    return owned


def scored_windows(time: np.ndarray, force: np.ndarray, double_runs: list, spans: list,
                   owned: list, which: str) -> tuple[list[Window], list[str]]:
    """(windows, skipped) of the double supports ``double_runs`` with their ``spans``
    and ``owned`` plate samples (:func:`owned_plate_samples`): skipped when cut by the
    recording's start or end or owning no plate double support; with ``which='best'``
    only the one of highest mean total vertical force ``force[:, 2]`` [N] is kept."""
    out, skipped = [], []
    for k, (start, stop) in enumerate(double_runs):
        span = f"double support {time[start]:.3f}-{time[stop - 1]:.3f} s"
        idx, mask = spans[k]
        scored = owned[k][idx]
        if start == 0 or stop == len(time):
            end = "start" if start == 0 else "end"
            skipped.append(f"{span} skipped: cut by the recording's {end}")
        elif not scored.any():
            skipped.append(f"{span} skipped: no plate double support of its own (a foot "
                           "off the plates)")
        else:
            out.append((start, stop, Window(len(out), idx, mask, scored)))
    if which == "best" and out:
        best = max(out, key=lambda w: force[w[0]:w[1], 2].mean())
        skipped += [f"double support {time[a]:.3f}-{time[b - 1]:.3f} s skipped: "
                    "windows is 'best'" for a, b, w in out if w is not best[2]]
        window = best[2]
        out = [(best[0], best[1], Window(0, window.index, window.support, window.scored))]
    return [w for _, _, w in out], skipped
