"""Recordings laid out the way other laboratories lay them out: trial names repeated in
each subject's folder, other frames, units and rates, only C3D files. Each variant is a
copy of a shared trial (Schreiber & Moissenet 2019) transformed in tmp_path, and the
same motion must score the same."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from grfdist.experiment.results import RunError
from grfdist.human import read_mot

from recorded_files import SHARED, copy_trial, run_recorded, vertical_scores, write_mot

needs_data = pytest.mark.skipif(SHARED is None, reason="gait data folder not found")
TRIALS = {"2014001_C4_05": 67.0, "2015026_C5_03": 51.5}  # kg, anthropometrics.csv


def _run(data: dict, tmp_path):
    return run_recorded(data, tmp_path)


def _vertical(result, strategy="rocker_lever") -> pd.Series:
    return vertical_scores(result, strategy, index=("subject", "trial"))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """Scores of the unchanged shared trials."""
    folder = tmp_path_factory.mktemp("ref")
    for name in TRIALS:
        copy_trial(name, folder / name.split("_")[0])
    return _run({"dir": str(folder), "masses": {n.split("_")[0]: m for n, m in TRIALS.items()}},
                folder)


@needs_data
def test_one_trial_name_in_every_subject_folder(tmp_path, reference):
    for k, name in enumerate(TRIALS):
        copy_trial(name, tmp_path / "lab" / f"S{k + 1}", stem="walk01")
    result = _run({"dir": str(tmp_path / "lab"), "masses": {"S1": 67.0, "S2": 51.5}}, tmp_path)
    got = _vertical(result)
    assert sorted(got.index) == [("S1", "S1_walk01"), ("S2", "S2_walk01")]
    expected = _vertical(reference)
    for k, name in enumerate(TRIALS):
        assert got[(f"S{k + 1}", f"S{k + 1}_walk01")] == pytest.approx(
            expected[(name.split("_")[0], name)], rel=1e-9)


def _plates_renamed(folder, name, columns, extra=()):
    """A copy of ``name`` whose force file has the plate columns renamed (``columns``:
    old prefix -> new prefix) and the ``extra`` plates of zeros, without a _grf.xml."""
    trc = copy_trial(name, folder, xml=False)
    mot = folder / f"{name}_grf.mot"
    table = read_mot(mot)
    renamed = {c: columns[c[:-1]] + c[-1] for c in table.columns if c[:-1] in columns}
    table = table.rename(columns=renamed)
    for prefix in extra:
        for axis in "xyz":
            table[prefix + axis] = 0.0
    write_mot(mot, table)
    return trc


FP = {"ground_force_1_v": "FP2_F", "ground_force_1_p": "FP2_COP", "ground_force_1_m": "FP2_M",
      "ground_force_2_v": "FP3_F", "ground_force_2_p": "FP3_COP", "ground_force_2_m": "FP3_M"}


@needs_data
def test_plates_auto_leaves_out_a_plate_that_nobody_steps_on(tmp_path, reference, caplog):
    name = "2014001_C4_05"
    _plates_renamed(tmp_path / "lab" / "2014001", name, FP, extra=("FP1_F", "FP1_COP", "FP1_M"))
    result = _run({"dir": str(tmp_path / "lab"), "mass": TRIALS[name],
                   "settings": {"plates": "auto"}}, tmp_path)
    assert _vertical(result)[("2014001", name)] == pytest.approx(
        _vertical(reference)[("2014001", name)], rel=1e-9)
    assert "plate(s) FP1_F never carry 20 N and are left out" in caplog.text


@needs_data
def test_a_foot_on_two_plates_of_a_walkway_is_their_sum(tmp_path, reference):
    """Each plate split in two at mid-stance (a walkway of four plates): the feet's
    wrenches and the scores are those of the two plates."""
    name = "2014001_C4_05"
    trc = _plates_renamed(tmp_path / "lab" / "2014001", name, FP)
    mot = trc.with_name(f"{name}_grf.mot")
    table = read_mot(mot)
    for plate, other in (("FP2", "FP4"), ("FP3", "FP5")):
        loaded = table[f"{plate}_Fy"] > 20.0
        middle = table["time"][loaded].median()
        late = table["time"] > middle
        for q in ("F", "COP", "M"):
            for axis in "xyz":
                table[f"{other}_{q}{axis}"] = np.where(late, table[f"{plate}_{q}{axis}"], 0.0)
                table[f"{plate}_{q}{axis}"] = np.where(late, 0.0, table[f"{plate}_{q}{axis}"])
    write_mot(mot, table)
    result = _run({"dir": str(tmp_path / "lab"), "mass": TRIALS[name],
                   "settings": {"plates": "auto"}}, tmp_path)
    assert _vertical(result)[("2014001", name)] == pytest.approx(
        _vertical(reference)[("2014001", name)], rel=1e-6)


@needs_data
def test_a_plate_under_both_feet_excludes_the_trial_with_the_reason(tmp_path):
    name = "2014001_C4_05"
    trc = _plates_renamed(tmp_path / "lab" / "2014001", name, FP)
    mot = trc.with_name(f"{name}_grf.mot")
    table = read_mot(mot)
    for q in ("F", "COP", "M"):  # both feet's loads in one plate's columns, the other empty
        for axis in "xyz":
            a, b = table[f"FP2_{q}{axis}"], table[f"FP3_{q}{axis}"]
            table[f"FP2_{q}{axis}"] = np.where(table["FP2_Fy"] > table["FP3_Fy"], a, b)
            table[f"FP3_{q}{axis}"] = 0.0
    write_mot(mot, table)
    with pytest.raises(RunError, match=r"plate FP2_F carries both feet"):
        _run({"dir": str(tmp_path / "lab"), "mass": TRIALS[name], "settings": {"plates": "auto"}},
             tmp_path)
    plates = [{"force": f"FP{k}_F", "point": f"FP{k}_COP", "torque": f"FP{k}_M", "foot": foot}
              for k, foot in ((2, "L"), (3, "R"))]
    with pytest.raises(RunError, match=r"the plate of foot L is loaded .* while the markers have "
                                       r"that foot in swing: the other foot steps on it too"):
        _run({"dir": str(tmp_path / "lab"), "mass": TRIALS[name], "settings": {"plates": plates}},
             tmp_path)


@needs_data
def test_a_folder_of_c3d_files_alone_scores_like_the_opensim_files(tmp_path, reference):
    """The C3D holds the markers and the plates (1500 Hz, not resampled: the scores agree
    within 0.1 % BW); without a _grf.xml, plates: auto puts the platforms under the feet."""
    pytest.importorskip("ezc3d", reason="optional extra 'c3d' (ezc3d) not installed")
    import shutil
    for name in TRIALS:
        subject = name.split("_")[0]
        (tmp_path / "lab" / subject).mkdir(parents=True)
        shutil.copy(SHARED / subject / f"{name}.c3d", tmp_path / "lab" / subject)
    masses = {n.split("_")[0]: m for n, m in TRIALS.items()}
    result = _run({"dir": str(tmp_path / "lab"), "masses": masses,
                   "settings": {"plates": "auto"}}, tmp_path)
    got, expected = _vertical(result), _vertical(reference)
    assert sorted(got.index) == sorted(expected.index)
    for key in expected.index:
        assert got[key] == pytest.approx(expected[key], abs=0.1)


@needs_data
def test_the_coordinates_frame_is_found_from_the_pelvis(tmp_path):
    """Markers in a z-up laboratory frame (metres) with inverse kinematics in OpenSim's
    Y-up ground: the loads must go into the ground's frame, not the markers'."""
    from types import SimpleNamespace

    from grfdist.experiment.ik_frame import IKFrameError, coordinates_frame
    from grfdist.human import read_trc
    from grfdist.human.recordings.settings import LabSettings
    from recorded_files import write_trc

    name = "2014001_C4_05"
    shared = SHARED / "2014001" / f"{name}.trc"
    coordinates = shared.with_name(f"{name}_ik.mot")
    markers = read_trc(shared)
    z_up = {m: 1e-3 * np.column_stack([p[:, 0], -p[:, 2], p[:, 1]]) for m, p in markers.positions.items()}
    lab = write_trc(tmp_path / f"{name}.trc", markers.time, z_up, units="m")
    settings = LabSettings(frame=("x", "y", "z"))
    trial = SimpleNamespace(name=name, source=lab)
    frame, note = coordinates_frame(trial, settings, coordinates, "auto")
    assert frame == ("x", "-z", "y") and "not the markers' frame [x, y, z]" in note
    with pytest.raises(IKFrameError, match=r"data.inverse_dynamics.frame \[x, y, z\].*\[x, -z, y\] "
                                           r"brings them within"):
        coordinates_frame(trial, settings, coordinates, ("x", "y", "z"))
    # the shared trial itself: the markers' frame, nothing to say
    same = SimpleNamespace(name=name, source=shared)
    assert coordinates_frame(same, LabSettings(), coordinates, "auto") == (("x", "-z", "y"), None)


_Z_UP_FEET = {side: {"heel": f"{side}HEE", "first_met": f"{side}MT1", "second_met": f"{side}TOE",
                     "fifth_met": f"{side}MT5", "lateral_malleolus": f"{side}ANK",
                     "medial_malleolus": f"{side}MED"} for side in "LR"}


def _z_up_lab_copy(name: str, folder, stem: str, lift: float = 0.0):
    """Shared trial ``name`` as a z-up, metre, Plug-in Gait style laboratory writes it:
    ``<stem>.trc`` (markers LHEE, LTOE, ... in m), ``<stem>_forces.mot`` (plates FP1_F,
    FP1_COP, FP1_M in the same frame, no _grf.xml) and the trial's ``<stem>_ik.mot``;
    ``lift`` [m] raises everything (a frame whose origin lies below the walkway)."""
    import shutil
    from grfdist.human import read_trc
    from recorded_files import shared_trial
    from recorded_files import write_trc as write_markers

    trc, mot, _ = shared_trial(name)
    markers = read_trc(trc)
    names = {"FCC": "HEE", "FM1": "MT1", "FM2": "TOE", "FM5": "MT5", "FAL": "ANK", "TAM": "MED",
             "IAS": "ASI", "IPS": "PSI"}
    def z_up(v, up=0.0):
        return np.column_stack([v[:, 0], -v[:, 2], v[:, 1] + up])
    out = {(m[0] + names.get(m[2:], m[2:]) if m[1:2] == "_" else m): 1e-3 * z_up(p, 1e3 * lift)
           for m, p in markers.positions.items()}
    folder.mkdir(parents=True, exist_ok=True)
    write_markers(folder / f"{stem}.trc", markers.time, out, units="m")
    table = read_mot(mot)
    plates = {"time": table["time"].to_numpy()}
    for k in (1, 2):
        for old, new in (("v", "F"), ("p", "COP"), ("m", "M")):
            xyz = z_up(table[[f"ground_force_{k}_{old}{a}" for a in "xyz"]].to_numpy(),
                       lift if old == "p" else 0.0)
            for i, a in enumerate("xyz"):
                plates[f"FP{k}_{new}{a}"] = xyz[:, i]
    write_mot(folder / f"{stem}_forces.mot", pd.DataFrame(plates))
    shutil.copy(mot.with_name(f"{name}_ik.mot"), folder / f"{stem}_ik.mot")


@needs_data
def test_inspect_of_a_z_up_lab_suggests_a_configuration_that_runs_unchanged(tmp_path, reference):
    """Other names, metres, z up, other plate columns, coordinates files beside the force
    files, a subjects table with its own columns: the suggestion runs as it is and scores
    like the shared files."""
    import yaml
    from grfdist.cli import main

    lab = tmp_path / "lab"
    for k, name in enumerate(TRIALS):
        _z_up_lab_copy(name, lab / f"S{k + 1}", "walk01")
    (lab / "subjects.csv").write_text("ID;Sex;BodyMass_kg\nS1;M;67.0\nS2;F;51.5\n")
    report, config = _inspect(main, lab)
    assert "walk01_ik.mot: 40 columns, no force-plate column groups" in report
    assert [t["forces"] for t in config["data"]["trials"]] == ["S1/walk01_forces.mot",
                                                              "S2/walk01_forces.mot"]
    assert config["data"]["anthropometrics"] == {"file": "subjects.csv", "subject_column": "ID",
                                                 "mass_column": "BodyMass_kg", "sex_column": "Sex"}
    settings = config["data"]["settings"]
    assert settings["frame"] == ["x", "y", "z"] and settings["plates"] == "auto"
    result = _run(config["data"], tmp_path)
    got, expected = _vertical(result), _vertical(reference)
    for k, name in enumerate(TRIALS):
        assert got[(f"S{k + 1}", f"S{k + 1}_walk01")] == pytest.approx(
            expected[(name.split("_")[0], name)], abs=1e-4)


def _inspect(main, folder):
    import yaml
    report = _capture(main, ["inspect", str(folder)])
    text = report.split("# a configuration for `grfdist run`")[1].split("\n", 1)[1]
    return report, yaml.safe_load(text)


def _capture(main, argv) -> str:
    import contextlib
    import io
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(argv) == 0
    return buffer.getvalue()


@needs_data
def test_inspect_of_c3d_files_suggests_a_configuration_that_runs(tmp_path):
    pytest.importorskip("ezc3d", reason="optional extra 'c3d' (ezc3d) not installed")
    import shutil
    from grfdist.cli import main

    name = "2014001_C4_05"
    (tmp_path / "lab" / "P1").mkdir(parents=True)
    shutil.copy(SHARED / "2014001" / f"{name}.c3d", tmp_path / "lab" / "P1")
    report, config = _inspect(main, tmp_path / "lab")
    assert "(C3D: markers and 2 force platform(s))" in report and "platform 1: 1500 Hz" in report
    assert config["data"]["trials"] == [{"markers": f"{name}.c3d", "subject": "P1"}]
    assert config["data"]["settings"]["plates"] == "auto"
    config["data"]["mass"] = TRIALS[name]
    result = _run(config["data"], tmp_path)
    assert _vertical(result)[("P1", name)] < 3.0


def test_a_subjects_table_with_its_own_columns_decimal_commas_and_capitals(tmp_path):
    from grfdist.human.recordings.anthropometrics import read_sexes
    from grfdist.human.recordings.specs import read_masses

    (tmp_path / "subjects.csv").write_text("ID;Sex;Masse_kg\nP01;F;61,5\nP02;M;80\n")
    assert read_masses(tmp_path, "subjects.csv", "ID", "Masse_kg") == {"P01": 61.5, "P02": 80.0}
    assert read_sexes(tmp_path, "subjects.csv", "ID") == {"P01": "female", "P02": "male"}


@needs_data
def test_a_walkway_above_the_lab_origin_is_refused_or_found(tmp_path, reference):
    """The laboratory's origin 8 cm below the walkway: soles placed at 0 would be off the
    plates' surface (before, rocker_lever lost 0.5 % BW on such trials, silently)."""
    from grfdist.cli import main

    name = "2014001_C4_05"
    lab = tmp_path / "lab"
    _z_up_lab_copy(name, lab / "S1", "walk01", lift=0.08)
    data = {"dir": str(lab), "forces": "{stem}_forces.mot", "mass": TRIALS[name],
            "settings": {"frame": ["x", "y", "z"], "plates": "auto",
                         "feet": _Z_UP_FEET, "pelvis_markers": ["LASI", "RASI", "LPSI", "RPSI"]}}
    with pytest.raises(RunError, match=r"centres of pressure lie at z = 0.078 m.*"
                                       r"set data.settings.ground_height to 0.078 or auto"):
        _run(data, tmp_path)
    data["settings"]["ground_height"] = "auto"
    got = _vertical(_run(data, tmp_path))[("S1", "walk01")]
    # auto puts the soles on the plates' surface (-2 mm in the shared lab): as unlifted
    _z_up_lab_copy(name, tmp_path / "flat" / "S1", "walk01")
    flat = _vertical(_run({**data, "dir": str(tmp_path / "flat")}, tmp_path))[("S1", "walk01")]
    assert got == pytest.approx(flat, abs=1e-4)
    assert got == pytest.approx(_vertical(reference)[("2014001", name)], abs=0.02)
    _, config = _inspect(main, lab)
    assert config["data"]["settings"]["ground_height"] == "auto"


@needs_data
def test_plate_points_in_millimetres_are_named_as_such(tmp_path):
    name = "2014001_C4_05"
    lab = tmp_path / "lab"
    _z_up_lab_copy(name, lab / "S1", "walk01")
    mot = lab / "S1" / "walk01_forces.mot"
    table = read_mot(mot)
    for column in [c for c in table.columns if "_COP" in c]:
        table[column] *= 1000.0
    write_mot(mot, table)
    data = {"dir": str(lab), "forces": "{stem}_forces.mot", "mass": TRIALS[name],
            "settings": {"frame": ["x", "y", "z"], "plates": "auto", "feet": _Z_UP_FEET,
                         "pelvis_markers": ["LASI", "RASI", "LPSI", "RPSI"]}}
    with pytest.raises(RunError, match=r"plate FP1_F's centre of pressure lies .* its point "
                                       r"columns are not in metres"):
        _run(data, tmp_path)


def test_a_vicon_subject_prefix_is_dropped_from_the_marker_names(tmp_path):
    from grfdist.human import read_trc
    from grfdist.human.recordings.readers import without_subject_prefix
    from recorded_files import write_trc

    t = np.arange(5) * 0.01
    xyz = np.column_stack([t, t, t])
    path = write_trc(tmp_path / "walk.trc", t, {"P01:LHEE": xyz, "P01:RHEE": xyz + 1})
    assert read_trc(path).names == ["LHEE", "RHEE"]
    assert without_subject_prefix(["P01:LHEE", "P02:RHEE"]) == ["P01:LHEE", "P02:RHEE"]
    assert without_subject_prefix(["P01:LHEE", "RHEE"]) == ["P01:LHEE", "RHEE"]


@needs_data
def test_without_a_grf_xml_the_default_plates_go_under_the_feet_by_their_pressure(tmp_path, reference,
                                                                                  caplog):
    name = "2014001_C4_05"
    copy_trial(name, tmp_path / "lab" / "2014001", xml=False)
    result = _run({"dir": str(tmp_path / "lab"), "mass": TRIALS[name]}, tmp_path)
    assert _vertical(result)[("2014001", name)] == pytest.approx(
        _vertical(reference)[("2014001", name)], rel=1e-9)
    assert "data.settings.plates null and no _grf.xml beside the force file: plate" in caplog.text


@needs_data
def test_a_frame_with_the_wrong_vertical_axis_is_named(tmp_path):
    name = "2014001_C4_05"
    _z_up_lab_copy(name, tmp_path / "lab" / "S1", "walk01")
    data = {"dir": str(tmp_path / "lab"), "forces": "{stem}_forces.mot", "mass": TRIALS[name],
            "settings": {"plates": "auto", "feet": _Z_UP_FEET,  # frame: the default, y up
                         "pelvis_markers": ["LASI", "RASI", "LPSI", "RPSI"]}}
    with pytest.raises(RunError, match=r"total force points along -y of grfdist's frame .* "
                                       r"data.settings.frame .* names the wrong vertical axis"):
        _run(data, tmp_path)


@needs_data
def test_subjects_from_the_file_names_of_one_flat_folder(tmp_path, reference):
    for k, name in enumerate(TRIALS):
        copy_trial(name, tmp_path / "lab", stem=f"P0{k + 1}_walk01")
    data = {"dir": str(tmp_path / "lab"), "subject_pattern": r"^(P\d+)_",
            "masses": {"P01": 67.0, "P02": 51.5}}
    got, expected = _vertical(_run(data, tmp_path)), _vertical(reference)
    for k, name in enumerate(TRIALS):
        assert got[(f"P0{k + 1}", f"P0{k + 1}_walk01")] == pytest.approx(
            expected[(name.split("_")[0], name)], rel=1e-9)
    with pytest.raises(RunError, match=r"data.subject_pattern '\^\(S\\\\d\+\)_' does not match"):
        _run({**data, "subject_pattern": r"^(S\d+)_"}, tmp_path)


@needs_data
def test_a_marker_set_without_medial_epicondyles_gives_the_body_demand():
    """Plug-in Gait has no medial elbow marker: the elbow centre is estimated from the
    lateral one, and the centre of mass moves by under 5 mm."""
    from grfdist.human import read_trc
    from grfdist.human.body.segments import body_model
    from grfdist.human.recordings.settings import LabSettings

    settings = LabSettings()
    markers = read_trc(SHARED / "2014001" / "2014001_C4_05.trc")
    full = body_model(markers, settings.body_markers, settings.frame, 67.0)
    fewer = {part: {**roles, **({"elbow_medial": None} if part != "trunk" else {})}
             for part, roles in settings.body_markers.items()}
    lateral_only = body_model(markers, fewer, settings.frame, 67.0)
    assert np.nanmax(np.linalg.norm(lateral_only.com - full.com, axis=1)) < 0.005
    assert any("left elbow centre estimated" in note for note in lateral_only.notes)


@needs_data
def test_inspect_of_one_flat_folder_takes_the_subjects_from_the_names(tmp_path):
    from pathlib import Path
    from grfdist.cli import main
    from grfdist.human.recordings.inspect import flat_subject_pattern

    for stem in ("P01_walk01", "P01_walk02", "P02_walk01"):
        copy_trial("2014001_C4_05", tmp_path / "lab", stem=stem)
    _, config = _inspect(main, tmp_path / "lab")
    assert [t["subject"] for t in config["data"]["trials"]] == ["P01", "P01", "P02"]
    assert flat_subject_pattern([Path("a/P01_x.trc"), Path("b/P01_y.trc")]) is None  # folders
    assert flat_subject_pattern([Path("P01_x.trc"), Path("P02_x.trc")]) is None  # one each


BAD_LAB_SETTINGS = [  # (case, --set override, expected part of the one-line message)
    ("subject-pattern-not-a-regex", "data.subject_pattern=(", "data.subject_pattern '(' is not a regular expression"),
    ("ik-frame-word", "data.inverse_dynamics.frame=sideways", "data.inverse_dynamics.frame: Input should be a valid tuple"),
    ("ik-frame-axis-twice", "data.inverse_dynamics.frame=[x, x, y]", "must use each laboratory axis exactly once"),
    ("ground-height-word", "data.settings.ground_height=high", "data.settings.ground_height"),
    ("ground-height-infinite", "data.settings.ground_height=-.inf", "must be a finite height [m] or auto"),
]


@needs_data
@pytest.mark.parametrize("override, expect", [c[1:] for c in BAD_LAB_SETTINGS], ids=[c[0] for c in BAD_LAB_SETTINGS])
def test_bad_values_of_the_other_lab_settings_are_one_line_errors(tmp_path, capsys, monkeypatch, override, expect):
    from grfdist.cli import main

    config = Path(__file__).resolve().parents[1] / "configs" / "human_joint_moments.yaml"
    monkeypatch.chdir(tmp_path)
    rc = main(["check", str(config), "--set", f"data.dir={SHARED}", "--set", override])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2, err
    assert len(err) == 1 and err[0].startswith("grfdist: error: ") and "Traceback" not in err[0], err
    assert expect in err[0], err[0]
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_inverse_dynamics_patterns_are_relative_to_the_folder_of_the_subject_folders(tmp_path):
    """data.dir one level above the dataset (``lab/<subject>/...`` under it): the patterns
    ``{subject}/...`` and ``{stem}`` resolve in ``lab``, as with data.dir = ``lab``."""
    from types import SimpleNamespace

    from grfdist.experiment.inverse_dynamics_config import InverseDynamicsConfig
    from grfdist.experiment.joint_moments import resolve_files
    subject = tmp_path / "lab" / "S01"
    subject.mkdir(parents=True)
    for name in ("S01_model.osim", "walk01_ik.mot", "walk01.trc"):
        (subject / name).write_text("x")
    spec = InverseDynamicsConfig(model="{subject}/{subject}_model.osim", coordinates="{stem}_ik.mot")
    for source in (subject / "walk01.trc", None):  # a trial read from its file, or found by name
        trial = SimpleNamespace(name="walk01", subject="S01", source=source)
        for root in (tmp_path, tmp_path / "lab"):
            assert resolve_files(spec, root, trial) == (subject / "S01_model.osim", subject / "walk01_ik.mot")
    with pytest.raises(FileNotFoundError, match=r"data.inverse_dynamics.model .*S02_model.osim does not exist"):
        resolve_files(spec, tmp_path, SimpleNamespace(name="walk01", subject="S02", source=None))
