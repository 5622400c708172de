"""The width ratios that place a joint centre without its medial marker
(``data.settings.medial_widths``, grfdist.human.body.medial_widths): a changed ratio moves
the estimated ankle, knee or elbow centre by half the width difference along the medial
direction, both computed here from the marker positions alone; the defaults keep the
shared laboratory's medians; the setting reaches the body model from the lab settings,
merges over a preset ratio by ratio, and bad values are refused naming the field."""

import numpy as np
import pytest

from grfdist.human.body.medial_widths import MedialWidths
from grfdist.human.body.segments import body_model
from grfdist.human.recordings import lab_presets
from grfdist.human.recordings.settings import LabSettings, SettingsError
from grfdist.human.validation import default_data_dir, load_cases
from test_human_segments import IDENTITY, MASS, markers

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
TRIAL = "schreiber2019/2014050/2014050_C5_05.trc"
SIDES = {"left": ("L_", -1.0), "right": ("R_", 1.0)}


def _sway(t, p):
    """The posture turning about the vertical by up to 0.4 rad and tilting sideways by up
    to 0.15 rad (so the medial directions change from frame to frame), walking forward."""
    yaw, roll = 0.4 * np.sin(2 * np.pi * 0.5 * t), 0.15 * np.sin(2 * np.pi * 0.8 * t)
    cy, sy, cr, sr = np.cos(yaw), np.sin(yaw), np.cos(roll), np.sin(roll)
    x, y, z = p
    y_rolled, z_rolled = cr * y - sr * z, sr * y + cr * z
    return np.stack([cy * x - sy * y_rolled + 1.2 * t, sy * x + cy * y_rolled,
                     np.broadcast_to(z_rolled, t.shape)], axis=1)


def _without(role: str) -> dict:
    body = LabSettings().body_markers
    return {part: {**roles, **({role: None} if part != "trunk" else {})} for part, roles in body.items()}


def _unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _medial(towards, lateral, axis_end):
    """``towards`` made perpendicular to the axis from ``lateral`` to ``axis_end``, unit."""
    axis = _unit(axis_end - lateral)
    return _unit(towards - (towards * axis).sum(axis=1, keepdims=True) * axis)


def _width(pos, a, b):
    return float(np.median(np.linalg.norm(pos[a] - pos[b], axis=1)))


def _models(role: str, **ratios):
    data = markers(_sway)
    body = _without(role)
    default = body_model(data, body, IDENTITY, MASS, "male", None)
    changed = body_model(data, body, IDENTITY, MASS, "male", None, MedialWidths(**ratios))
    return data.positions, default, changed


@pytest.mark.parametrize("side", SIDES)
def test_the_ankle_ratio_moves_the_ankle_centre_by_half_the_width_difference_medially(side):
    prefix, right = SIDES[side]
    pos, default, changed = _models("ankle_medial", ankle_to_knee=0.9)
    m = lambda name: pos[prefix + name]  # noqa: E731
    knee_width = _width(pos, prefix + "FLE", prefix + "FME")
    medial = _medial(_unit(m("FME") - m("FLE")), m("FAL"), 0.5 * (m("FLE") + m("FME")))
    ankle = f"{side}_foot"
    np.testing.assert_allclose(changed.origins[ankle] - default.origins[ankle],
                               0.5 * (0.9 - 0.71) * knee_width * medial, atol=1e-12)
    # the default ratio is the shared laboratory's median, 0.71, as before it was a setting
    np.testing.assert_allclose(default.origins[ankle], m("FAL") + 0.5 * 0.71 * knee_width * medial,
                               atol=1e-12)
    np.testing.assert_array_equal(changed.origins[f"{side}_shank"], default.origins[f"{side}_shank"])
    assert (f"{side} ankle centre estimated: no medial malleolus marker; lateral malleolus "
            f"moved {500 * 0.9 * knee_width:.0f} mm medially") in changed.notes


#: (dropped role, ratio, its value here, default, lateral marker, reference width markers
#: ("{p}": the side's prefix), proximal and distal segment of the joint)
PELVIS_Z_JOINTS = {
    "knee": ("knee_medial", "knee_to_pelvis", 0.7, 0.52, "FLE", ("L_IAS", "R_IAS"), "thigh", "shank"),
    "elbow": ("elbow_medial", "elbow_to_wrist", 1.5, 1.08, "HLE", ("{p}RSP", "{p}UHE"), "arm", "forearm"),
}


@pytest.mark.parametrize("side", SIDES)
@pytest.mark.parametrize("joint", PELVIS_Z_JOINTS)
def test_the_knee_and_elbow_ratios_move_the_centre_by_half_the_width_difference_medially(joint, side):
    """Along the pelvis's left-to-right axis made perpendicular to the segment (from the
    lateral marker to the hip or shoulder centre, which do not depend on the ratio)."""
    role, key, value, default_value, lateral, reference, upper, lower = PELVIS_Z_JOINTS[joint]
    prefix, right = SIDES[side]
    pos, default, changed = _models(role, **{key: value})
    width = _width(pos, *(name.format(p=prefix) for name in reference))
    proximal = default.origins[f"{side}_{upper}"]
    np.testing.assert_array_equal(changed.origins[f"{side}_{upper}"], proximal)
    medial = _medial(-right * _unit(pos["R_IAS"] - pos["L_IAS"]), pos[prefix + lateral], proximal)
    centre = f"{side}_{lower}"
    np.testing.assert_allclose(changed.origins[centre] - default.origins[centre],
                               0.5 * (value - default_value) * width * medial, atol=1e-12)
    np.testing.assert_allclose(default.origins[centre],
                               pos[prefix + lateral] + 0.5 * default_value * width * medial, atol=1e-12)
    # the medial malleolus is recorded: the ankle centre stays the malleoli's midpoint
    np.testing.assert_allclose(changed.origins[f"{side}_foot"],
                               0.5 * (pos[prefix + "FAL"] + pos[prefix + "TAM"]), atol=1e-12)


def test_the_ratios_do_not_touch_a_body_with_every_medial_marker():
    data = markers(_sway)
    body = LabSettings().body_markers
    default = body_model(data, body, IDENTITY, MASS, "male", None)
    odd = body_model(data, body, IDENTITY, MASS, "male", None, MedialWidths(
        ankle_to_knee=2.0, knee_to_pelvis=2.0, elbow_to_wrist=2.0))
    for key in default.coms:
        np.testing.assert_array_equal(odd.coms[key], default.coms[key])
    pos = data.positions
    np.testing.assert_allclose(default.origins["left_shank"], 0.5 * (pos["L_FLE"] + pos["L_FME"]), atol=1e-12)


@needs_data
def test_the_lab_settings_ratio_reaches_the_body_demand_of_a_recorded_trial():
    """Read without the medial knee markers, once with each knee ratio: the notes give
    the lateral epicondyles moved by half the ratio times the trial's inter-ASIS width,
    and the demand changes."""
    from grfdist.human import read_trc
    no_knee = {part: {role: None} for part, role in (("left", "knee_medial"), ("right", "knee_medial"))}
    runs = {}
    for ratio in (0.52, 0.62):
        settings = LabSettings(body_markers=no_knee, medial_widths={"knee_to_pelvis": ratio})
        assert settings.body_markers["left"]["knee_medial"] is None
        runs[ratio] = load_cases(DATA, trials=[DATA / TRIAL], demand="markers", settings=settings)
    raw = read_trc(DATA / TRIAL)
    asis = float(np.nanmedian(np.linalg.norm(raw.positions["R_IAS"] - raw.positions["L_IAS"], axis=1)))
    asis_mm = 1000.0 * raw.scale_to_metres() * asis
    for ratio, prepared in runs.items():
        moved = [int(note.rsplit("moved ", 1)[1].split(" mm")[0]) for note in prepared.notes
                 if "knee centre estimated" in note]
        assert len(moved) == 2 and all(abs(mm - 0.5 * ratio * asis_mm) <= 1.0 for mm in moved), moved
    first, second = runs[0.52].cases[0].problem, runs[0.62].cases[0].problem
    assert not np.allclose(first.moment, second.moment, rtol=0, atol=1e-6)


def test_a_preset_sets_the_ratios_and_a_configuration_overrides_one_of_them(tmp_path, monkeypatch):
    import yaml
    assert LabSettings().medial_widths == MedialWidths(ankle_to_knee=0.71, knee_to_pelvis=0.52,
                                                       elbow_to_wrist=1.08)  # the shipped preset sets none
    preset = dict(lab_presets.read_preset(lab_presets.DEFAULT_PRESET))
    preset["medial_widths"] = {"ankle_to_knee": 0.8, "elbow_to_wrist": 1.2}
    (tmp_path / "widelab.yaml").write_text(yaml.safe_dump(preset))
    monkeypatch.setattr(lab_presets, "PRESETS_DIR", tmp_path)
    from_preset = LabSettings(preset="widelab").medial_widths
    assert (from_preset.ankle_to_knee, from_preset.knee_to_pelvis, from_preset.elbow_to_wrist) == (0.8, 0.52, 1.2)
    given = LabSettings.from_dict({"preset": "widelab", "medial_widths": {"elbow_to_wrist": 1.0}})
    assert given.medial_widths == MedialWidths(ankle_to_knee=0.8, elbow_to_wrist=1.0)


@pytest.mark.parametrize("widths, expect", [
    ({"ankle_to_knee": 0.0}, "medial_widths.ankle_to_knee: Input should be greater than or equal to 0.2"),
    ({"knee_to_pelvis": -0.5}, "medial_widths.knee_to_pelvis"),
    ({"elbow_to_wrist": 3.5}, "medial_widths.elbow_to_wrist: Input should be less than or equal to 3"),
    ({"ankle_to_knee": float("nan")}, "medial_widths.ankle_to_knee: Input should be a finite number"),
    ({"knee_to_pelvis": float("inf")}, "medial_widths.knee_to_pelvis: Input should be a finite number"),
    ({"elbow_to_wrist": True}, "medial_widths.elbow_to_wrist: expected a number (a width ratio), got a boolean"),
    ({"ankle_to_knee": "wide"}, "medial_widths.ankle_to_knee: expected a number"),
    ({"ankle_to_kne": 0.7}, "unknown settings key 'medial_widths.ankle_to_kne'; did you mean 'ankle_to_knee'?"),
    (0.7, "medial_widths: Input should be a valid dictionary"),
])
def test_bad_ratios_are_refused_in_one_line_naming_the_field(widths, expect):
    with pytest.raises(SettingsError) as info:
        LabSettings(medial_widths=widths)
    assert expect in str(info.value) and "\n" not in str(info.value), str(info.value)
    with pytest.raises(SettingsError, match="medial_widths"):
        LabSettings.from_dict({"medial_widths": widths})


def test_the_ratios_are_frozen():
    widths = LabSettings().medial_widths
    with pytest.raises(Exception, match="frozen"):
        widths.ankle_to_knee = 0.9


def test_a_trials_width_ratios_are_its_median_marker_widths_over_each_other():
    """The posture's widths by hand: malleoli 0.12 - 0.05, epicondyles 0.14 - 0.04,
    inter-ASIS 2 x 0.12, humeral epicondyles 0.22 - 0.16, styloids 0.03 + 0.02 (m); a
    moving body keeps them, a unit does not change them, a missing marker drops its side,
    and frames where a marker is not seen are left out."""
    from grfdist.human.body.medial_widths import trial_width_ratios
    body = LabSettings().body_markers
    positions = markers(_sway).positions
    expected = {"ankle_to_knee": 0.07 / 0.10, "knee_to_pelvis": 0.10 / 0.24, "elbow_to_wrist": 0.06 / 0.05}
    got = trial_width_ratios(positions, body)
    for key, value in expected.items():
        assert got[key] == pytest.approx([value, value], rel=1e-9), key
    in_mm = {name: 1000.0 * xyz for name, xyz in positions.items()}
    in_mm_ratios = trial_width_ratios(in_mm, body)
    for key, values in got.items():
        assert in_mm_ratios[key] == pytest.approx(values, rel=1e-12), key
    fewer = {name: xyz for name, xyz in positions.items() if name != "R_TAM"}
    gaps = {**fewer, "L_HME": np.where(np.arange(len(fewer["L_HME"]))[:, None] < 50, np.nan, fewer["L_HME"])}
    partial = trial_width_ratios(gaps, body)
    assert partial["ankle_to_knee"] == pytest.approx([0.7]) and len(partial["elbow_to_wrist"]) == 2
    assert trial_width_ratios({}, body) == {key: [] for key in expected}


@needs_data
def test_the_measuring_script_gives_the_shared_labs_ratios_near_the_defaults(capsys):
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "experiments" / "medial_widths.py"
    spec = importlib.util.spec_from_file_location("medial_widths_script", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    assert script.main(["--data", str(DATA)]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    import yaml
    measured = LabSettings(medial_widths=yaml.safe_load(last)["medial_widths"]).medial_widths
    for key, value in MedialWidths():
        assert abs(getattr(measured, key) - value) <= 0.02, (key, getattr(measured, key), value)
