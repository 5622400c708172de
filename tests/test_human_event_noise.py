"""Zeni events under marker noise: one event per step, the dominant extremum."""

from __future__ import annotations

import numpy as np

from grfdist.human.body.events import _dominant_extrema, _local_extrema


def test_noise_does_not_split_a_step_into_several_events():
    step = 0.001
    t = np.arange(0.0, 3.0, step)
    clean = 0.3 * np.sin(2 * np.pi * t)  # one maximum per second
    noisy = clean + np.random.default_rng(0).normal(0.0, 0.002, t.size)
    half = int(round(0.15 / step))
    assert np.array_equal(_dominant_extrema(clean, True, half), _local_extrema(clean, True))
    found = _dominant_extrema(noisy, True, half)
    assert len(_local_extrema(noisy, True)) > 100
    assert len(found) == 3
    assert np.abs(t[found] - np.array([0.25, 1.25, 2.25])).max() < 0.06
