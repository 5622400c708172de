"""The markers' clock lead read off the signals (grfdist.human.body.synchrony and
``settings.marker_lead: auto``): synthetic walking-like CoM heights whose plates are a
known time late give that lead back to a fraction of a millisecond; a signal the
plates do not share, or a lead outside the search, is an error naming the setting."""

import numpy as np
import pytest

from grfdist.human.recordings.settings import LabSettings, SettingsError
from grfdist.human.body.synchrony import SynchronyError, estimate_lead
from grfdist.human.validation import ValidationError, default_data_dir, load_cases, prepare

MASS, G = 70.0, 9.81


def _height(t):
    """A CoM height with the double bump of walking (two steps per 1.1 s stride) [m]."""
    w = 2 * np.pi / 0.55
    return 0.95 + 0.02 * np.sin(w * t) + 0.004 * np.sin(2 * w * t + 0.7)


def _height_acc(t):
    w = 2 * np.pi / 0.55
    return -0.02 * w ** 2 * np.sin(w * t) - 0.004 * (2 * w) ** 2 * np.sin(2 * w * t + 0.7)


def _case(lead: float, noise: float = 0.0, seed: int = 0):
    """Markers at 100 Hz over 1.5 s; plates at 1 kHz over 0.2-1.2 s seeing the force of
    the CoM ``lead`` s earlier on the markers' clock: F(t) = m (z''(t - lead) + g)."""
    marker_time = np.arange(151) / 100.0
    com = np.zeros((151, 3))
    com[:, 2] = _height(marker_time)
    plate_time = np.arange(200, 1201) / 1000.0
    force = MASS * (_height_acc(plate_time - lead) + G)
    force += noise * np.random.default_rng(seed).standard_normal(force.size)
    return marker_time, com, plate_time, force


@pytest.mark.parametrize("lead", [0.0, 0.0173, -0.0121, 0.0385])
def test_a_known_lead_comes_back_to_a_fraction_of_a_millisecond(lead):
    found = estimate_lead(*_case(lead))
    assert found.lead == pytest.approx(lead, abs=3e-4)
    assert found.correlation > 0.999


def test_noise_on_the_plates_leaves_the_lead_within_a_millisecond():
    found = estimate_lead(*_case(0.017, noise=60.0, seed=3))
    assert found.lead == pytest.approx(0.017, abs=1e-3)
    assert 0.9 < found.correlation < 0.999


def test_a_lead_beyond_the_search_bound_is_an_error_naming_the_bound():
    with pytest.raises(SynchronyError, match="marker_lead_bound"):
        estimate_lead(*_case(0.08), bound=0.05)
    found = estimate_lead(*_case(0.08), bound=0.1)
    assert found.lead == pytest.approx(0.08, abs=3e-4)


def test_plates_that_do_not_follow_the_markers_are_an_error_naming_the_correlation():
    marker_time, com, plate_time, _ = _case(0.0)
    unrelated = MASS * G + 80.0 * np.random.default_rng(1).standard_normal(plate_time.size)
    with pytest.raises(SynchronyError, match="marker_lead_min_correlation|marker_lead_bound"):
        estimate_lead(marker_time, com, plate_time, unrelated)


def test_marker_lead_accepts_auto_subject_or_a_time_and_refuses_anything_else():
    assert LabSettings.from_dict({"marker_lead": "auto"}).marker_lead == "auto"
    assert LabSettings.from_dict({"marker_lead": "subject"}).marker_lead == "subject"
    assert LabSettings.from_dict({"marker_lead": 0.015}).marker_lead == 0.015
    for bad in ("automatic", float("inf"), True, [0.01]):
        with pytest.raises(SettingsError, match="marker_lead"):
            LabSettings(marker_lead=bad)
    with pytest.raises(SettingsError, match="marker_lead_bound"):
        LabSettings(marker_lead_bound=0.0)
    with pytest.raises(SettingsError, match="marker_lead_min_correlation"):
        LabSettings(marker_lead_min_correlation=1.5)


DATA = default_data_dir()


@pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
def test_auto_finds_the_recordings_own_leads_and_uses_them():
    """The markers of the 2014 subjects lead their plates by 15-20 ms, those of
    2015026 by 0-5 ms (seen in the .c3d analog channels as well)."""
    trials = [DATA / "schreiber2019/2014050/2014050_C5_05.trc",
              DATA / "schreiber2019/2015026/2015026_C4_04.trc"]
    auto = prepare(DATA, trials=trials, demand="markers",
                   settings=LabSettings(marker_lead="auto"))
    leads = {p.trial.subject: p.marker_lead for p in auto}
    assert 0.014 < leads["2014050"] < 0.024
    assert -0.002 < leads["2015026"] < 0.007
    fixed = prepare(DATA, trials=trials[:1], demand="markers",
                    settings=LabSettings(marker_lead=leads["2014050"]))[0]
    np.testing.assert_allclose(auto[0].problem.force, fixed.problem.force, atol=1e-9)
    plates = prepare(DATA, trials=trials[:1])[0]
    assert plates.marker_lead is None


@pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
def test_a_poor_alignment_excludes_the_trial_with_the_setting_named():
    trial = DATA / "schreiber2019/2014050/2014050_C5_05.trc"
    out, excluded, _, _ = load_cases(
        DATA, trials=[trial], demand="markers",
        settings=LabSettings(marker_lead="auto", marker_lead_min_correlation=0.999))
    assert out == [] and len(excluded) == 1
    assert "marker_lead_min_correlation" in excluded[0].reason
    assert "body-segment demand" in excluded[0].reason


@pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
def test_a_lead_past_the_markers_span_excludes_the_trial_instead_of_holding_their_ends():
    trial = DATA / "schreiber2019/2014050/2014050_C5_05.trc"
    settings = LabSettings(marker_lead=0.3, marker_lead_bound=1.0)  # scored window from 0.16 s
    cases, excluded, _, _ = load_cases(DATA, trials=[trial], demand="markers", settings=settings)
    assert cases == []
    assert len(excluded) == 1 and "beyond the markers'" in excluded[0].reason
    assert "settings.marker_lead +300.0 ms" in excluded[0].reason
    with pytest.raises(SettingsError, match="marker_lead_bound"):
        LabSettings(marker_lead=0.3)


@pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
def test_subject_clock_takes_each_trial_lead_from_the_subjects_other_trials():
    """marker_lead: subject never looks at the scored trial's own plates: each trial
    gets the mean ``auto`` lead of its subject's other trials, and a subject with a
    single trial has nothing to calibrate on."""
    pair = [DATA / "schreiber2019/2014050/2014050_C4_04.trc",
            DATA / "schreiber2019/2014050/2014050_C5_05.trc"]
    alone = DATA / "schreiber2019/2015026/2015026_C4_04.trc"
    auto = {p.trial.name: p.marker_lead for p in prepare(
        DATA, trials=pair, demand="markers", settings=LabSettings(marker_lead="auto"))}
    assert abs(auto["2014050_C4_04"] - auto["2014050_C5_05"]) > 1e-4  # the swap is visible
    subject, excluded, notes, _ = load_cases(DATA, trials=pair + [alone], demand="markers",
                                             settings=LabSettings(marker_lead="subject"))
    leads = {p.trial.name: p.marker_lead for p in subject}
    assert leads == pytest.approx({"2014050_C4_04": auto["2014050_C5_05"],
                                   "2014050_C5_05": auto["2014050_C4_04"]}, abs=1e-12)
    fixed = prepare(DATA, trials=pair[:1], demand="markers",
                    settings=LabSettings(marker_lead=auto["2014050_C5_05"]))[0]
    np.testing.assert_array_equal(subject[0].problem.force, fixed.problem.force)
    assert [e.trial for e in excluded] == ["2015026_C4_04"]
    assert "marker_lead subject" in excluded[0].reason and "2015026" in excluded[0].reason
    assert any("mean of the subject's other trials (2014050_C5_05" in n for n in notes)
    with pytest.raises(ValidationError, match="marker_lead subject"):
        prepare(DATA, trials=[alone], demand="markers", settings=LabSettings(marker_lead="subject"))
