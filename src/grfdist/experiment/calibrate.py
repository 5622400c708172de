"""``grfdist calibrate CONFIG --strategy NAME --out params.yaml``: a strategy's declared
parameters fitted on a laboratory's own plate trials, held out by subject.

A strategy declares which parameters may be fitted, and over which range, in its class
attribute ``fit`` (``{parameter: (low, high)}``; plug-ins the same way); the others keep
their defaults. The fit: coordinate search over the ranges (``points`` evenly spaced
values per parameter and the current one, ``passes`` rounds, from the shipped defaults
clipped into the ranges), minimising the mean over the scored windows of the per-foot
vertical RMSE [% BW] over the measured double support (:mod:`grfdist.human.validation`);
a point where the strategy fails scores :data:`PENALTY`.

Held out by subject: for each subject, the parameters are fitted on the other subjects'
windows and scored on that subject's, against the shipped parameters on the same windows
(the report); the parameter file holds the fit on every window. A config names it in a
strategy entry (``params_file: params.yaml``; the entry's own ``params`` override it).
"""

from __future__ import annotations

from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # imported where a table is made: it is slow to import
    import pandas as pd

from .params_file import CalibrationError, read_params_file

__all__ = ["CalibrationError", "PENALTY", "calibrate", "fit_params", "fit_ranges", "held_out",
           "read_params_file", "write_params"]

#: score of a point where the strategy fails or scores NaN [% BW]
PENALTY = 1e3


def fit_ranges(name: str) -> dict[str, tuple[float, float]]:
    """The ``fit`` declaration of strategy ``name``: parameter -> (low, high)."""
    from ..registry import strategy_class
    cls = strategy_class(name)
    declared = dict(getattr(cls, "fit", None) or {})
    known = cls.parameters()
    if not declared:
        raise CalibrationError(f"strategy {name!r} declares no parameter to fit (class attribute "
                               "`fit = {parameter: (low, high)}`)")
    for key, bounds in declared.items():
        if key not in known:
            raise CalibrationError(f"strategy {name!r}: `fit` names {key!r}, not one of its "
                                   f"parameters {sorted(known)}")
        low, high = map(float, bounds)
        if not low < high:
            raise CalibrationError(f"strategy {name!r}: fit range of {key!r} needs low < high, got {bounds}")
        declared[key] = (low, high)
    return declared


def _scores(cases: list, name: str, points: list[dict]) -> np.ndarray:
    """Mean vertical RMSE [% BW] over ``cases`` of each parameter point."""
    from ..human.validation import evaluate
    entries = [(name, point, f"point {k}") for k, point in enumerate(points)]
    rows = evaluate(cases, entries).validation
    vertical = rows[rows.component == "vertical"]
    out = np.full(len(points), PENALTY)
    for label, group in vertical.groupby("strategy"):
        values = group["value"]
        if values.notna().all() and len(values):
            out[int(label.split()[1])] = float(values.mean())
    return out


def _check_points(points) -> None:
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 2:
        raise CalibrationError(f"points (values per parameter and pass) must be an integer >= 2, "
                               f"got {points!r}")


def fit_params(cases: list, name: str, ranges: dict | None = None, *, points: int = 5,
               passes: int = 2) -> tuple[dict, float]:
    """(parameters, mean vertical RMSE [% BW]) of the coordinate search (module docstring)."""
    from ..registry import strategy_class
    _check_points(points)
    ranges = fit_ranges(name) if ranges is None else ranges
    defaults = strategy_class(name).parameters()
    current = {k: float(np.clip(defaults[k], *ranges[k])) for k in ranges}
    best = _scores(cases, name, [current])[0]
    for _ in range(passes):
        for key, (low, high) in ranges.items():
            values = sorted(set(np.round(np.linspace(low, high, points), 4)) | {current[key]})
            trial = [dict(current, **{key: float(v)}) for v in values]
            scores = _scores(cases, name, trial)
            k = int(np.argmin(scores))
            if scores[k] < best:
                best, current = float(scores[k]), trial[k]
    return current, float(best)


def held_out(cases: list, name: str, ranges: dict | None = None, **search) -> pd.DataFrame:
    """One row per subject: the parameters fitted on the other subjects, their mean
    vertical RMSE on the held-out subject's windows (``held_out_vertical``) and the
    shipped parameters' (``shipped_vertical``), and ``windows``."""
    import pandas as pd
    subjects = sorted({c.trial.subject for c in cases})
    if len(subjects) < 2:
        raise CalibrationError(f"held-out calibration needs trials of two subjects or more, got {subjects}")
    ranges = fit_ranges(name) if ranges is None else ranges
    rows = []
    for subject in subjects:
        train = [c for c in cases if c.trial.subject != subject]
        test = [c for c in cases if c.trial.subject == subject]
        params, train_score = fit_params(train, name, ranges, **search)
        fitted, shipped = _scores(test, name, [params, {}])
        rows.append({"held_out": subject, "windows": len(test), **params,
                     "train_vertical": train_score, "held_out_vertical": fitted,
                     "shipped_vertical": shipped})
    return pd.DataFrame(rows)


def calibrate(cases: list, name: str, **search) -> tuple[dict, pd.DataFrame]:
    """(parameters fitted on every case, the held-out report of :func:`held_out`)."""
    if not cases:
        raise CalibrationError("no scored window to calibrate on")
    report = held_out(cases, name, **search)
    params, _ = fit_params(cases, name, **search)
    return params, report


def write_params(path, name: str, params: dict, report: pd.DataFrame) -> Path:
    """The parameter file: ``strategy``, ``params`` and the held-out summary."""
    import yaml
    path = Path(path)
    summary = {"held_out_vertical_rmse_bw_mean": float(report.held_out_vertical.mean()),
               "shipped_vertical_rmse_bw_mean": float(report.shipped_vertical.mean()),
               "subjects": len(report)}
    text = yaml.safe_dump({"strategy": name, "params": {k: float(v) for k, v in params.items()},
                           "held_out_by_subject": summary}, sort_keys=False)
    try:
        path.write_text("# written by `grfdist calibrate`; name it in a strategy entry: "
                        "params_file: " + path.name + "\n" + text)
    except OSError as exc:
        raise CalibrationError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    return path


def main(args) -> int:
    """The ``calibrate`` subcommand (``args``: config, strategy, out, points, set); a
    :class:`CalibrationError` is one line on stderr and exit status 2."""
    import sys
    try:
        return _main(args)
    except CalibrationError as exc:
        print(f"grfdist: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2


def _main(args) -> int:
    import pandas as pd

    from .config import load_config
    from .recorded import _cases
    cfg, _ = load_config(args.config, args.set or [])
    if cfg.data is None:
        raise CalibrationError(f"{args.config}: calibrate needs a config with a data: section")
    fit_ranges(args.strategy)  # the strategy, the points and the output, before any fitting
    _check_points(args.points)
    target = Path(args.out)
    if target.is_dir() or not target.parent.is_dir():
        raise CalibrationError(f"--out {args.out}: " + ("is a folder" if target.is_dir() else
                               f"folder {target.parent} does not exist") + "; give a parameter file path")
    _, prepared = _cases(cfg)
    params, report = calibrate(prepared.cases, args.strategy, points=args.points)
    out = write_params(args.out, args.strategy, params, report)
    report_path = out.with_suffix(".report.csv")
    report.to_csv(report_path, index=False)
    with pd.option_context("display.width", 200):
        print(report.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"held out by subject: {report.held_out_vertical.mean():.3f} % BW fitted, "
          f"{report.shipped_vertical.mean():.3f} % BW shipped (per-foot vertical RMSE over the "
          f"measured double support)\n{args.strategy}: {params}\nwritten {out} and {report_path}")
    return 0
