"""The quick commands (``--help``, ``strategies``, ``check``, ``inspect``) start without
the heavy libraries: each runs in a fresh interpreter that reports the modules loaded
when it ends. Which libraries, not how long: a timing would depend on the machine.

Beyond the libraries of running, plotting and tables (none of them), each command has
its own floor: ``--help`` and ``--version`` load neither numpy nor pydantic nor yaml, and
no grfdist module but the command line's; ``strategies`` lists the registry without the
config layer (pydantic, yaml) or the compiled kernels; ``check`` validates a config
without the compiled kernels or the runner's modules (a config naming strategies imports
their classes, the QP layer's base among them, not a solver)."""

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
         "distributed", "tqdm", "numba", "llvmlite", "clarabel", "daqp", "quadprog", "osqp",
         "threadpoolctl")
#: libraries of the numerics and of the configs: not needed to print the usage
CORE = ("numpy", "pydantic", "yaml")
MARK = "heavy modules loaded: "
GRFDIST_MARK = "grfdist modules loaded: "
#: the only grfdist modules ``--help`` and ``--version`` may load
COMMAND_LINE = {"grfdist", "grfdist.cli", "grfdist.lazy_names", "grfdist.version"}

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
print({grfdist_mark!r} + json.dumps(sorted(m for m in sys.modules if m.split(".")[0] == "grfdist")))
print({mark!r} + json.dumps(sorted({{m.split(".")[0] for m in sys.modules}} & set({heavy!r}))))
print("exit code:", code)
"""


def loaded_modules(*args: str, preamble: str = "", watched=HEAVY) -> tuple[list[str], list[str]]:
    """The ``watched`` top-level packages and the grfdist modules in ``sys.modules`` after
    ``grfdist ARGS`` in a fresh interpreter (the command itself must succeed)."""
    code = PROBE.format(preamble=preamble, heavy=list(watched), mark=MARK, grfdist_mark=GRFDIST_MARK)
    done = subprocess.run([sys.executable, "-c", code, json.dumps(list(args))], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[-1] == "exit code: 0", done.stdout[-2000:] + done.stderr[-2000:]
    assert lines[-2].startswith(MARK), done.stdout[-2000:]
    assert lines[-3].startswith(GRFDIST_MARK), done.stdout[-2000:]
    return json.loads(lines[-2][len(MARK):]), json.loads(lines[-3][len(GRFDIST_MARK):])


def heavy_modules(*args: str, preamble: str = "") -> list[str]:
    """The heavy top-level packages in ``sys.modules`` after ``grfdist ARGS``."""
    return loaded_modules(*args, preamble=preamble)[0]


def test_the_probe_sees_a_heavy_import():
    assert "pandas" in heavy_modules("--help", preamble="import pandas")


def test_the_probe_sees_a_core_library_and_a_grfdist_module():
    libraries, modules = loaded_modules("--help", preamble="import grfdist.experiment.sweep",
                                        watched=HEAVY + CORE)
    assert {"numpy", "pydantic", "yaml"} <= set(libraries)
    assert "grfdist.experiment.sweep" in modules


@pytest.mark.parametrize("args", [["--help"], ["--version"], ["check", "--help"]], ids=" ".join)
def test_the_usage_loads_no_numpy_pydantic_yaml_nor_grfdist_modules(args):
    libraries, modules = loaded_modules(*args, watched=HEAVY + CORE)
    assert libraries == []
    assert set(modules) <= COMMAND_LINE, sorted(set(modules) - COMMAND_LINE)


def test_strategies_lists_the_registry_without_configs_or_kernels():
    libraries, modules = loaded_modules("strategies", watched=HEAVY + ("pydantic", "yaml"))
    assert libraries == []
    assert "grfdist.registry" in modules  # the probe saw the command's own imports
    assert [m for m in modules if m.startswith(("grfdist.experiment", "grfdist.kernels",
                                                "grfdist.motion", "grfdist.human"))] == []


@pytest.mark.parametrize("config", ["default.yaml", "sweep_step_length.yaml", "human_validation.yaml",
                                    "human_markers.yaml"])
def test_check_validates_without_kernels_or_the_runner(config):
    _, modules = loaded_modules("check", f"configs/{config}")
    assert "grfdist.experiment.config" in modules
    runner = ("grfdist.kernels", "grfdist.experiment.runner", "grfdist.experiment.single",
              "grfdist.experiment.sweep", "grfdist.experiment.output", "grfdist.experiment.recorded",
              "grfdist.experiment.figures", "grfdist.experiment.tables", "grfdist.human.validation")
    assert [m for m in modules if m.startswith(runner) and m != "grfdist.experiment.sweep_plan"] == []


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


LAZY_PROBE = """
import grfdist, grfdist.motion
names = {package.__name__: sorted(n for n in package.__all__ if getattr(package, n) is None)
         for package in (grfdist, grfdist.motion)}
print(grfdist.testing.check_strategy.__module__, grfdist.Problem.__module__, grfdist.__version__ != "")
try:
    grfdist.no_such_name
except AttributeError as exc:
    print("AttributeError:", exc)
print(names)
"""


def test_every_public_name_resolves_on_first_use_and_a_typo_is_an_attribute_error():
    done = subprocess.run([sys.executable, "-c", LAZY_PROBE], capture_output=True, text=True, cwd=ROOT,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "grfdist.testing grfdist.problem True",
        "AttributeError: module 'grfdist' has no attribute 'no_such_name'",
        "{'grfdist': [], 'grfdist.motion': []}"]


def test_the_type_checking_imports_of_grfdist_are_its_lazy_names():
    """What the tools and the documentation read (the imports under ``TYPE_CHECKING``)
    is what ``grfdist.NAME`` loads at run time."""
    import ast

    import grfdist
    tree = ast.parse(Path(grfdist.__file__).read_text())
    block = next(node for node in tree.body if isinstance(node, ast.If)
                 and getattr(node.test, "id", None) == "TYPE_CHECKING")
    imported = {alias.asname or alias.name: node.module or alias.name
                for node in block.body for alias in node.names}
    submodules = {name for name, module in imported.items() if module == name}
    assert {n: m for n, m in imported.items() if n not in submodules} == grfdist._LAZY
    assert set(grfdist.__all__) == set(grfdist._LAZY)
