"""Benchmark: ``min_friction`` on tilted and multi-contact trajectories, before and after
the corner-cone model, in one run.

Trajectories: from :func:`grfdist.testing.random_problem`, ``tilted walk`` (two feet
tilted up to 0.3 rad, single and double support), ``four tilted`` (four tilted contacts,
random support patterns) and ``flat walk`` (two horizontal feet), each made of random
walks laid end to end up to ``--samples`` samples (default 10000; the samples of a walk
are drawn independently, so consecutive samples are not close); ``slope walk``, the
motion of ``configs/slope_walk.yaml`` (a smooth walk on tilted soles, 1721 samples).
``before`` is the strategy of commit ``--before``
(default 62d107b, the Clarabel bisection on the corner cones), loaded from git with the
``corner_cones`` module of the same commit under the name ``min_friction_before``; it
costs 10-20 ms per sample, so it runs on the first ``--before-samples`` samples
(default 200), and the new strategy both on those and on all. Before timing, each
strategy solves a few samples of every trajectory (numba's compilation, or the loading
of its cache, is not timed). Each row prints the
median microseconds per sample over ``--repeats`` solves (the strategy's own
``solve_seconds``, and the process's CPU time, which a loaded machine inflates less), the samples solved, how the samples were solved (``extras["path"]``:
Newton's method on the previous sample's active set, the compiled interior-point
solver, the Clarabel bisection) and the status counts. Target: the new strategy at most
200 us per sample at T = 1e4.

    python experiments/bench_min_friction.py
    python experiments/bench_min_friction.py --samples 2000 --repeats 1   # quick look
    # two source trees in one run (e.g. a release's src beside this one's):
    for src in /path/to/other/src src; do PYTHONPATH=$src python experiments/bench_min_friction.py --skip-before; done
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import grfdist
from grfdist.testing import random_problem

ROOT = Path(__file__).resolve().parents[1]


def _load_module(commit: str, path: str, name: str, package: str, edit=lambda text: text):
    source = edit(subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:{path}"],
                                 check=True, capture_output=True, text=True).stdout)
    spec = importlib.util.spec_from_loader(name, loader=None)
    module = importlib.util.module_from_spec(spec)
    module.__package__ = package
    sys.modules[spec.name] = module
    exec(compile(source, f"{commit}:{path}", "exec"), module.__dict__)


def load_before(commit: str):
    """Register the min_friction of ``commit``, with the corner-cone module of the same
    commit, as ``min_friction_before``."""
    _load_module(commit, "src/grfdist/corner_cones.py", "grfdist._corner_cones_before", "grfdist")
    _load_module(commit, "src/grfdist/strategies/min_friction.py",
                 "grfdist.strategies._min_friction_before", "grfdist.strategies",
                 lambda text: text.replace('name = "min_friction"', 'name = "min_friction_before"')
                 .replace("from ..corner_cones import", "from .._corner_cones_before import"))
    return "min_friction_before"


PATHS = ("newton", "interior", "clarabel")


def path_counts(solution) -> str:
    """Samples per way of solving (``extras["path"]``), or '-' for a strategy without it."""
    from grfdist.corner_cones import PATH_CLARABEL, PATH_INTERIOR, PATH_NEWTON

    path = solution.extras.get("path")
    if path is None:
        return "-"
    codes = (PATH_NEWTON, PATH_INTERIOR, PATH_CLARABEL)
    return " ".join(f"{name} {int((path == code).sum())}" for name, code in zip(PATHS, codes))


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


def slope_walk():
    """``configs/slope_walk.yaml``'s motion: a smooth walk up a 10 degree slope (1721
    samples at 5 ms, consecutive samples close)."""
    from grfdist.experiment.config import load_config

    cfg = load_config(ROOT / "configs" / "slope_walk.yaml")[0]
    return cfg.motion.build(cfg.robot, cfg.contacts)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10000)
    parser.add_argument("--before-samples", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--before", default="62d107b")
    parser.add_argument("--skip-before", action="store_true",
                        help="time the current strategy only (to compare two source trees, "
                             "run the bench once per tree with its PYTHONPATH)")
    args = parser.parse_args(argv)
    before = None if args.skip_before else load_before(args.before)
    kinds = ("tilted walk", "four tilted", "flat walk", "slope walk")
    problems = {kind: trajectory(kind, args.samples) for kind in kinds[:3]}
    problems["slope walk"] = slope_walk()
    for name in (before, "min_friction")[args.skip_before:]:  # compile or load numba's cache, untimed
        for problem in problems.values():
            grfdist.solve(problem.select(np.arange(20)), name)
    print(f"{'trajectory':<12} {'strategy':<20} {'samples':>7} {'us/sample':>10} {'CPU us':>8}  {'paths':<34} statuses")
    for kind in kinds:
        problem = problems[kind]
        total = min(args.samples, problem.n_samples)
        first = min(args.before_samples, total)  # the new strategy on the same samples too
        rows = ((before, first), ("min_friction", first), ("min_friction", total))
        for name, count in rows[2 * args.skip_before:]:
            sub = problem.select(np.arange(count))
            times, cpu, sol = [], [], None
            for _ in range(args.repeats):
                start = time.process_time()
                sol = grfdist.solve(sub, name)
                cpu.append((time.process_time() - start) / count * 1e6)
                times.append(sol.solve_seconds / count * 1e6)
            counts = dict(sol.status_counts()) if hasattr(sol, "status_counts") else {}
            print(f"{kind:<12} {name:<20} {count:>7} {np.median(times):>10.0f} {np.median(cpu):>8.0f}  "
                  f"{path_counts(sol):<34} {counts}")


if __name__ == "__main__":
    main()
