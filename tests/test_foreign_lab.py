"""The foreign-lab study's marker variants, on synthetic markers (OpenSim frame, mm)."""

from __future__ import annotations

import numpy as np

from grfdist.studies.foreign_lab import VARIANTS, lowpassed, noisy, offset, resampled


def markers(t):
    walk = np.column_stack([1200.0 * t, np.zeros_like(t), np.zeros_like(t)])
    out = {}
    for side, z in (("L", -100.0), ("R", 100.0)):
        base = walk + [0.0, 30.0, z]
        out[f"{side}_FCC"] = base.copy()
        out[f"{side}_FM2"] = base + [180.0, -10.0, 0.0]
        for name in ("FM1", "FM5", "TOE_EST"):
            out[f"{side}_{name}"] = base + [170.0, -10.0, 0.0]
    return out


def test_offsets_move_along_and_across_each_foot():
    t = np.linspace(0.0, 1.0, 101)
    positions = markers(t)
    _, moved = offset(("FCC",), along=20.0, lateral=10.0, up=-5.0)(t, positions)
    np.testing.assert_allclose(moved["R_FCC"] - positions["R_FCC"], np.tile([20.0, -5.0, 10.0], (101, 1)))
    np.testing.assert_allclose(moved["L_FCC"] - positions["L_FCC"], np.tile([20.0, -5.0, -10.0], (101, 1)))
    assert moved["R_FM2"] is positions["R_FM2"]


def test_rates_noise_and_filters():
    t = np.linspace(0.0, 1.0, 101)
    positions = markers(t)
    new_t, at_60 = resampled(60.0)(t, positions)
    assert np.allclose(np.diff(new_t), 1 / 60) and at_60["R_FCC"].shape == (new_t.size, 3)
    np.testing.assert_allclose(at_60["R_FCC"][:, 0], 1200.0 * new_t, atol=1e-6)
    _, noise = noisy(2.0)(t, positions)
    assert 1.5 < np.std(noise["L_FM1"] - positions["L_FM1"]) < 2.5
    _, smooth = lowpassed(4.0)(t, positions)
    np.testing.assert_allclose(smooth["R_FM5"][30:70], positions["R_FM5"][30:70], atol=0.5)  # a line
    assert len({v.name for v in VARIANTS}) == len(VARIANTS)
