"""Benchmark: latency of one split per control tick, batched cost per sample, start-up.

    python experiments/bench_latency.py            # full run: 1e4 calls, T = 1e5
    python experiments/bench_latency.py --quick    # 500 calls, T = 1e4

Three tables, all measured in this run (the machine is shared: compare within a run):

1. per call: every built-in strategy through :class:`grfdist.Distributor` (two feet,
   double support, horizontal soles turned by a yaw, drawn from
   :func:`grfdist.demo_problems.random_double_support`), ``--calls`` calls cycling over 100
   samples; median and 99th percentile in us, the path (``compiled`` kernel or
   ``generic``: a one-sample Problem and ``Strategy.solve``) and the time to build the
   Distributor (the kernel's compilation or cache load included). Targets: median at most
   20 us (QPs) / 5 us (closed forms), p99 at most 3x the median.
2. batched: every strategy's ``Strategy.solve`` on T = ``--samples`` random double-support
   samples (the numpy path), the compiled batched kernel where there is one (its largest
   deviation from the numpy path and whether the statuses agree), and min_norm through
   DAQP called directly per sample (``daqp-raw``, on at most ``--daqp-samples`` samples);
   us per sample. Target: at most 1 us per sample.
3. start-up: ``python -m grfdist --help`` and ``python -m grfdist strategies`` in fresh
   processes, median of ``--repeats`` wall-clock runs. Target: at most 0.5 s.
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

CLOSED_FORMS = ("pseudo_inverse", "zielinska_trojnacki", "kajita_ratio", "smooth_transition", "rocker_lever")
QPS = ("min_norm", "cop_in_foot", "min_friction")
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


def per_call(calls: int) -> list[list]:
    problem = random_double_support(100, seed=1)
    samples = [(problem.com[t], problem.com_acc[t], np.array(problem.contact_positions[t]),
                np.array(problem.support[t]), problem.angmom_rate[t], np.array(problem.contact_rotation[t]))
               for t in range(problem.n_samples)]
    rows = []
    for name in CLOSED_FORMS + QPS:
        start = time.perf_counter()
        dist = grfdist.Distributor(name, **ROBOT)
        built = time.perf_counter() - start
        for s in samples[:10]:
            dist.step(*s)  # warm the caches
        times = np.empty(calls)
        for i in range(calls):
            s = samples[i % len(samples)]
            t0 = time.perf_counter()
            dist.step(*s)
            times[i] = time.perf_counter() - t0
        median, p99 = np.median(times) * 1e6, np.percentile(times, 99) * 1e6
        target = 5.0 if name in CLOSED_FORMS else 20.0
        met = "yes" if median <= target and p99 <= 3 * median else "no"
        rows.append([name, "compiled" if dist.compiled else "generic", median, p99, p99 / median,
                     f"<= {target:g}", met, built])
    return rows


def batched(n_samples: int, daqp_samples: int) -> list[list]:
    from grfdist.kernels import solve_batched
    problem = random_double_support(n_samples, seed=2)
    rows = []
    for name in CLOSED_FORMS + QPS:
        strategy = grfdist.get_strategy(name)
        start = time.perf_counter()
        ref = strategy.solve(problem)
        numpy_us = (time.perf_counter() - start) / n_samples * 1e6
        solve_batched(strategy, problem.select(slice(0, 10)))  # compile or load the cache
        start = time.perf_counter()
        out = solve_batched(strategy, problem)
        compiled_us = (time.perf_counter() - start) / n_samples * 1e6
        if out is None:
            rows.append([name, numpy_us, "-", "-", "-", "yes" if numpy_us <= 1 else "no"])
            continue
        dev = max(float(np.abs(a - b).max()) for a, b in zip(out[:3], (ref.forces, ref.cops, ref.moments)))
        same = "yes" if (out[3] == ref.status).all() else "no"
        rows.append([name, numpy_us, compiled_us, dev, same,
                     "yes" if min(numpy_us, compiled_us) <= 1 else "no"])
    part = problem.select(slice(0, min(daqp_samples, n_samples)))
    start = time.perf_counter()
    grfdist.get_strategy("min_norm", solver="daqp-raw").solve(part)
    raw = (time.perf_counter() - start) / part.n_samples * 1e6
    rows.append([f"min_norm daqp-raw (T = {part.n_samples})", raw, "-", "-", "-", "-"])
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--calls", type=int, default=10000, help="calls per strategy (table 1)")
    parser.add_argument("--samples", type=int, default=100000, help="trajectory length T (table 2)")
    parser.add_argument("--daqp-samples", type=int, default=10000, help="samples of the raw DAQP row")
    parser.add_argument("--repeats", type=int, default=5, help="start-up runs per command (table 3)")
    parser.add_argument("--quick", action="store_true", help="500 calls, T = 1e4, 3 start-up runs")
    args = parser.parse_args(argv)
    if args.quick:
        args.calls, args.samples, args.daqp_samples, args.repeats = 500, 10000, 2000, 3
    if min(args.calls, args.samples, args.daqp_samples, args.repeats) < 1:
        parser.error("--calls, --samples, --daqp-samples and --repeats must be positive")
    _show(f"Per call through grfdist.Distributor ({args.calls} calls, us)",
          ["strategy", "path", "median us", "p99 us", "p99/median", "target us", "met", "build s"],
          per_call(args.calls))
    _show(f"Batched, T = {args.samples} (us per sample)",
          ["strategy", "numpy path", "compiled", "max dev", "same statuses", "<= 1 us"],
          batched(args.samples, args.daqp_samples))
    _show(f"Start-up (s, median of {args.repeats})", ["command", "median s", "min s", "<= 0.5 s"],
          start_up(args.repeats))
    return 0


if __name__ == "__main__":
    sys.exit(main())
