"""Whole-trial external loads of a recorded trial, predicted by a strategy or measured by
the plates, for OpenSim (:mod:`.opensim` writes them, :func:`read_loads` reads them back).

A trial's loads cover every plate sample inside the marker range (:attr:`Trial.time`):

- a foot in single stance (kinematic events, :meth:`Trial.kinematic_support`) carries the
  whole demand, its point the ZMP on the ground plane ``z = settings.ground_height`` and
  its torque the demand's moment about that point (a vertical free moment);
- in double support, the strategy's split: the solution of the scored window that holds
  the sample, or, in a double support no window holds (cut by the recording's start or
  end), the strategy solved on that double support alone;
- a foot in swing (or both feet while the demand's vertical force is under 1 N): zero
  force and torque, its point the sole centre.

Every point is dropped to the ground plane, the torque taken about the new point, the
same load: ``tau' = tau + (p - p') x f`` (no change for a point already on the plane,
as the plates' CoPs and the strategies' CoPs on a sole at the ground height are).

The demand is the one of the cases: the plates' sum, or the markers' body-segment model
(:attr:`PreparedTrial.body`). The measured loads are the plates' per-foot wrenches at
their CoPs (on the plate surface), brought to the same plane.

Frame: arrays are in grfdist's frame (z up); :func:`grfdist.experiment.opensim.write_loads`
writes them in the trial's laboratory frame, which for OpenSim files is OpenSim's ground
frame (X forward, Y up, Z right: grfdist's (x, y, z) = OpenSim's (X, -Z, Y)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..human.validation.windows import runs

__all__ = ["TrialLoads", "measured_loads", "predicted_loads", "read_loads", "trial_demand"]

#: vertical force [N] under which the demand is carried by no foot
MIN_VERTICAL = 1.0


@dataclass
class TrialLoads:
    """Per-foot loads over a trial, grfdist's frame: ``time`` (T,) s, ``forces``,
    ``points``, ``torques`` (T, N, 3) in N, m, N m (torque about the point)."""

    time: np.ndarray
    names: tuple
    forces: np.ndarray
    points: np.ndarray
    torques: np.ndarray


def _on_plane(forces, points, torques, height: float):
    """Points dropped to ``z = height`` with the torque about the new point, the same
    load: ``tau' = tau + (p - p') x f`` (zero change for a point already on the plane)."""
    moved = points.copy()
    moved[..., 2] = height
    return moved, torques + np.cross(points - moved, forces)


def trial_demand(case) -> tuple[np.ndarray, np.ndarray]:
    """(force, moment) (T, 3) of the case's demand over its whole trial: the plates' sum,
    or the markers' body demand of the case (``case.body``)."""
    trial = case.trial
    if case.body is None:
        return trial.force, trial.moment
    every = np.arange(trial.time.size)
    problem = trial.problem_at(every, np.ones((every.size, len(trial.feet)), bool), case.support,
                               case.body)
    return problem.force, problem.moment


def _single_stance(trial, force, moment, support, height: float) -> TrialLoads:
    """The loads with the whole demand on the one supporting foot at the ZMP (the
    double-support samples left at zero for the caller to fill)."""
    T, N = support.shape
    centres = np.stack([trial.geometry[f].centre for f in trial.feet], axis=1)
    points = centres.copy()
    points[..., 2] = height
    forces, torques = np.zeros((T, N, 3)), np.zeros((T, N, 3))
    carried = force[:, 2] > MIN_VERTICAL
    fz = np.where(carried, force[:, 2], 1.0)
    zmp = np.column_stack([(height * force[:, 0] - moment[:, 1]) / fz,
                           (moment[:, 0] + height * force[:, 1]) / fz, np.full(T, height)])
    free = moment - np.cross(zmp, force)
    for k in range(N):
        single = carried & support[:, k] & (support.sum(axis=1) == 1)
        forces[single, k], points[single, k], torques[single, k] = force[single], zmp[single], free[single]
    return TrialLoads(trial.time, tuple(trial.feet), forces, points, torques)


def _put(loads: TrialLoads, idx, problem, solution, rows) -> None:
    """The solution's split at its samples ``rows`` (into the trial samples ``idx[rows]``)."""
    at = idx[rows]
    cops = np.where(np.isfinite(solution.cops[rows]), solution.cops[rows],
                    problem.contact_positions[rows])
    loads.forces[at] = np.nan_to_num(solution.forces[rows])
    loads.points[at] = cops
    loads.torques[at] = np.nan_to_num(solution.moments[rows])


def predicted_loads(cases: list, solutions: dict, entry, height: float, margin: float = 0.0
                    ) -> tuple[TrialLoads, list[str]]:
    """(loads, notes) of one strategy (``entry``: label, name, params) over the trial of
    ``cases`` (its scored windows, ``solutions`` (case index, label) -> (problem,
    solution)). Notes say where a double support no window holds could not be solved."""
    from ..comparison import solve_each

    trial = cases[0].trial
    force, moment = trial_demand(cases[0])
    support = trial.kinematic_support(margin)
    loads = _single_stance(trial, force, moment, support, height)
    double = support.all(axis=1) & (force[:, 2] > MIN_VERTICAL)
    held = np.zeros(trial.time.size, bool)
    for i, case in enumerate(cases):
        if (i, entry[0]) not in solutions:
            continue
        problem, solution = solutions[(i, entry[0])]
        rows = np.flatnonzero(problem.support.all(axis=1))
        _put(loads, case.index, problem, solution, rows)
        held[case.index[rows]] = True
    notes = []
    for start, stop in runs(double & ~held):
        idx = np.arange(start, stop)
        problem = trial.problem_at(idx, support[idx], cases[0].support, cases[0].body)
        solved = solve_each(problem, [entry])
        if not solved.solutions:
            notes.append(f"{trial.name}: {entry[0]} failed on the double support "
                         f"{trial.time[start]:.3f}-{trial.time[stop - 1]:.3f} s "
                         f"({'; '.join(solved.failed.values()) or 'skipped'}); its loads there are zero")
            continue
        _put(loads, idx, problem, solved.solutions[0], np.arange(idx.size))
    loads.points, loads.torques = _on_plane(loads.forces, loads.points, loads.torques, height)
    return loads, notes


def measured_loads(trial, height: float) -> TrialLoads:
    """The plates' per-foot wrenches over the trial, CoPs moved to ``z = height`` (a
    foot carrying less than 1 N: zero, its point the sole centre)."""
    meas = trial.measured
    centres = np.stack([trial.geometry[f].centre for f in trial.feet], axis=1)
    loaded = np.isfinite(meas.cops).all(axis=-1)
    forces = np.where(loaded[..., None], meas.forces, 0.0)
    points = np.where(loaded[..., None], meas.cops, centres)
    torques = np.zeros_like(forces)
    torques[..., 2] = np.where(loaded, np.nan_to_num(meas.free_moments), 0.0)
    points, torques = _on_plane(forces, points, torques, height)
    return TrialLoads(trial.time, tuple(trial.feet), forces, points, torques)


def read_loads(xml, frame) -> TrialLoads:
    """An ExternalLoads ``.xml`` and the ``.mot`` it names, back in grfdist's frame (the
    files in the laboratory frame ``frame``); feet in the order of the xml, named by body."""
    from pathlib import Path

    from ..human.recordings.lab_frames import frame_matrix
    from ..human.recordings.readers import read_external_loads, read_mot

    xml = Path(xml)
    efs = read_external_loads(xml)
    datafile = _datafile(xml)
    table = read_mot(xml.parent / datafile)
    R = frame_matrix(frame)  # v_grfdist = R v_lab

    def block(prefix):
        return np.stack([table[prefix + a].to_numpy() for a in "xyz"], axis=-1) @ R.T

    parts = [[block(getattr(ef, k)) for k in ("force_identifier", "point_identifier",
                                                "torque_identifier")] for ef in efs]
    f, p, t = (np.stack([part[j] for part in parts], axis=1) for j in range(3))
    return TrialLoads(table["time"].to_numpy(), tuple(ef.body for ef in efs), f, p, t)


def _datafile(xml) -> str:
    import xml.etree.ElementTree as ET

    node = ET.parse(xml).getroot().find(".//datafile")
    if node is None or not (node.text or "").strip():
        raise ValueError(f"{xml}: no <datafile>")
    return node.text.strip()
