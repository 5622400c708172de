"""How a run scales with its number of samples T: peak memory and wall time of CLI runs
(each in a fresh process, so the peak RSS is that run's own), the motion generator's
time, and the multibody sources' time for about 10 s of walking.

    PYTHONPATH=src .venv/bin/python experiments/bench_scale.py \
        [--samples 1e4 1e5 2e5 4e5 5e5] [--motion 1e5 2e5 4e5] [--motion-repeats 3]
        [--no-multibody] [--sweep]

Runs use configs/default.yaml (the small biped, every strategy, samples.parquet and the
figures written) with ``motion.plan.n_steps`` chosen to give about T samples. The
memory column ``beyond arrays`` is the peak RSS minus the RSS of a one-step run minus
the bytes of the problem's and the solutions' own arrays, per sample: what the run holds
on top of the data it is about (``marginal``: the same from the previous row's run, the
cost of one more sample without the fixed costs). The machine is shared: compare ratios
within one invocation rather than absolute numbers.

``--sweep`` measures sweep throughput (points per second) through
:func:`grfdist.run_experiment` against the in-process cost of the same points run one
by one; it is a placeholder to be re-measured once the sweep runner changes.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = ROOT / "configs" / "default.yaml"
sys.path.insert(0, str(Path(__file__).resolve().parent))


def steps_for(samples: float, dt: float = 0.005) -> int:
    """n_steps of the default plan (2.2 s standing and first transfer, 0.8 s a step)
    that gives about ``samples`` samples at ``dt``."""
    from grfdist.motion import SMALL_BIPED_PLAN as plan
    fixed = plan.initial_standing + plan.final_standing + plan.double_support
    per_step = plan.single_support + plan.double_support
    return max(1, int(round((samples * dt - fixed) / per_step)))


def cli_run(n_steps: int, out: Path) -> tuple[int, float, float]:
    """(samples, wall time [s], peak RSS [MB]) of ``grfdist run`` of the default config
    with ``n_steps`` steps, in a fresh process."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, "-m", "grfdist", "run", str(DEFAULT_CONFIG), "--quiet", "--out", str(out),
           "--set", f"motion.plan.n_steps={n_steps}"]
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - start
    err = proc.stderr.read().decode()
    proc.stderr.close()
    if status != 0:
        raise SystemExit(f"run with n_steps={n_steps} failed: {err.strip()[-400:]}")
    samples = json.loads((out / "manifest.json").read_text())["samples"]
    return samples, seconds, usage.ru_maxrss / 1024.0  # ru_maxrss is in KiB on Linux


def array_bytes_per_sample(n_steps: int = 8) -> float:
    """Bytes per sample of the problem's arrays and of every strategy's solution arrays
    (from a small in-process run of the default config)."""
    import grfdist
    result = grfdist.run_experiment(str(DEFAULT_CONFIG), write=False,
                                    overrides=[f"motion.plan.n_steps={n_steps}"])
    problem = result.problem
    total = sum(v.nbytes for v in vars(problem).values() if isinstance(v, np.ndarray)
                and v.shape[:1] == (problem.n_samples,))
    for s in result.solutions:
        total += s.forces.nbytes + s.cops.nbytes + s.moments.nbytes + s.status.nbytes
    return total / problem.n_samples


def memory_table(samples: list[float]) -> None:
    per_sample = array_bytes_per_sample()
    print(f"\n## CLI runs (configs/default.yaml, samples.parquet and figures written)\n")
    print(f"problem + solutions arrays: {per_sample:.0f} B per sample\n")
    print("| samples | n_steps | wall [s] | peak RSS [MB] | RSS per sample [KB] | beyond arrays [KB/sample] "
          "| marginal beyond arrays [KB/sample] |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        base_t, _, base_rss = cli_run(1, Path(tmp) / "base")
        rows = []
        previous = (base_t, base_rss)
        for target in samples:
            n_steps = steps_for(target)
            t, seconds, rss = cli_run(n_steps, Path(tmp) / f"run{n_steps}")
            beyond = ((rss - base_rss) * 2**20 - per_sample * (t - base_t)) / t / 1e3
            # the slope from the previous row: what one more sample costs
            marginal = ((rss - previous[1]) * 2**20 / (t - previous[0]) - per_sample) / 1e3
            previous = (t, rss)
            rows.append((t, seconds, rss))
            print(f"| {t} | {n_steps} | {seconds:.1f} | {rss:.0f} | {rss * 1024 / t:.2f} | {beyond:.2f} "
                  f"| {marginal:.2f} |", flush=True)
    _ratios(rows, "CLI run")


def _ratios(rows, what: str) -> None:
    """Growth of time (and memory) between the rows nearest 1e5 and 4e5 samples."""
    by_t = {round(t, -4): r for t, *r in rows}
    if 1e5 in by_t and 4e5 in by_t:
        a, b = by_t[1e5], by_t[4e5]
        text = ", ".join(f"{name} x{y / x:.2f}" for name, x, y in zip(("time", "peak RSS"), a, b))
        print(f"\n{what}, 1e5 -> 4e5 samples: {text}")


def motion_table(samples: list[float], repeats: int) -> None:
    from grfdist.motion import SMALL_BIPED_PLAN, lipm_walk
    print(f"\n## Motion generation (lipm_walk of the small biped, in process, median of {repeats})\n")
    print("| samples | n_steps | lipm_walk [s] | to_problem [s] | us per sample |")
    print("|---:|---:|---:|---:|---:|")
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
        walk, convert = float(np.median(walks)), float(np.median(converts))
        rows.append((t, walk))
        print(f"| {t} | {plan.n_steps} | {walk:.2f} | {convert:.3f} | {1e6 * walk / t:.1f} |", flush=True)
    _ratios(rows, "lipm_walk")


def multibody_table(repeats: int) -> None:
    from bench_sources import median_time
    from grfdist.motion import SMALL_BIPED, SMALL_BIPED_PLAN, build_biped, lipm_walk, multibody_gait, \
        talos_available
    print("\n## Multibody sources (about 10 s of walking)\n")
    print("| source | samples | median [s] |")
    print("|---|---:|---:|")
    plan = dataclasses.replace(SMALL_BIPED_PLAN, n_steps=10)
    robot = build_biped()
    body = dataclasses.replace(SMALL_BIPED, mass=robot.mass)
    cases = [("parametric biped", lambda: multibody_gait(lipm_walk(plan, body), robot))]
    if talos_available():
        from grfdist.motion import TALOS, TALOS_PLAN, load_talos
        talos = load_talos()
        tbody = dataclasses.replace(TALOS, mass=talos.mass)
        cases.append(("Talos", lambda: multibody_gait(lipm_walk(TALOS_PLAN, tbody), talos)))
    else:
        print("| Talos | not available (example-robot-data) | |")
    for label, make in cases:
        seconds, gait = median_time(make, repeats)
        print(f"| {label} | {gait.time.size} | {seconds:.2f} |", flush=True)


# --- sweep throughput (placeholder) -----------------------------------------------------
# The sweep runner (grfdist.experiment.sweep) is being reworked; this measures what the
# current one achieves on a 20-point grid, against the same points run one by one in
# this process. Re-run it after the sweep runner changes.
SWEEP_YAML = """
name: bench_sweep
motion:
  source: generator
  plan:
    n_steps: 6
    step_length: 0.05
  dt: 0.005
strategies: all
output:
  samples: false
  figures: false
sweep:
  grid:
    motion.plan.step_length: [{lengths}]
  executor: local
  jobs: {jobs}
"""


def sweep_table(points: int = 20, jobs: int = 2) -> None:
    import grfdist
    lengths = np.round(np.linspace(0.03, 0.07, points), 4)
    print(f"\n## Sweep throughput (placeholder: {points} points, the current sweep runner)\n")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sweep.yaml"
        path.write_text(SWEEP_YAML.format(lengths=", ".join(map(str, lengths)), jobs=jobs))
        start = time.perf_counter()
        grfdist.run_experiment(str(path), write=False)
        swept = time.perf_counter() - start
        single = Path(tmp) / "single.yaml"
        single.write_text(SWEEP_YAML.split("sweep:")[0].replace("bench_sweep", "bench_point"))
        start = time.perf_counter()
        for length in lengths:
            grfdist.run_experiment(str(single), write=False, overrides=[f"motion.plan.step_length={length}"])
        serial = time.perf_counter() - start
    print("| runner | points | wall [s] | points per second |")
    print("|---|---:|---:|---:|")
    print(f"| run_experiment (sweep, jobs={jobs}) | {points} | {swept:.2f} | {points / swept:.2f} |")
    print(f"| in process, one by one | {points} | {serial:.2f} | {points / serial:.2f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=float, nargs="*", default=[1e4, 5e4, 1e5, 2e5, 4e5, 5e5])
    parser.add_argument("--motion", type=float, nargs="*", default=[1e5, 2e5, 4e5])
    parser.add_argument("--motion-repeats", type=int, default=3, help="repeats of each motion size")
    parser.add_argument("--repeats", type=int, default=2, help="repeats of each multibody source")
    parser.add_argument("--no-multibody", action="store_true")
    parser.add_argument("--sweep", action="store_true", help="also measure sweep throughput (placeholder)")
    args = parser.parse_args()
    if args.samples:
        memory_table(args.samples)
    if args.motion:
        motion_table(args.motion, args.motion_repeats)
    if not args.no_multibody:
        multibody_table(args.repeats)
    if args.sweep:
        sweep_table()


if __name__ == "__main__":
    main()
