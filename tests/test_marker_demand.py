"""The chain from kinematics: ``data.demand: markers`` (the Problem's demand from the
body-segment model, the plates only scoring), the scores of the predicted total, and
the OpenSim export of a split read back with the project's readers."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import grfdist
from grfdist.demo_problems import double_support_transfer
from grfdist.experiment.config import load_config
from grfdist.experiment.loading import ConfigError
from grfdist.experiment.opensim import OPENSIM_FRAME, write_split
from grfdist.human.recordings.lab_frames import to_z_up
from grfdist.human.recordings.readers import read_external_loads, read_mot
from grfdist.human.validation.scoring import score_total
from grfdist.human.validation import TOTAL_SUMMARY_COLUMNS, default_data_dir, evaluate, prepare

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
TRIAL = "schreiber2019/2014050/2014050_C5_05.trc"


def _validation_config(**data):
    return {"name": "v", "data": {"dir": "/nowhere", **data}, "strategies": "all"}


def test_demand_is_a_config_field_plates_by_default():
    cfg, _ = load_config(_validation_config())
    assert cfg.data.demand == "plates"
    cfg, _ = load_config(_validation_config(), ["data.demand=markers"])
    assert cfg.data.demand == "markers"
    with pytest.raises(ConfigError, match="demand"):
        load_config(_validation_config(demand="imu"))
    cfg, _ = load_config(_validation_config(settings={"marker_cutoff": 8.0}))
    assert cfg.data.lab_settings().marker_cutoff == 8.0


def test_total_scores_see_a_force_offset_and_a_shifted_zmp():
    n, weight = 50, 700.0
    force = np.tile([10.0, 0.0, 700.0], (n, 1))
    zmp = np.column_stack([np.linspace(0, 0.3, n), np.full(n, 0.05), np.zeros(n)])
    moment = np.cross(zmp, force)
    heading = np.zeros(n)
    exact = score_total(force, moment, force, moment, heading, weight, 0.0)
    assert all(abs(v) < 1e-9 for v in exact.values())
    heavier = force + [0.0, 0.0, 35.0]  # + 5 % BW vertically, same ZMP
    scores = score_total(heavier, np.cross(zmp, heavier), force, moment, heading, weight, 0.0)
    assert scores["total_vertical_rmse_bw"] == pytest.approx(5.0)
    assert scores["zmp_error_mm"] == pytest.approx(0.0, abs=1e-9)
    shifted = np.cross(zmp + [0.0, 0.010, 0.0], force)  # ZMP 10 mm to the left
    scores = score_total(force, shifted, force, moment, heading, weight, 0.0)
    assert scores["zmp_error_mm"] == pytest.approx(10.0)
    assert scores["total_ap_rmse_bw"] == pytest.approx(0.0, abs=1e-12)


@needs_data
def test_markers_demand_feeds_every_strategy_and_the_plates_only_score():
    plates = prepare(DATA, trials=[DATA / TRIAL])[0]
    markers = prepare(DATA, trials=[DATA / TRIAL], demand="markers")[0]
    assert np.array_equal(plates.index, markers.index)
    assert markers.problem.com is not None and plates.problem.com is None
    bw = plates.trial.mass * 9.81
    gap = markers.problem.force[:, 2] - plates.problem.force[:, 2]
    assert 0.1 < 100 * np.sqrt(np.mean(gap ** 2)) / bw < 15.0  # differs, but close
    result = evaluate([plates, markers], ["rocker_lever", "pseudo_inverse"])
    rows = result.validation[result.validation.component == "vertical"]
    assert set(rows["demand"]) == {"plates", "markers"}
    by = rows.set_index(["demand", "strategy"])
    for strategy in ("rocker_lever", "pseudo_inverse"):
        assert by.loc[("plates", strategy), "total_vertical_rmse_bw"] < 1e-9
        assert by.loc[("plates", strategy), "zmp_error_mm"] < 1e-6
        assert by.loc[("markers", strategy), "total_vertical_rmse_bw"] == pytest.approx(
            100 * np.sqrt(np.mean(gap ** 2)) / bw, rel=1e-6)
        assert by.loc[("markers", strategy), "zmp_error_mm"] > 1.0
    assert set(TOTAL_SUMMARY_COLUMNS) <= set(result.summary.columns)


@needs_data
def test_marker_lead_takes_the_body_demand_earlier_on_the_markers_clock():
    from grfdist.human.recordings.settings import LabSettings
    base = prepare(DATA, trials=[DATA / TRIAL], demand="markers")[0]
    lead = prepare(DATA, trials=[DATA / TRIAL], demand="markers",
                   settings=LabSettings(marker_lead=0.02))[0]
    assert np.array_equal(base.index, lead.index)
    # plates at 1 kHz: 20 ms are 20 samples
    np.testing.assert_allclose(lead.problem.force[20:], base.problem.force[:-20], atol=1e-6)


def _read_back(mot, xml):
    """Per body: force, point, torque (T, 3) in grfdist's frame, through the readers."""
    table = read_mot(mot)
    out = {}
    for ef in read_external_loads(xml):
        block = lambda p: to_z_up(table[[p + a for a in "xyz"]].to_numpy(), OPENSIM_FRAME)  # noqa: E731
        out[ef.body] = tuple(block(p) for p in (ef.force_identifier, ef.point_identifier,
                                                ef.torque_identifier))
    return table["time"].to_numpy(), out


def test_opensim_export_reads_back_to_a_micronewton(tmp_path):
    problem = double_support_transfer(41)
    solution = grfdist.solve(problem, "min_friction")
    bodies = {"L": "calcn_l", "R": "calcn_r"}
    mot, xml = write_split(tmp_path, "walk_min_friction", problem, solution, bodies)
    header = mot.read_text().splitlines()
    assert header[5] == "endheader" and header[6].split("\t")[:2] == ["time", "l_ground_force_vx"]
    time, loads = _read_back(mot, xml)
    np.testing.assert_allclose(time, problem.time, atol=1e-9)
    assert set(loads) == {"calcn_l", "calcn_r"}
    for k, name in enumerate(problem.names):
        force, point, torque = loads[bodies[name]]
        np.testing.assert_allclose(force, solution.forces[:, k], atol=1e-6, rtol=0)
        np.testing.assert_allclose(point, solution.cops[:, k], atol=1e-9, rtol=0)
        np.testing.assert_allclose(torque, solution.moments[:, k], atol=1e-6, rtol=0)
    # OpenSim's ground frame: Y up carries the vertical force
    table = read_mot(mot)
    np.testing.assert_allclose(table["r_ground_force_vy"], solution.forces[:, 1, 2], atol=1e-6)


def test_opensim_export_names_a_contact_without_a_body(tmp_path):
    problem = double_support_transfer(5)
    solution = grfdist.solve(problem, "pseudo_inverse")
    with pytest.raises(ValueError, match="opensim_bodies"):
        write_split(tmp_path, "x", problem, solution, {"L": "calcn_l"})


def test_a_generated_gait_run_writes_opensim_files(tmp_path):
    from grfdist.experiment.runner import run_experiment
    from grfdist.experiment.config import DEFAULT_CONFIG
    result = run_experiment(DEFAULT_CONFIG, overrides=[
        "output.opensim=true", "output.figures=false",
        "strategies=[{name: pseudo_inverse}, {name: kajita_ratio}]"], out_dir=tmp_path / "run")
    files = sorted(p.name for p in (result.out_dir / "opensim").iterdir())
    assert files == ["kajita_ratio.mot", "kajita_ratio.xml", "pseudo_inverse.mot", "pseudo_inverse.xml"]
    time, loads = _read_back(result.out_dir / "opensim" / "kajita_ratio.mot",
                             result.out_dir / "opensim" / "kajita_ratio.xml")
    solution = next(s for s in result.solutions if s.strategy == "kajita_ratio")
    np.testing.assert_allclose(time, result.problem.time, atol=1e-9)  # the whole motion
    total = sum(f for f, _, _ in loads.values())
    np.testing.assert_allclose(total, solution.forces.sum(axis=1), atol=1e-6)


def test_the_lead_of_a_held_out_subject_is_chosen_on_the_others():
    import pandas as pd
    from grfdist.studies.demand_study import leave_one_subject_out_lead
    rows = []
    # subjects B and C fit best at 10 ms, A at 0 ms
    for subject, best in (("A", 0.0), ("B", 0.01), ("C", 0.01)):
        for lead in (0.0, 0.01):
            score = 1.0 if lead == best else 3.0
            rows.append({"subject": subject, "trial": subject + "1", "strategy": "s", "lead": lead,
                         "value": 10 * score, "total_vertical_rmse_bw": score,
                         "total_ap_rmse_bw": 0.0, "total_ml_rmse_bw": 0.0, "zmp_error_mm": score})
    loso = leave_one_subject_out_lead(pd.DataFrame(rows)).set_index("subject")
    assert loso.loc["A", "lead_ms"] == 10.0 and loso.loc["A", "vertical_rmse_bw"] == 30.0
    assert loso.loc["A", "zmp_error_mm"] == 3.0


@needs_data
def test_a_recorded_split_exported_in_the_lab_frame_loads_back_as_plates(tmp_path):
    from grfdist.human.validation.trial import load_trial
    item = prepare(DATA, trials=[DATA / TRIAL], demand="markers")[0]
    solution = grfdist.solve(item.problem, "rocker_lever")
    from grfdist.human.recordings.settings import LabSettings
    frame = LabSettings().frame  # the trial's laboratory frame (OpenSim's here)
    mot, _ = write_split(tmp_path, "split", item.problem, solution,
                         {"L": "calcn_l", "R": "calcn_r"}, frame)
    # the exported loads read as a trial's plates: each foot's "plate" is its prediction
    back = load_trial(DATA / TRIAL, mot, mass=item.trial.mass)
    assert back.feet == item.problem.names
    np.testing.assert_allclose(back.time, item.problem.time, atol=1e-9)
    np.testing.assert_allclose(back.measured.forces, solution.forces, atol=1e-6, rtol=0)
    loaded = solution.forces[..., 2] > 1.0
    np.testing.assert_allclose(back.measured.cops[loaded][:, :2], solution.cops[loaded][:, :2],
                               atol=1e-6)


@pytest.mark.parametrize("args,message", [
    (["--clock", "soon"], "a clock is 'auto', 'subject' or a lead in seconds, got 'soon'"),
    (["--fit-clock", "0.3"], "marker_lead 0.3 s lies beyond +-marker_lead_bound"),
    (["--cutoff", "-1"], "marker_cutoff: Input should be greater than or equal to 1")])
def test_the_study_script_refuses_a_bad_clock_or_cut_off_in_one_line(tmp_path, args, message):
    script = Path(__file__).resolve().parents[1] / "experiments" / "marker_demand.py"
    done = subprocess.run([sys.executable, str(script), "--data", str(tmp_path), *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert message in done.stderr and "Traceback" not in done.stderr
