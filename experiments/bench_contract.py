"""Benchmark: cost of the contract that ``Strategy.solve`` holds every strategy to.

A strategy that replays fixed arrays (the ``pseudo_inverse`` split of the trajectory,
computed once) isolates the base class's work from any strategy's own. On ``--samples``
double-support samples (:func:`grfdist.demo_problems.double_support_transfer`), the script
times, median of ``--repeats`` runs each:

- ``replay solve``: ``Strategy.solve`` of the replaying strategy (every check);
- ``without contract``: the same with the contract step (equivalent CoP and the
  equilibrium verdict) replaced by a no-op, i.e. the checks that existed before it;
- ``contract step``: that step alone (``grfdist.strategy._hold_to_contract``);
- ``pseudo_inverse`` / ``zielinska_trojnacki``: whole solves, for scale;

and prints microseconds per sample.

    python experiments/bench_contract.py                       # 1e5 samples, 7 repeats
    python experiments/bench_contract.py --samples 10000 --repeats 3
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import grfdist
import grfdist.strategy as strategy_module
from grfdist.demo_problems import double_support_transfer


class Replay(grfdist.Strategy):
    """Returns the arrays it holds."""

    name = "replay_bench_only"

    def __init__(self, *, arrays=None):
        self.arrays = arrays

    def _solve(self, problem):
        return self.arrays


def median_seconds(call, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)

    problem = double_support_transfer(args.samples)
    reference = grfdist.solve(problem, "pseudo_inverse")
    arrays = grfdist.SolvedArrays(reference.forces, reference.cops, reference.moments, reference.status)
    replay = Replay(arrays=arrays)

    rows = {"replay solve": median_seconds(lambda: replay.solve(problem), args.repeats)}
    original = strategy_module._hold_to_contract
    strategy_module._hold_to_contract = lambda problem, forces, cops, moments, status: (cops, moments)
    try:
        rows["without contract"] = median_seconds(lambda: replay.solve(problem), args.repeats)
    finally:
        strategy_module._hold_to_contract = original
    rows["contract step"] = median_seconds(lambda: original(
        problem, reference.forces, reference.cops, reference.moments, reference.status.copy()),
        args.repeats)
    for name in ("pseudo_inverse", "zielinska_trojnacki"):
        rows[name] = median_seconds(lambda: grfdist.solve(problem, name), args.repeats)

    print(f"{args.samples} samples, {problem.n_contacts} contacts, median of {args.repeats} runs")
    for label, seconds in rows.items():
        print(f"  {label:<22} {1e6 * seconds / args.samples:8.3f} us per sample  ({1e3 * seconds:8.2f} ms)")
    overhead = rows["replay solve"] - rows["without contract"]
    print(f"  contract overhead in solve: {1e6 * overhead / args.samples:.3f} us per sample")


if __name__ == "__main__":
    main()
