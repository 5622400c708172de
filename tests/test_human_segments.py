"""The body-segment model (grfdist.human.body.segments): a still body gives F = m g, a
translating one its known acceleration, and one turning about the vertical through its
centre of mass the rate of angular momentum I_zz theta'' (I_zz summed here from the
segments' masses, positions and inertias, independently of the model's derivatives)."""

import numpy as np
import pytest

from grfdist.human.recordings.readers import MarkerData
from grfdist.human.body.segments import SegmentError, TABLES, body_demand, body_model, low_pass
from grfdist.human.recordings.settings import LabSettings, SettingsError

RATE = 100.0
MASS = 70.0
IDENTITY = ("x", "y", "z")
#: a standing posture (x forward, y left, z up; metres); side markers for the left
#: side, the right side mirrored in y
TRUNK = {"CV7": (-0.08, 0.0, 1.45), "SJN": (0.05, 0.0, 1.40)}
SIDE = {"IAS": (0.05, 0.12, 0.95), "IPS": (-0.10, 0.05, 0.97), "SAE": (0.0, 0.19, 1.42),
        "HLE": (0.0, 0.22, 1.12), "HME": (0.0, 0.16, 1.12), "RSP": (0.03, 0.20, 0.86),
        "UHE": (-0.02, 0.20, 0.86), "HM2": (0.03, 0.20, 0.78), "HM5": (-0.02, 0.20, 0.78),
        "FLE": (0.0, 0.14, 0.50), "FME": (0.0, 0.04, 0.50), "FAL": (0.0, 0.12, 0.08),
        "TAM": (0.0, 0.05, 0.08), "FCC": (-0.05, 0.09, 0.03), "FM1": (0.14, 0.06, 0.02),
        "FM5": (0.12, 0.13, 0.02)}


def posture() -> dict:
    out = {k: np.array(v) for k, v in TRUNK.items()}
    for name, (x, y, z) in SIDE.items():
        out["L_" + name] = np.array([x, y, z])
        out["R_" + name] = np.array([x, -y, z])
    return out


def markers(motion, frames: int = 200, drop=()) -> MarkerData:
    """Markers of the posture moved by ``motion(t, p)`` -> (F, 3)."""
    t = np.arange(frames) / RATE
    positions = {n: motion(t, p) for n, p in posture().items() if n not in drop}
    return MarkerData(time=t, positions=positions, units="m", rate=RATE)


def model_of(data, sex="male", cutoff=6.0):
    return body_model(data, LabSettings().body_markers, IDENTITY, MASS, sex, cutoff)


def still(t, p):
    return np.tile(p, (len(t), 1))


def test_a_still_body_demands_its_weight_and_no_angular_momentum():
    model = model_of(markers(still))
    demand = body_demand(model, model.time)
    assert model.mass == pytest.approx(MASS)
    np.testing.assert_allclose(demand.force(9.81), np.tile([0.0, 0.0, MASS * 9.81], (200, 1)),
                               atol=1e-9)
    np.testing.assert_allclose(demand.angmom_rate, 0.0, atol=1e-9)
    # the centre of mass of a standing adult sits a little above the hips
    assert 0.85 < demand.com[0, 2] < 1.05 and abs(demand.com[0, 1]) < 0.01


def test_a_translating_body_has_the_acceleration_of_its_markers():
    amp, freq = 0.1, 0.5
    w = 2 * np.pi * freq
    moved = markers(lambda t, p: p + np.outer(amp * np.sin(w * t), [1.0, 0.0, 0.5]))
    model = model_of(moved)
    t = model.time[40:-40]
    demand = body_demand(model, t)
    expected = -amp * w ** 2 * np.outer(np.sin(w * t), [1.0, 0.0, 0.5])
    np.testing.assert_allclose(demand.com_acc, expected, atol=0.01 * amp * w ** 2)
    np.testing.assert_allclose(demand.angmom_rate, 0.0, atol=1e-6)


def test_a_body_turning_about_its_vertical_has_ldot_equal_to_izz_theta_ddot():
    still_model = model_of(markers(still), cutoff=None)
    g0 = still_model.com[0]
    amp, freq = 0.3, 0.5
    w = 2 * np.pi * freq

    def turn(t, p):
        th = amp * np.sin(w * t)
        c, s = np.cos(th), np.sin(th)
        r = p - g0
        return g0 + np.column_stack([c * r[0] - s * r[1], s * r[0] + c * r[1],
                                     np.full_like(t, r[2])])

    model = model_of(markers(turn))
    # I_zz about the vertical through the CoM, from the segments of the still body
    izz = 0.0
    for seg, m in still_model.masses.items():
        d = still_model.coms[seg][0] - g0
        rot = still_model.rotations[seg][0]
        izz += m * (d[0] ** 2 + d[1] ** 2) + (rot @ still_model.inertias[seg] @ rot.T)[2, 2]
    assert 0.5 < izz < 3.0  # kg m^2, a standing adult about the vertical
    t = model.time[40:-40]
    demand = body_demand(model, t)
    expected = -izz * amp * w ** 2 * np.sin(w * t)
    np.testing.assert_allclose(demand.angmom_rate[:, 2], expected, atol=0.01 * izz * amp * w ** 2)
    np.testing.assert_allclose(demand.com[:, :2], np.tile(g0[:2], (len(t), 1)), atol=1e-4)


def test_missing_medial_markers_are_estimated_and_noted_a_missing_pelvis_is_an_error():
    model = model_of(markers(still, drop=("L_FME", "L_TAM")))
    assert any("left knee centre estimated" in n for n in model.notes)
    assert any("left ankle centre estimated" in n for n in model.notes)
    full = model_of(markers(still))
    # the estimate moves the shank's centre of mass by a few centimetres at most
    assert np.linalg.norm(model.coms["left_shank"][0] - full.coms["left_shank"][0]) < 0.03
    with pytest.raises(SegmentError, match="R_IAS"):
        model_of(markers(still, drop=("R_IAS",)))


def test_unknown_sex_takes_the_mean_tables():
    masses = {sex: model_of(markers(still), sex).masses["left_thigh"] for sex in ("male", "female", None)}
    assert min(masses["male"], masses["female"]) < masses[None] < max(masses["male"], masses["female"])
    male, female = TABLES["thigh"]["male"][0], TABLES["thigh"]["female"][0]
    assert (masses["male"] < masses["female"]) == (male < female)
    with pytest.raises(SegmentError, match="sex"):
        model_of(markers(still), "other")


def test_low_pass_keeps_slow_motion_removes_fast_and_checks_its_cut_off():
    t = np.arange(300) / RATE
    slow, fast = np.sin(2 * np.pi * 1.0 * t), np.sin(2 * np.pi * 30.0 * t)
    out = low_pass((slow + fast)[:, None], RATE, 6.0)[:, 0]
    assert np.abs(out - slow)[50:-50].max() < 0.02
    with pytest.raises(SegmentError, match="cut-off"):
        low_pass(slow[:, None], RATE, 60.0)


def test_body_markers_and_cut_off_are_lab_settings():
    settings = LabSettings.from_dict({"body_markers": {"trunk": {"c7": "C7"}}, "marker_cutoff": 8})
    assert settings.body_markers["trunk"] == {"c7": "C7", "jugular_notch": "SJN"}
    assert settings.body_markers["left"]["asis"] == "L_IAS" and settings.marker_cutoff == 8
    with pytest.raises(SettingsError, match="elbw"):
        LabSettings.from_dict({"body_markers": {"left": {"elbw": "X"}}})
    with pytest.raises(SettingsError, match="marker_cutoff"):
        LabSettings(marker_cutoff=0.0)


@pytest.mark.parametrize("cutoff", [1e-6, 0.5])
def test_a_marker_cutoff_below_the_step_frequency_is_refused(cutoff):
    with pytest.raises(SettingsError, match=r"marker_cutoff.*greater than or equal to 1"):
        LabSettings(marker_cutoff=cutoff)
    assert LabSettings(marker_cutoff=1.0).marker_cutoff == 1.0
