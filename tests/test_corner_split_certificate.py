"""The corner-split verdict on a sole wrench against its four corner cones
(grfdist.corner_split.corner_split_verdict and its compiled twin): whenever it says inside, an
independent cone program finds corner forces in their Coulomb cones that sum to the
wrench; whenever it says outside, that program needs a positive slack; and it leaves
few wrenches undecided."""

from __future__ import annotations

import numpy as np
import pytest

from grfdist.corner_split import corner_split_verdict
from grfdist.wrench_cone import sole_wrench_cone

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


def corner_cone_slack(wrench: np.ndarray) -> float:
    """Least slack ``s`` [N] with four corner forces (sole frame) summing to the wrench,
    each ``||g_t|| <= mu g_n + s``: an independent second-order-cone program (cvxpy)."""
    cp = pytest.importorskip("cvxpy")
    g = cp.Variable((4, 3))
    s = cp.Variable()
    corners = [np.array([sx * X, sy * Y, 0.0]) for sx in (1, -1) for sy in (1, -1)]
    moment = sum(cp.hstack([c[1] * g[j, 2] - c[2] * g[j, 1], c[2] * g[j, 0] - c[0] * g[j, 2],
                            c[0] * g[j, 1] - c[1] * g[j, 0]]) for j, c in enumerate(corners))
    cons = [cp.sum(g, axis=0) == wrench[:3], moment == wrench[3:]]
    cons += [cp.norm(g[j, :2]) <= MU * g[j, 2] + s for j in range(4)]
    cp.Problem(cp.Minimize(s), cons).solve(solver="CLARABEL")
    return float(s.value)


def test_every_certified_wrench_is_inside_the_corner_cones():
    rng = np.random.default_rng(3)
    w = random_wrenches(rng, 160)
    fits = corner_split_verdict(w, np.full(160, MU), np.full(160, X), np.full(160, Y)) == 1
    assert 0.2 < fits.mean() < 0.95  # the battery has both answers
    slack = np.array([corner_cone_slack(wrench) for wrench in w])
    assert (slack[fits] <= 1e-7 * w[fits, 2]).all()
    # most wrenches inside the cones are certified (the certificate is not empty talk)
    inside = slack <= 1e-7 * w[:, 2]
    assert fits.sum() >= 0.8 * inside.sum()


def test_wrenches_outside_the_force_cone_or_the_sole_are_never_certified():
    f = np.array([[0.71 * 100, 0.0, 100.0, 0.0, 0.0, 0.0],  # shear above mu f_n
                  [0.0, 0.0, 100.0, 0.0, -100.0 * (X + 1e-3), 0.0],  # CoP beyond the toe
                  [0.0, 0.0, -100.0, 0.0, 0.0, 0.0]])  # pulling
    assert not (corner_split_verdict(f, np.full(3, MU), np.full(3, X), np.full(3, Y)) == 1).any()


def between_pyramids(w: np.ndarray) -> np.ndarray:
    """The wrenches the 16 rows cannot decide: inside the pyramids of ``mu``, outside
    those of ``mu / sqrt 2`` (the ones the verdict is asked about)."""
    rows = lambda mu: sole_wrench_cone(np.array([mu]), np.array([X]), np.array([Y]))[0]
    return w[((w @ rows(MU).T) <= 1e-6).all(1) & ~((w @ rows(MU / np.sqrt(2)).T) <= 1e-6).all(1)]


def test_the_verdict_between_the_pyramids_is_right_and_rarely_undecided():
    w = between_pyramids(random_wrenches(np.random.default_rng(11), 600))
    verdict = corner_split_verdict(w, np.full(len(w), MU), np.full(len(w), X), np.full(len(w), Y))
    slack = np.array([corner_cone_slack(wrench) for wrench in w]) / w[:, 2]
    assert len(w) > 60 and (slack > 1e-7).sum() > 10  # both answers are in the battery
    assert (slack[verdict == 1] <= 1e-7).all()
    assert (slack[verdict == -1] > 1e-7).all()
    assert (verdict == 0).mean() < 0.1


def test_the_compiled_verdict_gives_the_same_answers():
    pytest.importorskip("numba")
    from grfdist.kernels.corner_split import corner_split_verdict as compiled

    rng = np.random.default_rng(5)
    w = np.concatenate([random_wrenches(rng, 300), between_pyramids(random_wrenches(rng, 1500))])
    expected = corner_split_verdict(w, np.full(len(w), MU), np.full(len(w), X), np.full(len(w), Y))
    got = np.array([compiled(*row, MU, X, Y) for row in w])
    assert {-1, 0, 1} <= set(expected.tolist())
    np.testing.assert_array_equal(got, expected)
