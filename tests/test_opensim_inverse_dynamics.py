"""OpenSim itself on one shared trial (the ``opensim`` extra): the whole-trial loads a
recorded run writes cover the inverse kinematics' range, read back (grfdist's reader and
OpenSim's TimeSeriesTable) equal to the predicted forces, and the measured loads through
grfdist's path give OpenSim's own inverse dynamics with the laboratory's GRF file."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from grfdist.experiment import config as config_module
from grfdist.experiment.results import RunError

from recorded_files import SHARED

pytestmark = pytest.mark.skipif(SHARED is None or not SHARED.is_dir(), reason="no shared gait data")

TRIAL = "2014001_C4_05"
SUBJECT = "2014001"
ID = {"model": "{subject}/{subject}_scaledModelAdjusted.osim", "coordinates": "{stem}_ik.mot"}


def _config(tmp_path, **inverse):
    raw = {"name": "joint_moments_test", "data": {
        "dir": str(SHARED), "trials": [f"{SUBJECT}/{TRIAL}.trc"],
        "inverse_dynamics": {**ID, **inverse}},
        "strategies": [{"name": "rocker_lever"}, {"name": "kajita_ratio"}],
        "output": {"dir": str(tmp_path / "run"), "opensim": True, "figures": False, "samples": False}}
    return config_module.load_config(raw)[0]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    pytest.importorskip("opensim")
    from grfdist.experiment.recorded import run_validation
    return run_validation(_config(tmp_path_factory.mktemp("jm")))


def test_measured_loads_give_opensims_own_inverse_dynamics(run, tmp_path):
    from grfdist.experiment.inverse_dynamics import inverse_dynamics
    from grfdist.human.recordings.readers import read_mot

    base = SHARED / SUBJECT
    own = inverse_dynamics(base / f"{SUBJECT}_scaledModelAdjusted.osim", base / f"{TRIAL}_ik.mot",
                           base / f"{TRIAL}_grf.xml", tmp_path, "lab", 6.0)
    ours = read_mot(run.out_dir / "inverse_dynamics" / "plates" / f"{TRIAL}_measured_id.sto")
    assert np.array_equal(own["time"], ours["time"])
    moments = [c for c in own.columns if c.endswith("_moment")]
    assert max(np.abs(own[c] - ours[c]).max() for c in moments) < 1e-5  # N m


def test_the_whole_trial_files_cover_the_inverse_kinematics(run):
    from grfdist.experiment.inverse_dynamics import check_coverage, coordinates_range
    from grfdist.experiment.trial_loads import read_loads

    span = coordinates_range(SHARED / SUBJECT / f"{TRIAL}_ik.mot")
    frame = run.config.data.lab_settings().frame
    for label in ("measured", "rocker_lever", "kajita_ratio"):
        loads = read_loads(run.out_dir / "opensim" / f"{TRIAL}_{label}.xml", frame)
        assert check_coverage(loads.time, span, label) is None
        assert np.allclose(loads.points[..., 2], run.config.data.lab_settings().ground_height)
    assert "short" in check_coverage(np.array([0.2, 0.3]), span, "short")


def test_the_files_read_back_equal_the_predicted_forces(run):
    import opensim

    from grfdist.experiment.joint_moments import by_trial
    from grfdist.experiment.trial_loads import predicted_loads, read_loads

    cfg = run.config
    settings = cfg.data.lab_settings()
    cases, solutions = by_trial(run.outcome)[TRIAL]
    loads, _ = predicted_loads(cases, solutions, ("rocker_lever", "rocker_lever", {}), settings.ground_height)
    xml = run.out_dir / "opensim" / f"{TRIAL}_rocker_lever.xml"
    back = read_loads(xml, settings.frame)
    assert np.abs(back.forces - loads.forces).max() < 1e-6
    table = opensim.TimeSeriesTable(str(xml.with_suffix(".mot")))
    side = {"R": "r", "L": "l"}
    for k, foot in enumerate(loads.names):
        fy = table.getDependentColumn(f"{side[foot]}_ground_force_vy").to_numpy()
        assert np.abs(fy - loads.forces[:, k, 2]).max() < 1e-6  # OpenSim's Y up is grfdist's z
    storage, column = opensim.Storage(str(xml.with_suffix(".mot"))), opensim.ArrayDouble()
    storage.getDataColumn("r_ground_force_vy", column)
    fy = np.array([column.get(i) for i in range(column.getSize())])
    assert np.abs(fy - loads.forces[:, list(loads.names).index("R"), 2]).max() < 1e-6
    # in double support the window's split, in single stance the whole demand
    trial = cases[0].trial
    assert np.abs(loads.forces.sum(axis=1) - trial.force)[trial.kinematic_support().any(axis=1)].max() < 1e-6


def test_the_joint_moment_tables(run):
    table = pd.read_csv(run.out_dir / "joint_moments.csv")
    assert set(table.phase) == {"double_support", "stance"} and set(table.demand) == {"plates"}
    assert set(table.strategy) == {"rocker_lever", "kajita_ratio"}
    summary = pd.read_csv(run.out_dir / "joint_moments_summary.csv")
    assert {"sagittal_rmse_nm_kg_double_support", "sagittal_rmse_nm_kg_stance", "demand"} <= set(summary)
    assert "Ranked by `sagittal_rmse_nm_kg_double_support`" in (
        run.out_dir / "joint_moments_summary.md").read_text()


def test_a_missing_model_is_named(tmp_path):
    pytest.importorskip("opensim")
    from grfdist.experiment.recorded import run_validation
    with pytest.raises(RunError, match="no_such_model.osim"):
        run_validation(_config(tmp_path, model="{subject}/no_such_model.osim"))


def test_a_pattern_fills_only_subject_and_stem(tmp_path):
    with pytest.raises(Exception, match="only \\{subject\\} and \\{stem\\}"):
        _config(tmp_path, coordinates="{trial}_ik.mot")


def test_without_opensim_the_run_says_how_to_install_it(tmp_path, monkeypatch):
    import sys

    from grfdist.experiment.recorded import run_validation
    monkeypatch.setitem(sys.modules, "opensim", None)
    with pytest.raises(RunError, match=r"pip install -e '\.\[opensim\]'"):
        run_validation(_config(tmp_path))


def _lab_copy(tmp_path):
    """The shared trial's files (markers, plates, model, coordinates) copied under tmp_path."""
    lab = tmp_path / "lab" / SUBJECT
    lab.mkdir(parents=True)
    for name in (f"{TRIAL}.trc", f"{TRIAL}_grf.mot", f"{TRIAL}_grf.xml", f"{TRIAL}_ik.mot",
                 f"{SUBJECT}_scaledModelAdjusted.osim"):
        (lab / name).write_bytes((SHARED / SUBJECT / name).read_bytes())
    (tmp_path / "lab" / "anthropometrics.csv").write_bytes((SHARED / "anthropometrics.csv").read_bytes())
    return lab


def _cut_rows(path, keep):
    lines = path.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == "endheader") + 2
    path.write_text("\n".join(lines[:start + keep]) + "\n")


BAD_ID_INPUTS = [  # (case, change to the copy, config override, expected part of the message)
    ("model-not-xml", lambda lab: (lab / f"{SUBJECT}_scaledModelAdjusted.osim").write_text("<OpenSimDocument>"), {},
     f"{SUBJECT}_scaledModelAdjusted.osim: not an OpenSim model OpenSim can read"),
    ("coordinates-none", lambda lab: (lab / f"{TRIAL}_ik.mot").write_text("Coordinates\nendheader\ntime\n0.1\n0.2\n"), {},
     f"{TRIAL}_ik.mot: 0 coordinates over 2 samples"),
    ("coordinates-cut", lambda lab: _cut_rows(lab / f"{TRIAL}_ik.mot", 20), {},
     "the header declares nRows=53 but the file holds 20 data rows"),
    ("lowpass-above-nyquist", lambda lab: None, {"lowpass_hz": 500.0},
     "lowpass_hz 500 Hz is not below the Nyquist frequency 50 Hz"),
]


@pytest.mark.parametrize("change, inverse, expect", [c[1:] for c in BAD_ID_INPUTS], ids=[c[0] for c in BAD_ID_INPUTS])
def test_bad_inverse_dynamics_inputs_are_refused_by_check_and_run(tmp_path, monkeypatch, capsys, change, inverse, expect):
    pytest.importorskip("opensim")
    import yaml

    from grfdist.cli import main
    change(_lab_copy(tmp_path))
    monkeypatch.chdir(tmp_path)
    (tmp_path / "id.yaml").write_text(yaml.safe_dump({
        "name": "id", "data": {"dir": "lab", "trials": [f"{SUBJECT}/{TRIAL}.trc"],
                               "inverse_dynamics": {**ID, **inverse}},
        "strategies": [{"name": "rocker_lever"}], "output": {"figures": False, "samples": False}}))
    for argv in (["check", "id.yaml"], ["run", "id.yaml", "--out", "o", "--quiet"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("grfdist: error: data.inverse_dynamics: "), err
        assert expect in err[0], err[0]
    assert not (tmp_path / "o").exists()


def test_c3d_trials_get_the_joint_moments_of_their_opensim_files(tmp_path):
    """Only C3D files (their lab frame turned from OpenSim's ground, and not by the same
    turn in every trial): the loads go into each trial's coordinates' frame, found from
    the pelvis, so the joint moments are those of the OpenSim files' trial."""
    pytest.importorskip("opensim")
    pytest.importorskip("ezc3d")
    import shutil
    from grfdist.experiment.recorded import run_validation

    trial = "2014001_C5_01"
    folder = tmp_path / "lab" / SUBJECT
    folder.mkdir(parents=True)
    for name in (f"{trial}.c3d", f"{trial}_ik.mot", f"{SUBJECT}_scaledModelAdjusted.osim"):
        shutil.copy(SHARED / SUBJECT / name, folder)

    def moments(data_dir, marker_file, **settings):
        raw = {"name": "c3d_moments", "data": {
            "dir": str(data_dir), "trials": [marker_file], "settings": settings, "mass": 67.0,
            "inverse_dynamics": {**ID, "demands": ["plates"]}},
            "strategies": [{"name": "rocker_lever"}],
            "output": {"opensim": True, "figures": False, "samples": False}}
        cfg = config_module.load_config(raw)[0]
        result = run_validation(cfg, out_dir=tmp_path / marker_file.replace("/", "_"))
        return result.joint_moments.set_index("strategy")["sagittal_rmse_nm_kg_double_support"]

    from_c3d = moments(tmp_path / "lab", f"{SUBJECT}/{trial}.c3d", plates="auto")
    from_trc = moments(SHARED, f"{SUBJECT}/{trial}.trc")
    assert from_c3d["rocker_lever"] == pytest.approx(from_trc["rocker_lever"], rel=0.05)


def test_a_second_demand_that_scores_nothing_leaves_the_first_ones_moments(tmp_path):
    """``marker_lead: subject`` with one trial per subject: the markers' demand scores no
    trial; the plates' joint moments are kept and the reason is a note."""
    pytest.importorskip("opensim")
    from grfdist.experiment.recorded import run_validation

    cfg = _config(tmp_path, demands=["plates", "markers"])
    cfg.data.settings = cfg.data.settings.replace(marker_lead="subject")
    result = run_validation(cfg, out_dir=tmp_path / "out")
    assert set(result.joint_moments["demand"]) == {"plates"}
    assert any("no joint moments from the markers demand" in n and "marker_lead subject" in n
               for n in result.outcome.notes)


def test_coordinates_beyond_the_loads_are_cut_to_them(tmp_path):
    """A force file shorter than the inverse kinematics (a laboratory's IK over the whole
    walk, plates recorded over part of it): the inverse dynamics run where both are, and
    the double support's moments are those of the whole file's."""
    pytest.importorskip("opensim")
    import shutil
    from grfdist.experiment.recorded import run_validation
    from grfdist.human import read_mot
    from recorded_files import copy_trial, write_mot

    folder = tmp_path / "lab" / SUBJECT
    copy_trial(TRIAL, folder)
    for name in (f"{TRIAL}_ik.mot", f"{SUBJECT}_scaledModelAdjusted.osim"):
        shutil.copy(SHARED / SUBJECT / name, folder)
    mot = folder / f"{TRIAL}_grf.mot"
    table = read_mot(mot)
    write_mot(mot, table[table["time"] >= 0.3].reset_index(drop=True))
    raw = {"name": "cut", "data": {"dir": str(tmp_path / "lab"), "mass": 67.0,
                                   "inverse_dynamics": {**ID, "demands": ["plates"]}},
           "strategies": [{"name": "rocker_lever"}],
           "output": {"opensim": True, "figures": False, "samples": False}}
    result = run_validation(config_module.load_config(raw)[0], out_dir=tmp_path / "out")
    assert any("inverse dynamics over 0.300-" in note for note in result.outcome.notes)
    cut = result.joint_moments.set_index("strategy")["sagittal_rmse_nm_kg_double_support"]
    whole = run_validation(_config(tmp_path / "whole")).joint_moments.set_index("strategy")
    assert cut["rocker_lever"] == pytest.approx(whole.loc["rocker_lever",
                                                          "sagittal_rmse_nm_kg_double_support"], rel=0.1)


def test_a_model_without_the_compared_coordinates_is_named():
    from types import SimpleNamespace
    from grfdist.experiment.inverse_dynamics import compare

    trial = SimpleNamespace(time=np.array([0.0, 1.0]), feet=("L", "R"),
                            plate_loaded=np.ones((2, 2), bool))
    moments = pd.DataFrame({"time": [0.0, 1.0], "knee_r_moment": [1.0, 2.0]})
    with pytest.raises(ValueError, match=r"generalised forces have no ankle_angle_r_moment.*"
                                         r"its columns are knee_r_moment"):
        compare(moments, moments, trial, 60.0)


def test_each_leg_gets_its_own_stance_whatever_the_feet_are_called():
    from types import SimpleNamespace
    from grfdist.experiment.inverse_dynamics import phase_masks

    loaded = np.array([[True, False], [True, True], [False, True]])
    trial = SimpleNamespace(time=np.array([0.0, 0.5, 1.0]), feet=("droite", "gauche"),
                            plate_loaded=loaded)
    masks = phase_masks(trial, trial.time)
    assert masks["r"]["stance"].tolist() == [True, True, False]
    assert masks["l"]["stance"].tolist() == [False, True, True]
