"""Hostile and careless input, through the command line (in process) and the library.

Every bad input must give one line on stderr naming what is wrong, a non-zero exit (or
the project's own exception), no traceback, nothing written outside the target and
nothing the user owned deleted or changed. Interruptions must leave no staging folder
and no orphaned sweep worker.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from grfdist.cli import main
from grfdist.equilibrium import centroidal_residual, equilibrium_residual
from grfdist.online import Distributor, DistributorError
from grfdist.experiment import ConfigError, RunError, run_experiment
from grfdist.problem import Problem, ProblemError
from grfdist.registry import get_strategy, solve
from grfdist.strategy import StrategyError
from tiny_configs import SMALL


SWEEP = SMALL + """\
sweep:
  grid:
    motion.plan.step_length: [0.03, 0.05]
"""

DEEP_BLOCK = "name: x\nroot:\n" + "".join("  " * i + "k:\n" for i in range(1, 120))

BOMB = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{n}: &{n} [{', '.join(['*' + p] * 10)}]\n" for p, n in zip("abcdef", "bcdefg"))

#: configuration files of the cases, written into the working folder
FILES = {
    "small.yaml": SMALL,
    "sweep.yaml": SWEEP,
    "binary.yaml": bytes(range(256)) * 4,
    "latin1.yaml": "name: caf\xe9\n".encode("latin-1"),
    "utf16.yaml": SMALL.encode("utf-16"),
    "dup_top.yaml": SMALL + "name: other\n",
    "dup_nested.yaml": SMALL.replace("  dt: 0.01\n", "  dt: 0.01\n  dt: 0.02\n"),
    "deep_flow.yaml": "name: x\nmotion: " + "[" * 2000 + "]" * 2000 + "\n",
    "deep_block.yaml": DEEP_BLOCK,
    "bomb.yaml": BOMB,
    "syntax.yaml": "name: [unclosed\n",
    "list.yaml": "- name: small\n",
    "python_tag.yaml": "name: !!python/object/apply:os.system ['true']\n",
    "empty.yaml": "",
    "mass_type.yaml": SMALL.replace("  dt: 0.01\n", "  dt: 0.01\nrobot:\n  mass: abc\n"),
    "param_type.yaml": SMALL.replace("  - name: pseudo_inverse\n",
                                     "  - name: min_friction\n    params: {force_weight: abc}\n"),
    "grid_typo.yaml": SWEEP.replace("step_length:", "step_lenght:"),
    "grid_value.yaml": SWEEP.replace("[0.03, 0.05]", "[0.03, abc]"),
    "grid_param.yaml": SMALL + "sweep:\n  grid:\n    strategies.0.params.force_weight: [1.0, abc]\n",
    "grid_output.yaml": SMALL + "sweep:\n  grid:\n    output.dir: [a, b]\n",
    "grid_scalar.yaml": SMALL + "sweep:\n  grid:\n    robot.mass: 5\n",
    "remote.yaml": SWEEP + "  executor: dask\n  address: tcp://10.20.30.40:8786\n",
    "remote_name.yaml": SWEEP + "  executor: dask\n  address: scheduler.example.org:8786\n",
    "dask_noaddr.yaml": SWEEP + "  executor: dask\n",
    "dask_closed.yaml": SWEEP + "  executor: dask\n  address: tcp://127.0.0.1:1\n  connect_timeout: 1\n",
    "unknown_section.yaml": SMALL + "plots: {}\n",
}


def _snapshot(root: Path) -> dict[str, str]:
    """Relative path -> content hash ("dir" for folders) of everything under ``root``."""
    out = {}
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.is_symlink():
            out[rel] = "link:" + os.readlink(path)
        elif path.is_dir():
            out[rel] = "dir"
        else:
            out[rel] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out


@pytest.fixture
def work(tmp_path, monkeypatch):
    """A working folder holding the case files and things the user owns."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GRFDIST_DASK_ADDRESS", raising=False)
    monkeypatch.delenv("GRFDIST_MEMORY_LIMIT_GB", raising=False)
    for name, text in FILES.items():
        (tmp_path / name).write_bytes(text if isinstance(text, bytes) else text.encode())
    (tmp_path / "thesis").mkdir()
    (tmp_path / "thesis" / "t.txt").write_text("thesis")
    (tmp_path / "thesis" / "sub").mkdir()
    for name in ("exp_a", "exp_b"):
        (tmp_path / "results" / name).mkdir(parents=True)
        (tmp_path / "results" / name / "summary.csv").write_text(f"{name}\n")
    (tmp_path / "afile").write_text("mine")
    (tmp_path / "link").symlink_to(tmp_path / "thesis")
    return tmp_path


def _one_line_error(capsys, rc, expect):
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2, (rc, out, err)  # bad input: exit status 2 (1 is a failed strategy)
    assert "Traceback" not in err and "internal error" not in err, err
    assert len(lines) == 1 and lines[0].startswith("grfdist: error: "), err
    assert expect in lines[0], lines[0]
    return lines[0]


# (case id, argv, expected part of the message, extra environment)
CLI_CASES = [
    # result folders
    ("out-user-folder", ["run", "small.yaml", "--out", "thesis"], "thesis: holds files that are not a grfdist result", {}),
    ("out-results-of-others", ["run", "small.yaml", "--out", "results"], "not a grfdist result", {}),
    ("out-dot", ["run", "small.yaml", "--out", "."], "'.', '..' and '/' cannot be result folders", {}),
    ("out-dotdot", ["run", "small.yaml", "--out", ".."], "'.', '..' and '/' cannot be result folders", {}),
    ("out-sub-dotdot", ["run", "small.yaml", "--out", "thesis/.."], "cannot be result folders", {}),
    ("out-root", ["run", "small.yaml", "--out", "/"], "cannot be result folders", {}),
    ("out-cwd-absolute", ["run", "small.yaml", "--out", "{cwd}"], "is the current folder or one of its parents", {}),
    ("ankle-height-above-com", ["run", "small.yaml", "--set", "contacts.ankle_height=2.0"], "ankle_offset of contact 0 at sample 0: the ankle (2 m above the sole)", {}),
    ("out-empty", ["run", "small.yaml", "--out", ""], "empty path", {}),
    ("out-file", ["run", "small.yaml", "--out", "afile"], "afile: is an existing file", {}),
    ("out-under-file", ["run", "small.yaml", "--out", "afile/x"], "afile is a file, not a folder", {}),
    ("out-symlink", ["run", "small.yaml", "--out", "link"], "is a symbolic link", {}),
    ("out-unwritable", ["run", "small.yaml", "--out", "/proc/grfdist-out"], "cannot write in /proc", {}),
    ("out-unknown-user", ["run", "small.yaml", "--set", "output.dir=~no_such_user_zz/x"], "cannot expand '~no_such_user_zz'", {}),
    ("name-dotdot", ["run", "small.yaml", "--set", "name=.."], "small.yaml: name: Value error, '..' cannot name a result folder", {}),
    ("name-dot", ["run", "small.yaml", "--set", "name=."], "'.' cannot name a result folder", {}),
    ("name-slash", ["run", "small.yaml", "--set", "name=a/b"], "'a/b' cannot name a result folder", {}),
    ("sweep-out-user-folder", ["run", "sweep.yaml", "--out", "thesis"], "not a grfdist result", {}),
    ("sweep-out-file", ["run", "sweep.yaml", "--out", "afile"], "is an existing file", {}),
    # configuration files
    ("config-missing", ["run", "absent.yaml"], "absent.yaml: no such configuration file", {}),
    ("config-folder", ["check", "thesis"], "thesis: is a folder, not a configuration file", {}),
    ("config-binary", ["check", "binary.yaml"], "binary.yaml: is a binary file", {}),
    ("config-latin1", ["check", "latin1.yaml"], "latin1.yaml:1: not UTF-8 text (byte 0xe9)", {}),
    ("config-utf16", ["check", "utf16.yaml"], "utf16.yaml: is a binary file", {}),
    ("config-duplicate-key", ["check", "dup_top.yaml"], "dup_top.yaml:9:1: YAML syntax error: duplicate key 'name' (first at line 1)", {}),
    ("config-duplicate-nested", ["run", "dup_nested.yaml"], "duplicate key 'dt' (first at line 5)", {}),
    ("config-deep-flow", ["check", "deep_flow.yaml"], "nesting deeper than 64 levels", {}),
    ("config-deep-block", ["check", "deep_block.yaml"], "nesting deeper than 64 levels", {}),
    ("config-alias-bomb", ["check", "bomb.yaml"], "expands to more than 100000 values", {}),
    ("config-syntax", ["check", "syntax.yaml"], "syntax.yaml:2:1: YAML syntax error", {}),
    ("config-list", ["check", "list.yaml"], "must be a mapping of sections, got list", {}),
    ("config-python-tag", ["check", "python_tag.yaml"], "python_tag.yaml:1:7: YAML syntax error: could not determine a constructor", {}),
    ("config-empty", ["check", "empty.yaml"], "missing key 'name'", {}),
    ("config-wrong-type", ["check", "mass_type.yaml"], "mass_type.yaml:7: robot.mass: Input should be a valid number", {}),
    ("config-param-type-check", ["check", "param_type.yaml"], "param_type.yaml:7: strategies.0: Value error, strategy 'min_friction'", {}),
    ("config-param-type-run", ["run", "param_type.yaml", "--out", "o"], "strategy 'min_friction'", {}),
    ("config-unknown-section", ["check", "unknown_section.yaml"], "unknown key 'plots'", {}),
    # overrides
    ("set-into-scalar", ["check", "small.yaml", "--set", "name.x=1"], "--set name.x: name is not a section (it holds 'small')", {}),
    ("set-into-scalar-deep", ["check", "small.yaml", "--set", "motion.dt.x.y=1"], "is not a section (it holds 0.01)", {}),
    ("set-no-equals", ["check", "small.yaml", "--set", "robot.mass"], "expected KEY=VALUE", {}),
    ("set-bad-index", ["check", "small.yaml", "--set", "strategies.9.name=x"], "'9' is not an index of a list of 1 items", {}),
    ("set-misspelt", ["check", "small.yaml", "--set", "motion.plan.n_step=3"], "did you mean 'n_steps'?", {}),
    ("set-unknown-strategy", ["check", "small.yaml", "--set", "strategies=[{name: nope}]"], "unknown strategy 'nope'", {}),
    ("set-negative-mass", ["check", "small.yaml", "--set", "robot.mass=-1"], "robot.mass: Input should be greater than 0", {}),
    ("set-mass-list", ["check", "small.yaml", "--set", "robot={mass: [1, 2]}"], "robot.mass: Input should be a valid number", {}),
    ("set-dt-zero", ["check", "small.yaml", "--set", "motion.dt=0"], "motion.dt: Input should be greater than 0", {}),
    ("set-no-strategies", ["check", "small.yaml", "--set", "strategies=[]"], "the strategy list is empty", {}),
    ("set-duplicate-in-value", ["check", "small.yaml", "--set", "robot={mass: 1, mass: 2}"], "--set robot: duplicate key 'mass' (first at line 1)", {}),
    ("set-n-steps-text", ["check", "small.yaml", "--set", "motion.plan.n_steps=many"], "motion.plan.n_steps", {}),
    ("set-jobs-zero", ["check", "sweep.yaml", "--set", "sweep.jobs=0"], "sweep.jobs: Input should be greater than 0", {}),
    # sweeps
    ("grid-misspelt-key", ["check", "grid_typo.yaml"], "grid_typo.yaml:11: sweep point motion.plan.step_lenght=0.03: unknown key", {}),
    ("grid-bad-value", ["check", "grid_value.yaml"], "grid_value.yaml:11: sweep point motion.plan.step_length='abc'", {}),
    ("grid-bad-param", ["check", "grid_param.yaml"], "grid_param.yaml:11: sweep point strategies.0.params.force_weight='abc'", {}),
    ("grid-bad-value-run", ["run", "grid_value.yaml", "--out", "o"], "sweep point motion.plan.step_length='abc'", {}),
    ("grid-output-key", ["check", "grid_output.yaml"], "cannot sweep over 'output.dir'", {}),
    ("grid-not-a-list", ["check", "grid_scalar.yaml"], "sweep.grid.robot.mass: Input should be a valid list", {}),
    ("dask-remote-in-config", ["run", "remote.yaml", "--out", "o"], "'tcp://10.20.30.40:8786' is not a loopback address", {}),
    ("dask-remote-name-in-config", ["check", "remote_name.yaml"], "is not a loopback address", {}),
    ("dask-no-address", ["run", "dask_noaddr.yaml", "--out", "o"], "needs a scheduler address", {}),
    ("dask-malformed-cli", ["run", "dask_noaddr.yaml", "--out", "o", "--dask-address", "no such host::"], "cannot reach the dask scheduler", {}),
    ("dask-closed-port", ["run", "dask_closed.yaml", "--out", "o"], "cannot reach the dask scheduler at 'tcp://127.0.0.1:1' within 1 s", {}),
    # resources and motions
    ("huge-n-steps", ["run", "small.yaml", "--out", "o", "--set", "motion.plan.n_steps=1000000000"], "GB estimated, above the limit", {}),
    ("tiny-dt", ["run", "small.yaml", "--out", "o", "--set", "motion.dt=1e-9"], "GB estimated, above the limit", {}),
    ("memory-limit-config", ["run", "small.yaml", "--out", "o", "--set", "limits.memory_gb=1e-6"], "(limits.memory_gb)", {}),
    ("memory-limit-env", ["run", "small.yaml", "--out", "o"], "($GRFDIST_MEMORY_LIMIT_GB)", {"GRFDIST_MEMORY_LIMIT_GB": "1e-6"}),
    ("memory-limit-env-text", ["run", "small.yaml", "--out", "o"], "$GRFDIST_MEMORY_LIMIT_GB: expected a number of GB, got 'lots'", {"GRFDIST_MEMORY_LIMIT_GB": "lots"}),
    ("preview-huge", ["run", "small.yaml", "--out", "o", "--set", "motion.preview_time=1e9"], "and a preview of 1e+09 s", {}),
    ("mass-infinite", ["run", "small.yaml", "--out", "o", "--set", "robot.mass=.inf"], "robot.mass: Input should be a finite number", {}),
    ("sweep-too-many-points", ["check", "small.yaml", "--set", "sweep.grid={robot.mass: " + str(list(range(1, 102)))
                              + ", motion.dt: " + str(list(range(1, 101))) + "}"], "a sweep of 10100 points is more than 10000", {}),
    ("out-newline", ["run", "small.yaml", "--out", "a\nb"], "cannot hold control characters", {}),
    ("out-tab", ["run", "small.yaml", "--out", "res\tults/x"], "cannot hold control characters", {}),
    ("out-name-too-long", ["run", "small.yaml", "--out", "x" * 300], "File name too long", {}),
    ("config-name-too-long", ["check", "x" * 300 + ".yaml"], "File name too long", {}),
    ("set-bool-as-int", ["check", "small.yaml", "--set", "motion.plan.n_steps=true"], "motion.plan.n_steps: expected a number, got a YAML boolean", {}),
    ("set-bool-as-float", ["check", "small.yaml", "--set", "robot.mass=yes"], "robot.mass: expected a number, got a YAML boolean", {}),
    ("grid-bool-value", ["check", "small.yaml", "--set", "sweep.grid={contacts.friction: [0.5, false]}"], "sweep point contacts.friction=False: contacts.friction: expected a number", {}),
    ("dask-address-for-single-run", ["run", "small.yaml", "--out", "o", "--dask-address", "tcp://10.0.0.1:8786"], "this run would not use it", {}),
    ("dask-address-for-local-sweep", ["run", "sweep.yaml", "--out", "o", "--dask-address", "tcp://10.0.0.1:8786"], "sweeps with sweep.executor 'dask'", {}),
    ("sweep-parallel-memory", ["run", "sweep.yaml", "--out", "o", "--set", "sweep.jobs=2", "--set", "limits.memory_gb=0.001"], "sweep: 2 points at once need about", {}),
    ("motion-unbuildable", ["run", "small.yaml", "--out", "o", "--set", "motion.zmp_travel=0.5"], "motion (generator):", {}),
    # every number of a config is finite, refused by check as by run
    ("dt-infinite-check", ["check", "small.yaml", "--set", "motion.dt=.inf"], "motion.dt: Input should be a finite number", {}),
    ("friction-infinite-check", ["check", "small.yaml", "--set", "contacts.friction=.inf"], "contacts.friction: Input should be a finite number", {}),
    ("com-height-infinite-check", ["check", "small.yaml", "--set", "robot.com_height=.inf"], "robot.com_height: Input should be a finite number", {}),
    ("memory-limit-infinite", ["check", "small.yaml", "--set", "limits.memory_gb=.inf"], "limits.memory_gb: Input should be a finite number", {}),
    ("strategies-too-few-contacts", ["check", "small.yaml", "--set", "motion={source: quadruped}", "--set", "strategies=[{name: zielinska_trojnacki}]"],
     "no configured strategy handles the 4 contacts of the 'quadruped' motion (zielinska_trojnacki at most 2)", {}),
    ("motion-without-source", ["check", "small.yaml", "--set", "motion={dt: 0.01}"], "small.yaml: missing key 'motion.source'", {}),
    # a label names rows, columns and files
    ("label-slash", ["run", "small.yaml", "--out", "o", "--set", "strategies=[{name: pseudo_inverse, label: a/b}]"], "label 'a/b' must be letters", {}),
    ("label-empty", ["check", "small.yaml", "--set", "strategies=[{name: pseudo_inverse, label: ''}]"], "label '' must be letters", {}),
    ("label-newline", ["check", "small.yaml", "--set", "strategies=[{name: pseudo_inverse, label: \"a\\nb\"}]"], "must be letters", {}),
    # usage errors: one line as well
    ("usage-unknown-option", ["run", "small.yaml", "--bogus"], "grfdist: error: unrecognized arguments: --bogus (see grfdist --help)", {}),
    ("usage-unknown-command", ["frobnicate"], "invalid choice: 'frobnicate'", {}),
    ("usage-missing-option", ["calibrate", "small.yaml"], "calibrate: the following arguments are required: --strategy", {}),
    ("usage-extra-argument", ["strategies", "min_norm"], "unrecognized arguments: min_norm", {}),
    ("inspect-nowhere", ["inspect", "nowhere"], "nowhere does not exist", {}),
    ("inspect-no-recordings", ["inspect", "thesis"], "no .trc, .mot, .sto or .c3d file in thesis", {}),
]


@pytest.mark.parametrize("argv, expect, env", [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_cli_bad_input_is_one_line_and_touches_nothing(work, capsys, monkeypatch, argv, expect, env):
    if "/proc/grfdist-out" in argv and not Path("/proc/self").exists():
        pytest.skip("needs /proc")
    if "dask" in expect and importlib.util.find_spec("distributed") is None:
        pytest.skip("needs dask.distributed")
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    argv = [a.replace("{cwd}", str(work)) for a in argv]
    before = _snapshot(work)
    rc = main(argv)
    _one_line_error(capsys, rc, expect)
    assert _snapshot(work) == before  # nothing written, nothing deleted, no staging left


def _sweep_out(work, capsys, out="s"):
    assert main(["run", "sweep.yaml", "--out", out, "--quiet"]) == 0, capsys.readouterr().err
    capsys.readouterr()
    return work / out


def test_a_sweep_refuses_a_single_run_folder_and_vice_versa(work, capsys):
    assert main(["run", "small.yaml", "--out", "single", "--quiet"]) == 0
    sweep = _sweep_out(work, capsys)
    before = _snapshot(work)
    _one_line_error(capsys, main(["run", "sweep.yaml", "--out", "single"]),
                    "holds a grfdist single run result, not a sweep")
    _one_line_error(capsys, main(["run", "small.yaml", "--out", str(sweep)]),
                    "holds a grfdist sweep result, not a single run")
    assert _snapshot(work) == before


def test_a_run_keeps_files_the_user_put_into_its_folder(work, capsys):
    assert main(["run", "small.yaml", "--out", "r", "--quiet"]) == 0
    (work / "r" / "notes.txt").write_text("mine")
    before = _snapshot(work)
    _one_line_error(capsys, main(["run", "small.yaml", "--out", "r"]), "holds 'notes.txt', which grfdist did not write")
    assert _snapshot(work) == before


def test_a_broken_point_of_a_sweep_is_one_line(work, capsys):
    sweep = _sweep_out(work, capsys)
    point = sorted((sweep / "points").iterdir())[0]
    (point / "summary.csv").write_text("")  # an emptied point summary: its checksum differs, recomputed
    assert main(["run", "sweep.yaml", "--out", "s", "--quiet"]) == 0
    assert "solved" in (point / "summary.csv").read_text()
    manifest = json.loads((point / "manifest.json").read_text())
    del manifest["sha256"]  # a point of an earlier grfdist, without checksums
    (point / "manifest.json").write_text(json.dumps(manifest))
    (point / "summary.csv").write_text("")
    before = _snapshot(work)
    _one_line_error(capsys, main(["run", "sweep.yaml", "--out", "s"]), "unreadable point summary")
    assert _snapshot(work) == before
    (point / "manifest.json").unlink()  # no completion marker: foreign files, never replaced
    before = _snapshot(work)
    _one_line_error(capsys, main(["run", "sweep.yaml", "--out", "s"]), "holds files that are not a grfdist result")
    assert _snapshot(work) == before


def test_rerun_replaces_own_result_empty_folders_are_used_and_home_is_expanded(work, capsys, monkeypatch):
    assert main(["run", "small.yaml", "--out", "r", "--quiet"]) == 0
    first = (work / "r" / "manifest.json").read_text()
    assert main(["run", "small.yaml", "--out", "r", "--quiet", "--set", "robot.mass=5"]) == 0
    assert (work / "r" / "manifest.json").read_text() != first
    (work / "empty").mkdir()
    assert main(["run", "small.yaml", "--out", "empty", "--quiet"]) == 0
    assert (work / "empty" / "manifest.json").is_file()
    monkeypatch.setenv("HOME", str(work / "home"))
    assert main(["run", "small.yaml", "--quiet", "--set", "output.dir=~/res"]) == 0
    assert (work / "home" / "res" / "summary.csv").is_file()
    assert not list(work.rglob("*.partial")) and not list(work.rglob("*.old"))


def test_an_implausible_motion_is_warned_in_the_log_and_the_report(work, capsys, caplog):
    argv = ["run", "small.yaml", "--out", "far", "--quiet", "--set", "motion.plan.n_steps=3",
            "--set", "motion.plan.step_length=10"]
    assert main(argv) == 0
    report = (work / "far" / "report.md").read_text()
    assert "## Warnings" in report
    assert "horizontal demand reaches" in report and "body weights" in report
    assert "step_length 10 m is longer than the leg" in report
    assert any("implausible motion" in r.getMessage() for r in caplog.records)
    assert main(["run", "small.yaml", "--out", "near", "--quiet"]) == 0
    assert "## Warnings" not in (work / "near" / "report.md").read_text()


def test_keyboard_interrupt_while_writing_leaves_no_staging(work, capsys, monkeypatch):
    def interrupted(*_args, **_kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr("grfdist.experiment.run_writer.config_yaml", interrupted)
    before = _snapshot(work)
    assert main(["run", "small.yaml", "--out", "r"]) == 130
    assert capsys.readouterr().err.strip() == "grfdist: interrupted"
    assert _snapshot(work) == before


def test_stale_staging_of_dead_processes_is_removed(work, capsys):
    from grfdist.experiment.output import _host
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    stale = work / f".r.grfdist-{_host()}-{dead}-abcd.partial"
    (stale / "figures").mkdir(parents=True)
    alive = work / f".r.grfdist-{_host()}-{os.getpid()}-beef.partial"
    alive.mkdir()
    foreign = work / ".r.something.partial"
    foreign.mkdir()
    assert main(["run", "small.yaml", "--out", "r", "--quiet"]) == 0
    assert not stale.exists() and alive.exists() and foreign.exists()


# ---------------------------------------------------------------------------- library
T = 3
GOOD = dict(mass=4.0, com=np.tile([0.0, 0.0, 0.25], (T, 1)), com_acc=np.zeros((T, 3)),
            contact_positions=np.tile([[0.0, 0.04, 0.0], [0.0, -0.04, 0.0]], (T, 1, 1)),
            support=np.ones((T, 2), bool), half_length=0.05, half_width=0.03, friction=0.6)
WRENCH = dict(force=[[0.0, 0.0, 40.0]] * T, moment=[[0.0, 0.0, 0.0]] * T,
              contact_positions=GOOD["contact_positions"], support=GOOD["support"],
              half_length=0.05, half_width=0.03, friction=0.6)
PROBLEM = Problem.from_arrays(**GOOD)
TINY = {"name": "t", "motion": {"source": "generator", "plan": {"n_steps": 1}, "dt": 0.01},
        "strategies": [{"name": "pseudo_inverse"}], "output": {"figures": False, "samples": False}}

LIBRARY_CASES = [
    ("arrays-com-text", lambda: Problem.from_arrays(**{**GOOD, "com": "abc"}), ProblemError, "com must be numbers"),
    ("arrays-com-ragged", lambda: Problem.from_arrays(**{**GOOD, "com": [[0, 0, 1], [0, 0]]}), ProblemError, "com must be numbers with shape (T, 3): the input is ragged"),
    ("arrays-com-strings", lambda: Problem.from_arrays(**{**GOOD, "com": [["a", "b", "c"]] * T}), ProblemError, "com must be real numbers"),
    ("arrays-com-none", lambda: Problem.from_arrays(**{**GOOD, "com": None}), ProblemError, "com is missing"),
    ("arrays-com-acc-dict", lambda: Problem.from_arrays(**{**GOOD, "com_acc": {"x": 1}}), ProblemError, "com_acc must be numbers"),
    ("arrays-com-acc-shape", lambda: Problem.from_arrays(**{**GOOD, "com_acc": np.zeros((T, 2))}), ProblemError, "com_acc must have shape (T, 3)"),
    ("arrays-mass-text", lambda: Problem.from_arrays(**{**GOOD, "mass": "heavy"}), ProblemError, "mass must be a number in kg"),
    ("arrays-mass-negative", lambda: Problem.from_arrays(**{**GOOD, "mass": -1}), ProblemError, "mass must be positive"),
    ("arrays-gravity-text", lambda: Problem.from_arrays(**{**GOOD, "gravity": "g"}), ProblemError, "gravity must be a number"),
    ("arrays-support-ragged", lambda: Problem.from_arrays(**{**GOOD, "support": [[1, 1], [1], [1, 1]]}), ProblemError, "support must be booleans with shape (T, N)"),
    ("arrays-support-text", lambda: Problem.from_arrays(**{**GOOD, "support": [["y", "n"]] * T}), ProblemError, "support must be boolean"),
    ("arrays-support-none", lambda: Problem.from_arrays(**{**GOOD, "support": None}), ProblemError, "support must have shape (T, N)"),
    ("arrays-half-length-text", lambda: Problem.from_arrays(**{**GOOD, "half_length": "wide"}), ProblemError, "half_length must be numbers"),
    ("arrays-half-length-count", lambda: Problem.from_arrays(**{**GOOD, "half_length": [1, 2, 3]}), ProblemError, "half_length must have shape (N,)"),
    ("arrays-friction-nan", lambda: Problem.from_arrays(**{**GOOD, "friction": float("nan")}), ProblemError, "friction has a non-finite value at index (0,)"),
    ("arrays-names-int", lambda: Problem.from_arrays(**{**GOOD, "names": 5}), ProblemError, "names must be a sequence"),
    ("arrays-names-text", lambda: Problem.from_arrays(**{**GOOD, "names": "LR"}), ProblemError, "names must be a sequence"),
    ("arrays-yaw-ragged", lambda: Problem.from_arrays(**{**GOOD, "contact_yaw": [[0, 0], [0], [0, 0]]}), ProblemError, "contact_yaw must be numbers"),
    ("arrays-ankle-text", lambda: Problem.from_arrays(**{**GOOD, "ankle_offset": "x"}), ProblemError, "ankle_offset must be numbers"),
    ("arrays-time-text", lambda: Problem.from_arrays(**{**GOOD, "time": ["a", "b", "c"]}), ProblemError, "time must be real numbers"),
    ("arrays-positions-complex", lambda: Problem.from_arrays(**{**GOOD, "contact_positions": GOOD["contact_positions"] + 1j}), ProblemError, "got complex"),
    ("arrays-com-overflow", lambda: Problem.from_arrays(**{**GOOD, "com": [[10 ** 400, 0, 0]] * T}), ProblemError, "com must be numbers"),
    ("wrench-force-ragged", lambda: Problem.from_wrench(**{**WRENCH, "force": [[0, 0, 40], [0, 0]]}), ProblemError, "force must be numbers with shape (T, 3): the input is ragged"),
    ("wrench-moment-text", lambda: Problem.from_wrench(**{**WRENCH, "moment": [["x", 0, 0]] * T}), ProblemError, "moment must be"),
    ("wrench-mass-text", lambda: Problem.from_wrench(**{**WRENCH, "mass": "x"}), ProblemError, "mass must be a number in kg or None"),
    ("wrench-force-empty", lambda: Problem.from_wrench(**{**WRENCH, "force": []}), ProblemError, "T >= 1"),
    ("wrench-positions-text", lambda: Problem.from_wrench(**{**WRENCH, "contact_positions": "here"}), ProblemError, "contact_positions must be numbers"),
    ("solve-dict", lambda: solve({"force": 1}, "pseudo_inverse"), ProblemError, "solve() needs a grfdist Problem"),
    ("solve-none", lambda: solve(None, "pseudo_inverse"), ProblemError, "got NoneType"),
    ("solve-strategy-int", lambda: solve(PROBLEM, 42), StrategyError, "a strategy name must be a string"),
    ("solve-strategy-list", lambda: solve(PROBLEM, ["min_norm"]), StrategyError, "a strategy name must be a string"),
    ("solve-unknown-param", lambda: solve(PROBLEM, "pseudo_inverse", foo=1), StrategyError, "has no parameter 'foo'"),
    ("get-strategy-none", lambda: get_strategy(None), StrategyError, "a strategy name must be a string"),
    ("get-strategy-unknown", lambda: get_strategy("nope"), StrategyError, "unknown strategy 'nope'"),
    ("get-strategy-param-type", lambda: get_strategy("min_friction", force_weight="abc"), StrategyError, "force_weight"),
    ("get-strategy-solver-type", lambda: solve(PROBLEM, "min_norm", solver=3), StrategyError, "solver"),
    ("run-config-int", lambda: run_experiment(42), ConfigError, "config must be a YAML path, a mapping or an ExperimentConfig"),
    ("run-config-list", lambda: run_experiment([TINY]), ConfigError, "got list"),
    ("run-overrides-string", lambda: run_experiment(TINY, overrides="robot.mass=5", write=False), ConfigError, "overrides must be a list"),
    ("run-out-dir-int", lambda: run_experiment(TINY, out_dir=5), RunError, "output folder must be a path"),
    ("run-out-dir-dot", lambda: run_experiment(TINY, out_dir="."), RunError, "cannot be result folders"),
    ("run-no-motion", lambda: run_experiment({"name": "t"}, write=False), ConfigError, "give exactly one of 'motion'"),
    ("run-nonstring-keys", lambda: run_experiment({1: 2}, write=False), ConfigError, "Keys should be strings"),
    ("run-strategies-int", lambda: run_experiment({**TINY, "strategies": 5}, write=False), ConfigError, "strategies: Input should be a valid list"),
    ("run-dask-address-int", lambda: run_experiment(TINY, dask_address=5, write=False), ConfigError, "dask_address must be a string"),
    # numbers that are not numbers
    ("arrays-mass-bool", lambda: Problem.from_arrays(**{**GOOD, "mass": True}), ProblemError, "mass must be a number in kg, got True"),
    ("arrays-mass-text-number", lambda: Problem.from_arrays(**{**GOOD, "mass": "60"}), ProblemError, "mass must be a number in kg, got '60'"),
    ("wrench-mass-bool", lambda: Problem.from_wrench(**{**WRENCH, "mass": True}), ProblemError, "mass must be a number in kg or None, got True"),
    ("arrays-gravity-bool", lambda: Problem.from_arrays(**{**GOOD, "gravity": True}), ProblemError, "gravity must be a number in m/s^2, got True"),
    ("arrays-com-bool", lambda: Problem.from_arrays(**{**GOOD, "com": np.ones((T, 3), bool)}), ProblemError, "com must be real numbers with shape (T, 3), got booleans"),
    ("arrays-friction-bool", lambda: Problem.from_arrays(**{**GOOD, "friction": True}), ProblemError, "friction must be real numbers"),
    ("arrays-names-none", lambda: Problem.from_arrays(**{**GOOD, "names": [None, "R"]}), ProblemError, "names must be 2 distinct non-empty strings, got None"),
    ("arrays-names-empty", lambda: Problem.from_arrays(**{**GOOD, "names": ["", "R"]}), ProblemError, "non-empty strings, got ''"),
    ("arrays-names-numbers", lambda: Problem.from_arrays(**{**GOOD, "names": [1, 2]}), ProblemError, "non-empty strings, got 1"),
    ("arrays-ankle-below-sole", lambda: Problem.from_arrays(**{**GOOD, "ankle_offset": [[0.0, 0.0, -0.04]] * 2}), ProblemError, "ankle_offset of contact 0: height -0.04 m is below the sole surface"),
    ("arrays-ankle-above-com", lambda: Problem.from_arrays(**{**GOOD, "ankle_offset": [[0.0, 0.0, 0.04], [0.0, 0.0, 0.4]]}), ProblemError, "ankle_offset of contact 1 at sample 0: the ankle (0.4 m above the sole) is 0.15 m beyond the CoM"),
    ("select-out-of-range", lambda: PROBLEM.select(10), ProblemError, "select: [10] does not index the 3 samples"),
    ("select-text", lambda: PROBLEM.select("a"), ProblemError, "select: 'a' does not index"),
    ("select-lone-boolean", lambda: PROBLEM.select(True), ProblemError, "select: True does not pick samples along the time axis"),
    ("select-two-dimensional", lambda: PROBLEM.select(np.zeros((2, 2), int)), ProblemError, "does not pick samples along the time axis"),
    ("select-short-mask", lambda: PROBLEM.select(np.array([True])), ProblemError, "does not index the 3 samples"),
    ("distributor-contacts-bool", lambda: Distributor("pseudo_inverse", mass=4.0, half_length=0.05, half_width=0.03, friction=0.6, n_contacts=True), DistributorError, "n_contacts must be a positive integer, got True"),
    ("distributor-com-below-soles", lambda: Distributor("min_norm", mass=4.0, half_length=0.05, half_width=0.03, friction=0.6, n_contacts=2).step(
        -GOOD["com"][0], GOOD["com_acc"][0], GOOD["contact_positions"][0], GOOD["support"][0]),
     DistributorError, "contact 0: the sole normal (0, 0, 1) points away from the body (the CoM is 0.25 m behind"),
    ("distributor-reflection", lambda: Distributor("pseudo_inverse", mass=4.0, half_length=0.05, half_width=0.03, friction=0.6, n_contacts=2).step(
        GOOD["com"][0], GOOD["com_acc"][0], GOOD["contact_positions"][0], GOOD["support"][0], contact_rotation=np.tile(np.diag([1.0, 1.0, -1.0]), (2, 1, 1))),
     DistributorError, "contact 0 is not a rotation: its determinant is -1, not +1 (a reflection)"),
    # parameters out of their range
    ("zt-min-share-zero", lambda: get_strategy("zielinska_trojnacki", min_share=0.0), StrategyError, "min_share is a fraction of F_z in (0, 0.5), got 0.0"),
    ("zt-min-share-half", lambda: get_strategy("zielinska_trojnacki", min_share=0.5), StrategyError, "min_share is a fraction of F_z in (0, 0.5)"),
    ("zt-lateral-negative", lambda: get_strategy("zielinska_trojnacki", min_lateral_separation=-1.0), StrategyError, "min_lateral_separation must be >= 0 m"),
    ("rocker-separation-negative", lambda: get_strategy("rocker_lever", min_separation=-1.0), StrategyError, "min_separation must be >= 0 m"),
    ("anchored-separation-negative", lambda: get_strategy("rocker_anchored", min_separation=-1.0), StrategyError, "min_separation must be >= 0 m"),
    ("min-norm-weight-huge", lambda: get_strategy("min_norm", moment_weight=1e20), StrategyError, "min_norm moment_weight must be > 0 and at most 1e+09, got 1e+20"),
    ("min-friction-weight-huge", lambda: get_strategy("min_friction", force_weight=1e20), StrategyError, "min_friction force_weight must be > 0 and at most 1e+09"),
    ("pinv-weight-huge", lambda: get_strategy("pseudo_inverse", moment_weight=1e20), StrategyError, "pseudo_inverse moment_weight must be > 0"),
    ("cop-in-foot-weight-huge", lambda: get_strategy("cop_in_foot", ankle_torque_weight=1e20), StrategyError, "cop_in_foot ankle_torque_weight must be >= 0 and at most 1e+09"),
    ("cop-in-foot-net-weight-huge", lambda: get_strategy("cop_in_foot", net_wrench_weight=1e20), StrategyError, "net_wrench_weight must be > 0 and at most"),
    ("min-friction-tolerance-huge", lambda: get_strategy("min_friction", bisection_tol=1.0), StrategyError, "bisection_tol is a tolerance on the friction coefficient in (0, 0.01]"),
    ("residual-of-another-problem", lambda: equilibrium_residual(PROBLEM, solve(Problem.from_arrays(**{**GOOD, "com": GOOD["com"][:2], "com_acc": GOOD["com_acc"][:2], "contact_positions": GOOD["contact_positions"][:2], "support": GOOD["support"][:2]}), "pseudo_inverse")), ProblemError, "equilibrium_residual(): the solution's forces have shape (2, 2, 3), the problem's (T, N, 3) is (3, 2, 3)"),
    ("residual-none", lambda: equilibrium_residual(None, solve(PROBLEM, "pseudo_inverse")), ProblemError, "equilibrium_residual() needs a grfdist Problem, got NoneType"),
    ("residual-no-solution", lambda: centroidal_residual(PROBLEM, {"forces": 1}), ProblemError, "centroidal_residual() needs a grfdist Solution"),
    ("cop-margin-beyond-sole", lambda: solve(PROBLEM, "cop_in_foot", cop_margin=1.0), StrategyError, "cop_margin 1 m leaves no sole of contact 'L' (half sizes 0.05 x 0.03 m)"),
]


@pytest.mark.parametrize("call, error, expect", [c[1:] for c in LIBRARY_CASES], ids=[c[0] for c in LIBRARY_CASES])
def test_library_bad_input_raises_the_projects_error(call, error, expect, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(error) as info:
        call()
    message = str(info.value)
    assert expect in message and "\n" not in message
    assert list(tmp_path.iterdir()) == []


def test_at_least_sixty_distinct_cases():
    ids = [c[0] for c in CLI_CASES] + [c[0] for c in LIBRARY_CASES]
    assert len(set(ids)) == len(ids) >= 60


# ---------------------------------------------------------------------------- sweep workers
SLOW_SWEEP = """\
name: slow
motion:
  source: generator
  plan: {n_steps: 30}
  dt: 0.002
strategies: all
output: {figures: false, samples: false}
sweep:
  jobs: 2
  grid:
    motion.plan.step_length: [0.02, 0.03, 0.04, 0.05, 0.06, 0.07]
"""


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL], ids=["TERM", "INT", "KILL"])
def test_sweep_workers_die_with_their_parent(tmp_path, sig):
    (tmp_path / "slow.yaml").write_text(SLOW_SWEEP)
    src = Path(__file__).resolve().parents[1] / "src"
    env = dict(os.environ, PYTHONPATH=f"{src}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    # Ctrl-C reaches a foreground run whose SIGINT is at its default; a process started
    # with SIGINT ignored (a background job, or a test runner's worker that ignores it)
    # keeps ignoring it, as POSIX and Python want, so the run is started with the default
    proc = subprocess.Popen([sys.executable, "-m", "grfdist", "run", "slow.yaml", "--out", "s", "--quiet"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = _children(proc.pid)
        assert proc.poll() is None, proc.communicate()
    assert len(workers) >= 2, "the sweep did not start its pool"
    time.sleep(0.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode != 0
    assert "Traceback" not in err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), "orphaned sweep workers"
    # the workers removed their staging folders (SIGKILL: on their parent's death signal)
    assert not list(tmp_path.rglob("*.partial"))
