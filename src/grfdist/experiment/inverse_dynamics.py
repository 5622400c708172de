"""OpenSim's inverse dynamics on the measured and the predicted loads of a recorded trial
(the ``opensim`` extra: ``pip install -e '.[opensim]'``; OpenSim is imported only here,
and only when a run asks for ``data.inverse_dynamics``).

For each trial, :func:`inverse_dynamics` runs OpenSim's InverseDynamicsTool with the
subject's scaled model and the trial's coordinates (``data.inverse_dynamics.model`` /
``.coordinates``, patterns of ``{subject}`` and ``{stem}`` relative to ``data.dir``), the
coordinates low-passed at ``lowpass_hz``, over the coordinates' whole time range, once
with the plates' measured loads and once with each strategy's whole-trial loads
(:mod:`.trial_loads`). Loads that do not cover the coordinates' range are refused
(OpenSim would extrapolate them): :func:`check_coverage`.

Joint moments compared (:data:`JOINTS`): the sagittal ankle, knee and hip moments of both
legs, ``ankle_angle_<side>_moment``, ``knee_angle_<side>_moment`` and
``hip_flexion_<side>_moment`` of the generalised forces. Phases: ``double_support`` (both
plates above ``data.threshold``) and ``stance`` (the leg's own plate above it), at the
coordinates' samples. Per (trial, strategy, demand, joint, phase): RMSE [N m/kg] of the
predicted-loads moment against the measured-loads moment, Pearson r, and the peak
absolute error [N m/kg].
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import GrfdistError

__all__ = ["INSTALL_HINT", "JOINTS", "InverseDynamicsError", "check_coordinates", "check_coverage", "compare",
           "inverse_dynamics", "load_model", "require_opensim"]

INSTALL_HINT = "OpenSim is not installed: pip install -e '.[opensim]' (the opensim extra)"

#: the sagittal joint moments compared, per side
JOINTS = {side: (f"ankle_angle_{side}_moment", f"knee_angle_{side}_moment",
                 f"hip_flexion_{side}_moment") for side in ("r", "l")}
PHASES = ("double_support", "stance")


class InverseDynamicsError(GrfdistError, RuntimeError):
    """OpenSim cannot read a trial's model or coordinates, or its inverse dynamics fails
    (the message names the files)."""


def require_opensim():
    """The ``opensim`` module, or an ImportError whose message says how to install it."""
    try:
        import opensim
    except ImportError:
        raise ImportError(INSTALL_HINT) from None
    opensim.Logger.setLevelString("error")  # its per-file info lines, and the missing meshes
    opensim.Logger.removeFileSink()  # no opensim.log written into the working folder
    return opensim


def load_model(path):
    """The OpenSim ``Model`` of ``path`` (.osim); an :class:`InverseDynamicsError` naming
    the file when OpenSim cannot read it."""
    osim = require_opensim()
    try:
        return osim.Model(str(path))
    except RuntimeError as exc:
        reason = " ".join(str(exc).split())
        raise InverseDynamicsError(f"{path}: not an OpenSim model OpenSim can read "
                                   f"({reason[:200]})") from None


def check_coordinates(path, lowpass_hz: float) -> None:
    """A coordinates (.mot) file readable (a ReaderError naming the line otherwise), with
    at least one coordinate and two samples, sampled fast enough for ``lowpass_hz``
    (below its Nyquist frequency); an :class:`InverseDynamicsError` naming it if not."""
    from ..human.recordings.readers import read_mot, sample_rate

    table = read_mot(path)
    if table.shape[1] < 2 or len(table) < 2:
        raise InverseDynamicsError(f"{path}: {table.shape[1] - 1} coordinates over {len(table)} "
                                   "samples; inverse dynamics needs coordinates over time")
    rate = sample_rate(table["time"].to_numpy())
    if not lowpass_hz < rate / 2:
        raise InverseDynamicsError(f"data.inverse_dynamics.lowpass_hz {lowpass_hz:g} Hz is not below "
                                   f"the Nyquist frequency {rate / 2:g} Hz of {path} ({rate:g} Hz)")


def coordinates_range(path) -> tuple[float, float]:
    """(first, last) time [s] of a coordinates (.mot) file."""
    from ..human.recordings.readers import read_mot

    time = read_mot(path)["time"].to_numpy()
    return float(time[0]), float(time[-1])


def check_coverage(load_time, span: tuple[float, float], what: str) -> str | None:
    """None when ``load_time`` covers ``span``, else the one-line reason."""
    t0, t1 = float(load_time[0]), float(load_time[-1])
    if t0 <= span[0] + 1e-9 and t1 >= span[1] - 1e-9:
        return None
    return (f"{what}: the loads cover {t0:.3f}-{t1:.3f} s, not the coordinates' "
            f"{span[0]:.3f}-{span[1]:.3f} s; no inverse dynamics (OpenSim would extrapolate them)")


def inverse_dynamics(model, coordinates, loads_xml, out_dir, name: str, lowpass_hz: float,
                     span: tuple[float, float] | None = None) -> pd.DataFrame:
    """OpenSim's InverseDynamicsTool on ``model`` (.osim), ``coordinates`` (.mot) and the
    ExternalLoads ``loads_xml``, muscles excluded, over ``span`` (default: the
    coordinates' range); the generalised forces (``<out_dir>/<name>.sto``) as a table."""
    from ..human.recordings.readers import read_mot

    osim = require_opensim()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    span = span or coordinates_range(coordinates)
    tool = osim.InverseDynamicsTool()
    body_model = load_model(model)  # kept alive while the tool runs
    tool.setModel(body_model)
    tool.setCoordinatesFileName(str(coordinates))
    tool.setExternalLoadsFileName(str(loads_xml))
    tool.setLowpassCutoffFrequency(float(lowpass_hz))
    tool.setStartTime(span[0])
    tool.setEndTime(span[1])
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    tool.setExcludedForces(excluded)
    tool.setResultsDir(str(out_dir))
    tool.setOutputGenForceFileName(f"{name}.sto")
    try:
        with _quiet_stdout():
            ran = tool.run()
    except RuntimeError as exc:
        ran, why = False, " ".join(str(exc).split())[:200]
    else:
        why = "it reported a failure"
    if not ran:
        raise InverseDynamicsError(f"OpenSim's inverse dynamics failed on {model}, {coordinates} and "
                                   f"{loads_xml}: {why}")
    return read_mot(out_dir / f"{name}.sto")


@contextmanager
def _quiet_stdout():
    """OpenSim's model summary (printed on the C++ side's standard output) kept out of
    the run's output."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def phase_masks(trial, time) -> dict:
    """Per side, the (phase -> mask) at ``time`` (see the module docstring)."""
    loaded = trial.plate_loaded
    at = np.clip(np.searchsorted(trial.time, time), 0, trial.time.size - 1)
    double = loaded.all(axis=1)[at]
    from ..human.validation.consistency import foot_side
    side_of = {foot: {1: "l", -1: "r"}.get(foot_side(foot), "r" if foot.lower().startswith("r") else "l")
               for foot in trial.feet}
    masks = {}
    for k, foot in enumerate(trial.feet):
        masks[side_of[foot]] = {"double_support": double, "stance": loaded[at, k]}
    return masks


def compare(reference: pd.DataFrame, predicted: pd.DataFrame, trial, mass: float) -> list[dict]:
    """Rows (joint, phase, rmse_nm_kg, r, peak_error_nm_kg, samples) of the predicted
    joint moments against the reference ones (same time samples)."""
    time = reference["time"].to_numpy()
    masks = phase_masks(trial, time)
    wanted = [j for joints in JOINTS.values() for j in joints]
    missing = [j for j in wanted if j not in reference.columns or j not in predicted.columns]
    if missing:
        raise ValueError(f"the model's generalised forces have no {', '.join(missing)} (the "
                         "sagittal ankle, knee and hip coordinates compared); its columns are "
                         f"{', '.join(list(reference.columns)[1:12])}, ...")
    rows = []
    for side, joints in JOINTS.items():
        for joint in joints:
            ref = reference[joint].to_numpy() / mass
            pred = np.interp(time, predicted["time"].to_numpy(), predicted[joint].to_numpy()) / mass
            for phase in PHASES:
                mask = masks.get(side, {}).get(phase, np.zeros(time.size, bool))
                err = pred[mask] - ref[mask]
                r = (float(np.corrcoef(pred[mask], ref[mask])[0, 1])
                     if mask.sum() > 2 and np.std(ref[mask]) > 0 and np.std(pred[mask]) > 0 else np.nan)
                rows.append({"joint": joint.removesuffix("_moment"), "phase": phase,
                             "rmse_nm_kg": float(np.sqrt(np.mean(err ** 2))) if err.size else np.nan,
                             "r": r, "peak_error_nm_kg": float(np.abs(err).max()) if err.size else np.nan,
                             "samples": int(mask.sum())})
    return rows
