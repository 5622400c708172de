"""Recorded data through configuration alone: readers that tolerate header formatting
and check every row, the ``data`` section (trial mappings, force-file pattern, masses,
citation, windows), treadmill and walking-direction settings, and the checks that
exclude a trial with its reason. Files are written in tmp_path (copies of shared
trials of Schreiber & Moissenet 2019 where real walking is needed)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from grfdist.experiment.results import RunError
from grfdist.human import read_mot, read_trc
from grfdist.human.recordings.readers import ReaderError
from grfdist.human.recordings.settings import LabSettings, SettingsError

from recorded_files import SHARED, copy_trial, run_recorded, vertical_scores, write_trc

needs_data = pytest.mark.skipif(SHARED is None, reason="gait data folder not found")
TRIAL = "2014001_C4_05"
MASS = 67.0  # kg, anthropometrics.csv of subject 2014001
STRATEGIES = [{"name": "rocker_lever"}, {"name": "pseudo_inverse"}]


def _markers(n=5):
    t = np.arange(n) * 0.01
    return t, {"A": np.column_stack([t * 1000, np.ones(n), np.zeros(n)]),
               "B": np.column_stack([np.ones(n), t * 500, np.full(n, 3.0)])}


# -------------------------------------------------------------------- readers
def test_trc_header_with_empty_cells_pairs_keys_with_values(tmp_path):
    t, markers = _markers()
    path = write_trc(tmp_path / "padded.trc", t, markers, units="mm", doubled_tabs=True)
    data = read_trc(path)
    assert data.units == "mm" and data.rate == 100.0 and data.names == ["A", "B"]
    np.testing.assert_allclose(data.positions["B"][:, 1], t * 500)


def test_trc_units_from_settings_override_the_file(tmp_path):
    t, markers = _markers()
    path = write_trc(tmp_path / "m.trc", t, markers, units="238")
    with pytest.raises(ReaderError, match=r"m\.trc: line 3: marker units '238'.*marker_units"):
        read_trc(path)
    assert read_trc(path, units="mm").scale_to_metres() == 1e-3


def test_a_short_trc_row_is_an_error_naming_file_and_line(tmp_path):
    t, markers = _markers()
    path = write_trc(tmp_path / "short.trc", t, markers)
    lines = path.read_text().splitlines()
    lines[8] = "\t".join(lines[8].split("\t")[:-2])  # third data row loses two cells
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ReaderError, match=r"short\.trc: line 9: .*header gives 8"):
        read_trc(path)


def test_trc_gap_cells_are_nan_and_bad_numbers_name_the_marker(tmp_path):
    t, markers = _markers()
    markers["B"][2] = np.nan
    path = write_trc(tmp_path / "gap.trc", t, markers)
    assert np.isnan(read_trc(path).positions["B"][2]).all()
    lines = path.read_text().splitlines()
    lines[7] = lines[7].replace("\t5.000000\t", "\t5OO\t")  # row 2, marker B's Y
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ReaderError, match=r"gap\.trc: line 8: '5OO' \(B\)"):
        read_trc(path)


def test_mot_rows_are_checked_against_the_labels(tmp_path):
    body = "name\nendheader\ntime\tfx\tfy\n0.0\t1.0\t2.0\n0.001\t\t1.0\t2.0\n"
    path = tmp_path / "pad.mot"
    path.write_text(body)  # a doubled tab is padding: three values, three labels
    np.testing.assert_allclose(read_mot(path).to_numpy(), [[0, 1, 2], [0.001, 1, 2]])
    path.write_text("name\nendheader\ntime\tfx\tfy\n0.0\t1.0\t2.0\n0.001\t1.0\n")
    with pytest.raises(ReaderError, match=r"pad\.mot: line 5: 2 values where the header gives 3"):
        read_mot(path)
    path.write_text("name\nendheader\ntime\tfx\tfy\n0.0\t1.0\tx\n")
    with pytest.raises(ReaderError, match=r"line 4: 'x' in column 'fy'"):
        read_mot(path)


def test_new_settings_are_validated():
    with pytest.raises(SettingsError, match="walking_direction"):
        LabSettings(walking_direction="forward")
    with pytest.raises(SettingsError, match="belt_speed"):
        LabSettings(treadmill={"belt_speed": -1})
    with pytest.raises(SettingsError, match="marker_units"):
        LabSettings(marker_units="inch")
    assert LabSettings.from_dict({"treadmill": {"belt_speed": "auto"}}).treadmill == {"belt_speed": "auto"}


# -------------------------------------------------------------------- data section
def _run(data: dict, tmp_path, write=False, strategies=STRATEGIES):
    return run_recorded(data, tmp_path, write, strategies)


def _vertical(result, strategy="rocker_lever") -> pd.Series:
    return vertical_scores(result, strategy)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """Scores of the unchanged shared trial."""
    folder = tmp_path_factory.mktemp("ref")
    copy_trial(TRIAL, folder / "s1")
    return _run({"dir": str(folder), "mass": MASS}, folder)


@needs_data
def test_trial_mappings_with_other_names_score_like_the_original(tmp_path, reference):
    copy_trial(TRIAL, tmp_path / "lab", stem="walk01", forces="forces/{stem}.mot")
    data = {"dir": str(tmp_path / "lab"), "trials": [
        {"markers": "walk01.trc", "forces": "forces/walk01.mot", "subject": "P1", "mass": MASS,
         "condition": "slow"}]}
    result = _run(data, tmp_path, write=True)
    rows = result.validation
    assert set(rows.subject) == {"P1"} and set(rows.condition) == {"slow"}
    assert _vertical(result)["walk01"] == pytest.approx(_vertical(reference)[TRIAL], rel=1e-9)
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["citation"] is None  # no citation unless data.citation gives one
    assert "Data:" not in (tmp_path / "out" / "validation_summary.md").read_text()
    # the same through a force-file pattern and a per-subject mass
    pattern = _run({"dir": str(tmp_path / "lab"), "forces": "forces/{stem}.mot",
                    "masses": {"lab": MASS}, "citation": "Lab 2026"}, tmp_path)
    assert _vertical(pattern)["walk01"] == pytest.approx(_vertical(reference)[TRIAL], rel=1e-9)


@needs_data
def test_a_missing_force_file_is_named_or_listed(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1")
    copy_trial(TRIAL, tmp_path / "s1", stem="other", forces="elsewhere/{stem}_grf.mot")
    with pytest.raises(RunError, match=r"force file .*other_grf\.mot does not exist.*markers .*other\.trc"):
        _run({"dir": str(tmp_path), "mass": MASS, "trials": ["s1/other.trc"]}, tmp_path)
    # scanning the folder: the one without a force file is an exclusion, listed
    result = _run({"dir": str(tmp_path), "mass": MASS}, tmp_path, write=True)
    assert _vertical(result).notna().to_dict() == {TRIAL: True, "other": False}
    errors = result.validation.set_index("trial")["error"]
    assert "no force file" in errors["other"].iloc[0]
    listed = pd.read_csv(tmp_path / "out" / "validation_excluded.csv")
    assert list(listed.trial) == ["other"] and "data.forces" in listed.reason[0]


@needs_data
def test_masses_come_from_the_data_section(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1")
    with pytest.raises(RunError, match=r"no body mass for subject 's1'.*data\.mass.*data\.masses\.s1"):
        _run({"dir": str(tmp_path)}, tmp_path)
    (tmp_path / "body.csv").write_text("id;kg\ns1;67\n")
    table = _run({"dir": str(tmp_path), "anthropometrics": {
        "file": "body.csv", "subject_column": "id", "mass_column": "kg"}}, tmp_path)
    given = _run({"dir": str(tmp_path), "masses": {"s1": 67.0}, "mass": 10.0}, tmp_path)
    assert _vertical(table)[TRIAL] == pytest.approx(_vertical(given)[TRIAL], rel=1e-12)


@needs_data
def test_best_and_all_windows_agree_on_a_trial_with_one_double_support_on_the_plates(tmp_path, reference):
    copy_trial(TRIAL, tmp_path / "s1")
    best = _run({"dir": str(tmp_path), "mass": MASS, "windows": "best"}, tmp_path)
    assert _vertical(best)[TRIAL] == pytest.approx(_vertical(reference)[TRIAL], rel=1e-12)
    assert (reference.summary["windows"] == 1).all()


# -------------------------------------------------------------------- treadmill, direction
@needs_data
@pytest.mark.parametrize("speed", [1.2, "auto"])
def test_a_treadmill_copy_scores_like_the_overground_trial(tmp_path, reference, speed):
    copy_trial(TRIAL, tmp_path / "s1", belt=1.2)
    result = _run({"dir": str(tmp_path), "mass": MASS,
                   "settings": {"treadmill": {"belt_speed": speed}}}, tmp_path)
    tolerance = 1e-6 if speed == 1.2 else 0.05  # % BW; auto: the speed is estimated
    for strategy in ("rocker_lever", "pseudo_inverse"):
        assert _vertical(result, strategy)[TRIAL] == pytest.approx(
            _vertical(reference, strategy)[TRIAL], abs=tolerance)


@needs_data
def test_a_treadmill_trial_read_as_overground_warns(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1", belt=1.35)  # the subject walks at 1.43 m/s
    with pytest.warns(UserWarning, match="pelvis travels only 0.1"):
        from grfdist.human import load_trial
        load_trial(tmp_path / "s1" / f"{TRIAL}.trc", mass=MASS)


@needs_data
def test_a_pelvis_drifting_backwards_on_a_treadmill(tmp_path, reference):
    """A belt faster than the walking speed: the pelvis drifts backwards, the walking
    direction from it is reversed, so the feet lie on the wrong sides of it (the error
    says which settings to look at); with the treadmill setting the scores are the
    overground ones."""
    copy_trial(TRIAL, tmp_path / "s1", belt=1.6)
    with pytest.raises(RunError, match="wrong sides|walking direction is reversed.*walking_direction.*treadmill"):
        _run({"dir": str(tmp_path), "mass": MASS}, tmp_path)
    result = _run({"dir": str(tmp_path), "mass": MASS,
                   "settings": {"treadmill": {"belt_speed": "auto"}}}, tmp_path)
    assert _vertical(result)[TRIAL] == pytest.approx(_vertical(reference)[TRIAL], abs=0.05)


@needs_data
def test_a_reversed_walking_direction_is_named_in_the_error(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1")
    with pytest.raises(RunError, match="walking_direction"):
        _run({"dir": str(tmp_path), "mass": MASS, "settings": {"walking_direction": "-x"}}, tmp_path)
    given = _run({"dir": str(tmp_path), "mass": MASS, "settings": {"walking_direction": "+x"}},
                 tmp_path)
    assert _vertical(given)[TRIAL] < 3.0


# -------------------------------------------------------------------- checks and exclusions
@needs_data
def test_a_long_marker_gap_in_the_window_excludes_it_and_the_others_are_scored(tmp_path, reference):
    copy_trial(TRIAL, tmp_path / "s1")
    # the double support on the plates of this trial is near 0.55-0.70 s
    copy_trial(TRIAL, tmp_path / "s1", stem="gappy", gap=("L_FCC", 0.5, 0.75))
    result = _run({"dir": str(tmp_path), "mass": MASS}, tmp_path)
    scores = _vertical(result)
    assert scores[TRIAL] == pytest.approx(_vertical(reference)[TRIAL], rel=1e-12)
    assert np.isnan(scores["gappy"])
    error = result.validation.set_index("trial")["error"]["gappy"].iloc[0]
    assert "L_FCC" in error and "max_marker_gap" in error
    # a short gap (spline-filled, within the limit) is scored
    copy_trial(TRIAL, tmp_path / "s2", stem="short_gap", gap=("L_FCC", 0.6, 0.65))
    short = _run({"dir": str(tmp_path / "s2"), "mass": MASS}, tmp_path)
    assert np.isfinite(_vertical(short)["short_gap"])


@needs_data
def test_units_that_lie_are_caught_by_the_foot_length(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1", units="m")  # millimetres declared as metres
    with pytest.raises(RunError, match=r"no trial scored.*s1.*foot L is 2\d\d m long.*marker_units"):
        _run({"dir": str(tmp_path), "mass": MASS}, tmp_path)
    fixed = _run({"dir": str(tmp_path), "mass": MASS, "settings": {"marker_units": "mm"}}, tmp_path)
    assert np.isfinite(_vertical(fixed)[TRIAL])


@needs_data
def test_a_wrong_body_mass_excludes_the_trial(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1")
    with pytest.raises(RunError, match=r"subject s1.*x the body weight of 40 kg.*mass_tolerance"):
        _run({"dir": str(tmp_path), "mass": 40.0}, tmp_path)


@needs_data
def test_each_foot_needs_a_plate(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1")
    plates = [{"force": f"ground_force_{i}_v", "point": f"ground_force_{i}_p",
               "torque": f"ground_force_{i}_m", "foot": "L"} for i in (1, 2)]
    with pytest.raises(RunError, match=r"each foot needs a plate.*'L': 2, 'R': 0"):
        _run({"dir": str(tmp_path), "mass": MASS, "settings": {"plates": plates}}, tmp_path)


@needs_data
def test_a_missing_marker_names_the_setting_and_lists_the_file(tmp_path):
    copy_trial(TRIAL, tmp_path / "s1", rename={"L_FCC": "LHEE"}, drop=("L_FAL",))
    with pytest.raises(RunError, match=r"data\.settings\.feet\.L\.heel = 'L_FCC'.*LHEE"):
        _run({"dir": str(tmp_path), "mass": MASS}, tmp_path)


# -------------------------------------------------------------------- anatomical foot geometry
def _roles(**names):
    return {side: {role: f"{side}_{m}" for role, m in names.items()} for side in "LR"}


@needs_data
@pytest.mark.parametrize("trial", ["2014001_C4_05", "2014029_C4_05"])
def test_reduced_marker_sets_give_the_same_sole_and_scores(tmp_path, trial):
    """The sole runs heel to toe tip whatever the markers: without the first metatarsal
    and the medial malleolus, or with only heel, fifth metatarsal and a toe tip, each
    trial's scores stay within 0.5 % BW of the full set's."""
    copy_trial(trial, tmp_path / "s1", toe="TOE")
    mass = {"2014001_C4_05": 67.0, "2014029_C4_05": 89.9}[trial]  # anthropometrics.csv
    full = _run({"dir": str(tmp_path), "mass": mass}, tmp_path)
    reduced = {"no FM1, TAM": _roles(heel="FCC", second_met="FM2", fifth_met="FM5",
                                     lateral_malleolus="FAL"),
               "heel, FM5, toe": _roles(heel="FCC", fifth_met="FM5", toe="TOE",
                                        lateral_malleolus="FAL")}
    for label, feet in reduced.items():
        result = _run({"dir": str(tmp_path), "mass": mass, "settings": {"feet": feet}}, tmp_path)
        for strategy in ("rocker_lever", "pseudo_inverse"):
            assert _vertical(result, strategy)[trial] == pytest.approx(
                _vertical(full, strategy)[trial], abs=0.5), (label, strategy)


def test_a_fifth_metatarsal_alone_gives_the_foot_axis_and_length():
    """A flat right foot along +x, length 0.26 m: heel at the origin, fifth head at
    0.635 L from the heel and half the foot width to the side (lateral: -y), the left
    foot (medial reference) at +y."""
    from grfdist.human.body.feet import FIFTH_MET_FRACTION, WIDTH_TO_LENGTH, foot_geometry
    length, t = 0.26, 50
    side = WIDTH_TO_LENGTH / 2 * length
    along = np.sqrt((FIFTH_MET_FRACTION * length) ** 2 - side ** 2)
    heel = np.zeros((t, 3))
    fifth = np.tile([along, -side, 0.0], (t, 1))
    with pytest.warns(UserWarning, match="turned 17.4 deg"):
        geo = foot_geometry("R", {"heel": heel, "fifth_met": fifth},
                            medial=np.tile([0.3, 0.2, 0.0], (t, 1)))
    np.testing.assert_allclose(geo.yaw, 0.0, atol=1e-9)
    assert 2 * geo.half_length == pytest.approx(length, rel=1e-9)
    np.testing.assert_allclose(geo.centre[:, :2], np.tile([length / 2, 0.0], (t, 1)), atol=1e-9)


@needs_data
def test_one_corrupt_trial_among_others_is_excluded_and_listed(tmp_path, reference):
    copy_trial(TRIAL, tmp_path / "s1")
    broken = copy_trial(TRIAL, tmp_path / "s1", stem="broken")
    lines = broken.read_text().splitlines()
    lines[40] = "\t".join(lines[40].split("\t")[:20])  # a row cut short
    broken.write_text("\n".join(lines) + "\n")
    result = _run({"dir": str(tmp_path), "mass": MASS}, tmp_path, write=True)
    assert _vertical(result)[TRIAL] == pytest.approx(_vertical(reference)[TRIAL], rel=1e-12)
    listed = pd.read_csv(tmp_path / "out" / "validation_excluded.csv")
    assert list(listed.trial) == ["broken"]
    assert "broken.trc: line 41: 20 values where the header gives 158" in listed.reason[0]
    assert result.summary.set_index("strategy").loc["rocker_lever", "failed_trials"] == 1


@needs_data
def test_a_plate_double_support_is_scored_once(tmp_path):
    """With the earlier event settings, the windows of three kinematic double supports
    of this trial reach into its one plate double support; it belongs to one of them,
    so 'all' scores one window, the same as 'best'."""
    copy_trial("2014001_C5_01", tmp_path / "s1")
    settings = {"toe_off_method": "zeni", "heel_strike_speed": 0.3}
    every = _run({"dir": str(tmp_path), "mass": MASS, "settings": settings}, tmp_path)
    best = _run({"dir": str(tmp_path), "mass": MASS, "settings": settings, "windows": "best"},
                tmp_path)
    assert (every.summary["windows"] == 1).all()
    assert _vertical(every)["2014001_C5_01"] == pytest.approx(_vertical(best)["2014001_C5_01"], rel=1e-12)
