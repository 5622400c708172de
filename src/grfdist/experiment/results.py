"""The result types every part of the experiment layer shares (a leaf module: it
imports nothing else of the layer, so runner, sweeps and report can all use it)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import GrfdistError
from ..problem import Problem
from ..solution import Solution

if TYPE_CHECKING:  # pandas is imported where a table is read: it is slow to import
    import pandas as pd

__all__ = ["Result", "RunError", "RunFailure", "progress_bar"]


class RunError(GrfdistError, RuntimeError):
    """An experiment could not run (one line that says which part failed and why): an
    input it refused (a folder, a file, a recording, a motion it cannot build), exit
    status 2 on the command line."""


class RunFailure(RunError):
    """A run that started on valid input but could not complete: every strategy
    failed, or a sweep worker died (exit status 1 on the command line, like a failed
    strategy)."""


@dataclass(eq=False)
class Result:
    """What a run produced: the summary (one row per strategy, or per strategy and sweep
    point), the long per-sample table (None for sweeps or when not kept), the solved
    problem and solutions (single runs), the strategies skipped (cannot handle the
    problem) and failed (raised; label -> "ExceptionType: message"), where it was
    written, timings [s] and warnings about the run (e.g. a physically implausible demand).

    A recorded run's ``summary`` is the validation summary (scores against the plates and
    the metrics' columns), ``metrics`` the metrics' summary (the columns of a generated
    run's ``summary``), ``windows`` the metrics per scored window and ``validation`` the
    validation rows.

    ``samples`` of a run kept in memory (``write=False``) is the DataFrame itself. A
    written run streams the table to ``samples_file`` (its ``samples.parquet``) without
    holding it, and ``samples`` reads that file on each access (nothing is cached, so
    a long run's table is in memory only while the caller keeps it)."""

    config: Any  # grfdist.experiment.config.ExperimentConfig
    summary: pd.DataFrame
    samples: pd.DataFrame | None = field(default=None, repr=False)
    problem: Problem | None = None
    solutions: list[Solution] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)
    out_dir: Path | None = None
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)  # e.g. a physically implausible demand
    samples_file: Path | None = None
    # recorded runs: the metrics' summary (``summary`` is then the validation summary),
    # the metrics per window, the validation rows and the whole validation outcome
    metrics: pd.DataFrame | None = field(default=None, repr=False)
    # recorded runs with data.inverse_dynamics: the joint-moment summary
    joint_moments: pd.DataFrame | None = field(default=None, repr=False)
    windows: pd.DataFrame | None = field(default=None, repr=False)
    validation: pd.DataFrame | None = field(default=None, repr=False)
    outcome: Any = field(default=None, repr=False)  # grfdist.human.validation.ValidationResult


def _read_samples(result: Result) -> pd.DataFrame | None:
    """The in-memory table, else the one in ``samples_file``, else None."""
    if result._samples is None and result.samples_file is not None:
        import pandas as pd
        return pd.read_parquet(result.samples_file)
    return result._samples


def _keep_samples(result: Result, value) -> None:
    result._samples = value


# ``samples`` is a dataclass field (the constructor takes it) whose reads go through
# _read_samples, so a written run's table comes from its file
Result.samples = property(_read_samples, _keep_samples, doc="The long per-sample table (see Result).")


def progress_bar(items, enabled: bool, unit: str, total: int | None = None):
    """``items`` wrapped in a tqdm progress bar when ``enabled`` (``total``: the number of
    items, for iterators without a length)."""
    if not enabled:
        return items
    from tqdm.auto import tqdm
    return tqdm(items, unit=unit[:-1] if unit.endswith("s") else unit, leave=False, total=total)
