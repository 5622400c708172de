"""Readers, frame conversion and trial -> Problem on the recorded trials (Schreiber &
Moissenet 2019, Sci. Data 6:111). Known values are quoted from the raw files."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist.human import frame_matrix, load_trial, read_external_loads, read_mot, read_trc, to_z_up
from grfdist.human.recordings.lab_frames import FrameError
from grfdist.human.recordings.readers import ReaderError
from grfdist.human.validation import default_data_dir

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
TRIAL = "schreiber2019/2014001/2014001_C4_05"


def path(suffix: str):
    return DATA / f"{TRIAL}{suffix}"


# -------------------------------------------------------------------- frames
def test_opensim_frame_maps_forward_up_right_to_z_up():
    r = frame_matrix(("x", "-z", "y"))
    # X forward stays x, Y up becomes z, Z right becomes -y (left)
    np.testing.assert_array_equal(r @ [1.0, 0.0, 0.0], [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(r @ [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(r @ [0.0, 0.0, 1.0], [0.0, -1.0, 0.0])
    np.testing.assert_allclose(to_z_up([[1.0, 2.0, 3.0]], ("x", "-z", "y"), 1e-3), [[1e-3, -3e-3, 2e-3]])


def test_frame_is_a_rotation_so_moments_convert_like_forces():
    r = frame_matrix(("x", "-z", "y"))
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(r @ np.cross(a, b), np.cross(r @ a, r @ b), atol=1e-12)


@pytest.mark.parametrize("spec", [("x", "z", "y"), ("x", "x", "y"), ("x", "-w", "y"), ("x", "y")])
def test_bad_frame_specs_are_rejected(spec):
    with pytest.raises(FrameError):
        frame_matrix(spec)


# -------------------------------------------------------------------- readers
@needs_data
def test_read_mot_known_values():
    table = read_mot(path("_grf.mot"))
    assert table.shape == (1561, 19)  # header: nRows=1561, nColumns=19
    row = table.iloc[592]  # raw line 600: "0.59200000 -53.47065255 373.73134494 ..."
    assert row["time"] == pytest.approx(0.592)
    assert row["ground_force_1_vx"] == pytest.approx(-53.47065255)
    assert row["ground_force_1_vy"] == pytest.approx(373.73134494)
    assert row["ground_force_1_px"] == pytest.approx(-0.21599434)
    assert row["ground_force_1_my"] == pytest.approx(0.75817057)
    assert row["ground_force_2_vy"] == pytest.approx(412.76920214)
    assert row["ground_force_2_pz"] == pytest.approx(0.29741127)


@needs_data
def test_read_trc_known_values():
    markers = read_trc(path(".trc"))
    assert markers.units == "mm" and markers.rate == 100.0
    assert len(markers.time) == 156  # NumFrames 156
    assert markers.time[1] == pytest.approx(0.01)
    # raw line 7: "1 0 -1209.225830078125 852.0306396484377 76.71305084228503 ..."
    np.testing.assert_allclose(markers.positions["L_IAS"][0],
                               [-1209.225830078125, 852.0306396484377, 76.71305084228503])
    assert {"L_FCC", "R_FM2", "R_TAM", "L_FAL"} <= set(markers.names)


@needs_data
def test_read_external_loads_plate_mapping():
    loads = read_external_loads(path("_grf.xml"))
    assert [(f.body, f.force_identifier) for f in loads] == [
        ("calcn_l", "ground_force_1_v"), ("calcn_r", "ground_force_2_v")]
    assert loads[1].torque_identifier == "ground_force_2_m"


def test_read_mot_without_endheader_names_the_file(tmp_path):
    bad = tmp_path / "bad.mot"
    bad.write_text("time\tx\n0\t1\n")
    with pytest.raises(ReaderError, match="bad.mot.*endheader"):
        read_mot(bad)


# -------------------------------------------------------------------- trial -> Problem
@needs_data
def test_demand_is_the_sum_of_the_plates_from_raw_numbers():
    trial = load_trial(path(".trc"), mass=67.0)
    k = int(np.argmin(np.abs(trial.time - 0.592)))
    # raw line 600, plate 1 then plate 2: v (x, y, z), p (x, y, z), m (x, y, z)
    v = np.array([[-53.47065255, 373.73134494, -0.51653008], [123.31371754, 412.76920214, -9.33933891]])
    p = np.array([[-0.21599434, -0.00200000, 0.16497225], [-0.74516883, -0.00200000, 0.29741127]])
    m = np.array([[0.0, 0.75817057, 0.0], [0.0, 1.03032152, 0.0]])
    # by hand in the OpenSim frame, then (X, -Z, Y)
    moment_lab = np.zeros(3)
    for (vx, vy, vz), (px, py, pz), mm in zip(v, p, m):
        moment_lab += [py * vz - pz * vy, pz * vx - px * vz, px * vy - py * vx] + mm
    force_lab = v.sum(axis=0)
    np.testing.assert_allclose(trial.force[k], [force_lab[0], -force_lab[2], force_lab[1]], atol=1e-9)
    np.testing.assert_allclose(trial.moment[k], [moment_lab[0], -moment_lab[2], moment_lab[1]], atol=1e-9)
    # plate 1 is the left foot (calcn_l): its vertical force is the left foot's
    assert trial.measured.forces[k, trial.feet.index("L"), 2] == pytest.approx(373.73134494)
    assert trial.measured.free_moments[k, trial.feet.index("R")] == pytest.approx(1.03032152, abs=1e-9)


@needs_data
def test_trial_problem_geometry_from_markers_and_windows():
    trial = load_trial(path(".trc"), mass=67.0)
    problem, idx = trial.problem()
    assert problem.names == ("L", "R") and problem.mass == 67.0
    # feet of an adult: 0.2 .. 0.32 m long, 0.07 .. 0.14 m wide
    assert ((0.10 < problem.half_length) & (problem.half_length < 0.16)).all()
    assert ((0.035 < problem.half_width) & (problem.half_width < 0.07)).all()
    ds = trial.measured_double_support[idx]
    kin_ds = problem.support.all(axis=1)
    assert ds.sum() > 50 and kin_ds.sum() > 50
    # kinematic double support overlaps the measured one (events from markers only)
    assert (ds & kin_ds).sum() > 0.8 * ds.sum()
    # the demand is the whole ground reaction in the window: about body weight on average
    assert problem.force[:, 2].mean() / (67.0 * 9.81) == pytest.approx(1.0, abs=0.1)
    oracle, idx_o = trial.problem("plates")
    loaded = trial.plate_loaded[idx_o]
    some = loaded.any(axis=1)
    np.testing.assert_array_equal(oracle.support[some], loaded[some])


@needs_data
def test_missing_medial_malleolus_degrades_with_a_warning():
    trc = DATA / "schreiber2019/2015026/2015026_C4_04.trc"
    with pytest.warns(UserWarning, match="medial malleolus"):
        trial = load_trial(trc, mass=51.5)
    problem, _ = trial.problem()
    assert np.isfinite(problem.ankle_offset).all()
    assert any("TAM" in n for n in trial.notes)
