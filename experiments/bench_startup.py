"""Cold start-up of the command line: each command run in N fresh interpreters,
median and max wall time printed as a table (the machine may be shared, so a
median of several runs is the number to compare; the target is <= 0.5 s).

    .venv/bin/python experiments/bench_startup.py [--runs 5] [--gait-data DIR]

`inspect` reads the trial folder DIR (default $GRFDIST_GAIT_DATA, else
/work/shared/gait/schreiber2019); it is skipped when the folder is missing.
The commands run with this interpreter and the package this script finds next
to it (src/ of the same tree) before any installed one.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_GAIT = "/work/shared/gait/schreiber2019"


def commands(gait_data: Path | None) -> list[tuple[str, list[str]]]:
    cases = [("--help", ["--help"]),
             ("strategies", ["strategies"]),
             ("check configs/default.yaml", ["check", str(ROOT / "configs" / "default.yaml")])]
    if gait_data is not None:
        cases.append((f"inspect {gait_data.name}", ["inspect", str(gait_data)]))
    return cases


def time_command(argv: list[str], runs: int) -> list[float]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT / "src"), env.get("PYTHONPATH")) if p)
    env.pop("PYTHONSTARTUP", None)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "grfdist", *argv], cwd=ROOT, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        times.append(time.perf_counter() - start)
        if done.returncode != 0:
            raise SystemExit(f"grfdist {' '.join(argv)} exited with {done.returncode}: "
                             f"{done.stderr.strip().splitlines()[-1:]}")
    return times


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="fresh interpreters per command")
    parser.add_argument("--gait-data", default=os.environ.get("GRFDIST_GAIT_DATA", DEFAULT_GAIT),
                        help="trial folder for `inspect`")
    args = parser.parse_args()
    gait = Path(args.gait_data)
    if not gait.exists():
        print(f"(no {gait}: `inspect` skipped)")
        gait = None
    rows = []
    for label, argv in commands(gait):
        times = time_command(argv, args.runs)
        rows.append((label, statistics.median(times), max(times)))
    width = max(len("command"), *(len(r[0]) for r in rows))
    print(f"{'command':<{width}}  median [s]  max [s]   (N = {args.runs})")
    for label, median, worst in rows:
        print(f"{label:<{width}}  {median:10.2f}  {worst:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
