"""The quick commands (``--help``, ``strategies``, ``check``, ``inspect``) start without
the heavy libraries: each runs in a fresh interpreter that reports the modules loaded
when it ends. Which libraries, not how long: a timing would depend on the machine."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from recorded_files import write_trc

ROOT = Path(__file__).resolve().parents[1]
#: libraries that only running, plotting or tables of results need
HEAVY = ("matplotlib", "scipy", "pandas", "pyarrow", "cvxpy", "qpsolvers", "pinocchio", "dask",
         "distributed", "tqdm")
MARK = "heavy modules loaded: "

PROBE = """
import json, runpy, sys
{preamble}
sys.argv = ["grfdist", *json.loads(sys.argv[1])]
try:
    runpy.run_module("grfdist", run_name="__main__", alter_sys=True)
except SystemExit as exc:
    code = exc.code
else:
    code = 0
print({mark!r} + json.dumps(sorted({{m.split(".")[0] for m in sys.modules}} & set({heavy!r}))))
print("exit code:", code)
"""


def heavy_modules(*args: str, preamble: str = "") -> list[str]:
    """The heavy top-level packages in ``sys.modules`` after ``grfdist ARGS`` in a fresh
    interpreter (the command itself must succeed)."""
    code = PROBE.format(preamble=preamble, heavy=list(HEAVY), mark=MARK)
    done = subprocess.run([sys.executable, "-c", code, json.dumps(list(args))], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[-1] == "exit code: 0", done.stdout[-2000:] + done.stderr[-2000:]
    assert lines[-2].startswith(MARK), done.stdout[-2000:]
    return json.loads(lines[-2][len(MARK):])


def test_the_probe_sees_a_heavy_import():
    assert "pandas" in heavy_modules("--help", preamble="import pandas")


@pytest.mark.parametrize("args", [
    ["--help"], ["strategies"], ["check", "configs/default.yaml"],
    ["check", "configs/sweep_step_length.yaml"], ["check", "configs/human_validation.yaml"],
], ids=" ".join)
def test_quick_commands_import_no_heavy_library(args):
    assert heavy_modules(*args) == []


def test_inspect_reads_files_without_pandas_or_scipy(tmp_path):
    t = np.arange(0.0, 1.0, 0.01)
    markers = {name: np.column_stack([1000 * t + dx, np.full_like(t, dy), np.full_like(t, 50.0)])
               for name, dx, dy in (("L_FCC", 0, 100), ("L_FM2", 200, 100), ("R_FCC", 0, -100),
                                    ("R_FM2", 200, -100), ("L_IAS", 100, 120), ("R_IAS", 100, -120))}
    write_trc(tmp_path / "walk.trc", t, markers)
    columns = ["time"] + [f"ground_force_1_{kind}{axis}" for kind in "vpm" for axis in "xyz"]
    fine = np.arange(0.0, 1.0, 0.001)
    rows = np.zeros((fine.size, len(columns)))
    rows[:, 0] = fine
    rows[:, 2] = 700.0  # vertical (y) force
    header = (f"walk_grf.mot\nversion=1\nnRows={fine.size}\nnColumns={len(columns)}\n"
              "inDegrees=yes\nendheader\n")
    (tmp_path / "walk_grf.mot").write_text(header + "\t".join(columns) + "\n"
                                           + "\n".join("\t".join(f"{v:.6f}" for v in r) for r in rows))
    assert heavy_modules("inspect", str(tmp_path)) == []
