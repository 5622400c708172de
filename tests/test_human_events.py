"""Gait events from marker motion on a synthetic step with a known answer."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from grfdist.human import GaitEvent, detect_events, load_trial, support_from_events

V = 1.0  # m/s pelvis speed
D, T_OFF, T_SW = 0.8, 0.4, 0.4  # step [m], lift-off [s], swing duration [s]


def heel_x(t):
    tau = np.clip((t - T_OFF) / T_SW, 0.0, 1.0)
    return D * (1 - np.cos(np.pi * tau)) / 2


def test_heel_strike_and_toe_off_of_a_synthetic_swing():
    t = np.arange(0.0, 1.6001, 0.01)  # 100 Hz markers
    zeros = np.zeros_like(t)
    heel = np.column_stack([heel_x(t), zeros, zeros + 0.03])
    fore = heel + [0.18, 0.0, 0.0]
    pelvis = np.column_stack([V * t, zeros, zeros + 1.0])
    events = detect_events(t, {"R": (heel, fore)}, pelvis, heel_speed=0.3)
    kinds = [(e.kind, e.foot) for e in events]
    assert kinds == [("toe_off", "R"), ("heel_strike", "R")]
    # heel speed during the swing: (D pi / 2 T_SW) sin(pi tau) = pi sin(pi tau)
    amplitude = D * np.pi / (2 * T_SW)
    # Zeni toe off: forefoot as fast as the pelvis, first root of amplitude sin = V
    expected_to = T_OFF + T_SW * np.arcsin(V / amplitude) / np.pi
    # heel strike: after the heel's forward-most point, heel speed falls below 0.3 m/s
    expected_hs = T_OFF + T_SW * (1 - np.arcsin(0.3 / amplitude) / np.pi)
    assert events[0].time == pytest.approx(expected_to, abs=0.003)
    assert events[1].time == pytest.approx(expected_hs, abs=0.003)

    support = support_from_events(t, events, ["R"])[:, 0]
    assert support[t < expected_to - 0.01].all()
    assert not support[(t > expected_to + 0.01) & (t < expected_hs - 0.01)].any()
    assert support[t > expected_hs + 0.01].all()


def test_without_refinement_heel_strike_is_the_heel_forward_most_instant():
    t = np.arange(0.0, 1.6001, 0.01)
    zeros = np.zeros_like(t)
    heel = np.column_stack([heel_x(t), zeros, zeros + 0.03])
    pelvis = np.column_stack([V * t, zeros, zeros + 1.0])
    events = detect_events(t, {"R": (heel, heel + [0.18, 0.0, 0.0])}, pelvis, heel_speed=None)
    amplitude = D * np.pi / (2 * T_SW)
    # (heel - pelvis) is largest where the heel slows back to the pelvis speed
    expected = T_OFF + T_SW * (1 - np.arcsin(V / amplitude) / np.pi)
    strikes = [e.time for e in events if e.kind == "heel_strike"]
    assert strikes == [pytest.approx(expected, abs=0.003)]


def test_a_pelvis_that_does_not_travel_is_an_error():
    t = np.arange(0.0, 1.0, 0.01)
    still = np.zeros((t.size, 3))
    with pytest.raises(ValueError, match="walking direction"):
        detect_events(t, {"R": (still, still + [0.2, 0, 0])}, still)


# A smoother swing for the derivative-based methods: forward position
# x = D (tau - sin(2 pi tau) / (2 pi)) and height z = H sin^4(pi tau), tau in [0, 1].
H = 0.10  # m


def smooth_swing(t):
    tau = np.clip((t - T_OFF) / T_SW, 0.0, 1.0)
    x = D * (tau - np.sin(2 * np.pi * tau) / (2 * np.pi))
    z = 0.03 + H * np.sin(np.pi * tau) ** 4
    return x, z


def smooth_events(**kwargs):
    t = np.arange(0.0, 1.6001, 0.01)
    x, z = smooth_swing(t)
    zeros = np.zeros_like(t)
    heel = np.column_stack([x, zeros, z])
    pelvis = np.column_stack([V * t, zeros, zeros + 1.0])
    events = detect_events(t, {"R": (heel, heel + [0.18, 0.0, 0.0])}, pelvis, **kwargs)
    assert [e.kind for e in events] == ["toe_off", "heel_strike"]
    return events[0].time, events[1].time


def test_zeni_instants_of_the_smooth_swing_are_the_defaults():
    # heel speed (D / T_SW)(1 - cos 2 pi tau) equals the pelvis speed V at
    # cos 2 pi tau = 1 - V T_SW / D = 0.5: tau = 1/6 (toe off), 5/6 (heel strike)
    toe_off, strike = smooth_events()
    assert toe_off == pytest.approx(T_OFF + T_SW / 6, abs=0.002)
    assert strike == pytest.approx(T_OFF + 5 * T_SW / 6, abs=0.002)


def test_foot_velocity_events_are_the_extrema_of_the_vertical_velocity():
    # dz/dtau ~ sin^3 cos: maximum at tau = 1/3 (lift), minimum at tau = 2/3 (descent)
    toe_off, strike = smooth_events(heel_strike="foot_velocity", toe_off="foot_velocity")
    assert toe_off == pytest.approx(T_OFF + T_SW / 3, abs=0.005)
    assert strike == pytest.approx(T_OFF + 2 * T_SW / 3, abs=0.005)


def test_acceleration_events_are_the_acceleration_peaks():
    # forward acceleration ~ sin(2 pi tau): peak at tau = 1/4 (toe off);
    # vertical acceleration ~ s (3 - 4 s), s = sin^2(pi tau): peak at s = 3/8 on the descent
    toe_off, strike = smooth_events(heel_strike="acceleration", toe_off="acceleration")
    assert toe_off == pytest.approx(T_OFF + T_SW / 4, abs=0.005)
    expected = T_OFF + T_SW * (1 - np.arcsin(np.sqrt(3 / 8)) / np.pi)
    assert strike == pytest.approx(expected, abs=0.005)


def test_methods_mix_per_event():
    zeni_to, _ = smooth_events()
    _, fva_hs = smooth_events(heel_strike="foot_velocity")
    toe_off, strike = smooth_events(heel_strike="foot_velocity", toe_off="zeni")
    assert (toe_off, strike) == (zeni_to, fva_hs)


@pytest.mark.parametrize("kwargs,match", [({"heel_strike": "plates"}, "heel_strike method"),
                                          ({"toe_off": "fast"}, "toe_off method"),
                                          ({"heel_strike": "acceleration", "heel_speed": 0.3},
                                           "heel_speed")])
def test_unknown_methods_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        smooth_events(**kwargs)


DATA = Path(os.environ.get("GRFDIST_GAIT_DATA", Path(__file__).resolve().parents[2] / "shared" / "gait"))


@pytest.mark.skipif(not (DATA / "schreiber2019").is_dir(), reason=f"no gait data at {DATA}")
@pytest.mark.parametrize("trial", ["2015026/2015026_C5_03", "2014001/2014001_C5_01"])
def test_default_stances_cover_the_plate_contact(trial):
    """The default events err on the side the force split tolerates: each marker heel
    strike before its plate's onset, each toe off after its plate's release (20 N),
    on the two trials where the earlier default came late."""
    loaded = load_trial(DATA / "schreiber2019" / f"{trial}.trc", mass=70.0)
    checked = 0
    for k, foot in enumerate(loaded.feet):
        on = np.flatnonzero(loaded.plate_loaded[:, k])
        onset, release = loaded.time[on[0]], loaded.time[on[-1]]
        strikes = [e.time for e in loaded.events if e.foot == foot and e.kind == "heel_strike"]
        offs = [e.time for e in loaded.events if e.foot == foot and e.kind == "toe_off"]
        if onset - loaded.time[0] > 0.1:  # the plate's onset is in the recording
            nearest = min(strikes, key=lambda t: abs(t - onset))
            assert -0.1 < nearest - onset < 0.0, (foot, nearest, onset)
            checked += 1
        if loaded.time[-1] - release > 0.02:
            nearest = min(offs, key=lambda t: abs(t - release))
            assert 0.0 < nearest - release < 0.1, (foot, nearest, release)
            checked += 1
    assert checked >= 3


@pytest.mark.parametrize("clock", [0.0, 1.37, 12.345, 301.9])
def test_support_on_an_event_sample_does_not_depend_on_round_off(clock):
    """Events on a 1 ms grid built from the marker clock, plate samples at 1 kHz from
    their own clock: a sample at an event's instant is at it, whatever the clock's
    origin (the two grids agree only to round-off)."""
    plate_time = clock + np.arange(3000) / 1000.0
    fine = np.arange(clock, clock + 3.0, 0.001)  # the detector's grid
    events = [GaitEvent("R", "heel_strike", float(fine[i])) for i in (400, 1400, 2400)]
    events += [GaitEvent("R", "toe_off", float(fine[i])) for i in (1000, 2000)]
    events.sort(key=lambda e: e.time)
    support = support_from_events(plate_time, events, ["R"])[:, 0]
    index = np.arange(3000)
    expected = (((index >= 400) & (index < 1000)) | ((index >= 1400) & (index < 2000))
                | (index >= 2400))
    assert np.array_equal(support, expected), np.flatnonzero(support != expected)
