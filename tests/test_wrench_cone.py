"""The 16-row contact wrench cone against the cone spanned by four corner friction cones."""

import numpy as np
import pytest
from scipy.optimize import linprog

from grfdist.demo_problems import double_support_transfer
from grfdist.wrench_cone import (contact_inequalities, pyramid_coefficient, sole_wrench_cone,
                                 world_wrench_cone)

X, Y, MU = 0.11, 0.05, 0.7


def corner_generators(mu, x=X, y=Y):
    """(6, 16) centre wrenches of the edge rays of four corner friction pyramids
    ``|f_x|, |f_y| <= mu f_z`` at (+-x, +-y, 0), built from p x f directly."""
    cols = []
    for cx in (x, -x):
        for cy in (y, -y):
            p = np.array([cx, cy, 0.0])
            for f in ((mu, mu, 1), (mu, -mu, 1), (-mu, mu, 1), (-mu, -mu, 1)):
                f = np.array(f, dtype=float)
                cols.append(np.concatenate([f, np.cross(p, f)]))
    return np.array(cols).T


def in_corner_span(w, mu):
    """LP: is w a non-negative combination of the corner pyramid rays?"""
    gen = corner_generators(mu)
    res = linprog(np.zeros(gen.shape[1]), A_eq=gen, b_eq=w, bounds=(0, None), method="highs")
    return res.status == 0


def circular_corner_wrench(rng, mu):
    """Random wrench of four corner forces inside circular cones ||f_t|| <= mu f_z."""
    w = np.zeros(6)
    for cx in (X, -X):
        for cy in (Y, -Y):
            fz = rng.uniform(0, 1)
            ang, rad = rng.uniform(0, 2 * np.pi), mu * fz * np.sqrt(rng.uniform(0, 1))
            f = np.array([rad * np.cos(ang), rad * np.sin(ang), fz])
            w += np.concatenate([f, np.cross([cx, cy, 0.0], f)])
    return w


def sample_inside(rng, u, count):
    """Random wrenches with f_z = 1 that satisfy U w <= 0 (rejection sampling)."""
    out = []
    scale = np.array([MU, MU, 0, Y, X, MU * (X + Y)])
    while len(out) < count:
        w = rng.uniform(-1, 1, size=6) * scale
        w[2] = 1.0
        if (u @ w <= 0).all():
            out.append(w)
    return np.array(out)


def test_sixteen_rows_equal_span_of_corner_pyramids():
    rng = np.random.default_rng(1)
    mu = pyramid_coefficient(MU)
    u = sole_wrench_cone(mu, X, Y)
    assert u.shape == (16, 6)
    gen = corner_generators(mu)
    # span -> rows: every positive combination of the rays satisfies the 16 rows
    for _ in range(200):
        w = gen @ rng.exponential(size=16)
        assert (u @ w <= 1e-12 * np.abs(w).max()).all()
    # rows -> span: wrenches meeting the 16 rows decompose into corner forces
    for w in sample_inside(rng, u, 40):
        assert in_corner_span(w, mu)


def test_wrenches_just_outside_a_face_are_rejected():
    rng = np.random.default_rng(2)
    mu = pyramid_coefficient(MU)
    u = sole_wrench_cone(mu, X, Y)
    hit_rows = set()
    for w in sample_inside(rng, u, 60):
        d = rng.normal(size=6) * np.array([MU, MU, 0.0, Y, X, MU * (X + Y)])
        rates = u @ d
        with np.errstate(divide="ignore"):
            exits = np.where(rates > 0, -(u @ w) / rates, np.inf)
        row = int(np.argmin(exits))
        t_exit = exits[row]
        hit_rows.add(row)
        outside = w + 1.001 * t_exit * d
        inside = w + 0.999 * t_exit * d
        assert (u @ outside).max() > 0
        assert not in_corner_span(outside, mu)
        assert in_corner_span(inside, mu)
    assert len(hit_rows) >= 10  # faces of every block were probed


def test_inner_approximation_of_circular_corner_cones():
    """Wrenches of circular corner cones satisfy the rows with the full mu (outer
    pyramid); rows with mu / sqrt(2) admit only realisable wrenches and reject some
    realisable ones (the documented inner approximation)."""
    rng = np.random.default_rng(3)
    outer = sole_wrench_cone(MU, X, Y)
    inner = sole_wrench_cone(pyramid_coefficient(MU), X, Y)
    rejected = 0
    for _ in range(300):
        w = circular_corner_wrench(rng, MU)
        assert (outer @ w <= 1e-12).all()
        rejected += (inner @ w > 1e-12).any()
    assert rejected > 0
    # the inner pyramid's corner (mu/sqrt2, mu/sqrt2) lies on the circle |f_t| = mu
    corner = np.array([MU / np.sqrt(2), MU / np.sqrt(2), 1.0, 0, 0, 0])
    assert np.isclose(np.hypot(corner[0], corner[1]), MU)
    assert (inner @ corner <= 1e-12).all()
    assert (inner @ (corner * [1.001, 1.001, 1, 1, 1, 1]) > 0).any()
    # along x the inner pyramid admits only mu / sqrt(2)
    assert (inner @ np.array([0.99 * MU / np.sqrt(2), 0, 1, 0, 0, 0]) <= 0).all()
    assert (inner @ np.array([1.01 * MU / np.sqrt(2), 0, 1, 0, 0, 0]) > 0).any()


def test_world_rotation():
    rng = np.random.default_rng(4)
    yaw = 0.7
    c, s = np.cos(yaw), np.sin(yaw)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    u_sole = sole_wrench_cone(0.5, X, Y)
    u_world = world_wrench_cone(0.5, X, Y, yaw)
    for _ in range(20):
        w_sole = rng.normal(size=6)
        w_world = np.concatenate([rot @ w_sole[:3], rot @ w_sole[3:]])
        np.testing.assert_allclose(u_world @ w_world, u_sole @ w_sole, atol=1e-12)


def test_contact_inequalities_blocks_and_min_normal_force():
    problem = double_support_transfer(n_samples=5)
    g, h = contact_inequalities(problem, np.arange(5), np.array([0, 1]), min_normal_force=15.0)
    assert g.shape == (5, 34, 12) and h.shape == (5, 34)
    # a wrench of 10 N normal on each foot violates only the min-normal rows
    x = np.zeros(12)
    x[2] = x[8] = 10.0
    viol = g[0] @ x - h[0]
    assert set(np.flatnonzero(viol > 0)) == {16, 33}
    # the blocks of contact 0 never touch the variables of contact 1
    assert not g[:, :17, 6:].any() and not g[:, 17:, :6].any()
    g_cop, _ = contact_inequalities(problem, np.arange(5), np.array([0]), blocks=("cop",),
                                    cop_margin=0.01)
    # CoP rows of a 0.01 m margin: |tau_x| <= (Y - 0.01) f_z
    np.testing.assert_allclose(g_cop[0, 0, [2, 3]], [-(0.05 - 0.01), 1.0])
    with pytest.raises(ValueError, match="cop_margin"):
        contact_inequalities(problem, np.arange(5), np.array([0]), cop_margin=0.06)
