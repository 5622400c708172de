"""A recorded run's whole-trial OpenSim loads and, with ``data.inverse_dynamics``, the
strategies compared on joint moments (OpenSim's inverse dynamics: :mod:`.inverse_dynamics`).

Files (in the run's folder):

- ``opensim/<trial>_<strategy>.mot`` / ``.xml`` (``output.opensim``): each strategy's
  loads over the whole trial (:mod:`.trial_loads`), and ``<trial>_measured`` the plates'
  loads written the same way; OpenSim's ground frame, points on the ground plane;
- ``inverse_dynamics/<demand>/``: the loads of each demand source and OpenSim's
  generalised forces ``<trial>_<strategy>_id.sto`` (``<trial>_measured_id.sto`` with the
  plates' loads);
- ``joint_moments.csv``: per trial, strategy, demand, joint and phase the RMSE
  [N m/kg], r and peak error of the moment against the one with the measured loads;
- ``joint_moments_summary.csv`` / ``.md``: per strategy and demand source,
  ``sagittal_rmse_nm_kg_double_support`` and ``sagittal_rmse_nm_kg_stance``, the mean
  over the trials of the mean over ankle, knee and hip of both legs of the sagittal
  moment RMSE; ranked by ``sagittal_rmse_nm_kg_double_support`` within each demand;
- ``<trial>_<demand>_joint_moments.png``: those moments over the trial, measured loads
  against each strategy's.
"""

from __future__ import annotations

import logging
from pathlib import Path

import pandas as pd

from .opensim import file_stem, write_loads
from .trial_loads import measured_loads, predicted_loads

__all__ = ["RANK_METRIC", "joint_moment_summary", "resolve_files", "run_joint_moments",
           "write_trial_loads"]

log = logging.getLogger("grfdist")

#: the column the joint-moment summary ranks by
RANK_METRIC = "sagittal_rmse_nm_kg_double_support"


def by_trial(outcome) -> dict:
    """trial name -> (cases, solutions keyed (case number in the list, label))."""
    grouped: dict = {}
    for case, _, kept in outcome.case_solutions():
        cases, solutions = grouped.setdefault(case.trial.name, ([], {}))
        for label, solution in kept.items():
            solutions[(len(cases), label)] = (case.problem, solution)
        cases.append(case)
    return grouped


def write_trial_loads(outcome, folder: Path, entries, bodies: dict, frame, height: float,
                      margin: float = 0.0) -> tuple[dict, list[str]]:
    """Each trial's loads per strategy and measured as ``<trial>_<label>.mot`` / ``.xml``
    in ``folder``, in ``frame`` (a spec, or a mapping trial name -> spec: a trial not in
    it is left out), points on ``z = height`` (None: each trial's ground height);
    returns (trial -> label -> (xml, loads), notes)."""
    files: dict = {}
    notes: list[str] = []
    for name, (cases, solutions) in by_trial(outcome).items():
        trial = cases[0].trial
        if isinstance(frame, dict) and name not in frame:
            continue
        trial_frame = frame[name] if isinstance(frame, dict) else frame
        plane = trial.ground_height if height is None else height
        made = {"measured": measured_loads(trial, plane)}
        for entry in entries:
            if any(label == entry[0] for _, label in solutions):
                made[entry[0]], more = predicted_loads(cases, solutions, entry, plane, margin)
                notes += more
        files[name] = {}
        for label, loads in made.items():
            _, xml = write_loads(folder, file_stem(name, label), loads.time, loads.names,
                                 loads.forces, loads.points, loads.torques, bodies, trial_frame)
            files[name][label] = (xml, loads)
    return files, notes


def resolve_files(spec, folder: Path, trial) -> tuple[Path, Path]:
    """(model, coordinates) of a trial from the ``data.inverse_dynamics`` patterns,
    relative to :func:`pattern_base`; FileNotFoundError naming the file and the pattern
    when one is missing."""
    source = _marker_file(folder, trial)
    base = pattern_base(folder, trial, source)
    fill = {"subject": trial.subject, "stem": _stem(base, trial, source)}
    found = []
    for key in ("model", "coordinates"):
        pattern = getattr(spec, key)
        path = base / pattern.format(**fill)
        if not path.is_file():
            raise FileNotFoundError(f"data.inverse_dynamics.{key} {pattern!r}: {path} does not "
                                    f"exist (trial {trial.name})")
        found.append(path)
    return found[0], found[1]


def pattern_base(folder: Path, trial, source: Path | None) -> Path:
    """The folder the ``data.inverse_dynamics`` patterns are relative to: the one holding
    the trial's subject folder (its marker file ``source`` in a folder named after its
    subject, at any depth under ``data.dir``: ``data.dir`` itself when the subject folders
    sit in it), else ``folder`` (``data.dir``)."""
    if source is not None:
        parent = source.resolve().parent
        root = folder.resolve()
        if parent.name == trial.subject and parent != root and root in parent.parents:
            return parent.parent
    return folder


def _marker_file(folder: Path, trial) -> Path | None:
    """The trial's marker file: its ``source``, else the first ``.trc`` / ``.c3d`` of its
    name under ``folder``, else None."""
    source = getattr(trial, "source", None)
    if source is not None:
        return Path(source)
    found = sorted(p for p in folder.rglob(f"{trial.name}.*") if p.suffix.lower() in (".trc", ".c3d"))
    return found[0] if found else None


def _stem(folder: Path, trial, source: Path | None) -> str:
    """The marker file ``source`` relative to ``folder``, without its suffix."""
    if source is not None:
        try:
            return source.resolve().relative_to(folder.resolve()).with_suffix("").as_posix()
        except ValueError:  # a marker file outside data.dir: its own stem
            return source.stem
    return f"{trial.subject}/{trial.name}" if (folder / trial.subject).is_dir() else trial.name


#: s, the least overlap of the coordinates and the loads that the inverse dynamics run on
MIN_OVERLAP = 0.1


def loads_span(span: tuple[float, float], load_time, name: str) -> tuple[tuple[float, float], str | None]:
    """(time range, note) of a trial's inverse dynamics: the coordinates' ``span`` cut to
    the loads' time range ``load_time`` (the plate samples inside the markers' span: every
    scored sample) when the coordinates run beyond it, and a note saying so; ``span`` as it
    is when they do not overlap by :data:`MIN_OVERLAP` (its coverage check refuses it)."""
    start, stop = max(span[0], float(load_time[0])), min(span[1], float(load_time[-1]))
    if (start, stop) == tuple(span) or stop - start < MIN_OVERLAP:
        return span, None
    return (start, stop), (f"{name}: the coordinates run {span[0]:.3f}-{span[1]:.3f} s, the loads "
                           f"{float(load_time[0]):.3f}-{float(load_time[-1]):.3f} s; inverse dynamics "
                           f"over {start:.3f}-{stop:.3f} s")


def _trial_moments(name, files, spec, folder, out: Path, reference_cache: dict, demand: str):
    """(rows, moments by label, notes) of one trial's strategies against its measured loads."""
    from .inverse_dynamics import check_coverage, compare, coordinates_range, inverse_dynamics

    trial = reference_cache["trials"][name]
    model, coords = resolve_files(spec, folder, trial)
    rows, moments, notes = [], {}, []
    span = coordinates_range(coords)
    if "measured" in files:
        span, note = loads_span(span, files["measured"][1].time, name)
        notes += [note] if note else []
    for label, (xml, loads) in files.items():
        reason = check_coverage(loads.time, span, f"{name} {label}")
        if reason:
            notes.append(reason)
            continue
        if label == "measured" and name in reference_cache:
            moments[label] = reference_cache[name]
            continue
        moments[label] = inverse_dynamics(model, coords, xml, out, f"{file_stem(name, label)}_id",
                                          spec.lowpass_hz, span)
        if label == "measured":
            reference_cache[name] = moments[label]
    if "measured" not in moments:
        return rows, moments, notes
    for label, table in moments.items():
        if label != "measured":
            try:
                compared = compare(moments["measured"], table, trial, trial.mass)
            except ValueError as exc:
                notes.append(f"{name}: no joint moments compared: {exc}")
                break
            rows += [{"trial": name, "strategy": label, "demand": demand, **row} for row in compared]
    return rows, moments, notes


def run_joint_moments(cfg, outcomes: dict, folder: Path, staging: Path, entries, figures=True
                      ) -> tuple[pd.DataFrame, pd.DataFrame, list[str]]:
    """Joint moments of every trial of every demand's outcome (``outcomes``: demand ->
    ValidationResult); writes the files of the module docstring into ``staging``."""
    spec = cfg.data.inverse_dynamics
    settings = cfg.data.lab_settings()
    cache: dict = {"trials": {}}
    rows, notes = [], []
    frames: dict = {}
    for outcome in outcomes.values():
        for case in outcome.cases:
            if case.trial.name not in frames:
                frames[case.trial.name] = trial_frame(spec, folder, case.trial, settings, notes)
    frames = {name: frame for name, frame in frames.items() if frame is not None}
    for demand, outcome in outcomes.items():
        where = staging / "inverse_dynamics" / demand
        files, more = write_trial_loads(outcome, where, entries, cfg.output.opensim_bodies,
                                        frames, None, cfg.data.margin)
        notes += more
        for case in outcome.cases:
            cache["trials"][case.trial.name] = case.trial
        for name, trial_files in files.items():
            found, moments, more = _trial_moments(name, trial_files, spec, folder, where, cache, demand)
            rows += found
            notes += more
            if figures and len(moments) > 1:
                from .joint_figures import joint_moment_figure
                joint_moment_figure(name, demand, moments, cache["trials"][name].mass,
                                    staging / f"{name}_{demand}_joint_moments.png", cfg.data.citation)
    table = pd.DataFrame(rows, columns=["trial", "strategy", "demand", "joint", "phase", "rmse_nm_kg",
                                        "r", "peak_error_nm_kg", "samples"])
    summary = joint_moment_summary(table)
    table.to_csv(staging / "joint_moments.csv", index=False)
    summary.to_csv(staging / "joint_moments_summary.csv", index=False)
    (staging / "joint_moments_summary.md").write_text(summary_markdown(summary))
    for note in notes:
        log.warning("%s", note)
    return table, summary, notes


def joint_moment_summary(table: pd.DataFrame) -> pd.DataFrame:
    """A row per (strategy, demand): the mean over trials of the mean over the six
    sagittal joint moments' RMSE, per phase, and the trials it holds; ranked by
    :data:`RANK_METRIC` within each demand."""
    columns = ["strategy", "demand", RANK_METRIC, "sagittal_rmse_nm_kg_stance", "trials"]
    if table.empty:
        return pd.DataFrame(columns=columns)
    per_trial = table.groupby(["strategy", "demand", "trial", "phase"], sort=False)["rmse_nm_kg"].mean()
    wide = per_trial.unstack("phase").groupby(["strategy", "demand"], sort=False)
    summary = wide.mean().rename(columns=lambda p: f"sagittal_rmse_nm_kg_{p}").reset_index()
    summary["trials"] = wide.size().to_numpy()
    summary = summary.reindex(columns=columns)
    return summary.sort_values(["demand", RANK_METRIC], kind="stable").reset_index(drop=True)


def summary_markdown(summary: pd.DataFrame) -> str:
    """joint_moments_summary.md: the table per demand source, its metric named."""
    from .tables import markdown_table

    lines = ["# Joint moments: predicted against measured loads (OpenSim inverse dynamics)", "",
             f"Ranked by `{RANK_METRIC}` within each demand source: the mean over trials of the "
             "mean over the ankle, knee and hip sagittal moments of both legs of the RMSE "
             "[N m/kg] against the moments with the plates' measured loads, over the measured "
             "double support; `sagittal_rmse_nm_kg_stance` over each leg's plate-loaded stance.", ""]
    for demand, part in summary.groupby("demand", sort=False):
        lines += [f"## Demand from the {demand}", "",
                  markdown_table(part.round(4).reset_index(drop=True)), ""]
    return "\n".join(lines) + "\n"


def check_inputs(cfg, cases, folder: Path) -> None:
    """Before a run with ``data.inverse_dynamics`` scores anything: OpenSim importable
    (ImportError naming the extra), every trial's model and coordinates there
    (FileNotFoundError naming the file), the coordinates readable and sampled above twice
    ``lowpass_hz``, the model readable by OpenSim (an InverseDynamicsError or ReaderError
    naming the file), and the coordinates' frame found for at least one trial
    (:mod:`.ik_frame`; else its IKFrameError)."""
    from .ik_frame import IKFrameError
    from .inverse_dynamics import check_coordinates, load_model, require_opensim

    require_opensim()
    spec, settings = cfg.data.inverse_dynamics, cfg.data.lab_settings()
    trials = {case.trial.name: case.trial for case in cases}
    models = set()
    for trial in trials.values():
        model, coordinates = resolve_files(spec, folder, trial)
        check_coordinates(coordinates, spec.lowpass_hz)
        if model not in models:  # each subject's model read once
            load_model(model)
            models.add(model)
    first = None
    for trial in trials.values():
        try:
            _frame_of(spec, folder, trial, settings)
            return
        except IKFrameError as exc:
            first = first or exc
    if first is not None:
        raise first


def _frame_of(spec, folder: Path, trial, settings):
    from .ik_frame import coordinates_frame
    _, coordinates = resolve_files(spec, folder, trial)
    return coordinates_frame(trial, settings, coordinates, spec.frame)


def trial_frame(spec, folder: Path, trial, settings, notes: list):
    """The frame spec the trial's loads are written in for its coordinates (:mod:`.ik_frame`),
    its note appended to ``notes``; None (the reason in ``notes``) when it does not fit."""
    from .ik_frame import IKFrameError
    try:
        frame, note = _frame_of(spec, folder, trial, settings)
    except IKFrameError as exc:
        notes.append(f"{exc}; no joint moments for this trial")
        return None
    if note:
        notes.append(note)
    return frame


def demand_outcomes(cfg, outcome, solve_demand) -> tuple[dict, list[str]]:
    """(demand -> outcome, notes) for ``data.inverse_dynamics.demands`` (None:
    ``data.demand``); ``solve_demand(demand)`` gives the outcome of a demand other than the
    run's own. Such a demand that scores no trial (a RunError: e.g. ``marker_lead:
    subject`` with one trial per subject) is left out of the joint moments with its reason,
    and the run's own demand keeps its results."""
    from .results import RunError
    demands = cfg.data.inverse_dynamics.demands or [cfg.data.demand]
    outcomes, notes = {}, []
    for demand in demands:
        if demand == cfg.data.demand:
            outcomes[demand] = outcome
            continue
        try:
            outcomes[demand] = solve_demand(demand)
        except RunError as exc:
            notes.append(f"data.inverse_dynamics.demands: no joint moments from the {demand} "
                         f"demand: {exc}")
    return outcomes, notes
