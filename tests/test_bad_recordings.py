"""Inputs that are each well formed but do not fit together: concurrent runs into one
result folder, repeated sweep points, edited results, plug-ins that exit, recordings that
contradict their settings, each other or themselves.

Each case must end in one clean line on stderr (``grfdist: error: ...``) and a non-zero
exit, or in a run that succeeds and states the problem; never a traceback, an internal
error, a silent result or a changed file of the user's."""

from __future__ import annotations

import hashlib
import os
import socket
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import grfdist
from grfdist.cli import main

SMALL = """\
name: small
motion:
  source: generator
  plan: {n_steps: 1, initial_standing: 0.2, final_standing: 0.2}
  dt: 0.01
strategies:
  - name: pseudo_inverse
output: {figures: false, samples: false}
"""

SWEEP = SMALL + "sweep:\n  grid:\n    motion.plan.step_length: [0.03, 0.05]\n"

HOST = re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname()) or "host"
SOURCE = str(Path(grfdist.__file__).resolve().parents[1])


def _snapshot(root: Path) -> dict[str, str]:
    return {p.relative_to(root).as_posix(): "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*"))}


def _one_line_error(capsys, rc, expect):
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc not in (0, None, 3), (out, err)
    assert "Traceback" not in err and "internal error" not in err, err
    assert len(lines) == 1 and lines[0].startswith("grfdist: error: "), err
    assert expect in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "small.yaml").write_text(SMALL)
    (tmp_path / "sweep.yaml").write_text(SWEEP)
    return tmp_path


# ---------------------------------------------------------------------------- output
OUTPUT_CASES = [
    ("grid-repeated-value-check", ["check", "sweep.yaml", "--set", "sweep.grid={motion.plan.step_length: [0.03, 0.03, 0.05]}"],
     "grid key 'motion.plan.step_length' repeats the value(s) 0.03"),
    ("grid-repeated-value-run", ["run", "sweep.yaml", "--out", "o", "--set", "sweep.grid={motion.plan.step_length: [0.05, 0.05]}"],
     "repeats the value(s) 0.05"),
    ("grid-repeated-list-value", ["check", "sweep.yaml", "--set", "sweep.grid={contacts.friction: [0.5, 0.50]}"],
     "repeats the value(s) 0.5"),
    ("points-repeat-grid", ["check", "sweep.yaml", "--set", "sweep.points=[{motion.plan.step_length: 0.03}]"],
     "is the same run as sweep point motion.plan.step_length=0.03"),
    ("points-repeat-each-other", ["check", "small.yaml", "--set", "sweep.points=[{robot.mass: 40}, {robot.mass: 40.0}]"],
     "sweep point robot.mass=40.0 is the same run as sweep point robot.mass=40"),
    ("points-repeat-the-default", ["run", "small.yaml", "--out", "o", "--set", "sweep.points=[{motion.dt: 0.01}, {}]"],
     "is the same run as"),
    ("held-by-live-run", ["run", "small.yaml", "--out", "o"], f"output folder o: in use by another grfdist run (host {HOST}, pid 1)"),
    ("sweep-held-by-live-run", ["run", "sweep.yaml", "--out", "o"], f"(host {HOST}, pid 1)"),
]


@pytest.mark.parametrize("argv, expect", [c[1:] for c in OUTPUT_CASES], ids=[c[0] for c in OUTPUT_CASES])
def test_output_case_is_one_line_and_touches_nothing(work, capsys, argv, expect):
    if "pid 1)" in expect:
        (work / ".o.grfdist.lock").write_text(f"{HOST} 1\n")  # pid 1 always runs
    before = _snapshot(work)
    _one_line_error(capsys, main(argv), expect)
    assert _snapshot(work) == before


def test_a_stale_lock_of_a_dead_process_is_taken_over(work, capsys):
    (work / ".o.grfdist.lock").write_text(f"{HOST} {2**22 + 12345}\n")
    assert main(["run", "small.yaml", "--out", "o", "--quiet"]) == 0, capsys.readouterr().err
    assert (work / "o" / "summary.csv").is_file() and not (work / ".o.grfdist.lock").exists()


def test_concurrent_runs_into_one_folder_one_wins_the_others_are_refused(work):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SOURCE, os.environ.get("PYTHONPATH", "")]))
    runs = [subprocess.Popen([sys.executable, "-m", "grfdist", "run", "sweep.yaml", "--out", "o", "--quiet"],
                             cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for _ in range(3)]
    done = [(r.wait(timeout=300), r.stderr.read()) for r in runs]
    ok = [d for d in done if d[0] == 0]
    refused = [d for d in done if d[0] != 0]
    assert ok, done
    for rc, err in refused:
        assert rc == 1 and len(err.strip().splitlines()) == 1 and "in use by another grfdist run" in err, err
    assert not list(work.glob(".*lock")) and not list(work.glob(".*partial"))


def test_resume_recomputes_a_point_whose_files_were_edited(work, capsys, caplog):
    assert main(["run", "sweep.yaml", "--out", "s", "--quiet"]) == 0
    point = sorted((work / "s" / "points").iterdir())[0]
    original = (point / "summary.csv").read_text()
    (point / "summary.csv").write_text(original.replace("solved", "edited"))
    assert main(["run", "sweep.yaml", "--out", "s", "--quiet"]) == 0
    assert "edited" not in (point / "summary.csv").read_text() and "solved" in original
    assert "differ from the checksums of its manifest" in caplog.text
    assert "edited" not in (work / "s" / "summary.csv").read_text()


@pytest.mark.parametrize("raised", ["SystemExit(0)", "SystemExit('bye')", "BaseException()"])
def test_a_plugin_that_exits_is_one_failed_strategy(work, raised):
    script = textwrap.dedent(f"""
        import sys, grfdist
        from grfdist.cli import main

        @grfdist.register
        class Quit(grfdist.Strategy):
            name = "quit_test_only"

            def _solve(self, problem):
                raise {raised}

        sys.exit(main(["run", "small.yaml", "--out", "q", "--quiet", "--set",
                       "strategies=[{{name: pseudo_inverse}}, {{name: quit_test_only}}]"]))
    """)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SOURCE, os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-c", script], cwd=work, env=env, capture_output=True,
                          text=True, timeout=300)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 1 and len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith("grfdist: error: strategy 'quit_test_only' failed: ")
    assert (work / "q" / "summary.csv").is_file()


# ---------------------------------------------------------------------------- recorded data
TRIAL = "2014001_C4_05"
DATA = Path("/work/shared/gait/schreiber2019")

REC = f"""\
name: rec
data:
  dir: lab
  trials:
    - s1/{TRIAL}.trc
strategies: [{{name: rocker_lever}}]
output: {{figures: false, samples: false}}
"""


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """One shared trial copied once per module (``lab/s1``), a subject ``007`` and a
    mass table; cases copy this folder and change the copy."""
    from recorded_files import SHARED
    if SHARED is None:
        pytest.skip("needs the shared gait data")
    root = tmp_path_factory.mktemp("lab")
    for sub in ("s1", "007"):
        (root / sub).mkdir()
        for suffix in (".trc", "_grf.mot", "_grf.xml"):
            src = SHARED / TRIAL.split("_")[0] / f"{TRIAL}{suffix}"
            (root / sub / src.name).write_bytes(src.read_bytes())
    (root / "anthropometrics.csv").write_text("subjectID,mass\ns1,71.4\n007,71.4\n")
    return root


@pytest.fixture
def rec(tmp_path, monkeypatch, lab):
    import shutil
    monkeypatch.chdir(tmp_path)
    shutil.copytree(lab, tmp_path / "lab", symlinks=True)
    (tmp_path / "rec.yaml").write_text(REC)
    return tmp_path


def _write(path: str, text: str):
    def setup(root: Path):
        (root / path).parent.mkdir(parents=True, exist_ok=True)
        (root / path).write_text(text)
    return setup


# (case id, argv, expected part of the message, setup of the copy or None)
CONFIG_CASES = [
    ("trial-listed-twice", ["check", "rec.yaml", "--set", f"data.trials=[s1/{TRIAL}.trc, ./s1/{TRIAL}.trc]"],
     "is listed twice (also trial 0)", None),
    ("trial-twice-path-and-mapping", ["check", "rec.yaml", "--set", f"data.trials=[s1/{TRIAL}.trc, {{markers: s1/{TRIAL}.trc}}]"],
     "is listed twice", None),
    ("trial-twice-absolute", ["run", "rec.yaml", "--out", "o", "--set", f"data.trials=[s1/{TRIAL}.trc, '{{cwd}}/lab/s1/{TRIAL}.trc']"],
     "is listed twice (data.trials 0 and 1)", None),
    ("trial-mapping-typo", ["check", "rec.yaml", "--set", f"data.trials=[{{markers: s1/{TRIAL}.trc, mas: 70}}]"],
     "unknown key 'data.trials.0.mas'; did you mean 'mass'?", None),
    ("trial-mapping-typo-markers", ["check", "rec.yaml", "--set", f"data.trials=[{{marker: s1/{TRIAL}.trc}}]"],
     "did you mean 'markers'?", None),
    ("trial-mapping-nan-mass", ["check", "rec.yaml", "--set", f"data.trials=[{{markers: s1/{TRIAL}.trc, mass: .nan}}]"],
     "data.trials.0.mass: Input should be a finite number", None),
    ("trial-mapping-inf-mass", ["check", "rec.yaml", "--set", f"data.trials=[{{markers: s1/{TRIAL}.trc, mass: .inf}}]"],
     "data.trials.0.mass", None),
    ("trial-mapping-no-markers", ["check", "rec.yaml", "--set", "data.trials=[{mass: 70}]"],
     "missing key 'data.trials.0.markers'", None),
    ("trial-entry-number", ["check", "rec.yaml", "--set", "data.trials=[5]"],
     "data.trials.0: Input should be a valid string (got 5)", None),
    ("data-mass-nan", ["check", "rec.yaml", "--set", "data.mass=.nan"], "data.mass: Input should be a finite number", None),
    ("data-masses-inf", ["check", "rec.yaml", "--set", "data.masses={s1: .inf}"], "data.masses.s1", None),
    ("masses-key-typo", ["run", "rec.yaml", "--out", "o", "--set", "data.masses={s2: 70}"],
     "data.masses.s2: no trial of subject 's2'; did you mean 's1'?", None),
    ("masses-key-zeros-dropped", ["run", "rec.yaml", "--out", "o", "--set", "data.masses={'7': 70}"],
     "data.masses.7: no trial of subject '7'", None),
    ("anthropometrics-two-masses", ["run", "rec.yaml", "--out", "o"], "subject s1 has two masses, 71.4 and 80 kg",
     _write("lab/anthropometrics.csv", "subjectID,mass\ns1,71.4\ns1,80\n")),
    ("anthropometrics-two-files", ["run", "rec.yaml", "--out", "o"], "subject s1 has two masses",
     _write("lab/more/anthropometrics.csv", "subjectID;mass\ns1;65\n")),
    ("anthropometrics-binary", ["run", "rec.yaml", "--out", "o", "--set", "data.anthropometrics={file: bad.csv}"],
     "bad.csv", _write("lab/bad.csv", "\x00\x01\x02")),
    ("settings-feet-list", ["check", "rec.yaml", "--set", "data.settings.feet=[L, R]"], "data.settings.feet: Input should be a valid dictionary", None),
    ("settings-cutoff-text", ["check", "rec.yaml", "--set", "data.settings.marker_cutoff=abc"], "data.settings.marker_cutoff: Input should be a valid number", None),
    ("settings-gap-text", ["check", "rec.yaml", "--set", "data.settings.max_marker_gap=abc"], "data.settings.max_marker_gap: Input should be a valid number", None),
]


@pytest.mark.parametrize("argv, expect, setup", [c[1:] for c in CONFIG_CASES], ids=[c[0] for c in CONFIG_CASES])
def test_config_case_is_one_line_and_touches_nothing(rec, capsys, argv, expect, setup):
    if setup is not None:
        setup(rec)
    argv = [a.replace("{cwd}", str(rec)) for a in argv]
    before = _snapshot(rec)
    _one_line_error(capsys, main(argv), expect)
    assert _snapshot(rec) == before


def test_subject_ids_stay_text(rec, capsys):
    """``007`` (a folder, the table, a data.masses key, a trial's subject) stays ``007``."""
    (rec / "lab" / "anthropometrics.csv").write_text("subjectID,mass\n007,71.4\n7,20\n")
    assert main(["run", "rec.yaml", "--out", "o", "--quiet", "--set", f"data.trials=[007/{TRIAL}.trc]"]) == 0, \
        capsys.readouterr().err
    assert main(["run", "rec.yaml", "--out", "o", "--quiet", "--set", "data.masses={007: 71.4}",
                 "--set", f"data.trials=[{{markers: s1/{TRIAL}.trc, subject: 007}}]"]) == 0, capsys.readouterr().err
