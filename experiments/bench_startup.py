"""Cold start-up of the command line: each command run in N fresh interpreters,
median and max wall time and the median CPU time (user + system of the child) printed
as a table (the machine may be shared, so a median of several runs is the number to
compare, and the CPU time, which waits for no other process, with it; the target is
<= 0.5 s of wall time). Two reference rows: the bare interpreter (``-c pass``, the floor
no command goes under) and ``import grfdist``.

    .venv/bin/python experiments/bench_startup.py [--runs 5] [--gait-data DIR]

`inspect` reads the trial folder DIR (default schreiber2019/ of the gait data folder,
$GRFDIST_GAIT_DATA or else /work/shared/gait), then its first subject's folder alone
(reading the whole folder's files is a good part of its time); it is skipped when the
folder is missing.
The commands run with this interpreter and the package this script finds next
to it (src/ of the same tree) before any installed one. As after an installation,
the bytecode is cached (in a temporary PYTHONPYCACHEPREFIX, written by one unmeasured
run of each command), so PYTHONDONTWRITEBYTECODE does not turn the timings into
compile times; --no-bytecode measures with every module compiled afresh instead.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_GAIT = Path(os.environ.get("GRFDIST_GAIT_DATA") or "/work/shared/gait") / "schreiber2019"


def commands(gait_data: Path | None) -> list[tuple[str, list[str]]]:
    """(label, arguments of ``python``) of each measured command."""
    cli = [("--help", ["--help"]),
             ("strategies", ["strategies"]),
             ("check configs/default.yaml", ["check", str(ROOT / "configs" / "default.yaml")])]
    if gait_data is not None:
        cli.append((f"inspect {gait_data.name}", ["inspect", str(gait_data)]))
        # one subject's folder: less reading, so closer to the start-up alone
        subject = next((d for d in sorted(gait_data.iterdir()) if d.is_dir()), None)
        if subject is not None:
            cli.append((f"inspect {gait_data.name}/{subject.name}", ["inspect", str(subject)]))
    return ([("python -c pass", ["-c", "pass"]), ("import grfdist", ["-c", "import grfdist"])]
            + [(label, ["-m", "grfdist", *argv]) for label, argv in cli])


def _children_cpu() -> float:
    """User + system CPU time of the waited-for children of this process so far [s]."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def time_command(argv: list[str], runs: int, env: dict, warm_up: bool) -> tuple[list[float], list[float]]:
    """Wall and CPU times [s] of ``runs`` runs of ``python ARGV`` (after ``warm_up`` unmeasured ones)."""
    times, cpu = [], []
    for run in range(runs + warm_up):
        start, start_cpu = time.perf_counter(), _children_cpu()
        done = subprocess.run([sys.executable, *argv], cwd=ROOT, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if run >= warm_up:
            times.append(time.perf_counter() - start)
            cpu.append(_children_cpu() - start_cpu)
        if done.returncode != 0:
            raise SystemExit(f"python {' '.join(argv)} exited with {done.returncode}: "
                             f"{done.stderr.strip().splitlines()[-1:]}")
    return times, cpu


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="fresh interpreters per command")
    parser.add_argument("--gait-data", default=str(DEFAULT_GAIT),
                        help="trial folder for `inspect`")
    parser.add_argument("--no-bytecode", action="store_true",
                        help="no cached bytecode: each run compiles every module")
    args = parser.parse_args()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env.get("PYTHONPATH")) if p)
    env.pop("PYTHONSTARTUP", None)
    cache = tempfile.TemporaryDirectory(prefix="grfdist-bytecode-")
    if args.no_bytecode:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env["PYTHONPYCACHEPREFIX"] = cache.name  # empty and never written: nothing cached
    else:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = cache.name
    gait = Path(args.gait_data)
    if not gait.exists():
        print(f"(no {gait}: `inspect` skipped)")
        gait = None
    rows = []
    for label, argv in commands(gait):
        times, cpu = time_command(argv, args.runs, env, warm_up=not args.no_bytecode)
        rows.append((label, statistics.median(times), max(times), statistics.median(cpu)))
    width = max(len("command"), *(len(r[0]) for r in rows))
    cache.cleanup()
    kind = "no cached bytecode" if args.no_bytecode else "bytecode cached"
    print(f"{'command':<{width}}  median [s]  max [s]  cpu median [s]   (N = {args.runs}, {kind}, "
          f"load average {os.getloadavg()[0]:.1f})")
    for label, median, worst, cpu in rows:
        print(f"{label:<{width}}  {median:10.2f}  {worst:7.2f}  {cpu:14.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
