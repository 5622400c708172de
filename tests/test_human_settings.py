"""A recording in another laboratory's naming (OpenSim example gait style: markers
R.Heel, R.Toe.Tip, R.MT5, R.Ankle; plate columns ground_force_v* / 1_ground_force_v*,
ground_torque_* / 1_ground_torque_*) loads with settings only. The files are
synthetic and written here."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist import equilibrium_residual, solve
from grfdist.human import LabSettings, load_trial
from grfdist.human.recordings.settings import SettingsError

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
