"""The force plates of a recorded trial: their wrenches read from a ``.mot`` table,
the demand they add up to and the measured wrench of each foot (kept for scoring).

Plate i (grfdist's frame): reaction force ``f_i`` [N], CoP ``p_i`` [m], vertical free
moment ``tau_i`` [N m] at the CoP. Demand ``F = sum_i f_i``,
``M_O = sum_i (p_i x f_i + tau_i)``; each foot's wrench is the sum over its plates,
its CoP the point of the plate surface where its horizontal moment vanishes.
Errors are raised as the caller's class ``error`` (:class:`TrialError` for a trial),
naming the trial or file, the plate and the sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...problem import line_of_action_point
from ..recordings.lab_frames import to_z_up

__all__ = ["BOTH_FEET_SHARE", "FAR_FROM_FEET", "MeasuredFeet", "demand_wrench", "feet_of_plates",
           "measured_feet", "plate_surface", "plate_wrenches", "within_markers"]

#: m, a loaded plate's centre of pressure this far (median) from both feet is not under them
FAR_FROM_FEET = 0.5
#: share of a plate's loaded samples whose centre of pressure may lie nearer to another
#: foot than to the one it is given to (``plates: auto``); beyond it both feet stand on it
BOTH_FEET_SHARE = 0.25


@dataclass(frozen=True)
class MeasuredFeet:
    """Measured wrench of each foot (order of the trial's feet), grfdist frame:
    ``forces`` (T, N, 3) N, ``cops`` (T, N, 3) m (NaN where the foot's plates carry
    less than 1 N), ``free_moments`` (T, N) N m vertical free moment at the CoP."""

    forces: np.ndarray
    cops: np.ndarray
    free_moments: np.ndarray


def plate_wrenches(table, plates, frame, source, error) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, T, 3) forces [N], CoPs [m] and free moments [N m] of the ``plates``
    (:class:`PlateColumns`) from the columns of ``table``, turned to grfdist's frame."""
    def block(prefix: str, i: int, key: str) -> np.ndarray:
        cols = [prefix + a for a in "xyz"]
        missing = [c for c in cols if c not in table.columns]
        if missing:
            raise error(f"{source or '.mot'}: no column(s) {missing} (plate {i} {key} "
                        f"{prefix!r}, data.settings.plates); its columns are "
                        f"{list(table.columns)}")
        return to_z_up(table[cols].to_numpy(), frame)
    forces = np.stack([block(p.force, i, "force") for i, p in enumerate(plates)])
    cops = np.stack([block(p.point, i, "point") for i, p in enumerate(plates)])
    torques = np.stack([block(p.torque, i, "torque") for i, p in enumerate(plates)])
    return forces, cops, torques


def within_markers(name: str, plate_time, forces, cops, torques, marker_time: np.ndarray, error):
    """(time (T,) [s], forces, cops, torques (P, T, 3)) of the plate samples inside
    the marker span ``[marker_time[0], marker_time[-1]]`` (1e-9 s slack); the plates
    must be finite and at least two samples inside."""
    forces, cops, torques = (np.asarray(a, dtype=float) for a in (forces, cops, torques))
    for label, arr in (("forces", forces), ("cops", cops), ("torques", torques)):
        if not np.isfinite(arr).all():
            p, t = np.argwhere(~np.isfinite(arr).all(axis=-1))[0]
            raise error(f"{name}: plate {p} {label} are not finite at sample {t}")
    t_all = np.asarray(plate_time, dtype=float)
    keep = (t_all >= marker_time[0] - 1e-9) & (t_all <= marker_time[-1] + 1e-9)
    if keep.sum() < 2:
        raise error(f"{name}: no plate sample inside the marker time span "
                    f"[{marker_time[0]}, {marker_time[-1]}] s")
    return t_all[keep], forces[:, keep], cops[:, keep], torques[:, keep]


def demand_wrench(forces: np.ndarray, cops: np.ndarray, torques: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3) total force ``F = sum_i f_i`` [N] and moment about the origin
    ``M_O = sum_i (p_i x f_i + tau_i)`` [N m] of the plates (each (P, T, 3))."""
    return forces.sum(axis=0), (np.cross(cops, forces) + torques).sum(axis=0)


def measured_feet(name: str, forces: np.ndarray, cops: np.ndarray, torques: np.ndarray,
                  plate_feet, feet: tuple[str, ...], error) -> MeasuredFeet:
    """Each foot's wrench from the plates under it (``plate_feet``: the foot of each
    plate): ``f = sum f_i``, ``M_O = sum (p_i x f_i + tau_i)``; where ``f_z > 1`` N the
    CoP ``p`` on the plate surface (height of its loaded plate's CoP) where the
    horizontal moment vanishes and the free moment ``M_z - (p_x f_y - p_y f_x)`` [N m]."""
    n_samples = forces.shape[1]
    foot_forces = np.zeros((n_samples, len(feet), 3))
    foot_moment = np.zeros((n_samples, len(feet), 3))
    plate_z = np.zeros((n_samples, len(feet)))
    for i, foot in enumerate(plate_feet):
        if foot not in feet:
            raise error(f"{name}: plate {i} is under foot {foot!r}, not one of {feet}")
        k = feet.index(foot)
        foot_forces[:, k] += forces[i]
        foot_moment[:, k] += np.cross(cops[i], forces[i]) + torques[i]
        plate_z[:, k] = np.where(forces[i, :, 2] > 1.0, cops[i, :, 2], plate_z[:, k])
    loaded = foot_forces[..., 2] > 1.0
    foot_cops = np.full_like(foot_forces, np.nan)
    free = np.full(foot_forces.shape[:2], np.nan)
    for k in range(len(feet)):
        on = loaded[:, k]
        p = line_of_action_point(foot_forces[on, k], foot_moment[on, k], plate_z[on, k])
        foot_cops[on, k] = p
        free[on, k] = foot_moment[on, k, 2] - (p[:, 0] * foot_forces[on, k, 1]
                                               - p[:, 1] * foot_forces[on, k, 0])
    return MeasuredFeet(foot_forces, foot_cops, free)


def plate_surface(forces: np.ndarray, cops: np.ndarray, threshold: float) -> float:
    """The median height [m] of the plates' centres of pressure (each (P, T, 3)) over the
    samples where a plate carries more than ``threshold`` N; NaN when none does."""
    loaded = forces[..., 2] > threshold
    return float(np.median(cops[..., 2][loaded])) if loaded.any() else float("nan")


def feet_of_plates(trial, forces, cops, plate_time, plate_names, forces_file, error) -> list:
    """The foot of each plate (None: never above the threshold): the foot whose sole
    centre is nearest its centre of pressure at most of its loaded samples; a plate whose
    centre of pressure lies nearer the other foot for more than :data:`BOTH_FEET_SHARE`
    of them carries both feet: ``error`` (as a plate whose centre of pressure
    lies beyond :data:`FAR_FROM_FEET` of both feet)."""
    keep = np.isin(np.asarray(plate_time, float), trial.time)
    centres = np.stack([trial.geometry[f].centre[:, :2] for f in trial.feet], axis=1)
    found = []
    for i in range(len(forces)):
        loaded = forces[i, keep, 2] > trial.threshold
        if not loaded.any():
            found.append(None)
            continue
        distance = np.linalg.norm(cops[i, keep][loaded, None, :2] - centres[loaded], axis=-1)
        nearest = float(np.median(distance.min(axis=1)))
        if nearest > FAR_FROM_FEET:
            raise error(
                f"{forces_file}: plate {plate_names[i]}'s centre of pressure lies {nearest:.2f} m "
                "(median) from the nearest foot while it carries load: its point columns are not "
                "in metres or not in the markers' frame (data.settings.frame), or the force file "
                "is another trial's")
        share = np.bincount(np.argmin(distance, axis=1), minlength=len(trial.feet)) / loaded.sum()
        k = int(np.argmax(share))
        if 1.0 - share[k] > BOTH_FEET_SHARE:
            times = trial.time[loaded]
            raise error(
                f"{forces_file}: plate {plate_names[i]} carries both feet ({', '.join(f'{100 * v:.0f} % of its loaded samples under foot {f}' for f, v in zip(trial.feet, share))}, {times[0]:.2f}-{times[-1]:.2f} s); "
                "a foot's wrench cannot be told apart there: leave the trial out (data.trials)")
        found.append(trial.feet[k])
    return found
