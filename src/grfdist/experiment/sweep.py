"""Sweeps: one run per point of a grid / list over dotted config keys, on a local
process pool or a dask.distributed cluster, resumable.

Each point is the base config (without its ``sweep`` section) with the point's keys
set; its resolved config is hashed (SHA-256 of its canonical JSON) and the point's
result folder ``<out>/points/<hash12>/`` is written atomically (a staging folder renamed
into place), its ``manifest.json`` written last as the completion marker: a re-run
skips every point whose folder holds a complete grfdist result of the same config, and
never reads a half-written one. The sweep folder's ``manifest.json`` marks it as a
sweep from the start (``complete: false`` until the end), so a single run cannot write
into it nor a sweep into a single run's folder (:mod:`.output`). The aggregate
``summary.csv`` / ``summary.md`` (swept keys as the first columns) and the final
``manifest.json`` are written last, each file atomically (temporary file + rename).

The points and their hashes are :mod:`.sweep_plan`'s (``grfdist check`` validates them
without this module's imports); they run one after the other, on a process pool or on a
dask cluster (:mod:`.sweep_executors`).
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import TYPE_CHECKING

from ..metrics import SUMMARY_COLUMNS
from .config import ExperimentConfig
from .guards import check_memory, estimate_memory
from .output import (changed_files, check_target, environment_versions, git_commit, read_manifest,
                     result_kind, write_atomic, write_manifest)
from .results import Result, RunError, progress_bar
from .sweep_plan import config_hash, sweep_points
from .dask_cluster import connect, scheduler_address
from .sweep_executors import (_finished_points, _run_on_dask, _run_on_pool, _run_point,  # noqa: F401
                              _SharedBlas, _threads_per_host, blas_threads, chunk_sizes)

if TYPE_CHECKING:  # pandas, and the single run's solvers and figures, are imported where used
    import pandas as pd

__all__ = ["blas_threads", "chunk_sizes", "config_hash", "run_sweep", "sweep_points"]

log = logging.getLogger("grfdist")


def point_done(folder: Path, cfg: ExperimentConfig) -> bool:
    """Whether ``folder`` holds the complete result of the point ``cfg`` (its manifest,
    written last, marks a single run of the same config hash)."""
    manifest = read_manifest(folder)
    if result_kind(folder, manifest) != "run" or not isinstance(manifest.get("config"), dict):
        return False
    marker = manifest.get("grfdist_result")
    if isinstance(marker, dict) and marker.get("complete") is False:
        return False
    if config_hash(manifest["config"]) != config_hash(cfg) or not (folder / "summary.csv").is_file():
        return False
    changed = changed_files(folder, manifest)
    if changed:
        log.warning("sweep point %s: %s differ from the checksums of its manifest (edited?); "
                    "the point is run again", folder.name, ", ".join(changed[:3])
                    + (f" and {len(changed) - 3} more" if len(changed) > 3 else ""))
        return False
    return True


def run_sweep(cfg: ExperimentConfig, raw: dict, *, out_dir=None, write: bool = True,
              progress: bool = False, dask_address: str | None = None):
    """Run every point of ``cfg.sweep`` and aggregate the summaries. ``dask_address``
    (a dask sweep): the scheduler, before ``$GRFDIST_DASK_ADDRESS`` and ``sweep.address``."""
    import pandas as pd

    from .tables import RUN_COLUMNS, markdown_table
    start = time.perf_counter()
    out = check_target(out_dir if out_dir is not None else cfg.output_dir(), "sweep")
    points = sweep_points(cfg, raw)
    address = scheduler_address(cfg.sweep.address, dask_address) if cfg.sweep.executor == "dask" else None
    folders = [out / "points" / config_hash(c)[:12] for _, c in points]
    todo = [(c, f) for (_, c), f in zip(points, folders) if not point_done(f, c)]
    for _, folder in todo:
        check_target(folder, "run")  # an incomplete point folder of foreign files is refused
    if cfg.sweep.executor == "local" and cfg.sweep.jobs > 1 and len(todo) > 1:
        sized = [(estimate_memory(c), c) for c, _ in todo if c.motion is not None]
        sized = [(e[2], c) for e, c in sized if e is not None]
        if sized:
            check_memory(max(sized, key=lambda item: item[0])[1], parallel=min(cfg.sweep.jobs, len(todo)))
    log.info("%s: %d sweep points, %d to run, %d already done", cfg.name, len(points), len(todo),
             len(points) - len(todo))
    base_manifest = {"experiment": cfg.name, "config": cfg.model_dump(mode="json"),
                     "points": [{"values": p, "folder": f"points/{f.name}"}
                                for (p, _), f in zip(points, folders)]}
    client = connect(address, cfg.sweep.connect_timeout) if address is not None else None
    try:
        if result_kind(out) is None:  # new or empty: mark it as a sweep before any point runs
            write_manifest(out, "sweep", base_manifest, complete=False)
        jobs = [(c.model_dump_json(), str(f)) for c, f in todo]
        if client is not None:
            _run_on_dask(client, jobs, progress)
        elif cfg.sweep.jobs > 1 and len(jobs) > 1:
            _run_on_pool(cfg.sweep.jobs, jobs, progress)
        else:
            for job in progress_bar(jobs, progress, "points"):
                _run_point(*job)
    finally:
        if client is not None:
            client.close()

    frames = []
    for (point, _), folder in zip(points, folders):
        frame = _point_summary(folder)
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
        write_manifest(out, "sweep", {**base_manifest, "failed_strategies": failed,
                                      "versions": environment_versions(), "git_commit": git_commit(),
                                      "timings_s": {"total": time.perf_counter() - start}})
    return result


def _point_summary(folder: Path) -> pd.DataFrame:
    """The summary table of a finished point; an unreadable one is one line naming it."""
    import pandas as pd
    path = folder / "summary.csv"
    try:
        frame = pd.read_csv(path)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise RunError(f"{path}: unreadable point summary ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__}); "
                       "remove its point folder to run the point again") from None
    if frame.empty or "strategy" not in frame.columns:
        raise RunError(f"{path}: the point summary has no strategy rows; remove its point "
                       "folder to run the point again")
    return frame
