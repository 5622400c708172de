"""Timing tables of the strategies and their solver backends (the library side of
``experiments/bench_strategies.py``).

:func:`strategy_table`: every strategy x every installed backend on one problem, the
median microseconds per sample over ``repeats`` solves (the solution's own
``us_per_sample``: matrix building, the solves and the conversion to CoPs included),
the largest equilibrium residual in m g (force) and m g x 1 m (moment), and the status
counts. :func:`fast_path_table`: the batched QP kernels against per-sample DAQP (via
qpsolvers and called directly) on the same problems, interleaved so that load changes
hit every backend alike: medians, the ratio batched / raw DAQP, the samples left to
the per-sample solver, the largest force deviation from ``daqp`` relative to the
sample's largest force, and whether every status agrees; a strategy may have several
rows, one per parameter set of :data:`FAST_PATH_PARAMETERS` (:func:`fast_path_variants`).
"""

from __future__ import annotations

import statistics
import time
import warnings
from typing import Callable, Iterable

import numpy as np
import pandas as pd

from ..equilibrium import equilibrium_residual
from ..problem import Problem
from ..qp import DEFAULT_SOLVER, installed_solvers
from ..registry import available_strategies, solve, strategy_class

__all__ = ["FAST_PATH_PARAMETERS", "FAST_PATH_STRATEGIES", "fast_path_table", "fast_path_variants",
           "strategy_table"]

#: backends timed on the whole problem; the other dense ones and cvxpy on prefixes
FAST_BACKENDS = ("daqp", "daqp-raw", "batched", "quadprog")
QP_TARGET_US = 60.0  # us per sample, a QP strategy on its default backend
CLOSED_FORM_TARGET_US = 1.0  # us per sample, a closed form
#: the strategies with a batched kernel
FAST_PATH_STRATEGIES = ("min_norm", "cop_in_foot", "min_friction")
#: the parameter sets of a strategy's fast-path rows (else its defaults only): cop_in_foot
#: with hard equilibrium and with mc_rtc's soft net-wrench term (weight 1e4)
FAST_PATH_PARAMETERS = {"cop_in_foot": ({}, {"net_wrench_weight": 1e4})}


def _quiet_solve(problem: Problem, name: str, params: dict):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return solve(problem, name, **params)


def _measure(problem: Problem, name: str, params: dict, repeats: int) -> dict:
    times, solution = [], None
    for _ in range(repeats):
        solution = _quiet_solve(problem, name, params)
        times.append(solution.us_per_sample)
    res = equilibrium_residual(problem, solution)
    return {"us_per_sample": statistics.median(times),
            "max_force_residual_mg": np.abs(res[:, :3]).max() / problem.weight,
            "max_moment_residual_mg_m": np.abs(res[:, 3:]).max() / problem.weight,
            "statuses": ", ".join(f"{k} {v}" for k, v in solution.status_counts().items() if v)}


def _target(backend: str | None, us: float) -> str:
    limit = CLOSED_FORM_TARGET_US if backend is None else QP_TARGET_US if backend == DEFAULT_SOLVER else None
    return "-" if limit is None else f"<= {limit:g} us " + ("ok" if us <= limit else "MISS")


def strategy_table(problem: Problem, repeats: int, *, strategies: Iterable[str] | None = None,
                   slow_samples: int = 2000, cvxpy_samples: int = 300,
                   on_row: Callable[[dict], None] | None = None) -> pd.DataFrame:
    """One row per (strategy, backend); slow dense backends run on the first
    ``slow_samples`` samples, cvxpy on the first ``cvxpy_samples`` (column ``samples``).
    A backend that raises gets its error in ``statuses``. ``on_row`` sees each row as it
    is measured (for progress output)."""
    prefixes: dict[int, Problem] = {}

    def prefix(n: int) -> Problem:
        n = min(n, problem.n_samples)
        if n not in prefixes:
            prefixes[n] = problem if n == problem.n_samples else problem.select(slice(0, n))
        return prefixes[n]

    rows = []
    for name in strategies or available_strategies():
        if "solver" in strategy_class(name).parameters():
            runs = [(b, prefix(problem.n_samples if b in FAST_BACKENDS else
                               cvxpy_samples if b.startswith("cvxpy:") else slow_samples))
                    for b in installed_solvers()]
        else:
            runs = [(None, problem)]
        for backend, part in runs:
            row = {"strategy": name, "backend": backend or "closed form", "samples": part.n_samples}
            try:
                row.update(_measure(part, name, {} if backend is None else {"solver": backend}, repeats))
                row["target"] = _target(backend, row["us_per_sample"])
            except Exception as exc:  # report it, keep benchmarking the others
                row["statuses"] = f"error: {type(exc).__name__}: {exc}"
            rows.append(row)
            if on_row is not None:
                on_row(row)
    return pd.DataFrame(rows)


def fast_path_variants(strategies: Iterable[str] = FAST_PATH_STRATEGIES) -> list[tuple[str, str, dict]]:
    """``(label, strategy, parameters)`` of the fast-path rows of ``strategies``, one per
    parameter set of :data:`FAST_PATH_PARAMETERS`; the label is the strategy's name,
    followed by ``(key=value, ...)`` for parameters other than the defaults."""
    variants = []
    for name in strategies:
        for params in FAST_PATH_PARAMETERS.get(name, ({},)):
            args = ", ".join(f"{key}={value:g}" for key, value in params.items())
            variants.append((f"{name}({args})" if args else name, name, params))
    return variants


def fast_path_table(trajectories: dict[str, tuple[int, Callable[[int], Problem]]], sizes: Iterable[int],
                    repeats: int, *, strategies: Iterable[str] = FAST_PATH_STRATEGIES,
                    clock: str = "wall", on_row: Callable[[dict], None] | None = None) -> pd.DataFrame:
    """One row per (strategy variant, trajectory, T) (:func:`fast_path_variants`;
    column ``strategy`` holds the label): ``trajectories`` maps a label to
    ``(contacts, build(T) -> Problem)``. ``clock="cpu"`` times each solve by this
    process's CPU time instead of the solution's wall-clock ``us_per_sample`` (steadier
    on a loaded machine; ``batched:2``, whose work runs in other processes, is then left out)."""
    if clock not in ("wall", "cpu"):
        raise ValueError(f"clock must be 'wall' or 'cpu', got {clock!r}")
    backends = ("daqp", "daqp-raw", "batched") + (("batched:2",) if clock == "wall" else ())
    rows = []
    for variant, name, params in fast_path_variants(strategies):
        limit = strategy_class(name).max_contacts
        for label, (n_contacts, build) in trajectories.items():
            if limit is not None and n_contacts > limit:
                continue
            for size in sizes:
                problem = build(size)
                times: dict[str, list[float]] = {b: [] for b in backends}
                sols = {}
                for _ in range(repeats):
                    for b in backends:
                        start = time.process_time()
                        sols[b] = _quiet_solve(problem, name, {**params, "solver": b})
                        cpu_us = (time.process_time() - start) / size * 1e6
                        times[b].append(sols[b].us_per_sample if clock == "wall" else cpu_us)
                med = {b: statistics.median(v) for b, v in times.items()}
                ref = sols["daqp"].forces
                scale = np.abs(ref).max(axis=(1, 2))
                row = {"strategy": variant, "trajectory": label, "N": n_contacts, "T": size,
                       **{f"{b} us": med[b] for b in backends},
                       "batched/raw": med["batched"] / med["daqp-raw"],
                       "per-sample": int(sols["batched"].extras["per_sample"].sum()),
                       "max dev": float((np.abs(sols["batched"].forces - ref).max(axis=(1, 2)) / scale).max()),
                       "statuses": "equal" if all(np.array_equal(sols[b].status, sols["daqp"].status)
                                                  for b in backends) else "DIFFER"}
                rows.append(row)
                if on_row is not None:
                    on_row(row)
    return pd.DataFrame(rows)
