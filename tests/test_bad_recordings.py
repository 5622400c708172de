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
from tiny_configs import SMALL


SWEEP = SMALL + "sweep:\n  grid:\n    motion.plan.step_length: [0.03, 0.05]\n"

HOST = re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname()) or "host"
SOURCE = str(Path(grfdist.__file__).resolve().parents[1])


def _snapshot(root: Path) -> dict[str, str]:
    return {p.relative_to(root).as_posix(): "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*"))}


def _one_line_error(capsys, rc, expect):
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert rc == 2, (rc, out, err)  # bad input: exit status 2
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
    ("opensim-motion-contact-without-body", ["run", "small.yaml", "--out", "o", "--set", "output.opensim=true",
                                             "--set", "output.opensim_bodies={L: calcn_l}"],
     "output.opensim_bodies has no body for contact(s) ['R'] of the motion"),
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
        assert rc == 2 and len(err.strip().splitlines()) == 1 and "in use by another grfdist run" in err, err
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
    ("anthropometrics-column-twice", ["run", "rec.yaml", "--out", "o"], "anthropometrics.csv: column(s) ['mass'] appear twice",
     _write("lab/anthropometrics.csv", "subjectID,mass,mass\ns1,71.4,80\n")),
    ("anthropometrics-mass-infinite", ["run", "rec.yaml", "--out", "o"], "mass '1e309' of subject s1 is not a positive finite number of kg",
     _write("lab/anthropometrics.csv", "subjectID,mass\ns1,1e309\n")),
    ("anthropometrics-mass-nan", ["check", "rec.yaml"], "mass 'nan' of subject s1 is not a positive finite",
     _write("lab/anthropometrics.csv", "subjectID,mass\ns1,nan\n")),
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


def test_a_gait_data_variable_that_is_not_a_folder_is_named(rec, capsys, monkeypatch):
    monkeypatch.setenv("GRFDIST_GAIT_DATA", str(rec / "nowhere"))
    _one_line_error(capsys, main(["check", "rec.yaml", "--set", "data.dir=null"]),
                    f"$GRFDIST_GAIT_DATA is '{rec / 'nowhere'}', not a folder")


def test_subject_ids_stay_text(rec, capsys):
    """``007`` (a folder, the table, a data.masses key, a trial's subject) stays ``007``."""
    (rec / "lab" / "anthropometrics.csv").write_text("subjectID,mass\n007,71.4\n7,20\n")
    assert main(["run", "rec.yaml", "--out", "o", "--quiet", "--set", f"data.trials=[007/{TRIAL}.trc]"]) == 0, \
        capsys.readouterr().err
    assert main(["run", "rec.yaml", "--out", "o", "--quiet", "--set", "data.masses={007: 71.4}",
                 "--set", f"data.trials=[{{markers: s1/{TRIAL}.trc, subject: 007}}]"]) == 0, capsys.readouterr().err


# ---------------------------------------------------------------------------- recordings
PLATES = "[{{force: ground_force_1_v, point: ground_force_1_p, torque: ground_force_1_m, foot: {a}}}, " \
         "{{force: ground_force_2_v, point: ground_force_2_p, torque: ground_force_2_m, foot: {b}}}]"
FEET_SWAPPED = ("{L: {heel: R_FCC, first_met: R_FM1, second_met: R_FM2, fifth_met: R_FM5, lateral_malleolus: R_FAL}, "
                "R: {heel: L_FCC, first_met: L_FM1, second_met: L_FM2, fifth_met: L_FM5, lateral_malleolus: L_FAL}}")
FEET_SAME = ("{L: {heel: L_FCC, first_met: L_FM1, second_met: L_FM2, fifth_met: L_FM5}, "
             "R: {heel: L_FCC, first_met: L_FM1, second_met: L_FM2, fifth_met: L_FM5}}")
MOT = f"lab/s1/{TRIAL}_grf.mot"
TRC = f"lab/s1/{TRIAL}.trc"


def _edit(path: str, edit):
    def setup(root: Path):
        file = root / path
        file.write_text(edit(file.read_text()))
    return setup


def _mot_cell(value: str, row: int = 650, column: int = 3):
    """The force file with one cell (row after the header, column) replaced."""
    def edit(text):
        lines = text.splitlines()
        start = next(i for i, line in enumerate(lines) if line.strip() == "endheader") + 2
        cells = lines[start + row].split("\t")
        cells[column] = value
        lines[start + row] = "\t".join(cells)
        return "\n".join(lines) + "\n"
    return _edit(MOT, edit)


def _other_trial(root: Path):
    from recorded_files import SHARED
    src = SHARED / "2014007" / "2014007_C4_04_grf.mot"
    (root / "lab" / "s1" / "other_grf.mot").write_bytes(src.read_bytes())
    (root / "lab" / "s1" / "other_grf.xml").write_bytes(src.with_suffix(".xml").read_bytes())
    (root / "lab" / "s1" / f"{TRIAL}_alt.mot").write_bytes(src.read_bytes())
    (root / "lab" / "s1" / f"{TRIAL}_alt.xml").write_bytes(src.with_suffix(".xml").read_bytes())


def _swap_xml(root: Path):
    xml = root / "lab" / "s1" / f"{TRIAL}_grf.xml"
    xml.write_text(xml.read_text().replace("calcn_l", "TMP").replace("calcn_r", "calcn_l").replace("TMP", "calcn_r"))


def _cross_points(text: str) -> str:
    head, sep, body = text.partition("endheader\n")
    labels, _, rows = body.partition("\n")
    labels = labels.replace("ground_force_1_p", "TMP").replace("ground_force_2_p", "ground_force_1_p") \
        .replace("TMP", "ground_force_2_p")
    return head + sep + labels + "\n" + rows


def _trc_cell(value: str, row: int = 60, column: int = 5):
    """The marker file with one cell (data row, column) replaced."""
    def edit(text):
        lines = text.splitlines()
        cells = lines[6 + row].split("\t")
        cells[column] = value
        lines[6 + row] = "\t".join(cells)
        return "\n".join(lines) + "\n"
    return _edit(TRC, edit)


def _trc_rate(rate: str):
    def edit(text):
        lines = text.splitlines()
        lines[2] = "\t".join([rate, rate] + lines[2].split("\t")[2:])
        return "\n".join(lines) + "\n"
    return _edit(TRC, edit)


RUN = ["run", "rec.yaml", "--out", "o"]
RECORDING_CASES = [
    ("plates-feet-swapped-in-settings", RUN + ["--set", "data.settings.plates=" + PLATES.format(a="R", b="L")],
     "the plates' feet are swapped; correct data.settings.plates or the _grf.xml", None),
    ("plates-swapped-in-xml", RUN, "the plates' feet are swapped", _swap_xml),
    ("plates-one-foot-twice", RUN + ["--set", "data.settings.plates=" + PLATES.format(a="L", b="L")],
     "each foot needs a plate", None),
    ("plate-points-crossed", RUN, "its centre of pressure lies", _edit(MOT, _cross_points)),
    ("feet-markers-swapped", RUN + ["--set", "data.settings.feet=" + FEET_SWAPPED],
     "lies to the right of the walking direction", None),
    ("feet-same-markers-check", ["check", "rec.yaml", "--set", "data.settings.feet=" + FEET_SAME],
     "is given to both foot 'L' and foot 'R'; each foot needs its own markers", None),
    ("feet-same-markers-run", RUN + ["--set", "data.settings.feet=" + FEET_SAME], "each foot needs its own markers", None),
    ("forces-of-another-trial", RUN + ["--set", f"data.trials=[{{markers: s1/{TRIAL}.trc, forces: s1/other_grf.mot}}]"],
     "other_grf.mot", _other_trial),
    ("forces-pattern-of-another-trial", RUN + ["--set", "data.forces={stem}_alt.mot"], "_alt.mot", _other_trial),
    ("walking-direction-sideways", RUN + ["--set", "data.settings.walking_direction=+y"],
     "data.settings.walking_direction +y contradicts the pelvis", None),
    ("walking-direction-reversed", RUN + ["--set", "data.settings.walking_direction=-x"],
     "data.settings.walking_direction -x contradicts the pelvis", None),
    ("trc-header-rate-contradicts", RUN, "DataRate 250 Hz contradicts the time column (100 Hz", _trc_rate("250")),
    ("trc-header-rate-2-percent", RUN, "DataRate 102 Hz contradicts", _trc_rate("102")),
    ("force-sample-huge", RUN, "more than 10 body weights", _mot_cell("1e300")),
    ("force-sample-negative-huge", RUN, "more than 10 body weights", _mot_cell("-1e6", column=1)),
    ("force-sample-infinite", RUN, "non-finite value in column 'ground_force_1_vz'", _mot_cell("inf")),
    ("force-sample-nan", RUN, "non-finite value in column 'ground_force_1_vz'", _mot_cell("nan")),
    ("cop-sample-infinite", RUN, "non-finite value in column 'ground_force_1_px'", _mot_cell("inf", column=4)),
    ("mot-time-repeated", RUN, "_grf.mot: line 658: time 0.649 s does not follow 0.649 s (line 657)",
     _mot_cell("0.649", column=0)),
    # files cut at a line boundary (a copy interrupted): their headers' counts say so
    ("mot-cut-at-a-row", RUN, "line 3: the header declares nRows=1561 but the file holds 1000 data rows",
     _edit(MOT, lambda text: "\n".join(text.splitlines()[:7 + 1000]) + "\n")),
    ("mot-rows-beyond-its-header", RUN, "the header declares nRows=99 but the file holds 1561 data rows",
     _edit(MOT, lambda text: text.replace("nRows=1561", "nRows=99"))),
    ("trc-cut-at-a-row", RUN, "line 3: NumFrames is 156 but the file holds 100 frames",
     _edit(TRC, lambda text: "\n".join(text.splitlines()[:6 + 100]) + "\n")),
    ("trc-marker-infinite", RUN, "line 67: marker L_IPS X is infinite: not a position in the lab", _trc_cell("inf")),
    ("trc-marker-far", RUN, "line 67: marker L_IPS X = 1e+300 mm lies beyond 1e+06 m", _trc_cell("1e300")),
    # the configured mass comes before the anthropometrics table (a run with it is checked against the plates)
    ("data-mass-before-table", RUN + ["--set", "data.mass=1e-6"], "more than 10 body weights", None),
]


@pytest.mark.parametrize("argv, expect, setup", [c[1:] for c in RECORDING_CASES], ids=[c[0] for c in RECORDING_CASES])
def test_recording_case_is_one_line_and_touches_nothing(rec, capsys, argv, expect, setup):
    if setup is not None:
        setup(rec)
    before = _snapshot(rec)
    line = _one_line_error(capsys, main(argv), expect)
    assert " inf " not in line and "nan" not in line.lower().replace("non-finite", "")
    assert _snapshot(rec) == before


def test_the_copy_runs_and_a_trial_note_reaches_log_report_and_manifest(rec, capsys, caplog):
    assert main(RUN + ["--quiet", "--set", "data.settings.pelvis_markers=[L_IAS, X_IAS]"]) == 0, capsys.readouterr().err
    note = "pelvis markers ['X_IAS'] (data.settings.pelvis_markers) are not in the file"
    assert note in caplog.text
    assert note in (rec / "o" / "report.md").read_text()
    assert note in (rec / "o" / "manifest.json").read_text().replace('\\"', '"')


# ---------------------------------------------------------------------------- check = run
CHECK_CASES = [
    ("check-masses-key", ["check", "rec.yaml", "--set", "data.masses={s2: 3}"], "data.masses.s2: no trial of subject 's2'", None),
    ("check-no-mass", ["check", "rec.yaml", "--set", "data.anthropometrics={file: a.csv}"],
     "no body mass for subject 's1'", _write("lab/a.csv", "subjectID,mass\nzz,70\n")),
    ("check-mass-null-no-table", ["check", "rec.yaml", "--set", "data.mass=null"], "no body mass for subject 's1'",
     lambda root: (root / "lab" / "anthropometrics.csv").unlink()),
    ("check-anthropometrics-missing", ["check", "rec.yaml", "--set", "data.anthropometrics={file: nope.csv}"],
     "data.anthropometrics.file lab/nope.csv does not exist", None),
    ("check-anthropometrics-two-masses", ["check", "rec.yaml"], "subject s1 has two masses",
     _write("lab/anthropometrics.csv", "subjectID,mass\ns1,71\ns1,72\n")),
    ("check-empty-trials", ["check", "rec.yaml", "--set", "data.trials=[]"], "the trial list is empty", None),
    ("check-no-dir", ["check", "rec.yaml", "--set", "data.dir=nowhere"], "nowhere", None),
    ("check-marker-file-missing", ["check", "rec.yaml", "--set", "data.trials=[s1/none.trc]"], "none.trc does not exist", None),
    ("check-plate-column-missing", ["check", "rec.yaml", "--set", "data.settings.plates="
                                    + PLATES.format(a="L", b="R").replace("ground_force_1_p", "ground_force_1_q")],
     "no column(s) ['ground_force_1_qx'", None),
    ("check-trc-rate", ["check", "rec.yaml"], "DataRate 250 Hz contradicts", _trc_rate("250")),
    ("check-foot-marker-missing", ["check", "rec.yaml", "--set", "data.settings.feet={L: {heel: L_XXX, second_met: L_FM2}, R: {heel: R_FCC, second_met: R_FM2}}"], "L_XXX", None),
    ("opensim-body-empty", ["check", "rec.yaml", "--set", "output.opensim_bodies={L: '', R: calcn_r}"],
     "body name '' (of contact 'L') must be non-empty without spaces", None),
    ("opensim-body-repeated", ["check", "rec.yaml", "--set", "output.opensim_bodies={L: calcn_r, R: calcn_r}"],
     "body 'calcn_r' is given to several contacts", None),
    ("opensim-body-space", ["check", "rec.yaml", "--set", "output.opensim_bodies={L: calcn l, R: calcn_r}"],
     "body name 'calcn l'", None),
    ("opensim-contact-space", ["check", "rec.yaml", "--set", "output.opensim_bodies={left foot: calcn_l, R: calcn_r}"],
     "contact name 'left foot'", None),
    ("opensim-foot-without-body", ["check", "rec.yaml", "--set", "output.opensim=true", "--set", "output.opensim_bodies={L: calcn_l}"],
     "output.opensim_bodies has no body for foot 'R'", None),
]


@pytest.mark.parametrize("argv, expect, setup", [c[1:] for c in CHECK_CASES], ids=[c[0] for c in CHECK_CASES])
def test_check_refuses_what_run_would(rec, capsys, argv, expect, setup):
    if setup is not None:
        setup(rec)
    before = _snapshot(rec)
    _one_line_error(capsys, main(argv), expect)
    assert _snapshot(rec) == before
    if argv[0] == "check":  # and run refuses it as well
        _one_line_error(capsys, main(["run", *argv[1:], "--out", "o"]), "")
        assert _snapshot(rec) == before


def test_check_passes_the_copy(rec, capsys):
    assert main(["check", "rec.yaml"]) == 0, capsys.readouterr().err


# ---------------------------------------------------------------------------- inspect
def _inspect_folder(rec) -> Path:
    folder = rec / "ins"
    folder.mkdir()
    src = rec / "lab" / "s1"
    (folder / "walk01.trc").write_bytes((src / f"{TRIAL}.trc").read_bytes())
    (folder / "forces_1.mot").write_bytes((src / f"{TRIAL}_grf.mot").read_bytes())
    (folder / "forces_1.xml").write_bytes((src / f"{TRIAL}_grf.xml").read_bytes())
    return folder


@pytest.mark.timeout(60) if hasattr(pytest.mark, "timeout") else (lambda f: f)
def test_inspect_skips_fifos_and_devices_and_pairs_by_name(rec, capsys):
    folder = _inspect_folder(rec)
    os.mkfifo(folder / "pipe.trc")
    (folder / "zero.mot").symlink_to("/dev/zero")
    assert main(["inspect", str(folder)]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "skipped" in out and "pipe.trc: not a regular file" in out and "zero.mot: not a regular file" in out
    assert "guess: walk01.trc paired with" in out and "forces: forces_1.mot" in out
    for name in ("pipe.trc", "zero.mot"):
        _one_line_error(capsys, main(["inspect", str(folder / name)]), "inspect reads only regular files")


def test_inspect_suggests_a_config_that_runs_once_the_mass_is_filled_in(rec, capsys):
    folder = _inspect_folder(rec)
    assert main(["inspect", str(folder)]) == 0
    text = capsys.readouterr().out
    config = text[text.index("name: "):]
    assert "mass: null  # body mass [kg]: fill in" in config
    (rec / "s.yaml").write_text(config)
    _one_line_error(capsys, main(["run", "s.yaml", "--out", "o"]), "no body mass for subject")
    (rec / "s.yaml").write_text(config.replace("mass: null", "mass: 71.4")
                                + "strategies: [{name: rocker_lever}]\noutput: {figures: false, samples: false}\n")
    assert main(["run", "s.yaml", "--out", "o", "--quiet"]) == 0, capsys.readouterr().err


def test_inspect_rates_come_from_the_steps(rec, capsys):
    from recorded_files import write_mot
    import numpy as np
    import pandas as pd
    time = np.round(np.arange(600) / 600.0, 4)  # a rounded time column: steps 0.0016 / 0.0017
    table = pd.DataFrame({"time": time, **{f"ground_force_1_{k}{a}": np.zeros(600) for k in "vpm" for a in "xyz"}})
    write_mot(rec / "rounded.mot", table)
    assert main(["inspect", str(rec / "rounded.mot")]) == 0
    assert "forces, 600 Hz" in capsys.readouterr().out


def test_inspect_takes_a_far_second_metatarsal_marker_as_a_toe_tip(rec, capsys):
    from recorded_files import copy_trial
    copy_trial(TRIAL, rec / "toe", drop=("L_FM2", "R_FM2"), toe="FM2")  # toe tips named as second heads
    assert main(["inspect", str(rec / "toe")]) == 0
    out = capsys.readouterr().out
    assert "guess: foot L marker L_FM2 lies" in out and "taken as the toe tip" in out
    assert "toe: L_FM2" in out


def test_at_least_sixty_new_inputs():
    ids = [c[0] for cases in (OUTPUT_CASES, CONFIG_CASES, RECORDING_CASES, CHECK_CASES) for c in cases]
    assert len(set(ids)) == len(ids) >= 60


def test_inspect_says_an_unreadable_marker_file_and_describes_the_others(rec, capsys):
    folder = _inspect_folder(rec)
    _trc_rate("250")(rec)
    (folder / "bad.trc").write_bytes((rec / TRC).read_bytes())
    assert main(["inspect", str(folder)]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "skipped " in out and "bad.trc: the header's DataRate 250 Hz contradicts" in out
    assert "walk01.trc: markers, 100 Hz" in out
    _one_line_error(capsys, main(["inspect", str(folder / "bad.trc")]), "DataRate 250 Hz contradicts")


def test_a_closed_pipe_ends_the_command_quietly(rec):
    folder = _inspect_folder(rec)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SOURCE, os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run(f"'{sys.executable}' -m grfdist inspect '{folder}' | head -1", shell=True,
                          cwd=rec, env=env, capture_output=True, text=True, timeout=120)
    assert "Traceback" not in done.stderr and "internal error" not in done.stderr, done.stderr


@pytest.mark.parametrize("setup", [_swap_xml, lambda root: (root / "lab" / "s1" / f"{TRIAL}_grf.xml").unlink()],
                         ids=["xml-swapped", "no-xml"])
def test_plates_auto_puts_each_plate_under_its_foot_and_says_so(rec, capsys, caplog, setup):
    setup(rec)
    assert main(RUN + ["--quiet", "--set", "data.settings.plates=auto"]) == 0, capsys.readouterr().err
    note = "data.settings.plates auto: plate ground_force_1_v under foot L, plate ground_force_2_v under foot R"
    assert note in caplog.text and note in (rec / "o" / "report.md").read_text()
