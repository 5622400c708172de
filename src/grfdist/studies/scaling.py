"""How runs scale (the library side of ``experiments/bench_scale.py``); every function
returns a table (pandas DataFrame) of its measurements.

- :func:`cli_scaling`: wall time and peak RSS of ``grfdist run`` against the number of
  samples T, each run in a fresh process (``os.wait4``'s ``ru_maxrss``, so the peak is
  that run's own). ``beyond_arrays_kb`` is the peak RSS minus a one-step run's minus the
  bytes of the problem's and the solutions' own arrays, per sample; ``marginal_kb`` the
  same from the previous row (the cost of one more sample without the fixed costs).
- :func:`motion_scaling`: time of the LIPM generator against T (median of repeats).
- :func:`multibody_timings`: the multibody sources for about 10 s of walking.
- :func:`sweep_throughput`: a sweep of ``points`` points on ``jobs`` pool workers
  against the same points run one by one in this process (both write their point
  folders): points per second of each and the ratio ``sweep / (in process / jobs)``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..experiment.config import DEFAULT_CONFIG, load_config

__all__ = ["array_bytes_per_sample", "cli_scaling", "growth", "motion_scaling", "multibody_timings",
           "steps_for", "sweep_throughput"]


def steps_for(samples: float, dt: float = 0.005) -> int:
    """``n_steps`` of the default plan that gives about ``samples`` samples at ``dt`` [s]."""
    from ..motion import SMALL_BIPED_PLAN as plan
    fixed = plan.initial_standing + plan.final_standing + plan.double_support
    per_step = plan.single_support + plan.double_support
    return max(1, int(round((samples * dt - fixed) / per_step)))


def _cli_run(n_steps: int, out: Path) -> tuple[int, float, float]:
    """(samples, wall time [s], peak RSS [MB]) of ``grfdist run`` of the default config."""
    cmd = [sys.executable, "-m", "grfdist", "run", str(DEFAULT_CONFIG), "--quiet", "--out", str(out),
           "--set", f"motion.plan.n_steps={n_steps}"]
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - start
    err = proc.stderr.read().decode()
    proc.stderr.close()
    if status != 0:
        raise RuntimeError(f"grfdist run with n_steps={n_steps} failed: {err.strip()[-400:]}")
    samples = json.loads((out / "manifest.json").read_text())["samples"]
    return samples, seconds, usage.ru_maxrss / 1024.0  # ru_maxrss is in KiB on Linux


def array_bytes_per_sample(n_steps: int = 8) -> float:
    """Bytes per sample of the problem's arrays and every strategy's solution arrays."""
    from ..experiment.runner import run_experiment
    result = run_experiment(str(DEFAULT_CONFIG), write=False, overrides=[f"motion.plan.n_steps={n_steps}"])
    problem = result.problem
    total = sum(v.nbytes for v in vars(problem).values() if isinstance(v, np.ndarray)
                and v.shape[:1] == (problem.n_samples,))
    for s in result.solutions:
        total += s.forces.nbytes + s.cops.nbytes + s.moments.nbytes + s.status.nbytes
    return total / problem.n_samples


def cli_scaling(samples) -> pd.DataFrame:
    """One row per target T (see the module docstring)."""
    per_sample = array_bytes_per_sample()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        base_t, _, base_rss = _cli_run(1, Path(tmp) / "base")
        previous = (base_t, base_rss)
        for target in samples:
            n_steps = steps_for(target)
            t, seconds, rss = _cli_run(n_steps, Path(tmp) / f"run{n_steps}")
            rows.append({"samples": t, "n_steps": n_steps, "wall_s": seconds, "peak_rss_mb": rss,
                         "beyond_arrays_kb": ((rss - base_rss) * 2**20 - per_sample * (t - base_t)) / t / 1e3,
                         "marginal_kb": ((rss - previous[1]) * 2**20 / (t - previous[0]) - per_sample) / 1e3})
            previous = (t, rss)
    return pd.DataFrame(rows)


def motion_scaling(samples, repeats: int = 3) -> pd.DataFrame:
    """Median time of :func:`grfdist.motion.lipm_walk` and of ``to_problem`` per target T."""
    from ..motion import SMALL_BIPED_PLAN, lipm_walk
    rows = []
    for target in samples:
        plan = dataclasses.replace(SMALL_BIPED_PLAN, n_steps=steps_for(target))
        walks, converts = [], []
        for _ in range(repeats):
            start = time.perf_counter()
            gait = lipm_walk(plan)
            walks.append(time.perf_counter() - start)
            gait.to_problem(**gait.info["contact"])
            converts.append(time.perf_counter() - start - walks[-1])
            t = gait.time.size
            del gait
        walk = statistics.median(walks)
        rows.append({"samples": t, "n_steps": plan.n_steps, "lipm_walk_s": walk,
                     "to_problem_s": statistics.median(converts), "us_per_sample": 1e6 * walk / t})
    return pd.DataFrame(rows)


def multibody_timings(repeats: int = 2) -> pd.DataFrame:
    """Median time of the parametric biped (10 steps) and Talos (if installed) walks."""
    from ..motion import SMALL_BIPED, SMALL_BIPED_PLAN, build_biped, lipm_walk, multibody_gait, talos_available
    robot = build_biped()
    plan = dataclasses.replace(SMALL_BIPED_PLAN, n_steps=10)
    cases = [("parametric biped", lambda: multibody_gait(
        lipm_walk(plan, dataclasses.replace(SMALL_BIPED, mass=robot.mass)), robot))]
    if talos_available():
        from ..motion import TALOS, TALOS_PLAN, load_talos
        talos = load_talos()
        cases.append(("Talos", lambda: multibody_gait(
            lipm_walk(TALOS_PLAN, dataclasses.replace(TALOS, mass=talos.mass)), talos)))
    rows = []
    for label, make in cases:
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            gait = make()
            times.append(time.perf_counter() - start)
        rows.append({"source": label, "samples": gait.time.size, "walk_s": float(gait.time[-1]),
                     "median_s": statistics.median(times)})
    return pd.DataFrame(rows)


def sweep_throughput(points: int = 100, jobs: int = 2, n_steps: int = 6,
                     dask: bool = False) -> pd.DataFrame:
    """A ``points``-point sweep over the step length on ``jobs`` pool workers against
    the same points run one by one in process (see the module docstring); with
    ``dask``, also the sweep on a local dask cluster of ``jobs`` single-threaded worker
    processes (started before the clock runs, as a cluster a user keeps up would be)."""
    from ..experiment.runner import run_experiment
    from ..experiment.single import run_single
    from ..experiment.sweep import sweep_points
    lengths = [round(float(v), 5) for v in np.linspace(0.02, 0.08, points)]
    config = {"name": "bench_sweep", "motion": {"source": "generator", "plan": {"n_steps": n_steps}},
              "strategies": "all", "output": {"samples": False, "figures": False},
              "sweep": {"grid": {"motion.plan.step_length": lengths}, "executor": "local", "jobs": jobs}}
    cfg, raw = load_config(config)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        for i, (_, point) in enumerate(sweep_points(cfg, raw)):
            run_single(point, out_dir=Path(tmp) / "in_process" / f"p{i}", write=True)
        serial = time.perf_counter() - start
        rows.append({"runner": "in process, one by one", "points": points, "wall_s": serial})
        runs = [(f"sweep, {jobs} pool workers", config)]
        cluster = None
        if dask:
            from distributed import LocalCluster
            cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            runs.append((f"sweep, dask, {jobs} workers", {**config, "sweep": {
                **config["sweep"], "executor": "dask", "address": cluster.scheduler_address}}))
        try:
            for i, (label, run) in enumerate(runs):
                start = time.perf_counter()
                run_experiment(run, out_dir=Path(tmp) / f"sweep{i}")
                rows.append({"runner": label, "points": points, "wall_s": time.perf_counter() - start})
        finally:
            if cluster is not None:
                cluster.close()
    table = pd.DataFrame(rows)
    table["points_per_s"] = points / table["wall_s"]
    table["ratio_to_in_process_per_worker"] = np.where(
        table.index > 0, table["wall_s"] / (serial / jobs), np.nan)
    return table


def growth(table: pd.DataFrame, columns, low: float = 1e5, high: float = 4e5) -> dict[str, float]:
    """Ratio of ``columns`` between the rows nearest ``low`` and ``high`` samples (empty
    when the table has no such rows)."""
    by_t = {round(float(t), -4): row for t, row in zip(table["samples"], table.to_dict("records"))}
    if low not in by_t or high not in by_t:
        return {}
    return {c: by_t[high][c] / by_t[low][c] for c in columns}
