"""Problem construction: the demand it stores and the errors it gives."""

import numpy as np
import pytest

import grfdist
from grfdist import Problem, ProblemError


def _args(t=3, n=2, **over):
    args = dict(mass=60.0, com=np.tile([0.1, 0.0, 0.8], (t, 1)), com_acc=np.zeros((t, 3)),
                contact_positions=np.tile([[0.2, 0.1, 0.0], [0.0, -0.1, 0.0]][:n], (t, 1, 1)),
                support=np.ones((t, n), bool), half_length=0.1, half_width=0.05, friction=0.7)
    args.update(over)
    return args


def test_demand_force_and_moment_about_the_origin():
    acc = np.array([[0.5, -0.2, 1.0]] * 3)
    ldot = np.array([[1.0, 2.0, 3.0]] * 3)
    p = Problem.from_arrays(**_args(com_acc=acc, angmom_rate=ldot), gravity=9.81)
    f = 60.0 * np.array([0.5, -0.2, 10.81])
    np.testing.assert_allclose(p.force[0], f)
    c = np.array([0.1, 0.0, 0.8])
    by_hand = np.array([c[1] * f[2] - c[2] * f[1], c[2] * f[0] - c[0] * f[2], c[0] * f[1] - c[1] * f[0]])
    np.testing.assert_allclose(p.moment[0], by_hand + [1, 2, 3])


def test_zmp_matches_the_design_formula_with_angular_momentum():
    acc = np.array([[0.5, -0.2, 1.0]] * 3)
    ldot = np.array([[1.0, 2.0, 3.0]] * 3)
    p = Problem.from_arrays(**_args(com_acc=acc, angmom_rate=ldot), gravity=9.81)
    m, g = 60.0, 9.81
    x = 0.1 - 0.8 * 0.5 / (1.0 + g) - 2.0 / (m * (1.0 + g))
    y = 0.0 - 0.8 * -0.2 / (1.0 + g) + 1.0 / (m * (1.0 + g))
    np.testing.assert_allclose(p.zmp[0], [x, y, 0.0], atol=1e-14)


def test_from_wrench_builds_the_same_problem():
    a = Problem.from_arrays(**_args(com_acc=np.full((3, 3), 0.3)))
    kw = {k: v for k, v in _args().items() if k not in ("mass", "com", "com_acc")}
    b = Problem.from_wrench(force=a.force, moment=a.moment, mass=60.0, **kw)
    np.testing.assert_array_equal(a.zmp, b.zmp)
    for name in grfdist.available_strategies():
        np.testing.assert_array_equal(grfdist.solve(a, name).forces, grfdist.solve(b, name).forces)


def test_ankle_points_follow_the_sole_yaw():
    yaw = np.full((3, 2), np.pi / 2)
    p = Problem.from_arrays(**_args(contact_yaw=yaw, ankle_offset=[[0.03, 0.0, 0.06]] * 2))
    np.testing.assert_allclose(p.ankle_points[0, 0], [0.2, 0.13, 0.06], atol=1e-15)


@pytest.mark.parametrize("over, message", [
    (dict(com=np.zeros((3, 2))), r"com must have shape \(T, 3\)"),
    (dict(com_acc=np.zeros((4, 3))), r"com_acc must have shape \(T, 3\) = \(3, 3\)"),
    (dict(contact_positions=np.zeros((3, 3))), r"contact_positions must have shape \(T, N, 3\)"),
    (dict(support=np.ones((3, 3), bool)), r"support must have shape \(T, N\)"),
    (dict(mass=0.0), "mass must be positive"),
    (dict(mass="heavy"), "mass must be a number"),
    (dict(half_width=[0.05, -0.01]), "half_width must be positive, got -0.01 for contact 1"),
    (dict(friction=0.0), "friction must be positive"),
    (dict(half_length=[0.1, 0.1, 0.1]), r"half_length must have shape \(N,\)"),
    (dict(names=("L", "L")), "names must be 2 distinct"),
    (dict(time=[0.0, 0.1, 0.1]), "time must increase strictly; it does not at sample 2"),
])
def test_bad_input_names_the_field(over, message):
    with pytest.raises(ProblemError, match=message):
        Problem.from_arrays(**_args(**over))


def test_nan_names_the_sample():
    acc = np.zeros((5, 3))
    acc[3, 1] = np.nan
    with pytest.raises(ProblemError, match="com_acc has a non-finite value at sample 3"):
        Problem.from_arrays(**_args(t=5, com_acc=acc))


def test_no_supporting_contact_names_the_sample():
    support = np.ones((4, 2), bool)
    support[2] = False
    with pytest.raises(ProblemError, match="no supporting contact at sample 2"):
        Problem.from_arrays(**_args(t=4, support=support))


def test_falling_demand_is_rejected():
    acc = np.zeros((3, 3))
    acc[1, 2] = -9.81
    with pytest.raises(ProblemError, match="at sample 1"):
        Problem.from_arrays(**_args(com_acc=acc))


def test_arrays_are_read_only_and_select_keeps_the_demand():
    p = Problem.from_arrays(**_args(t=6, com_acc=np.random.default_rng(0).normal(size=(6, 3))))
    with pytest.raises(ValueError):
        p.force[0, 0] = 1.0
    q = p.select(slice(2, 5))
    np.testing.assert_array_equal(q.force, p.force[2:5])
    np.testing.assert_array_equal(q.zmp, p.zmp[2:5])


def test_n_contacts_is_not_limited_to_two():
    p = Problem.from_arrays(**_args(n=1))
    assert p.n_contacts == 1 and p.names == ("c0",)
    sol = grfdist.solve(p, "pseudo_inverse")
    np.testing.assert_allclose(sol.forces[:, 0], p.force)
