"""The foreign-lab study: the shared trials recorded the way another laboratory would
record them, and how every strategy and the event detection respond (the library side
of ``experiments/foreign_lab.py``).

A :class:`Variant` is a copy of every shared trial whose markers differ the way
laboratories differ (:data:`VARIANTS`): foot markers placed 1-3 cm off along and
across the foot, a heel marker higher or lower on the calcaneus, a toe marker at the
tip or over the metatarsal heads, no metatarsal-head markers, marker rates of 60 and
120 Hz (the ``.trc`` resampled), added marker noise, markers low-passed by the lab
before export, a treadmill belt (:func:`grfdist.studies.transfer.copy_trials`). The
plates are never changed (beyond the belt's travel of their CoPs): they only score.

:func:`sensitivity` scores each variant held out by subject: every parameter that is
fitted (rocker_lever's CoP priors, :func:`grfdist.studies.fitting.fit_rocker`, or a
``fit`` callable per strategy) is fitted on the *unmodified* trials of five subjects
and the sixth subject's trials of the variant are scored, so a variant tells what a
laboratory with that placement would see with parameters it never tuned. Scores: the
per-foot vertical RMSE [% BW] over the measured double support (mean and max over the
windows), the whole-cycle one (:func:`grfdist.human.validation.scoring.score_cycle`),
and for the event detection the mean absolute heel-strike and toe-off errors [ms]
against the plates (:func:`grfdist.human.validation.event_errors`).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
from scipy.signal import butter, filtfilt

from ..strategies import rocker_anchored as _registered  # noqa: F401  (its entry point, in-process)
from ..human.recordings.readers import read_trc
from ..human.recordings.settings import FootMarkers, LabSettings
from ..human.recordings.writers import write_trc
from ..human.validation import evaluate, event_errors, load_cases
from .transfer import TOE, copy_trials

__all__ = ["ANCHOR_GRID", "FOOT", "STRATEGIES", "VARIANTS", "Variant", "fit_anchored", "fold_params",
           "make_variant",
           "sensitivity", "variant_cases"]

#: foot markers of the shared lab (suffixes after ``L_`` / ``R_``)
FOOT = ("FCC", "FM1", "FM2", "FM5", TOE)
METATARSALS = ("FM1", "FM2", "FM5")
FULL = dict(heel="FCC", first_met="FM1", second_met="FM2", fifth_met="FM5",
            lateral_malleolus="FAL", medial_malleolus="TAM")
STRATEGIES = ["rocker_anchored", "rocker_lever", "pseudo_inverse", "min_norm", "min_friction", "kajita_ratio",
              "cop_in_foot", "smooth_transition", "zielinska_trojnacki"]


@dataclass(frozen=True)
class Variant:
    """One way of recording the shared trials: ``move`` (time, positions) -> (time,
    positions) on the ``.trc`` (OpenSim frame, mm; None: unchanged), ``roles`` the foot
    marker roles (suffixes; None: :data:`FULL`), ``belt`` [m/s] of treadmill travel
    (scored with ``treadmill: {belt_speed: auto}``)."""

    name: str
    move: Callable | None = None
    roles: dict | None = None
    belt: float = 0.0
    about: str = ""
    extra: dict = field(default_factory=dict)

    def settings(self) -> LabSettings:
        roles = FULL if self.roles is None else self.roles
        values = dict(feet={side: FootMarkers.with_prefix(f"{side}_", **roles) for side in "LR"})
        if self.belt:
            values["treadmill"] = {"belt_speed": "auto"}
        return LabSettings(**values)


def _axes(positions: dict, side: str) -> tuple[np.ndarray, np.ndarray]:
    """(along, lateral) horizontal unit vectors (T, 3) of a foot in the OpenSim frame
    (X forward, Y up, Z right): heel to second head, and its normal to the foot's
    lateral side (right for the right foot)."""
    axis = positions[f"{side}_FM2"] - positions[f"{side}_FCC"]
    axis[:, 1] = 0.0
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    right = np.column_stack([-axis[:, 2], np.zeros(len(axis)), axis[:, 0]])
    return axis, right if side == "R" else -right


def offset(markers: tuple, along: float = 0.0, lateral: float = 0.0, up: float = 0.0) -> Callable:
    """A ``move`` shifting the named foot markers by ``along`` / ``lateral`` / ``up`` [mm]
    in each foot's own frame."""
    def move(time, positions):
        out = dict(positions)
        for side in "LR":
            u, n = _axes(positions, side)
            for name in markers:
                key = f"{side}_{name}"
                out[key] = positions[key] + along * u + lateral * n + np.array([0.0, up, 0.0])
        return time, out
    return move


def scattered(low: float = 10.0, high: float = 30.0, seed: int = 0) -> Callable:
    """A ``move`` placing every foot marker off by a random distance in [low, high] mm
    in a random horizontal direction of the foot's frame (seeded per marker name)."""
    def move(time, positions):
        out = dict(positions)
        for side in "LR":
            u, n = _axes(positions, side)
            for name in FOOT:
                rng = np.random.default_rng([seed, sum(map(ord, side + name))])
                r, angle = rng.uniform(low, high), rng.uniform(0, 2 * np.pi)
                out[f"{side}_{name}"] = positions[f"{side}_{name}"] + r * (np.cos(angle) * u
                                                                            + np.sin(angle) * n)
        return time, out
    return move


def resampled(rate: float) -> Callable:
    """A ``move`` resampling every marker to ``rate`` Hz (cubic through the valid frames)."""
    from scipy.interpolate import CubicSpline

    def move(time, positions):
        new = np.arange(time[0], time[-1] + 1e-9, 1.0 / rate)
        out = {}
        for name, xyz in positions.items():
            ok = np.isfinite(xyz).all(axis=1)
            out[name] = CubicSpline(time[ok], xyz[ok], axis=0)(new) if ok.sum() > 3 else \
                np.full((new.size, 3), np.nan)
        return new, out
    return move


def noisy(sd: float, seed: int = 0) -> Callable:
    """A ``move`` adding white noise of ``sd`` mm to every marker (seeded)."""
    def move(time, positions):
        rng = np.random.default_rng(seed)
        return time, {name: xyz + rng.normal(0.0, sd, xyz.shape) for name, xyz in positions.items()}
    return move


def lowpassed(cutoff: float) -> Callable:
    """A ``move`` low-passing every marker (zero-lag 2nd-order Butterworth, ``cutoff``
    Hz), as a lab exporting filtered markers."""
    def move(time, positions):
        rate = 1.0 / float(np.median(np.diff(time)))
        b, a = butter(2, cutoff / (rate / 2))
        out = {}
        for name, xyz in positions.items():
            ok = np.isfinite(xyz).all(axis=1)
            out[name] = filtfilt(b, a, xyz, axis=0) if ok.all() else xyz
        return time, out
    return move


def _chain(*moves: Callable) -> Callable:
    def move(time, positions):
        for m in moves:
            time, positions = m(time, positions)
        return time, positions
    return move


NO_MET = dict(heel="FCC", toe=TOE, lateral_malleolus="FAL", medial_malleolus="TAM")
VARIANTS = [
    Variant("shared lab", about="the shared trials as recorded (toe-tip marker synthesised, unused)"),
    Variant("heel marker 2 cm forward", offset(("FCC",), along=20.0)),
    Variant("forefoot markers 2 cm back", offset(METATARSALS, along=-20.0)),
    Variant("forefoot markers 2 cm forward", offset(METATARSALS, along=20.0)),
    Variant("foot markers 2 cm lateral", offset(FOOT, lateral=20.0)),
    Variant("foot markers 1-3 cm scattered", scattered()),
    Variant("heel marker 2 cm higher", offset(("FCC",), up=20.0)),
    Variant("heel marker 2 cm lower", offset(("FCC",), up=-20.0)),
    Variant("heel, fifth head, toe tip", roles=dict(heel="FCC", fifth_met="FM5", toe=TOE,
                                                     lateral_malleolus="FAL")),
    Variant("toe tip, no metatarsal markers", roles=NO_MET),
    Variant("toe over the heads, no metatarsal markers",
            roles=dict(NO_MET, toe="FM2")),
    Variant("markers at 60 Hz", resampled(60.0)),
    Variant("markers at 120 Hz", resampled(120.0)),
    Variant("marker noise 2 mm", noisy(2.0)),
    Variant("markers low-passed 4 Hz", lowpassed(4.0)),
    Variant("markers low-passed 12 Hz", lowpassed(12.0)),
    Variant("treadmill 1.2 m/s", belt=1.2),
    Variant("treadmill, 60 Hz, toe tip, no metatarsals", resampled(60.0), roles=NO_MET, belt=1.2),
    Variant("heel, fifth head, toe tip, heel 2 cm higher", offset(("FCC",), up=20.0),
            roles=dict(heel="FCC", fifth_met="FM5", toe=TOE, lateral_malleolus="FAL")),
]


def make_variant(base: Path, variant: Variant, out: Path) -> Path:
    """The trials of ``base`` (a :func:`~grfdist.studies.transfer.copy_trials` folder)
    with ``variant.move`` applied to their markers, under ``out``; ``base`` itself when
    the variant does not move markers."""
    if variant.move is None:
        return base
    for trc in sorted(base.rglob("*.trc")):
        markers = read_trc(trc)
        time, positions = variant.move(markers.time, {k: v.copy() for k, v in markers.positions.items()})
        folder = out / trc.parent.name
        folder.mkdir(parents=True, exist_ok=True)
        write_trc(folder / trc.name, time, positions, units=markers.units)
        for other in trc.parent.glob(trc.stem + "_grf.*"):
            shutil.copy(other, folder / other.name)
    return out


def variant_cases(data: Path, tmp: Path, variant: Variant, masses: dict):
    """The :class:`~grfdist.human.validation.Prepared` cases (kinematic events, plates'
    demand) of ``variant`` of the trials of ``data``, with the trials it excludes."""
    key = f"belt_{variant.belt:g}"
    base = tmp / key
    if not base.is_dir():
        copy_trials(data, base, belt=variant.belt)
    slug = "".join(ch if ch.isalnum() else "_" for ch in variant.name)
    folder = make_variant(base, variant, tmp / f"variant_{slug}")
    return load_cases(folder, settings=variant.settings(), masses=masses)


#: the grid of :func:`fit_anchored` (rocker_anchored's parameters)
ANCHOR_GRID = {"trailing_speed_gain": (0.0, 0.2, 0.5), "leading_speed_gain": (0.5, 0.8, 1.0, 1.3),
               "speed_window": (0.03, 0.05)}


def fit_anchored(cases: list, grid: dict | None = None) -> dict:
    """rocker_anchored's parameters of least mean vertical RMSE over ``cases`` (the
    measured double support) on the points of ``grid`` (default :data:`ANCHOR_GRID`)."""
    import itertools
    grid = ANCHOR_GRID if grid is None else grid
    points = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    entries = [("rocker_anchored", point, f"point {k}") for k, point in enumerate(points)]
    rows = evaluate(cases, entries).validation
    mean = rows[rows.component == "vertical"].groupby("strategy")["value"].mean()
    return points[int(mean.idxmin().split()[1])]


def fold_params(cases: list, fit: Callable) -> dict:
    """subject -> ``fit`` (cases -> params) on the other subjects' ``cases``."""
    subjects = sorted({c.trial.subject for c in cases})
    return {s: fit([c for c in cases if c.trial.subject != s]) for s in subjects}


def _scores(cases: list, entries_of: Callable) -> pd.DataFrame:
    """Per (strategy label, window): double-support and cycle vertical RMSE, each
    subject's cases scored with ``entries_of(subject)``."""
    tables = []
    for subject in sorted({c.trial.subject for c in cases}):
        held = [c for c in cases if c.trial.subject == subject]
        rows = evaluate(held, entries_of(subject)).validation
        tables.append(rows[rows.component == "vertical"])
    return pd.concat(tables, ignore_index=True)


def _event_row(name: str, cases: list, excluded: int) -> dict:
    errors = event_errors(cases)
    get = lambda kind: errors[errors.event == kind]["error_ms"]  # noqa: E731
    return {"variant": name, "strategy": "events (kinematic)", "windows": len(cases),
            "excluded_trials": excluded,
            "heel_strike_mean_ms": get("heel_strike").mean(),
            "heel_strike_abs_ms": get("heel_strike").abs().mean(),
            "toe_off_mean_ms": get("toe_off").mean(), "toe_off_abs_ms": get("toe_off").abs().mean()}


def sensitivity(data: Path, tmp: Path, masses: dict, strategies=None, fits: dict | None = None,
                variants=None, log: Callable | None = None) -> pd.DataFrame:
    """One row per (variant, strategy): ``vertical_mean`` / ``vertical_max`` [% BW]
    over the measured double support and ``cycle_vertical_mean`` over the cycle, held
    out by subject (``excluded_trials``: trials the variant's markers leave without a
    scored window, listed and not scored); ``fits`` label -> (strategy name, fit: cases -> params) fitted per
    fold on the unmodified trials (e.g. ``{"rocker_lever (fitted)": ("rocker_lever",
    fit_rocker)}``); plus one row per variant for the kinematic events."""
    strategies = list(STRATEGIES if strategies is None else strategies)
    variants = VARIANTS if variants is None else variants
    folds = {}
    if fits:
        shared = variant_cases(data, tmp, VARIANTS[0], masses).cases
        folds = {label: (name, fold_params(shared, fit)) for label, (name, fit) in fits.items()}

    def entries_of(subject):
        fitted = [(name, params[subject], label) for label, (name, params) in folds.items()]
        return strategies + fitted

    rows = []
    for variant in variants:
        found = variant_cases(data, tmp, variant, masses)
        cases = found.cases
        table = _scores(cases, entries_of)
        excluded = len({e.trial for e in found.excluded})
        for label, group in table.groupby("strategy", sort=False):
            rows.append({"variant": variant.name, "strategy": label, "windows": len(group),
                         "excluded_trials": excluded,
                         "vertical_mean": group.value.mean(), "vertical_max": group.value.max(),
                         "cycle_vertical_mean": group.cycle_value.mean()})
        rows.append(_event_row(variant.name, cases, excluded))
        if log:
            log(variant.name)
    return pd.DataFrame(rows)


def pivot(table: pd.DataFrame, value: str = "vertical_mean") -> pd.DataFrame:
    """variant x strategy of ``value`` (the events' rows left out)."""
    scores = table[table.strategy != "events (kinematic)"]
    return scores.pivot_table(index="variant", columns="strategy", values=value, sort=False)
