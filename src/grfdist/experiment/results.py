"""The result types every part of the experiment layer shares (a leaf module: it
imports nothing else of the layer, so runner, sweeps and report can all use it)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from ..problem import Problem
from ..solution import Solution

__all__ = ["Result", "RunError", "progress_bar"]


class RunError(RuntimeError):
    """An experiment could not run (one line that says which part failed and why)."""


@dataclass
class Result:
    """What a run produced: the summary (one row per strategy, or per strategy and sweep
    point), the long per-sample table (None for sweeps or when not kept), the solved
    problem and solutions (single runs), the strategies skipped (cannot handle the
    problem) and failed (raised; label -> "ExceptionType: message"), where it was
    written, timings [s] and warnings about the run (e.g. a physically implausible demand)."""

    config: Any  # grfdist.experiment.config.ExperimentConfig
    summary: pd.DataFrame
    samples: pd.DataFrame | None = None
    problem: Problem | None = None
    solutions: list[Solution] = field(default_factory=list)
    skipped: dict[str, str] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)
    out_dir: Path | None = None
    timings: dict[str, float] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)  # e.g. a physically implausible demand


def progress_bar(items, enabled: bool, unit: str):
    """``items`` wrapped in a tqdm progress bar when ``enabled``."""
    if not enabled:
        return items
    from tqdm.auto import tqdm
    return tqdm(items, unit=unit[:-1] if unit.endswith("s") else unit, leave=False)
