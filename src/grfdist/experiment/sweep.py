"""Sweeps: one run per point of a grid / list over dotted config keys, on a local
process pool or a dask.distributed cluster, resumable.

Each point is the base config (without its ``sweep`` section) with the point's keys
set; its resolved config is hashed (SHA-256 of its canonical JSON) and the point's
result folder ``<out>/points/<hash12>/`` is written atomically, so a re-run skips
every point whose folder already holds a ``summary.csv`` of the same config. The
aggregate ``summary.csv`` / ``summary.md`` (swept keys as the first columns) and
``manifest.json`` are written last, each file atomically (temporary file + rename).
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from pathlib import Path

import pandas as pd

from ..metrics import SUMMARY_COLUMNS
from .config import ExperimentConfig
from .loading import ConfigError, set_dotted, validate
from .output import environment_versions, git_commit, json_text, write_atomic
from .results import Result, progress_bar
from .single import run_single
from .tables import RUN_COLUMNS, markdown_table

__all__ = ["config_hash", "run_sweep", "sweep_points"]

log = logging.getLogger("grfdist")


def config_hash(cfg: ExperimentConfig) -> str:
    """SHA-256 of the resolved config's canonical JSON (output section excluded)."""
    data = cfg.model_dump(mode="json", exclude={"output"})
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def sweep_points(cfg: ExperimentConfig, raw: dict) -> list[tuple[dict, ExperimentConfig]]:
    """``(point, config)`` of every sweep point, each config validated."""
    base = {k: v for k, v in raw.items() if k != "sweep"}
    points = []
    for point in cfg.sweep.expand():
        data = base
        for key, value in point.items():
            data = set_dotted(data, key, value)
        label = "sweep point " + ", ".join(f"{k}={v!r}" for k, v in point.items())
        points.append((point, validate(ExperimentConfig, data, label)))
    return points


def _run_point(config_json: str, folder: str) -> str:
    """Worker: run one point's config into ``folder`` (importable by pool workers)."""
    cfg = ExperimentConfig.model_validate_json(config_json)
    run_single(cfg, out_dir=Path(folder), write=True, progress=False)
    return folder


def run_sweep(cfg: ExperimentConfig, raw: dict, *, out_dir=None, write: bool = True,
              progress: bool = False):
    """Run every point of ``cfg.sweep`` and aggregate the summaries."""
    start = time.perf_counter()
    out = Path(out_dir) if out_dir is not None else cfg.output_dir()
    points = sweep_points(cfg, raw)
    folders = [out / "points" / config_hash(c)[:12] for _, c in points]
    todo = [(c, f) for (_, c), f in zip(points, folders) if not (f / "summary.csv").is_file()]
    log.info("%s: %d sweep points, %d to run, %d already done", cfg.name, len(points), len(todo),
             len(points) - len(todo))
    jobs = [(c.model_dump_json(), str(f)) for c, f in todo]
    if cfg.sweep.executor == "dask":
        _run_on_dask(cfg.sweep.address, jobs, progress)
    elif cfg.sweep.jobs > 1 and len(jobs) > 1:
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(max_workers=cfg.sweep.jobs) as pool:
            for _ in progress_bar(pool.map(_run_point, *zip(*jobs)), progress, "points"):
                pass
    else:
        for job in progress_bar(jobs, progress, "points"):
            _run_point(*job)

    frames = []
    for (point, _), folder in zip(points, folders):
        frame = pd.read_csv(folder / "summary.csv")
        for i, (key, value) in enumerate(point.items()):
            frame.insert(i, key, value if not isinstance(value, (list, dict)) else json.dumps(value))
        frame.insert(len(point), "point", folder.name)
        frames.append(frame)
    summary = pd.concat(frames, ignore_index=True)
    failed = {}
    if "status" in summary:
        for _, row in summary[summary["status"] == "failed"].iterrows():
            failed[f"{row['strategy']} (point {row['point']})"] = row["error"]
    result = Result(cfg, summary, out_dir=out if write else None, failed=failed,
                    timings={"total": time.perf_counter() - start})
    if write:
        write_atomic(out / "summary.csv", summary.to_csv(index=False))
        write_atomic(out / "summary.md", markdown_table(summary, {**SUMMARY_COLUMNS, **RUN_COLUMNS}))
        manifest = {
            "experiment": cfg.name, "config": cfg.model_dump(mode="json"),
            "points": [{"values": p, "folder": f"points/{f.name}"} for (p, _), f in zip(points, folders)],
            "failed_strategies": failed,
            "versions": environment_versions(), "git_commit": git_commit(),
            "timings_s": {"total": time.perf_counter() - start}}
        write_atomic(out / "manifest.json", json_text(manifest))
    return result


def _run_on_dask(address: str, jobs: list[tuple[str, str]], progress: bool) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ConfigError("sweep.executor 'dask' needs dask.distributed: pip install 'grfdist[dask]'") from None
    with Client(address, timeout="20s") as client:
        futures = [client.submit(_run_point, *job, pure=False) for job in jobs]
        for future in progress_bar(as_completed(futures), progress, "points"):
            future.result()
