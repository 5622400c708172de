"""Benchmark: every registered strategy x every installed solver backend.

Trajectory: ``--samples`` double-support samples (default 10000) made of repeated
:func:`grfdist.demo_problems.double_support_transfer` phases (201 samples each), every phase
with its own random step length, step width, CoM height, phase duration and mass, and
the soles turned by a random yaw; the phases are laid end to end in time.

For each strategy (closed forms once; strategies with a ``solver`` parameter once per
installed backend) the script solves the trajectory ``--repeats`` times and prints the
median microseconds per sample (the strategy's own ``solve_seconds``, so matrix
building, the per-sample solves and the conversion to CoPs are all included), the
largest equilibrium residual in units of m g (force) and m g x 1 m (moment), and the
status counts. Slow backends run on the first ``--slow-samples`` samples and the cvxpy
path on the first ``--cvxpy-samples``; the ``samples`` column says how many.

Targets on the 2-core reference machine: QP strategies on their default backend
<= 60 us per sample, closed forms <= 1 us per sample (column ``target``).

    python experiments/bench_strategies.py                  # full run (several minutes)
    python experiments/bench_strategies.py --samples 2000 --repeats 1   # quick look
    python experiments/bench_strategies.py --samples 100000 --repeats 5 --strategy pseudo_inverse
    python experiments/bench_strategies.py --fast-path      # batched paths vs DAQP
    python experiments/bench_strategies.py --fast-path --sizes 10000 --repeats 5 --strategy cop_in_foot

``--fast-path``: the strategies with a batched kernel (``min_norm``, ``cop_in_foot``, with
hard equilibrium and with the soft net-wrench term ``net_wrench_weight=1e4``,
``min_friction``; ``--strategy`` picks some) on three trajectories: the walk above
(N = 2), random independent double-support samples (N = 2: feet, yaws, ZMP inside
the soles and CoM accelerations drawn at random, no two samples alike; see
:func:`grfdist.demo_problems.random_double_support`) and a trotting quadruped's gait, repeated (N = 4, not
for ``cop_in_foot``, which takes at most two feet), for T = 1e3, 1e4, 1e5
(``--sizes``). Each row solves the same problem through per-sample DAQP via qpsolvers
(``daqp``), DAQP called directly (``daqp-raw``) and the batched path (``batched``, and
``batched:2`` processes), interleaved ``--repeats`` times, and prints the median us
per sample of each, the ratio batched / raw DAQP of those medians, how many samples
the batched path left to the per-sample solver, the largest force deviation from
``daqp`` relative to the sample's largest force, and whether all statuses agree.
Targets: batched at least 3x faster than raw DAQP (ratio <= 0.33) at T = 1e4 on the
walk and the random samples, cost linear in T. On a loaded machine ``--clock cpu``
times each solve by this process's CPU time instead of wall-clock time.
"""

from __future__ import annotations

import argparse
import sys

from grfdist.demo_problems import perturbed_transfers, random_double_support, repeated_trot
from grfdist.studies.benchmark import (FAST_PATH_STRATEGIES, fast_path_table, fast_path_variants,
                                         strategy_table)


def _printer(columns: list[str], widths: list[int]):
    """A function that prints a row of ``columns`` (floats to 4 significant digits)."""
    def cell(value, width):
        text = f"{value:.4g}" if isinstance(value, float) else str(value)
        return text.rjust(width)
    print("".join(c.rjust(w) for c, w in zip(columns, widths)))

    def show(row: dict) -> None:
        print("".join(cell(row.get(c, ""), w) for c, w in zip(columns, widths)), flush=True)
    return show


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--samples", type=int, default=10000, help="trajectory length T")
    parser.add_argument("--repeats", type=int, default=3, help="repeats per entry (median)")
    parser.add_argument("--slow-samples", type=int, default=2000,
                        help="samples for the dense backends other than daqp/quadprog")
    parser.add_argument("--cvxpy-samples", type=int, default=300, help="samples for cvxpy:*")
    parser.add_argument("--strategy", action="append", metavar="NAME",
                        help="benchmark only this strategy (repeatable; default: all)")
    parser.add_argument("--fast-path", action="store_true",
                        help="only the batched-path table (walk, random samples, trot; T = --sizes)")
    parser.add_argument("--sizes", default="1000,10000,100000",
                        help="comma-separated trajectory lengths of --fast-path")
    parser.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                        help="--fast-path timings: the solutions' wall-clock us_per_sample, or "
                             "this process's CPU time (steadier on a loaded machine)")
    args = parser.parse_args(argv)
    if args.samples < 1 or args.repeats < 1:
        parser.error("--samples and --repeats must be positive")
    if args.fast_path:
        try:
            sizes = tuple(int(v) for v in args.sizes.split(","))
        except ValueError:
            parser.error(f"--sizes must be comma-separated integers, got {args.sizes!r}")
        if min(sizes) < 1:
            parser.error("--sizes must be positive")
        unknown = set(args.strategy or ()) - set(FAST_PATH_STRATEGIES)
        if unknown:
            parser.error(f"--fast-path covers {', '.join(FAST_PATH_STRATEGIES)}; not {', '.join(sorted(unknown))}")
        backends = ["daqp", "daqp-raw", "batched"] + (["batched:2"] if args.clock == "wall" else [])
        print(f"{args.repeats} repeat(s), median {args.clock}-clock us per sample; max dev = max over "
              "samples of |f - f_daqp| / max |f_daqp|")
        columns = ["strategy", "trajectory", "N", "T"] + [f"{b} us" for b in backends] + \
            ["batched/raw", "per-sample", "max dev", "statuses"]
        strategies = tuple(args.strategy or FAST_PATH_STRATEGIES)
        label_width = 2 + max(len(label) for label, _, _ in fast_path_variants(strategies))
        show = _printer(columns, [label_width, 11, 3, 8] + [14] * len(backends) + [13, 12, 11, 10])
        trajectories = {"walk": (2, perturbed_transfers), "random": (2, random_double_support),
                        "trot": (4, repeated_trot)}
        fast_path_table(trajectories, sizes, args.repeats, clock=args.clock, on_row=show,
                        strategies=strategies)
        return 0

    problem = perturbed_transfers(args.samples)
    print(f"trajectory: {problem.n_samples} double-support samples, {args.repeats} repeat(s); "
          f"slow dense backends on {min(args.slow_samples, args.samples)} samples, cvxpy on "
          f"{min(args.cvxpy_samples, args.samples)}")
    show = _printer(["strategy", "backend", "samples", "us_per_sample", "max_force_residual_mg",
                     "max_moment_residual_mg_m", "target", "statuses"], [22, 17, 8, 15, 23, 26, 16, 40])
    strategy_table(problem, args.repeats, strategies=args.strategy, slow_samples=args.slow_samples,
                   cvxpy_samples=args.cvxpy_samples, on_row=show)
    return 0


if __name__ == "__main__":
    sys.exit(main())
