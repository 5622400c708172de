"""A recording in another laboratory's naming (OpenSim example gait style: markers
R.Heel, R.Toe.Tip, R.MT5, R.Ankle; plate columns ground_force_v* / 1_ground_force_v*,
ground_torque_* / 1_ground_torque_*) loads with settings only. The files are
synthetic and written here."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grfdist import equilibrium_residual, solve
from grfdist.human import LabSettings, load_trial
from grfdist.human.recordings.settings import DEFAULT_PRESET, SettingsError, preset_names, read_preset
from grfdist.human.validation import default_data_dir

MASS = 70.0
HEEL_R, HEEL_L = 0.0, 0.6  # heel positions along X [m]
Z_R, Z_L = 0.10, -0.10  # OpenSim Z (to the right) [m]
FOOT = 0.25  # heel to toe tip [m]


def _foot_markers(t, heel_x, z_side, lateral):
    """Heel, toe tip, fifth metatarsal head, lateral malleolus [mm], flat foot."""
    n = t.size
    def at(dx, dy, dz):
        return np.column_stack([np.full(n, heel_x + dx), np.full(n, dy), np.full(n, z_side + dz)]) * 1000
    return {"Heel": at(0.0, 0.03, 0.0), "Toe.Tip": at(FOOT, 0.03, 0.0),
            "MT5": at(0.18, 0.02, lateral * 0.04), "Ankle": at(0.06, 0.08, lateral * 0.035)}


def write_trc(path, t, markers):
    names = list(markers)
    lines = [f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
             f"100\t100\t{t.size}\t{len(names)}\tmm\t100\t1\t{t.size}",
             "Frame#\tTime\t" + "\t\t\t".join(names) + "\t\t",
             "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))), ""]
    for i, ti in enumerate(t):
        cells = [str(i + 1), f"{ti:.4f}"] + [f"{v:.6f}" for n in names for v in markers[n][i]]
        lines.append("\t".join(cells))
    path.write_text("\n".join(lines) + "\n")


def write_mot(path, t, plates):
    labels = ["time"]
    for force, point, torque in plates:
        labels += [f"{force[0]}{a}" for a in "xyz"] + [f"{point[0]}{a}" for a in "xyz"] + \
                  [f"{torque[0]}{a}" for a in "xyz"]
    rows = [np.column_stack([t] + [np.column_stack([f[1], p[1], m[1]]) for f, p, m in plates])]
    header = [path.stem, "version=1", f"nRows={t.size}", f"nColumns={len(labels)}",
              "inDegrees=no", "endheader", "\t".join(labels)]
    body = ["\t".join(f"{v:.8f}" for v in row) for row in rows[0]]
    path.write_text("\n".join(header + body) + "\n")


@pytest.fixture
def other_lab_trial(tmp_path):
    t_markers = np.arange(0.0, 1.0001, 0.01)
    markers = {}
    for side, heel_x, z_side, lateral in (("R", HEEL_R, Z_R, 1.0), ("L", HEEL_L, Z_L, -1.0)):
        for name, xyz in _foot_markers(t_markers, heel_x, z_side, lateral).items():
            markers[f"{side}.{name}"] = xyz
    pelvis = np.column_stack([300 + 1000 * t_markers, np.full(t_markers.size, 950.0), np.zeros(t_markers.size)])
    markers["R.ASIS"] = pelvis + [100, 0, 120]
    markers["L.ASIS"] = pelvis + [100, 0, -120]
    markers["V.Sacral"] = pelvis + [-100, 0, 0]
    write_trc(tmp_path / "walk.trc", t_markers, markers)

    t = np.arange(0.0, 1.0001, 0.001)
    share_l = np.clip((t - 0.4) / 0.2, 0.0, 1.0)  # load passes from R to L over 0.4 .. 0.6 s
    weight = MASS * 9.81
    def plate(share, cop_x, cop_z):
        fy = weight * share
        force = np.column_stack([0.05 * fy, fy, np.zeros_like(t)])
        point = np.column_stack([np.full(t.size, cop_x), np.zeros(t.size), np.full(t.size, cop_z)])
        torque = np.column_stack([np.zeros(t.size), 0.002 * fy, np.zeros(t.size)])
        return force, point, torque
    fr, pr, mr = plate(1 - share_l, HEEL_R + 0.18, Z_R)
    fl, pl, ml = plate(share_l, HEEL_L + 0.04, Z_L)
    write_mot(tmp_path / "walk_grf.mot", t, [
        (("ground_force_v", fr), ("ground_force_p", pr), ("ground_torque_", mr)),
        (("1_ground_force_v", fl), ("1_ground_force_p", pl), ("1_ground_torque_", ml))])
    return tmp_path


def other_lab_settings() -> LabSettings:
    """As it would come from YAML: plain dicts and lists."""
    feet = {side: {"heel": f"{side}.Heel", "toe": f"{side}.Toe.Tip", "fifth_met": f"{side}.MT5",
                   "lateral_malleolus": f"{side}.Ankle"} for side in ("R", "L")}
    plates = [{"force": "ground_force_v", "point": "ground_force_p", "torque": "ground_torque_", "foot": "R"},
              {"force": "1_ground_force_v", "point": "1_ground_force_p", "torque": "1_ground_torque_", "foot": "L"}]
    return LabSettings.from_dict({"feet": feet, "plates": plates,
                                  "pelvis_markers": ["R.ASIS", "L.ASIS", "V.Sacral"]})


def test_other_lab_trial_loads_with_settings_only(other_lab_trial):
    with pytest.warns(UserWarning, match="metatarsal"):
        trial = load_trial(other_lab_trial / "walk.trc", settings=other_lab_settings(), mass=MASS)
    assert trial.feet == ("R", "L")
    problem, idx = trial.problem("plates")
    # sole from heel to toe tip; width from the documented ratio (no first metatarsal)
    np.testing.assert_allclose(problem.half_length, [FOOT / 2, FOOT / 2], atol=1e-9)
    np.testing.assert_allclose(problem.half_width, [0.38 * FOOT / 2] * 2, atol=1e-9)
    np.testing.assert_allclose(problem.contact_yaw, 0.0, atol=1e-9)  # toes point along +X
    # OpenSim Z (right) becomes -y: the right foot is at y = -0.10
    np.testing.assert_allclose(problem.contact_positions[0, 0], [HEEL_R + FOOT / 2, -Z_R, 0.0], atol=1e-9)
    np.testing.assert_allclose(problem.contact_positions[0, 1], [HEEL_L + FOOT / 2, -Z_L, 0.0], atol=1e-9)
    # ankle: lateral malleolus moved onto the long axis, 6 cm from the heel, 8 cm up
    np.testing.assert_allclose(problem.ankle_offset[0], [0.06 - FOOT / 2, 0.0, 0.08], atol=1e-9)
    # measured feet: plate "ground_force" is R, "1_ground_force" is L
    k = int(np.argmin(np.abs(trial.time - 0.5)))
    assert trial.measured.forces[k, 0, 2] == pytest.approx(0.5 * MASS * 9.81, rel=1e-6)
    np.testing.assert_allclose(trial.measured.cops[k, 1], [HEEL_L + 0.04, -Z_L, 0.0], atol=1e-9)
    solution = solve(problem, "rocker_lever")
    residual = equilibrium_residual(problem, solution)
    assert np.abs(residual).max() <= 1e-9 * MASS * 9.81


def test_unknown_settings_keys_and_roles_are_named():
    with pytest.raises(SettingsError, match="markers_of_feet"):
        LabSettings.from_dict({"markers_of_feet": {}})
    with pytest.raises(SettingsError, match="'feet.R.hell'; did you mean 'heel'"):
        LabSettings.from_dict({"feet": {"R": {"hell": "R.Heel"}, "L": {"heel": "L.Heel"}}})
    with pytest.raises(SettingsError, match="foot 'X'"):
        LabSettings.from_dict({"plates": [{"force": "a", "point": "b", "torque": "c", "foot": "X"}]})


def test_event_methods_are_settings_and_bad_ones_are_named():
    settings = LabSettings.from_dict({"heel_strike_method": "foot_velocity", "toe_off_method": "zeni"})
    assert (settings.heel_strike_method, settings.toe_off_method) == ("foot_velocity", "zeni")
    with pytest.raises(SettingsError, match="toe_off_method"):
        LabSettings(toe_off_method="plates")
    with pytest.raises(SettingsError, match="heel_strike_speed"):
        LabSettings(heel_strike_method="acceleration", heel_strike_speed=0.3)
    with pytest.raises(SettingsError, match="heel_strike_speed"):
        LabSettings(heel_strike_speed=-0.3)
    # the earlier default stays reachable
    assert LabSettings(toe_off_method="zeni", heel_strike_speed=0.3).heel_strike_speed == 0.3


# --- the default preset, written out from the shared data's own marker names -------------

DATA = default_data_dir()
SHARED = Path("nowhere") if DATA is None else DATA / "schreiber2019"


def _side(p: str) -> dict:
    return {"asis": f"{p}_IAS", "psis": f"{p}_IPS", "acromion": f"{p}_SAE",
            "elbow_lateral": f"{p}_HLE", "elbow_medial": f"{p}_HME", "wrist_radial": f"{p}_RSP",
            "wrist_ulnar": f"{p}_UHE", "mc2": f"{p}_HM2", "mc5": f"{p}_HM5",
            "knee_lateral": f"{p}_FLE", "knee_medial": f"{p}_FME", "ankle_lateral": f"{p}_FAL",
            "ankle_medial": f"{p}_TAM", "heel": f"{p}_FCC", "mt1": f"{p}_FM1", "mt5": f"{p}_FM5"}


#: the settings every configuration had before the presets (README of the shared data:
#: markers L_/R_ FCC, FM1, FM2, FM5, FAL, TAM; OpenSim Y-up frame; plates from _grf.xml)
PREVIOUS_DEFAULTS = {
    "feet": {s: {"heel": f"{s}_FCC", "first_met": f"{s}_FM1", "second_met": f"{s}_FM2",
                 "fifth_met": f"{s}_FM5", "toe": None, "lateral_malleolus": f"{s}_FAL",
                 "medial_malleolus": f"{s}_TAM"} for s in ("L", "R")},
    "plates": None, "body_to_foot": {"calcn_l": "L", "calcn_r": "R"},
    "frame": ("x", "-z", "y"), "c3d_frame": ("-x", "-y", "z"), "marker_units": None,
    "walking_direction": "auto", "treadmill": None, "max_marker_gap": 0.1,
    "foot_length_range": (0.1, 0.4), "mass_tolerance": 0.25,
    "pelvis_markers": ("L_IAS", "R_IAS", "L_IPS", "R_IPS"), "ground_height": 0.0,
    "toe_extension": 0.35, "heel_strike_method": "zeni", "toe_off_method": "acceleration",
    "heel_strike_speed": None,
    "body_markers": {"trunk": {"c7": "CV7", "jugular_notch": "SJN"}, "left": _side("L"),
                     "right": _side("R")},
    "marker_cutoff": 6.0, "marker_lead": 0.0, "marker_lead_bound": 0.05,
    "marker_lead_min_correlation": 0.9,
}


def _plain(settings: LabSettings) -> dict:
    values = {name: getattr(settings, name) for name in PREVIOUS_DEFAULTS}
    values["feet"] = {name: markers.as_dict() for name, markers in settings.feet.items()}
    return values


def test_the_default_preset_gives_the_previous_defaults():
    assert LabSettings().preset == "schreiber2019" == DEFAULT_PRESET
    assert _plain(LabSettings()) == PREVIOUS_DEFAULTS
    assert LabSettings(preset="schreiber2019") == LabSettings() == LabSettings.from_dict({})
    assert list(LabSettings().feet) == ["L", "R"]  # the Problem's contact order


@pytest.mark.skipif(not SHARED.is_dir(), reason="shared gait data not present")
def test_the_default_preset_names_markers_of_the_shared_files():
    trc = SHARED / "2014001" / "2014001_C4_05.trc"
    names = set(trc.read_text().splitlines()[3].split("\t")[2:]) - {""}
    settings = LabSettings()
    named = {m for foot in settings.feet.values() for m in foot.as_dict().values() if m}
    named |= set(settings.pelvis_markers)
    named |= {m for part in settings.body_markers.values() for m in part.values() if m}
    assert named <= names, sorted(named - names)


def test_preset_values_are_overridden_key_by_key_and_body_markers_role_by_role():
    preset = read_preset("schreiber2019")
    assert preset["frame"] == ["x", "-z", "y"] and preset["feet"]["R"]["heel"] == "R_FCC"
    preset["frame"] = ["y", "x", "-z"]  # a copy: the shipped values stay
    assert read_preset("schreiber2019")["frame"] == ["x", "-z", "y"]
    settings = LabSettings.from_dict({"pelvis_markers": ["L_IAS", "R_IAS"], "marker_cutoff": 12,
                                      "body_markers": {"left": {"mc2": "L_MC2", "mc5": None}}})
    assert settings.pelvis_markers == ("L_IAS", "R_IAS") and settings.marker_cutoff == 12.0
    assert settings.body_markers["left"]["mc2"] == "L_MC2" and settings.body_markers["left"]["mc5"] is None
    assert settings.body_markers["left"]["asis"] == "L_IAS"  # the preset's other roles stay
    assert settings.body_markers["right"] == _side("R")
    assert settings.feet == LabSettings().feet and settings.frame == ("x", "-z", "y")
    # feet are replaced as a whole: another lab's names
    other = LabSettings.from_dict({"feet": {"left": {"heel": "LHEE"}, "right": {"heel": "RHEE"}}})
    assert list(other.feet) == ["left", "right"] and other.feet["left"].first_met is None


def test_unknown_preset_lists_the_shipped_ones_and_no_preset_needs_the_lab_names():
    assert "schreiber2019" in preset_names()
    with pytest.raises(SettingsError, match=r"preset: not a shipped preset; did you mean "
                                            r"'schreiber2019'\? \(presets: .*schreiber2019"):
        LabSettings(preset="schreiber")
    with pytest.raises(SettingsError, match="preset 'nolab'.*schreiber2019"):
        read_preset("nolab")
    with pytest.raises(SettingsError, match="missing settings key 'feet'"):
        LabSettings(preset=None)
    bare = dict(read_preset("schreiber2019"), preset=None, marker_lead="auto")
    assert LabSettings.from_dict(bare) == LabSettings(marker_lead="auto").replace(preset=None)


@pytest.mark.parametrize("name", preset_names())
def test_every_shipped_preset_validates_on_its_own(name):
    values = read_preset(name)
    assert set(values) <= set(LabSettings.model_fields) - {"preset"}
    LabSettings.from_dict({**values, "preset": None})


def test_replace_returns_a_validated_copy():
    settings = LabSettings(marker_lead="auto")
    changed = settings.replace(marker_lead=0.012, marker_cutoff=10)
    assert (changed.marker_lead, changed.marker_cutoff) == (0.012, 10.0)
    assert (settings.marker_lead, settings.marker_cutoff) == ("auto", 6.0)
    assert changed.feet == settings.feet and changed.body_markers == settings.body_markers
    with pytest.raises(SettingsError, match="marker_cutoff"):
        settings.replace(marker_cutoff=-1)
    with pytest.raises(Exception):
        settings.marker_cutoff = 3.0  # frozen


@pytest.mark.parametrize("values, field", [
    ({"feet": ["L", "R"]}, "feet: Input should be a valid dictionary"),
    ({"feet": {"L": {"heel": "L_FCC"}}}, "feet: .*exactly two feet"),
    ({"feet": {"L": {"toe": "a"}, "R": {"heel": "b"}}}, "foot 'L' needs at least a heel"),
    ({"feet": {"L": {"heel": 3}, "R": {"heel": "b"}}}, r"feet\.L\.heel"),
    ({"marker_cutoff": "abc"}, "marker_cutoff: Input should be a valid number"),
    ({"marker_cutoff": [6]}, "marker_cutoff: Input should be a valid number"),
    ({"marker_cutoff": float("inf")}, "marker_cutoff"),
    ({"max_marker_gap": "abc"}, "max_marker_gap: Input should be a valid number"),
    ({"max_marker_gap": float("nan")}, "max_marker_gap"),
    ({"mass_tolerance": 0.0}, "mass_tolerance"),
    ({"mass_tolerance": 1.5}, "mass_tolerance"),
    ({"mass_tolerance": True}, "mass_tolerance: expected a number"),
    ({"pelvis_markers": "L_IAS"}, "pelvis_markers: Input should be a valid tuple"),
    ({"pelvis_markers": [1, 2]}, r"pelvis_markers\.0"),
    ({"foot_length_range": [0.4, 0.1]}, "foot_length_range: must be"),
    ({"foot_length_range": [-0.1, 0.4]}, "foot_length_range: must be"),
    ({"foot_length_range": [0.1]}, "foot_length_range"),
    ({"frame": ["x", "y"]}, "frame: must name three axes"),
    ({"frame": ["x", "x", "y"]}, "frame: .*exactly once"),
    ({"frame": ["x", "y", "-z"]}, "frame: .*left-handed"),
    ({"c3d_frame": "xyz"}, "c3d_frame"),
    ({"walking_direction": "forward"}, "walking_direction: Input should be 'auto'"),
    ({"marker_units": 5}, "marker_units: Input should be a valid string"),
    ({"marker_units": "inch"}, "marker_units: must be mm, cm, m"),
    ({"treadmill": {"belt_sped": 1.0}}, "treadmill: unknown key 'belt_sped'; did you mean 'belt_speed'"),
    ({"treadmill": {"belt_speed": "fast"}}, "belt_speed"),
    ({"treadmill": 1.2}, "treadmill: Input should be a valid dictionary"),
    ({"marker_lead": "soon"}, "marker_lead: must be a finite time"),
    ({"marker_lead": True}, "marker_lead: must be a finite time"),
    ({"marker_lead": 0.08}, "beyond \\+-marker_lead_bound"),
    ({"heel_strike_method": 3}, "heel_strike_method: Input should be 'zeni'"),
    ({"body_markers": ["c7"]}, "body_markers: Input should be a valid dictionary"),
    ({"body_markers": {"head": {"top": "X"}}}, "body_markers: unknown part 'head'"),
    ({"plates": {"force": "a"}}, "plates: Input should be a valid tuple"),
    ({"plates": [{"force": "a", "point": "b", "torque": "c"}]}, r"missing settings key 'plates\.0\.foot'"),
    ({"plates": [{"force": "a", "point": "b", "torque": "c", "foot": "L", "side": "l"}]},
     r"unknown settings key 'plates\.0\.side'"),
    ({"marker_cutof": 15}, "unknown settings key 'marker_cutof'; did you mean 'marker_cutoff'"),
])
def test_bad_values_are_one_line_naming_the_field(values, field):
    with pytest.raises(SettingsError, match=field) as caught:
        LabSettings.from_dict(values)
    assert "\n" not in str(caught.value)
