"""Benchmark: the compiled batched kernels alone, CPU time as well as wall time.

``grfdist.kernels.solve_batched`` of every strategy with a kernel on ``--samples``
random double-support samples (:func:`grfdist.demo_problems.random_double_support`,
seed 2), on one thread and on ``--threads``, ``--repeats`` solves each; prints the
medians in microseconds a sample: on one thread the wall time and the thread's CPU time
(``time.thread_time``, which other work on a shared machine inflates less), on
``--threads`` the wall time and the process's CPU time (``time.process_time``: near the
wall time when the threads had about one core between them). No numpy path and no
``min_friction`` (``experiments/bench_latency.py --only batched`` has both), so a run
takes about a minute and two checkouts can be compared run by run.

    python experiments/bench_batched.py                        # T = 1e5, 5 repeats, 2 threads
    python experiments/bench_batched.py --only min_norm --only cop_in_foot
"""

from __future__ import annotations

import argparse
import statistics
import time

import grfdist
from grfdist.demo_problems import random_double_support

STRATEGIES = ("pseudo_inverse", "zielinska_trojnacki", "kajita_ratio", "smooth_transition", "rocker_lever",
              "rocker_anchored", "min_norm", "cop_in_foot")


def timed(strategy, problem, threads: int, repeats: int) -> tuple[float, float, float]:
    """Median wall, thread CPU and process CPU seconds of ``repeats`` batched solves."""
    from grfdist.kernels import solve_batched
    walls, threads_cpu, process_cpu = [], [], []
    for _ in range(repeats):
        start, thread, process = time.perf_counter(), time.thread_time(), time.process_time()
        solve_batched(strategy, problem, threads=threads)
        walls.append(time.perf_counter() - start)
        threads_cpu.append(time.thread_time() - thread)
        process_cpu.append(time.process_time() - process)
    return statistics.median(walls), statistics.median(threads_cpu), statistics.median(process_cpu)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--only", action="append", choices=STRATEGIES, help="strategies to time (default: all)")
    args = parser.parse_args(argv)
    from grfdist.kernels import solve_batched
    problem = random_double_support(args.samples, seed=2)
    per_sample = 1e6 / args.samples
    print(f"T = {args.samples}, medians of {args.repeats} solves, us a sample")
    print("| strategy | 1 thread wall | 1 thread CPU | "
          f"{args.threads} threads wall | {args.threads} threads process CPU |")
    print("|---|---|---|---|---|")
    for name in args.only or STRATEGIES:
        strategy = grfdist.get_strategy(name)
        solve_batched(strategy, problem.select(slice(0, 10)))  # compile or load the cache
        wall, cpu, _ = timed(strategy, problem, 1, args.repeats)
        wall_n, _, process_n = timed(strategy, problem, args.threads, args.repeats)
        print(f"| {name} | {wall * per_sample:.3f} | {cpu * per_sample:.3f} | {wall_n * per_sample:.3f} | "
              f"{process_n * per_sample:.3f} |", flush=True)


if __name__ == "__main__":
    main()
