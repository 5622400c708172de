"""Benchmark: every registered strategy x every installed solver backend.

Trajectory: ``--samples`` double-support samples (default 10000) made of repeated
:func:`grfdist.examples.double_support_transfer` phases (201 samples each), every phase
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

``--fast-path``: the strategies with a batched kernel (``min_norm``, ``cop_in_foot``,
``min_friction``; ``--strategy`` picks some) on three trajectories: the walk above
(N = 2), random independent double-support samples (N = 2: feet, yaws, ZMP inside
the soles and CoM accelerations drawn at random, no two samples alike; see
:func:`random_double_support`) and a trotting quadruped's gait, repeated (N = 4, not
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
import statistics
import sys
import time
import warnings

import numpy as np

import grfdist
from grfdist import Problem
from grfdist.examples import double_support_transfer
from grfdist.qp import DEFAULT_SOLVER, installed_solvers

FAST_BACKENDS = ("daqp", "daqp-raw", "batched", "quadprog")
QP_TARGET_US = 60.0
CLOSED_FORM_TARGET_US = 1.0


def walking_trajectory(n_samples: int, seed: int = 0) -> Problem:
    """Double-support phases with perturbed gait parameters, laid end to end."""
    rng = np.random.default_rng(seed)
    phase = 201
    parts, t0 = [], 0.0
    mass = 60.0
    while sum(p.n_samples for p, _ in parts) < n_samples:
        duration = rng.uniform(0.15, 0.3)
        p = double_support_transfer(n_samples=phase, duration=duration, mass=mass,
                                    com_height=rng.uniform(0.75, 0.9),
                                    step_length=rng.uniform(0.2, 0.4),
                                    step_width=rng.uniform(0.15, 0.25))
        parts.append((p, t0))
        t0 += duration + 1e-3
    cat = lambda get: np.concatenate([get(p) for p, _ in parts])[:n_samples]
    yaw = np.concatenate([np.broadcast_to(rng.uniform(-0.2, 0.2, size=2), (p.n_samples, 2))
                          for p, _ in parts])[:n_samples]
    return Problem.from_arrays(
        mass=mass, com=cat(lambda p: p.com), com_acc=cat(lambda p: p.com_acc),
        contact_positions=cat(lambda p: p.contact_positions), support=cat(lambda p: p.support),
        half_length=0.11, half_width=0.05, friction=0.7, contact_yaw=yaw,
        ankle_offset=[[0.0, 0.0, 0.05]] * 2, names=("L", "R"),
        time=np.concatenate([p.time + t for p, t in parts])[:n_samples])


def measure(problem: Problem, name: str, params: dict, repeats: int):
    """(median us/sample, max force residual / mg, max moment residual / mg m, counts)."""
    times, solution = [], None
    for _ in range(repeats):
        solution = grfdist.solve(problem, name, **params)
        times.append(solution.us_per_sample)
    res = grfdist.equilibrium_residual(problem, solution)
    weight = problem.weight
    return (statistics.median(times), np.abs(res[:, :3]).max() / weight,
            np.abs(res[:, 3:]).max() / weight, solution.status_counts())


def quadruped_trajectory(n_samples: int) -> Problem:
    """A trot (N = 4: diagonal pairs, four-foot transfers) repeated to ``n_samples``."""
    from grfdist.motion import trot
    gait = trot()
    base = gait.to_problem(**gait.info["contact"])
    idx = np.resize(np.arange(base.n_samples), n_samples)
    return Problem.from_wrench(
        force=base.force[idx], moment=base.moment[idx], contact_positions=base.contact_positions[idx],
        contact_yaw=base.contact_yaw[idx], support=base.support[idx], half_length=base.half_length,
        half_width=base.half_width, friction=base.friction, ankle_offset=base.ankle_offset,
        names=base.names, mass=base.mass, time=0.01 * np.arange(n_samples))


def random_double_support(n_samples: int, seed: int = 0) -> Problem:
    """Independent random double-support samples: left foot at x in [-0.3, 0.3], y in
    [0.06, 0.25] m, right foot mirrored, yaws in [-0.4, 0.4] rad; the ZMP a random
    convex combination of a point inside each sole (within 70 % of its size); CoM
    height in [0.4, 1.0] m, CoM acceleration in [-2, 2] x [-1.5, 1.5] x [-3, 3] m/s^2
    and the CoM placed on the line of action through the ZMP."""
    rng = np.random.default_rng(seed)
    u = lambda lo, hi, *shape: rng.uniform(lo, hi, size=(n_samples,) + shape)
    feet = np.zeros((n_samples, 2, 3))
    feet[:, 0, :2] = np.column_stack([u(-0.3, 0.3), u(0.06, 0.25)])
    feet[:, 1, :2] = np.column_stack([u(-0.3, 0.3), u(-0.25, -0.06)])
    yaw = u(-0.4, 0.4, 2)
    half_length, half_width = 0.11, 0.05
    local = np.stack([u(-0.7, 0.7, 2) * half_length, u(-0.7, 0.7, 2) * half_width], axis=-1)
    c, s = np.cos(yaw), np.sin(yaw)
    inner = feet[..., :2] + np.stack([c * local[..., 0] - s * local[..., 1],
                                      s * local[..., 0] + c * local[..., 1]], axis=-1)
    share = u(0.1, 0.9)[:, None]
    zmp = share * inner[:, 0] + (1.0 - share) * inner[:, 1]
    height = u(0.4, 1.0)
    acc = np.column_stack([u(-2.0, 2.0), u(-1.5, 1.5), u(-3.0, 3.0)])
    com_xy = zmp + height[:, None] * acc[:, :2] / (acc[:, 2:] + 9.81)
    return Problem.from_arrays(
        mass=60.0, com=np.column_stack([com_xy, height]), com_acc=acc, contact_positions=feet,
        contact_yaw=yaw, support=np.ones((n_samples, 2), dtype=bool), half_length=half_length,
        half_width=half_width, friction=0.8, ankle_offset=[[0.0, 0.0, 0.05]] * 2,
        names=("L", "R"), time=0.01 * np.arange(n_samples))


FAST_PATH_STRATEGIES = ("min_norm", "cop_in_foot", "min_friction")


def fast_path(repeats: int, sizes=(1000, 10000, 100000), strategies=FAST_PATH_STRATEGIES,
              clock: str = "wall") -> None:
    """The ``--fast-path`` table (see the module docstring). ``clock="cpu"``: this
    process's CPU time around each solve instead of the solution's own wall-clock
    ``us_per_sample`` (steadier on a loaded machine; ``batched:2``, whose work is done
    in other processes, is then left out)."""
    backends = ("daqp", "daqp-raw", "batched") + (("batched:2",) if clock == "wall" else ())
    print(f"{repeats} repeat(s), median {clock}-clock us per sample; deviation = max over samples of "
          "|f - f_daqp| / max |f_daqp|")
    header = (f"{'strategy':<14}{'trajectory':<8}{'N':>2} {'T':>7} " + "".join(f"{b:>11}" for b in backends)
              + f"{'batched/raw':>13}{'per-sample':>12}{'max dev':>10}{'statuses':>10}")
    print(header)
    print("-" * len(header))
    trajectories = (("walk", 2, walking_trajectory), ("random", 2, random_double_support),
                    ("trot", 4, quadruped_trajectory))
    for name in strategies:
        for label, n_contacts, build in trajectories:
            if n_contacts > (grfdist.strategy_class(name).max_contacts or n_contacts):
                continue
            for size in sizes:
                problem = build(size)
                times, sols = {}, {}
                for _ in range(repeats):  # interleaved, so load changes hit every backend alike
                    for b in backends:
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore")
                            start = time.process_time()
                            sol = grfdist.solve(problem, name, solver=b)
                            cpu_us = (time.process_time() - start) / size * 1e6
                        times.setdefault(b, []).append(sol.us_per_sample if clock == "wall" else cpu_us)
                        sols[b] = sol
                med = {b: statistics.median(v) for b, v in times.items()}
                ref = sols["daqp"].forces
                scale = np.abs(ref).max(axis=(1, 2))
                dev = (np.abs(sols["batched"].forces - ref).max(axis=(1, 2)) / scale).max()
                left = int(sols["batched"].extras["per_sample"].sum())
                same = all(np.array_equal(sols[b].status, sols["daqp"].status) for b in backends)
                print(f"{name:<14}{label:<8}{n_contacts:>2} {size:>7} "
                      + "".join(f"{med[b]:>11.2f}" for b in backends)
                      + f"{med['batched'] / med['daqp-raw']:>13.2f}{left:>12d}{dev:>10.1e}"
                      + f"{'equal' if same else 'DIFFER':>10}", flush=True)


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
        fast_path(args.repeats, sizes, tuple(args.strategy or FAST_PATH_STRATEGIES), args.clock)
        return 0

    problem = walking_trajectory(args.samples)
    subsets = {}

    def subset(n):
        n = min(n, problem.n_samples)
        if n not in subsets:
            subsets[n] = problem if n == problem.n_samples else problem.select(slice(0, n))
        return subsets[n]

    backends = installed_solvers()
    print(f"trajectory: {problem.n_samples} double-support samples, {args.repeats} repeat(s); "
          f"installed backends: {', '.join(backends)}")
    print(f"slow dense backends on {min(args.slow_samples, args.samples)} samples, "
          f"cvxpy on {min(args.cvxpy_samples, args.samples)} samples")
    header = (f"{'strategy':<22}{'backend':<17}{'samples':>8}{'us/sample':>12}"
              f"{'max |res_f|/mg':>16}{'max |res_m|/mg m':>18}  {'target':<15}statuses")
    print(header)
    print("-" * len(header))
    for name in args.strategy or grfdist.available_strategies():
        cls = grfdist.strategy_class(name)
        if "solver" in cls.parameters():
            runs = [(b, subset(args.samples if b in FAST_BACKENDS else
                               args.cvxpy_samples if b.startswith("cvxpy:") else args.slow_samples))
                    for b in backends]
        else:
            runs = [(None, problem)]
        for backend, prob in runs:
            params = {} if backend is None else {"solver": backend}
            label = "closed form" if backend is None else backend
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    us, res_f, res_m, counts = measure(prob, name, params, args.repeats)
            except Exception as exc:  # report, keep benchmarking the others
                print(f"{name:<22}{label:<17}{prob.n_samples:>8}  error: {type(exc).__name__}: {exc}")
                continue
            if backend is None:
                target = f"<= {CLOSED_FORM_TARGET_US:g} us " + ("ok" if us <= CLOSED_FORM_TARGET_US else "MISS")
            elif backend == DEFAULT_SOLVER:
                target = f"<= {QP_TARGET_US:g} us " + ("ok" if us <= QP_TARGET_US else "MISS")
            else:
                target = "-"
            shown = ", ".join(f"{k} {v}" for k, v in counts.items() if v)
            print(f"{name:<22}{label:<17}{prob.n_samples:>8}{us:>12.2f}{res_f:>16.2e}{res_m:>18.2e}"
                  f"  {target:<15}{shown}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
