"""The experiment runner: a YAML path, mapping or config -> the run it describes (a
single generated motion, a sweep over its points, or a validation over recorded
trials)."""

from __future__ import annotations

from pathlib import Path

from .config import load_config
from .recorded import run_validation
from .results import Result
from .single import run_single
from .sweep import run_sweep

__all__ = ["run_experiment"]


def run_experiment(config=None, *, overrides=(), out_dir: str | Path | None = None,
                   write: bool = True, progress: bool = False) -> Result:
    """Run an experiment. ``config``: a YAML path (None: the packaged default
    experiment, :data:`grfdist.experiment.config.DEFAULT_CONFIG`), a mapping or an
    :class:`~grfdist.experiment.config.ExperimentConfig`; ``overrides``: ``KEY=VALUE``
    strings; ``out_dir`` replaces ``output.dir``; ``write=False`` keeps everything in
    memory."""
    cfg, raw = load_config(config, overrides)
    if cfg.sweep is not None:
        return run_sweep(cfg, raw, out_dir=out_dir, write=write, progress=progress)
    if cfg.data is not None:
        return run_validation(cfg, out_dir=out_dir, write=write)
    return run_single(cfg, out_dir=out_dir, write=write, progress=progress)
