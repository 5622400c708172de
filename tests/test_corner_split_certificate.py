"""The bilinear corner split that certifies a sole wrench inside its four corner cones
(grfdist.sole.bilinear_split_fits and its compiled twin): whenever it says yes, four
explicit corner forces, built here from the corners' positions with cross products, sum
to the wrench and each lies in its Coulomb cone."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist.sole import bilinear_split_fits

X, Y, MU = 0.12, 0.05, 0.7


def random_wrenches(rng, n: int) -> np.ndarray:
    """(n, 6) sole-frame centre wrenches: CoP inside the sole, shear up to 1.2 mu f_n,
    free yaw moment up to 3 N m per 100 N."""
    fn = rng.uniform(50, 800, n)
    p = np.column_stack([rng.uniform(-X, X, n), rng.uniform(-Y, Y, n)])
    ft = rng.normal(size=(n, 2)) * (rng.uniform(0, 1.2 * MU, n) * fn / np.sqrt(2))[:, None]
    twist = rng.uniform(-0.03, 0.03, n) * fn
    f = np.column_stack([ft, fn])
    pos = np.column_stack([p, np.zeros(n)])
    tau = np.cross(pos, f) + np.column_stack([np.zeros((n, 2)), twist])
    return np.concatenate([f, tau], axis=1)


def explicit_split(w: np.ndarray) -> list[np.ndarray]:
    """The four corner forces of the documented split of one wrench, assembled from
    vectors: bilinear normal shares, the shear shared alike, and a circulation about the
    CoP scaled to carry the free yaw moment."""
    f, tau = w[:3], w[3:]
    cop = np.array([-tau[1] / f[2], tau[0] / f[2], 0.0])
    free = tau - np.cross(cop, f)  # about the CoP: only its z part is left
    corners = [np.array([sx * X, sy * Y, 0.0]) for sx in (1, -1) for sy in (1, -1)]
    shares = [(1 + c[0] * cop[0] / X ** 2) * (1 + c[1] * cop[1] / Y ** 2) / 4 for c in corners]
    spin = [share * np.cross([0.0, 0.0, 1.0], c - cop) for share, c in zip(shares, corners)]
    yaw_per_unit = sum(np.cross(c - cop, s)[2] for c, s in zip(corners, spin))
    alpha = free[2] / yaw_per_unit
    return corners, [share * f + alpha * s for share, s in zip(shares, spin)]


def test_every_certified_wrench_has_an_explicit_split_inside_the_cones():
    rng = np.random.default_rng(3)
    w = random_wrenches(rng, 400)
    fits = bilinear_split_fits(w, np.full(400, MU), np.full(400, X), np.full(400, Y))
    assert 0.2 < fits.mean() < 0.95  # the battery has both answers
    for wrench in w[fits]:
        corners, forces = explicit_split(wrench)
        np.testing.assert_allclose(sum(forces), wrench[:3], atol=1e-9)
        moment = sum(np.cross(c, g) for c, g in zip(corners, forces))
        np.testing.assert_allclose(moment, wrench[3:], atol=1e-9)
        for g in forces:
            assert np.hypot(g[0], g[1]) <= MU * g[2] + 1e-9 and g[2] >= -1e-12


def test_wrenches_outside_the_force_cone_or_the_sole_are_never_certified():
    f = np.array([[0.71 * 100, 0.0, 100.0, 0.0, 0.0, 0.0],  # shear above mu f_n
                  [0.0, 0.0, 100.0, 0.0, -100.0 * (X + 1e-3), 0.0],  # CoP beyond the toe
                  [0.0, 0.0, -100.0, 0.0, 0.0, 0.0]])  # pulling
    assert not bilinear_split_fits(f, np.full(3, MU), np.full(3, X), np.full(3, Y)).any()


def test_the_compiled_certificate_gives_the_same_answers():
    pytest.importorskip("numba")
    from grfdist.kernels.corner_split import bilinear_split_fits as compiled

    w = random_wrenches(np.random.default_rng(5), 300)
    expected = bilinear_split_fits(w, np.full(300, MU), np.full(300, X), np.full(300, Y))
    got = np.array([compiled(*row, MU, X, Y) for row in w])
    np.testing.assert_array_equal(got, expected)
