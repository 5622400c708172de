"""The experiment runner: a YAML path, mapping or config -> the run it describes (a
single generated motion, a sweep over its points, or a validation over recorded
trials)."""

from __future__ import annotations

from pathlib import Path

from .config import load_config
from .folder_lock import hold_folder
from .loading import ConfigError
from .output import resolve_target
from .results import Result
from .single import run_single
from .sweep import run_sweep

__all__ = ["run_experiment"]


def run_experiment(config=None, *, overrides=(), out_dir: str | Path | None = None,
                   write: bool = True, progress: bool = False, dask_address: str | None = None) -> Result:
    """Run an experiment: a generated motion, a sweep over its points, or a validation
    over recorded trials, as the config describes.

    Parameters
    ----------
    config : str, Path, dict, ExperimentConfig or None
        A YAML path (None: the packaged default experiment,
        :data:`grfdist.experiment.config.DEFAULT_CONFIG`), a mapping or a validated config.
    overrides : list of str
        ``KEY=VALUE`` strings with dotted keys, e.g. ``["robot.mass=5"]``.
    out_dir : str or Path, optional
        Replaces ``output.dir`` (a result folder: see :mod:`grfdist.experiment.output`
        for what may be written; one run at a time, :mod:`grfdist.experiment.folder_lock`).
    write : bool
        False keeps everything in memory and writes nothing.
    progress : bool
        Show progress bars.
    dask_address : str, optional
        The scheduler of a dask sweep, the only way besides ``$GRFDIST_DASK_ADDRESS`` to
        name a remote one (see :mod:`grfdist.experiment.dask_cluster`).

    Returns
    -------
    Result
        Summary, per-sample table, solutions, timings; for recorded runs also the
        validation rows and the metrics per window (see :class:`~.results.Result`).

    Raises
    ------
    ConfigError
        The config or an override is invalid (one line naming the key).
    RunError
        The run cannot proceed (a folder it may not write, a motion that fails, no
        strategy solved, no trial scored).
    """
    cfg, raw = load_config(config, overrides)
    if out_dir is not None:
        out_dir = resolve_target(out_dir)
    if dask_address is not None:
        if not isinstance(dask_address, str):
            raise ConfigError(f"dask_address must be a string, got {type(dask_address).__name__}")
        if cfg.sweep is None or cfg.sweep.executor != "dask":
            raise ConfigError(f"a dask scheduler address ({dask_address}) is for sweeps with "
                              "sweep.executor 'dask'; this run would not use it")
    if not write:
        return _dispatch(cfg, raw, out_dir, write, progress, dask_address)
    with hold_folder(out_dir if out_dir is not None else cfg.output_dir()) as held:
        return _dispatch(cfg, raw, held, write, progress, dask_address)


def _dispatch(cfg, raw, out_dir, write: bool, progress: bool, dask_address) -> Result:
    if cfg.sweep is not None:
        return run_sweep(cfg, raw, out_dir=out_dir, write=write, progress=progress,
                         dask_address=dask_address)
    if cfg.data is not None:  # the recorded trials' machinery (scipy.signal, the body model): here only
        from .recorded import run_validation
        return run_validation(cfg, out_dir=out_dir, write=write)
    return run_single(cfg, out_dir=out_dir, write=write, progress=progress)
