"""Benchmark: ``min_friction`` on tilted and multi-contact trajectories, before and after
the corner-cone model, in one run.

Trajectories (:func:`grfdist.testing.random_problem`): ``tilted walk`` (two feet tilted
up to 0.3 rad, single and double support) and ``four tilted`` (four tilted contacts,
random support patterns) and ``flat walk`` (two horizontal feet), each made of random
independent walks laid end to end up to
``--samples`` samples (default 10000). ``before`` is the strategy of commit
``--before`` (default 48a6376, the Clarabel bisection on the corner cones), loaded from
git under the name ``min_friction_before`` (its module only: the Clarabel path it calls
is unchanged); it costs ~10 ms per sample, so it runs on the
first ``--before-samples`` samples (default 200). Each row prints the median
microseconds per sample over ``--repeats`` solves (the strategy's own
``solve_seconds``), the samples solved, and the status counts. Target: the new
strategy at most 200 us per sample at T = 1e4.

    python experiments/bench_min_friction.py
    python experiments/bench_min_friction.py --samples 2000 --repeats 1   # quick look
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np

import grfdist
from grfdist.testing import random_problem

ROOT = Path(__file__).resolve().parents[1]


def load_before(commit: str):
    """Register the min_friction of ``commit`` as ``min_friction_before``."""
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:src/grfdist/strategies/min_friction.py"],
                            check=True, capture_output=True, text=True).stdout
    source = source.replace('name = "min_friction"', 'name = "min_friction_before"')
    spec = importlib.util.spec_from_loader("grfdist.strategies._min_friction_before", loader=None)
    module = importlib.util.module_from_spec(spec)
    module.__package__ = "grfdist.strategies"
    sys.modules[spec.name] = module
    exec(compile(source, f"{commit}:min_friction.py", "exec"), module.__dict__)
    return "min_friction_before"


def trajectory(kind: str, samples: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    parts, total = [], 0
    while total < samples:
        p = random_problem(rng, 4 if kind == "four tilted" else 2, tilt=0.0 if kind == "flat walk" else 0.3)
        parts.append(p)
        total += p.n_samples
    keep = lambda a: np.concatenate(a)[:samples]
    first = parts[0]
    return grfdist.Problem.from_wrench(
        force=keep([p.force for p in parts]), moment=keep([p.moment for p in parts]),
        contact_positions=keep([p.contact_positions for p in parts]),
        support=keep([p.support for p in parts]),
        contact_rotation=keep([p.contact_rotation for p in parts]),
        half_length=first.half_length, half_width=first.half_width, friction=first.friction,
        time=np.arange(samples) * 0.01)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10000)
    parser.add_argument("--before-samples", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--before", default="48a6376")
    args = parser.parse_args(argv)
    before = load_before(args.before)
    print(f"{'trajectory':<12} {'strategy':<20} {'samples':>7} {'us/sample':>10}  statuses")
    for kind in ("tilted walk", "four tilted", "flat walk"):
        problem = trajectory(kind, args.samples)
        for name, count in ((before, min(args.before_samples, args.samples)), ("min_friction", args.samples)):
            sub = problem.select(np.arange(count))
            times, sol = [], None
            for _ in range(args.repeats):
                sol = grfdist.solve(sub, name)
                times.append(sol.solve_seconds / count * 1e6)
            counts = dict(sol.status_counts()) if hasattr(sol, "status_counts") else {}
            print(f"{kind:<12} {name:<20} {count:>7} {np.median(times):>10.0f}  {counts}")


if __name__ == "__main__":
    main()
