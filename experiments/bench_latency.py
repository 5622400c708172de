"""Benchmark: latency of one split per control tick, batched cost per sample, start-up,
and a sweep from the command line.

    python experiments/bench_latency.py            # full run: 1e4 calls, T = 1e5, 100 points
    python experiments/bench_latency.py --quick    # 500 calls, T = 1e4, 10 points
    python experiments/bench_latency.py --only batched --samples 100000   # table 2 alone

Four tables, all measured in this run (the machine is shared: compare within a run, and
read the sweep's load average):

1. per call: every built-in strategy through :class:`grfdist.Distributor` (two feet,
   double support, horizontal soles turned by a yaw, drawn from
   :func:`grfdist.demo_problems.random_double_support`), ``--calls`` calls cycling over 100
   unrelated samples (the worst case for the QPs' warm start); median and 99th percentile
   in us, the 99th percentile again with the garbage collector off (a column of its own:
   the step allocates nothing, so it should not matter), the same on consecutive 1 kHz
   ticks of the small biped's walk (single and double support; a controller's stream),
   the path (``compiled`` kernel or ``generic``: a one-sample Problem and
   ``Strategy.solve``, timed on a twentieth of the calls) and the time to build the
   Distributor (the kernel's compilation or cache load included). Targets: median at most
   20 us (QPs) / 5 us (closed forms), p99 at most 3x the median.
2. batched: every strategy's ``Strategy.solve`` on T = ``--samples`` random double-support
   samples (the numpy path), the compiled batched kernel where there is one
   (:func:`grfdist.kernels.solve_batched`, on one thread and on ``--threads``; its
   largest deviation from the numpy path and whether the statuses agree; the compiled
   columns are medians of ``--batch-repeats`` runs, wall clock and, on one thread, the
   thread's CPU time, which other work on a shared machine inflates less), and min_norm
   through DAQP called directly per sample (``daqp-raw``, on at most ``--daqp-samples``
   samples); us per sample. Target: at most 1 us per sample.
3. start-up: ``python -m grfdist --help`` and ``python -m grfdist strategies`` in fresh
   processes, median of ``--repeats`` wall-clock runs. Target: at most 0.5 s.
4. sweep: a ``--sweep-points`` sweep over the step length (every strategy) from the
   command line on ``--jobs`` pool workers (a fresh process: start-up included) against
   the same points run one by one in this process (imports done); wall time, its ratio to
   the in-process time / jobs (target: at most 1.5), CPU time (the command's with its
   workers') and its ratio, and the load average. On a machine that other work keeps
   busy the wall ratio measures the contention; the CPU ratio what the command line adds.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np

import grfdist
from grfdist.demo_problems import random_double_support

CLOSED_FORMS = ("pseudo_inverse", "zielinska_trojnacki", "kajita_ratio", "smooth_transition", "rocker_lever",
                "rocker_anchored")
QPS = ("min_norm", "cop_in_foot", "min_friction")
TABLES = ("per-call", "batched", "start-up", "sweep")
ROBOT = dict(mass=60.0, half_length=0.11, half_width=0.05, friction=0.8, n_contacts=2,
             ankle_offset=[[0.0, 0.0, 0.05]] * 2)


def _rotations(problem):
    return None if problem.horizontal_soles else problem.contact_rotation


def _show(title: str, columns: list[str], rows: list[list]) -> None:
    print(f"\n## {title}\n")
    print("| " + " | ".join(columns) + " |")
    print("|" + "|".join("---" for _ in columns) + "|")
    for row in rows:
        print("| " + " | ".join(v if isinstance(v, str) else f"{v:.3g}" for v in row) + " |")


def _samples(problem) -> list[tuple]:
    """The arguments of one Distributor.step per sample of ``problem``."""
    return [(problem.com[t], problem.com_acc[t], np.array(problem.contact_positions[t]),
             np.array(problem.support[t]), problem.angmom_rate[t], np.array(problem.contact_rotation[t]))
            for t in range(problem.n_samples)]


def _walk_ticks():
    """Consecutive 1 kHz ticks of the small biped's walk (single and double support)."""
    from grfdist.motion import FootstepPlan, lipm_walk
    gait = lipm_walk(FootstepPlan(n_steps=4, initial_standing=0.2, final_standing=0.2), dt=1e-3)
    return _samples(gait.to_problem(half_length=ROBOT["half_length"], half_width=ROBOT["half_width"],
                                    friction=ROBOT["friction"], ankle_offset=ROBOT["ankle_offset"]))


def _latencies(dist, samples, calls: int, collect: bool = True) -> np.ndarray:
    """Wall time [us] of ``calls`` steps cycling over ``samples`` (after ten warm-up
    steps), the garbage collector enabled or not."""
    import gc
    for s in samples[:10]:
        dist.step(*s)
    times = np.empty(calls)
    if not collect:
        gc.disable()
    try:
        for i in range(calls):
            s = samples[i % len(samples)]
            t0 = time.perf_counter()
            dist.step(*s)
            times[i] = time.perf_counter() - t0
    finally:
        gc.enable()
    return times * 1e6


def per_call(calls: int) -> list[list]:
    random = _samples(random_double_support(100, seed=1))
    walk = _walk_ticks()
    rows = []
    for name in CLOSED_FORMS + QPS:
        start = time.perf_counter()
        dist = grfdist.Distributor(name, **ROBOT)
        built = time.perf_counter() - start
        short = calls if dist.compiled else max(1, calls // 20)  # the generic path: ms a call
        times = _latencies(dist, random, short)
        median, p99 = np.median(times), np.percentile(times, 99)
        no_gc = np.percentile(_latencies(dist, random, short, collect=False), 99)
        ticks = _latencies(grfdist.Distributor(name, **ROBOT), walk, min(short, len(walk)))
        target = 5.0 if name in CLOSED_FORMS else 20.0
        met = "yes" if median <= target and p99 <= 3 * median else "no"
        rows.append([name, "compiled" if dist.compiled else "generic", median, p99, p99 / median,
                     f"<= {target:g}", met, no_gc, np.median(ticks), np.percentile(ticks, 99), built])
    return rows


def batched(n_samples: int, daqp_samples: int, threads: int, repeats: int = 3) -> list[list]:
    from grfdist.kernels import solve_batched
    problem = random_double_support(n_samples, seed=2)
    rows = []
    for name in CLOSED_FORMS + QPS:
        strategy = grfdist.get_strategy(name)
        start = time.perf_counter()
        ref = strategy.solve(problem)
        numpy_us = (time.perf_counter() - start) / n_samples * 1e6
        if solve_batched(strategy, problem.select(slice(0, 10))) is None:  # compile or load the cache
            rows.append([name, numpy_us, "-", "-", "-", "-", "-", "yes" if numpy_us <= 1 else "no"])
            continue
        timed = []
        for count in (1, threads):
            walls, cpus = [], []
            for _ in range(repeats):
                start, cpu = time.perf_counter(), time.thread_time()
                out = solve_batched(strategy, problem, threads=count)
                walls.append(time.perf_counter() - start)
                cpus.append(time.thread_time() - cpu)
            timed.append(float(np.median(walls)) / n_samples * 1e6)
            if count == 1:
                timed.append(float(np.median(cpus)) / n_samples * 1e6)
        dev = max(float(np.abs(a - b).max()) for a, b in zip(out[:3], (ref.forces, ref.cops, ref.moments)))
        same = "yes" if (out[3] == ref.status).all() else "no"
        rows.append([name, numpy_us, *timed, dev, same, "yes" if min(numpy_us, timed[0], timed[2]) <= 1 else "no"])
    part = problem.select(slice(0, min(daqp_samples, n_samples)))
    start = time.perf_counter()
    grfdist.get_strategy("min_norm", solver="daqp-raw").solve(part)
    raw = (time.perf_counter() - start) / part.n_samples * 1e6
    rows.append([f"min_norm daqp-raw (T = {part.n_samples})", raw, "-", "-", "-", "-", "-", "-"])
    return rows


def start_up(repeats: int) -> list[list]:
    env = dict(os.environ)
    rows = []
    for args in (["--help"], ["strategies"]):
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "grfdist", *args], env=env, check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            times.append(time.perf_counter() - start)
        median = float(np.median(times))
        rows.append([f"grfdist {' '.join(args)}", median, min(times), "yes" if median <= 0.5 else "no"])
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import grfdist"], env=env, check=True)
    rows.append(["import grfdist", time.perf_counter() - start, "-", "-"])
    return rows


def sweep(points: int, jobs: int) -> list[list]:
    """A ``points``-point sweep over the step length (``strategies: all``, nothing but the
    summary written) from the command line on ``jobs`` pool workers, a fresh process
    (start-up included), against the same points run one by one in this process after
    one warm-up point (imports done): wall time and CPU time (the command's with its
    workers'), and the load average of the machine over the last minute after each."""
    import json
    import resource
    import tempfile
    from pathlib import Path

    from grfdist.experiment.config import load_config
    from grfdist.experiment.single import run_single
    from grfdist.experiment.sweep import sweep_points
    lengths = [round(float(v), 5) for v in np.linspace(0.02, 0.08, points)]
    config = {"name": "bench_sweep", "motion": {"source": "generator", "plan": {"n_steps": 6}},
              "strategies": "all", "output": {"samples": False, "figures": False},
              "sweep": {"grid": {"motion.plan.step_length": lengths}, "executor": "local", "jobs": jobs}}
    cfg, raw = load_config(config)
    with tempfile.TemporaryDirectory() as tmp:
        configs = [point for _, point in sweep_points(cfg, raw)]
        run_single(configs[0], out_dir=Path(tmp) / "warm", write=True, progress=False)
        start, cpu = time.perf_counter(), time.process_time()
        for i, point in enumerate(configs):
            run_single(point, out_dir=Path(tmp) / f"p{i}", write=True, progress=False)
        serial, serial_cpu, serial_load = time.perf_counter() - start, time.process_time() - cpu, os.getloadavg()[0]
        path = Path(tmp) / "sweep.yaml"
        path.write_text(json.dumps(config))  # JSON is YAML
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "grfdist", "run", str(path), "--out", str(Path(tmp) / "cli"),
                        "--quiet"], check=True, stdout=subprocess.DEVNULL)
        cli = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cli_cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    ratio = cli / (serial / jobs)
    return [[f"in process, one by one ({points} points)", serial, "-", "-", serial_cpu, "-", serial_load],
            [f"grfdist run, {jobs} pool workers (fresh process)", cli, ratio, "yes" if ratio <= 1.5 else "no",
             cli_cpu, cli_cpu / serial_cpu, os.getloadavg()[0]]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--calls", type=int, default=10000, help="calls per strategy (table 1)")
    parser.add_argument("--samples", type=int, default=100000, help="trajectory length T (table 2)")
    parser.add_argument("--daqp-samples", type=int, default=10000, help="samples of the raw DAQP row")
    parser.add_argument("--repeats", type=int, default=5, help="start-up runs per command (table 3)")
    parser.add_argument("--threads", type=int, default=2, help="threads of the second compiled column")
    parser.add_argument("--batch-repeats", type=int, default=3,
                        help="runs of each compiled batched solve (table 2: their median)")
    parser.add_argument("--sweep-points", type=int, default=100, help="points of the sweep (table 4)")
    parser.add_argument("--jobs", type=int, default=2, help="pool workers of the sweep (table 4)")
    parser.add_argument("--quick", action="store_true",
                        help="500 calls, T = 1e4, 3 start-up runs, a 10-point sweep")
    parser.add_argument("--only", action="append", choices=TABLES,
                        help="run only this table (repeatable; default: all four)")
    args = parser.parse_args(argv)
    if args.quick:
        args.calls, args.samples, args.daqp_samples, args.repeats, args.sweep_points = 500, 10000, 2000, 3, 10
    if min(args.calls, args.samples, args.daqp_samples, args.repeats, args.batch_repeats) < 1:
        parser.error("--calls, --samples, --daqp-samples, --repeats and --batch-repeats must be positive")
    tables = args.only or TABLES
    if "per-call" in tables:
        _show(f"Per call through grfdist.Distributor ({args.calls} calls, us)",
              ["strategy", "path", "median us", "p99 us", "p99/median", "target us", "met",
               "p99 us, GC off", "walk median us", "walk p99 us", "build s"],
              per_call(args.calls))
    if "batched" in tables:
        _show(f"Batched, T = {args.samples} (us per sample)",
              ["strategy", "numpy path", "compiled", "compiled, CPU", f"compiled, {args.threads} threads",
               "max dev", "same statuses", "<= 1 us"],
              batched(args.samples, args.daqp_samples, args.threads, args.batch_repeats))
    if "start-up" in tables:
        _show(f"Start-up (s, median of {args.repeats})", ["command", "median s", "min s", "<= 0.5 s"],
              start_up(args.repeats))
    if "sweep" in tables:
        _show(f"Sweep from the command line against in process (s; target: ratio to the in-process "
              f"cost / {args.jobs} at most 1.5)",
              ["runner", "wall s", "ratio", "<= 1.5", "CPU s", "CPU ratio", "load average"],
              sweep(args.sweep_points, args.jobs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
