"""How a sweep's points run (:func:`grfdist.experiment.sweep.run_sweep` decides which):
one after the other in this process (:func:`_run_point`), in chunks on a local process
pool (:func:`_run_on_pool`) or as dask.distributed tasks (:func:`_run_on_dask`).

Process-pool workers die with the sweep: on Linux each asks the kernel for SIGTERM when
its parent dies (``prctl(PR_SET_PDEATHSIG)``), and everywhere a watchdog thread exits
the worker once its parent is gone; an interrupted sweep (KeyboardInterrupt, SIGTERM
through the command line) terminates its workers before it stops. Dask schedulers: see
:mod:`.dask_cluster`.

Both executors take the points in chunks (:func:`chunk_sizes`, guided: each chunk about
``remaining / (2 workers)`` points, so the large first chunks save round trips and the
single-point last ones keep the workers busy to the end). A worker writes each point's
folder as it finishes it and reports the point at once (a multiprocessing queue for the
pool, a ``distributed.Queue`` for dask), so the progress bar counts points, not chunks.
Each worker's BLAS shares the cores: ``cpu_count // workers`` threads on the pool,
``cpu_count // (task threads of all workers on the host)`` on dask (:func:`blas_threads`).
"""

from __future__ import annotations

import ctypes
import math
import os
import queue
import signal
import sys
import threading
import time
from pathlib import Path

from .config import ExperimentConfig
from .output import remove_active_staging
from .results import RunError, RunFailure, progress_bar

__all__ = ["blas_threads", "chunk_sizes"]


def _run_point(config_json: str, folder: str) -> str:
    """Worker: run one point's config into ``folder`` (importable by pool workers)."""
    from .single import run_single
    cfg = ExperimentConfig.model_validate_json(config_json)
    run_single(cfg, out_dir=Path(folder), write=True, progress=False)
    return folder


def chunk_sizes(n_points: int, n_workers: int) -> list[int]:
    """Sizes of the chunks ``n_points`` points are handed out in to ``n_workers``
    workers, in order: each chunk takes ``ceil(remaining / (2 n_workers))`` points
    (guided scheduling), so every worker gets several chunks and the last ones hold a
    single point."""
    if n_points < 0 or n_workers < 1:
        raise ValueError(f"chunk_sizes needs n_points >= 0 and n_workers >= 1, got {n_points}, {n_workers}")
    sizes, remaining = [], n_points
    while remaining:
        sizes.append(math.ceil(remaining / (2 * n_workers)))
        remaining -= sizes[-1]
    return sizes


def _chunks(items: list, n_workers: int) -> list[list]:
    out, start = [], 0
    for size in chunk_sizes(len(items), n_workers):
        out.append(items[start:start + size])
        start += size
    return out


def blas_threads(sharing: int) -> int:
    """BLAS threads for each of ``sharing`` concurrent workers on this machine:
    ``cpu_count // sharing``, at least 1."""
    return max(1, (os.cpu_count() or 1) // max(1, sharing))



# ---------------------------------------------------------------------------- process pool
_PR_SET_PDEATHSIG = 1


_reports = None  # in a pool worker: the queue it reports each finished point on


def _worker_init(parent_pid: int, n_workers: int = 1, reports=None) -> None:
    """Pool worker initializer: die with the parent (PR_SET_PDEATHSIG on Linux, and a
    watchdog thread polling the parent PID), leave Ctrl-C to the parent, remove
    unfinished staging folders on SIGTERM, keep the queue ``reports`` to report finished
    points on, and share the cores: each worker's BLAS gets :func:`blas_threads`
    ``(n_workers)`` threads. Left at the default, two workers with two BLAS threads each
    on two cores ran a 100-point sweep 1.7x slower (``experiments/bench_scale.py``)."""
    from threadpoolctl import threadpool_limits
    global _reports
    _reports = reports
    threadpool_limits(limits=blas_threads(n_workers))
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _worker_terminated)
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before the request took effect
        _worker_terminated()
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                     name="grfdist-parent-watch").start()


def _watch_parent(parent_pid: int, period: float = 0.5) -> None:
    while os.getppid() == parent_pid:
        time.sleep(period)
    _worker_terminated()


def _worker_terminated(*_args) -> None:
    remove_active_staging()
    os._exit(128 + signal.SIGTERM)


def _run_chunk(chunk: list[tuple[int, tuple[str, str]]], report) -> list[int]:
    """Run the ``(token, job)`` points of ``chunk`` one after the other, calling
    ``report(token)`` as soon as each point's folder is written; the tokens."""
    for token, job in chunk:
        _run_point(*job)
        report(token)
    return [token for token, _ in chunk]


def _run_chunk_in_pool(chunk) -> list[int]:
    """Pool worker: :func:`_run_chunk` reporting on the queue of :func:`_worker_init`."""
    return _run_chunk(chunk, _reports.put if _reports is not None else (lambda _token: None))


def _finished_points(futures, poll, total: int):
    """Yield the token of every finished point once, as its worker reports it
    (``poll(timeout)``: a reported token, or None after ``timeout`` s) or, at the
    latest, when its chunk's future returns; a chunk's error is raised as soon as its
    future holds it."""
    seen: set[int] = set()
    pending = list(futures)
    while len(seen) < total:
        token = poll(0.1)
        if token is not None and token not in seen:
            seen.add(token)
            yield token
        still = []
        for future in pending:
            if not future.done():
                still.append(future)
                continue
            for token in future.result():  # raises the chunk's error
                if token not in seen:
                    seen.add(token)
                    yield token
        pending = still
        if not pending and len(seen) < total:
            raise RunFailure(f"sweep: {total - len(seen)} points were neither reported nor returned")


def _queue_poll(reports):
    def poll(timeout: float):
        try:
            return reports.get(timeout=timeout)
        except queue.Empty:
            return None
    return poll


def _run_on_pool(n_workers: int, jobs: list[tuple[str, str]], progress: bool) -> None:
    """Run ``jobs`` in chunks (:func:`chunk_sizes`) on a process pool, counting each
    point as its worker reports it; on any error or interruption the workers are
    terminated before the exception propagates."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool
    if multiprocessing.get_start_method() == "fork":
        _warm_up(jobs[0][0])
    reports = multiprocessing.get_context().Queue()
    pool = ProcessPoolExecutor(max_workers=n_workers, initializer=_worker_init,
                               initargs=(os.getpid(), n_workers, reports))
    try:
        futures = [pool.submit(_run_chunk_in_pool, chunk) for chunk in _chunks(list(enumerate(jobs)), n_workers)]
        for _ in progress_bar(_finished_points(futures, _queue_poll(reports), len(jobs)), progress,
                              "points", total=len(jobs)):
            pass
    except BaseException as exc:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        if isinstance(exc, BrokenProcessPool):
            raise RunFailure("sweep: a worker process died (killed, or out of memory?); the points "
                           "finished so far are kept, run the sweep again to resume") from None
        raise
    finally:
        reports.close()
    pool.shutdown(wait=True)


def _warm_up(config_json: str) -> None:
    """Before the pool forks: every configured strategy solves a three-sample problem
    once in this process, so the modules a point's first solve imports (the solvers'
    backends) are loaded once and shared by the forked workers instead of imported by
    each (about a second of CPU per worker); any error is left to the points."""
    from ..comparison import solve_each
    from ..demo_problems import double_support_transfer
    from .single import config_entries
    try:
        entries = config_entries(ExperimentConfig.model_validate_json(config_json))
        solve_each(double_support_transfer(n_samples=3), entries)
    except Exception:  # noqa: BLE001 - the points report their own errors
        pass


# ---------------------------------------------------------------------------- dask
_blas_lock = threading.Lock()
_blas_users = 0
_blas_limiter = None


class _SharedBlas:
    """Within a dask worker: BLAS limited to ``threads`` while any chunk of this process
    runs (the first to enter sets the limit, the last to leave restores the worker's
    own), so concurrent task threads never undo each other's limit."""

    def __init__(self, threads: int):
        self.threads = threads

    def __enter__(self):
        global _blas_users, _blas_limiter
        from threadpoolctl import threadpool_limits
        with _blas_lock:
            if _blas_users == 0:
                _blas_limiter = threadpool_limits(limits=self.threads)
            _blas_users += 1
        return self

    def __exit__(self, *_exc):
        global _blas_users, _blas_limiter
        with _blas_lock:
            _blas_users -= 1
            if _blas_users == 0 and _blas_limiter is not None:
                _blas_limiter.restore_original_limits()
                _blas_limiter = None


def _threads_per_host(client) -> dict[str, int]:
    """Task threads of all the cluster's workers, per host."""
    totals: dict[str, int] = {}
    for worker in client.scheduler_info().get("workers", {}).values():
        totals[worker["host"]] = totals.get(worker["host"], 0) + int(worker.get("nthreads", 1))
    return totals


def _run_chunk_on_dask(chunk, queue_name: str, threads_per_host: dict[str, int]) -> list[int]:
    """Dask task: :func:`_run_chunk` with BLAS limited to :func:`blas_threads` of the
    task threads sharing this host, each point reported on the ``queue_name`` queue."""
    from distributed import Queue, get_worker
    from distributed.comm import get_address_host
    worker = get_worker()
    sharing = threads_per_host.get(get_address_host(worker.address), worker.state.nthreads)
    with _SharedBlas(blas_threads(sharing)):
        return _run_chunk(chunk, Queue(queue_name).put)


def _run_on_dask(client, jobs: list[tuple[str, str]], progress: bool) -> None:
    """Run ``jobs`` in chunks (:func:`chunk_sizes` over the cluster's task threads) as
    dask tasks, counting each point as its task reports it."""
    import asyncio
    import uuid

    from distributed import Queue
    threads = _threads_per_host(client)
    name = f"grfdist-sweep-{uuid.uuid4().hex}"
    reports = Queue(name, client=client)

    def poll(timeout: float):
        try:
            return reports.get(timeout=timeout)
        except (TimeoutError, asyncio.TimeoutError):  # the same class from Python 3.11 on
            return None

    chunks = _chunks(list(enumerate(jobs)), max(1, sum(threads.values())))
    futures = [client.submit(_run_chunk_on_dask, chunk, name, threads, pure=False) for chunk in chunks]
    try:
        for _ in progress_bar(_finished_points(futures, poll, len(jobs)), progress, "points",
                              total=len(jobs)):
            pass
    finally:
        client.cancel(futures)
        reports.close()
