"""How a run scales with its number of samples T: peak memory and wall time of CLI runs
(each in a fresh process, so the peak RSS is that run's own), the motion generator's
time, and the multibody sources' time for about 10 s of walking.

    .venv/bin/python experiments/bench_scale.py \
        [--samples 1e4 1e5 2e5 4e5 5e5] [--motion 1e5 2e5 4e5] [--motion-repeats 3]
        [--no-multibody] [--sweep] [--sweep-points 100] [--dask]

Runs use configs/default.yaml (the small biped, every strategy, samples.parquet and the
figures written) with ``motion.plan.n_steps`` chosen to give about T samples. The
memory column ``beyond arrays`` is the peak RSS minus the RSS of a one-step run minus
the bytes of the problem's and the solutions' own arrays, per sample: what the run holds
on top of the data it is about (``marginal``: the same from the previous row's run, the
cost of one more sample without the fixed costs). The machine is shared: compare ratios
within one invocation rather than absolute numbers.

``--sweep`` measures sweep throughput: a ``--sweep-points`` sweep on two pool workers
against the in-process cost of the same points run one by one (both measured in this
run); target: sweep wall time at most 1.5x (in-process cost / 2). ``--dask`` adds the
same sweep on a local dask cluster of two single-threaded worker processes. The measurements are
:mod:`grfdist.studies.scaling`.
"""

from __future__ import annotations

import argparse

from grfdist.studies.scaling import (array_bytes_per_sample, cli_scaling, growth, motion_scaling,
                                        multibody_timings, sweep_throughput)
from grfdist.experiment.tables import markdown_table


def _show(title: str, table, columns=(), note: str = "") -> None:
    print(f"\n## {title}\n")
    if note:
        print(note + "\n")
    print(markdown_table(table), end="")
    ratios = growth(table, columns) if columns else {}
    if ratios:
        print("\n1e5 -> 4e5 samples: " + ", ".join(f"{c} x{r:.2f}" for c, r in ratios.items()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=float, nargs="*", default=[1e4, 5e4, 1e5, 2e5, 4e5, 5e5])
    parser.add_argument("--motion", type=float, nargs="*", default=[1e5, 2e5, 4e5])
    parser.add_argument("--motion-repeats", type=int, default=3, help="repeats of each motion size")
    parser.add_argument("--repeats", type=int, default=2, help="repeats of each multibody source")
    parser.add_argument("--no-multibody", action="store_true")
    parser.add_argument("--sweep", action="store_true", help="also measure sweep throughput")
    parser.add_argument("--sweep-points", type=int, default=100)
    parser.add_argument("--dask", action="store_true",
                        help="with --sweep: also on a local dask cluster of two workers")
    args = parser.parse_args()
    if args.samples:
        _show("CLI runs (configs/default.yaml, samples.parquet and figures written)",
              cli_scaling(args.samples), ("wall_s", "peak_rss_mb"),
              f"problem + solutions arrays: {array_bytes_per_sample():.0f} B per sample")
    if args.motion:
        _show(f"Motion generation (lipm_walk, median of {args.motion_repeats})",
              motion_scaling(args.motion, args.motion_repeats), ("lipm_walk_s",))
    if not args.no_multibody:
        _show("Multibody sources (about 10 s of walking)", multibody_timings(args.repeats))
    if args.sweep:
        _show("Sweep throughput", sweep_throughput(args.sweep_points, dask=args.dask))


if __name__ == "__main__":
    main()
