"""Checks that a trial's files fit together, made before it is scored (each failure a
:class:`~.trial.TrialError` naming the files and the fix; the trial is then excluded
with that reason):

- up (:func:`check_up`, when the trial is built): the plates' median total force points up (+z, at least :data:`UP_SHARE` of it): the
  frame names the laboratory's vertical axis;
- force samples: no plate may carry more than :data:`MAX_BODY_WEIGHTS` body weights;
- ground: the plates' loaded centres of pressure lie within :data:`MAX_GROUND_OFFSET` of
  the soles' plane ``settings.ground_height`` (a laboratory origin off the floor);
- sides: a foot named left (``L``, ``left``, ...) lies left of the walking direction,
  one named right to its right (feet given each other's markers are refused);
- plates under their feet: while a plate alone carries load, its centre of pressure
  lies under the foot it is mapped to (median horizontal distance to the sole centre
  at most :data:`MAX_COP_DISTANCE`), not under the other foot (plates swapped);
- pairing: a plate carries load only while the kinematic events have its foot in
  stance (at most :data:`MAX_LOAD_OUTSIDE_STANCE` of its loaded samples outside),
  else the force file belongs to another trial.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_BODY_WEIGHTS", "MAX_COP_DISTANCE", "MAX_GROUND_OFFSET", "MAX_LOAD_OUTSIDE_STANCE",
           "check_trial", "check_up", "foot_side"]

#: most body weights a plate sample may carry
MAX_BODY_WEIGHTS = 10.0
#: m, median horizontal distance of a lone plate's CoP from its foot's sole centre
MAX_COP_DISTANCE = 0.15
#: share of a plate's loaded samples allowed outside its foot's kinematic stances
MAX_LOAD_OUTSIDE_STANCE = 0.05
#: least share of the plates' median total force along +z (the frame's up axis)
UP_SHARE = 0.8
#: m, largest distance of the plates' loaded CoP height from data.settings.ground_height
MAX_GROUND_OFFSET = 0.02
#: samples a lone plate must carry its foot for the CoP check
MIN_ALONE = 20

_LEFT, _RIGHT = ("l", "left", "links", "gauche"), ("r", "right", "rechts", "droite")


def check_trial(trial, markers_file, forces_file, error: type[Exception]) -> None:
    """Raise ``error`` (the trial's TrialError) when ``trial``'s recording does not fit
    together (module docstring); ``markers_file`` / ``forces_file`` name the files."""
    where = f"trial {trial.name} ({markers_file}, {forces_file})"
    _check_loads(trial, where, error)
    _check_sides(trial, where, error)
    _check_plates_under_feet(trial, where, error)
    _check_ground(trial, where, error)
    _check_pairing(trial, where, error)


def _check_loads(trial, where, error) -> None:
    if not trial.mass:
        return
    weight = trial.mass * trial.gravity
    size = np.abs(trial.measured.forces).max(axis=-1)  # no overflow of a norm of 1e300
    worst = np.unravel_index(np.argmax(size), size.shape)
    if size[worst] > MAX_BODY_WEIGHTS * weight:
        raise error(f"{where}: plate of foot {trial.feet[worst[1]]} carries {size[worst]:.3g} N at "
                    f"{trial.time[worst[0]]:.3f} s, more than {MAX_BODY_WEIGHTS:g} body weights "
                    f"({weight:.0f} N); the force file is corrupt there: repair or drop the trial")


def check_up(force: np.ndarray, threshold: float, where: str, error) -> None:
    """The plates' total ``force`` (T, 3), where it exceeds ``threshold`` N, must point up
    (z): a frame spec that names the wrong vertical axis turns it sideways or down (made
    by :func:`~.trial.build_trial`, before the feet are put on the plates)."""
    large = np.abs(force).max(axis=1) > threshold  # no overflow of a norm of 1e300
    if not large.any():
        return
    typical = np.median(force[large], axis=0)  # a corrupt sample is another check's
    if typical[2] < UP_SHARE * np.linalg.norm(typical):
        axis = int(np.argmax(np.abs(typical)))
        towards = ("+" if typical[axis] > 0 else "-") + "xyz"[axis]
        raise error(f"{where}: the plates' total force points along {towards} of grfdist's frame "
                    f"(median {np.round(typical, 0).tolist()} N), not up (+z): data.settings.frame "
                    "(c3d_frame for a C3D) names the wrong vertical axis; its third axis must be "
                    "the laboratory's up axis" + (" (or the force file holds the force on the "
                                                  "plates, not the ground's reaction)"
                                                  if towards == "-z" else ""))


def _check_ground(trial, where, error) -> None:
    surface = getattr(trial, "plate_surface", float("nan"))
    if np.isfinite(surface) and abs(surface - trial.ground_height) > MAX_GROUND_OFFSET:
        raise error(f"{where}: the plates' centres of pressure lie at z = {surface:.3f} m, "
                    f"{abs(surface - trial.ground_height):.3f} m from data.settings.ground_height "
                    f"{trial.ground_height:g} m (the soles' plane; at most {MAX_GROUND_OFFSET:g} m "
                    f"off): set data.settings.ground_height to {surface:.3f} or auto, or check "
                    "data.settings.frame and that the plates' point columns are in metres")


def foot_side(name: str) -> int:
    """+1 for a foot named left (``L``, ``left``, ``links``, ``gauche``), -1 for one named
    right (``R``, ``right``, ``rechts``, ``droite``), 0 otherwise."""
    low = name.lower()
    return 1 if low in _LEFT else -1 if low in _RIGHT else 0


def _check_sides(trial, where, error) -> None:
    if trial.direction is None or len(trial.feet) != 2:
        return
    direction = np.asarray(trial.direction, float)[:2]
    left = np.array([-direction[1], direction[0]])
    centres = [trial.geometry[f].centre[:, :2] for f in trial.feet]
    mid = (centres[0] + centres[1]) / 2
    for foot, centre in zip(trial.feet, centres):
        side = foot_side(foot)
        lateral = float(np.nanmedian((centre - mid) @ left))
        if side and side * lateral < 0:
            said = "left" if side > 0 else "right"
            raise error(f"{where}: foot {foot} lies to the {'right' if side > 0 else 'left'} of "
                        f"the walking direction {np.round(direction, 2).tolist()}, yet it is named "
                        f"{said}: the feet's markers are swapped in data.settings.feet, or the "
                        "walking direction is reversed (check data.settings.walking_direction, "
                        "and data.settings.treadmill for a treadmill trial)")


def _check_plates_under_feet(trial, where, error) -> None:
    forces, cops = trial.measured.forces, trial.measured.cops
    if len(trial.feet) != 2:
        return
    for k, foot in enumerate(trial.feet):
        other = trial.feet[1 - k]
        alone = (forces[:, k, 2] > trial.threshold) & (forces[:, 1 - k, 2] < trial.threshold)
        alone &= np.isfinite(cops[:, k, :2]).all(axis=1)
        if alone.sum() < MIN_ALONE:
            continue
        cop = cops[alone, k, :2]
        own = float(np.nanmedian(np.linalg.norm(cop - trial.geometry[foot].centre[alone, :2], axis=1)))
        far = float(np.nanmedian(np.linalg.norm(cop - trial.geometry[other].centre[alone, :2], axis=1)))
        if far < own and own > MAX_COP_DISTANCE / 2:
            raise error(f"{where}: while the plate of foot {foot} alone carries load, its centre of "
                        f"pressure lies under foot {other} ({far:.2f} m from it, {own:.2f} m from "
                        f"foot {foot}): the plates' feet are swapped; correct data.settings.plates "
                        "or the _grf.xml")
        if own > MAX_COP_DISTANCE:
            raise error(f"{where}: while the plate of foot {foot} alone carries load, its centre of "
                        f"pressure lies {own:.2f} m from that foot (at most {MAX_COP_DISTANCE:g} m): "
                        "the force file is another trial's, or the plates' point columns, their "
                        "units (metres) or the frames do not match; check data.trials, "
                        "data.settings.plates and data.settings.frame")


def _check_pairing(trial, where, error) -> None:
    stance = trial.kinematic_support(0.0)
    for k, foot in enumerate(trial.feet):
        loaded = trial.measured.forces[:, k, 2] > trial.threshold
        if loaded.sum() < MIN_ALONE or not stance[:, k].any():
            continue  # no stance found: the events say nothing to compare with
        outside = float((loaded & ~stance[:, k]).sum() / loaded.sum())
        if outside > MAX_LOAD_OUTSIDE_STANCE:
            raise error(f"{where}: the plate of foot {foot} is loaded for {100 * outside:.0f} % of its "
                        f"loaded time while the markers have that foot in swing: the other foot "
                        "steps on it too (leave the trial out), or the force file does not belong "
                        "to this trial (or the clocks differ; pair each marker file with its own "
                        "force file: data.trials, data.forces)")
