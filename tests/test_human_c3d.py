"""C3D through ezc3d (optional), cross-checked against the .mot/.trc of the same trial
(Schreiber & Moissenet 2019, Sci. Data 6:111)."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist.human import load_trial
from grfdist.human.validation import default_data_dir

pytest.importorskip("ezc3d", reason="optional extra 'c3d' (ezc3d) not installed")
from grfdist.human.recordings.c3d import load_trial_c3d, read_c3d  # noqa: E402

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
STEM = "schreiber2019/2014001/2014001_C4_05"


@needs_data
def test_c3d_raw_values_match_the_opensim_files():
    rec = read_c3d(DATA / f"{STEM}.c3d")
    assert rec.markers.units == "mm" and rec.markers.rate == 100.0
    # .trc line 7 has L_IAS = (-1209.2258, 852.0306, 76.7131) in the OpenSim frame;
    # the C3D frame is turned 180 degrees about the vertical: (-X, Z, Y)
    np.testing.assert_allclose(rec.markers.positions["L_IAS"][0],
                               [1209.225830078125, 76.71305084228503, 852.0306396484377], atol=1e-3)
    i = int(np.argmin(np.abs(rec.plate_time - 0.592)))
    # .mot line 600: plate 1 v = (-53.47065255, 373.73134494, -0.51653008), my = 0.75817057
    np.testing.assert_allclose(rec.plates[0].force[i], [53.47065255, -0.51653008, 373.73134494], atol=1e-3)
    assert rec.plates[0].free_moment[i, 2] == pytest.approx(0.75817057, abs=1e-4)


@needs_data
def test_c3d_trial_matches_the_mot_trial():
    from_mot = load_trial(DATA / f"{STEM}.trc", mass=67.0)
    from_c3d = load_trial_c3d(DATA / f"{STEM}.c3d", mass=67.0)
    # the .mot is the C3D's plates resampled to 1000 Hz: compare at the .mot times
    for k in range(3):
        c3d_force = np.interp(from_mot.time, from_c3d.time, from_c3d.force[:, k])
        assert np.abs(c3d_force - from_mot.force[:, k]).max() < 0.02 * 67.0 * 9.81
    p_mot, _ = from_mot.problem()
    p_c3d, _ = from_c3d.problem()
    np.testing.assert_allclose(p_c3d.half_length, p_mot.half_length, atol=1e-4)
    np.testing.assert_allclose(p_c3d.contact_positions[0], p_mot.contact_positions[0], atol=2e-3)
    assert p_c3d.time[0] == pytest.approx(p_mot.time[0], abs=0.005)


@needs_data
@pytest.mark.parametrize("damage, expect", [
    (lambda raw: raw[:20000], "its header declares 156 frames but the file holds 7; it is truncated"),
    (lambda raw: b"", "not a readable C3D file (File is empty"),
    (lambda raw: bytes(range(256)) * 12, "not a readable C3D file"),
], ids=["cut", "empty", "not-c3d"])
def test_a_damaged_c3d_is_a_trial_error_naming_it(tmp_path, damage, expect):
    from grfdist.human.validation.trial import TrialError
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(damage((DATA / f"{STEM}.c3d").read_bytes()))
    with pytest.raises(TrialError, match="bad.c3d") as info:
        read_c3d(bad)
    assert expect in str(info.value)
