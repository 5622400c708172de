"""Contact frames: Problem.contact_rotation, sole-frame judging, QPs on tilted soles."""

import numpy as np
import pytest
from scipy.optimize import linprog

import grfdist
from grfdist import Problem, ProblemError, Status
from grfdist.metrics import summary
from grfdist.sole import cop_margin, equivalent_cop, friction_demand
from grfdist.testing import random_problem
from grfdist.wrench_cone import pyramid_coefficient, world_wrench_cone


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _args(t=3, **over):
    args = dict(mass=60.0, com=np.tile([0.1, 0.0, 0.8], (t, 1)), com_acc=np.zeros((t, 3)),
                contact_positions=np.tile([[0.2, 0.1, 0.0], [0.0, -0.1, 0.0]], (t, 1, 1)),
                support=np.ones((t, 2), bool), half_length=0.1, half_width=0.05, friction=0.7)
    args.update(over)
    return args


# ---------------------------------------------------------------- the Problem
def test_rotation_of_shape_n_is_broadcast_and_tilt_is_flagged():
    tilted = np.stack([rot("y", 0.2), np.eye(3)])
    p = Problem.from_arrays(**_args(contact_rotation=tilted))
    assert p.contact_rotation.shape == (3, 2, 3, 3) and not p.horizontal_soles
    np.testing.assert_allclose(p.contact_normals[1, 0], [np.sin(0.2), 0, np.cos(0.2)])
    flat = Problem.from_arrays(**_args(contact_rotation=np.stack([rot("z", 0.4), np.eye(3)])))
    assert flat.horizontal_soles
    np.testing.assert_allclose(flat.contact_yaw[:, 0], 0.4, atol=1e-15)
    assert Problem.from_arrays(**_args()).horizontal_soles  # no frames: yaw 0


@pytest.mark.parametrize("matrix, message", [
    (np.diag([1.0, 1.0, 1.1]), r"sample 2, contact 1 is not a rotation: its columns are not orthonormal"),
    (np.diag([1.0, 1.0, -1.0]), r"sample 2, contact 1 is not a rotation: its determinant is -1"),
    (np.full((3, 3), np.nan), r"non-finite value at sample 2, contact 1"),
])
def test_a_matrix_that_is_not_a_rotation_is_named(matrix, message):
    frames = np.broadcast_to(np.eye(3), (3, 2, 3, 3)).copy()
    frames[2, 1] = matrix
    with pytest.raises(ProblemError, match=message):
        Problem.from_arrays(**_args(contact_rotation=frames))


def test_rotation_shape_and_agreement_with_yaw():
    with pytest.raises(ProblemError, match=r"contact_rotation must have shape \(T, N, 3, 3\)"):
        Problem.from_arrays(**_args(contact_rotation=np.eye(3)))
    yaw = np.full((3, 2), 0.3)
    same = np.broadcast_to(rot("z", 0.3), (3, 2, 3, 3))
    p = Problem.from_arrays(**_args(contact_yaw=yaw, contact_rotation=same))
    np.testing.assert_allclose(p.contact_yaw, yaw, atol=1e-15)
    other = same.copy()
    other[1, 0] = rot("z", 0.5)
    with pytest.raises(ProblemError, match="disagree at sample 1, contact 0"):
        Problem.from_arrays(**_args(contact_yaw=yaw, contact_rotation=other))
    tilted = same.copy()
    tilted[2, 1] = rot("z", 0.3) @ rot("x", 0.1)
    with pytest.raises(ProblemError, match="disagree at sample 2, contact 1"):
        Problem.from_wrench(force=np.tile([0, 0, 600.0], (3, 1)), moment=np.zeros((3, 3)),
                            **{k: v for k, v in _args(contact_yaw=yaw, contact_rotation=tilted).items()
                               if k not in ("mass", "com", "com_acc")})


def test_nearly_horizontal_frames_are_stored_as_yaw_rotations():
    noisy = rot("z", 0.3) @ rot("x", 1e-14)
    p = Problem.from_arrays(**_args(contact_rotation=np.stack([noisy, np.eye(3)])))
    assert p.horizontal_soles
    assert p.contact_rotation[0, 0, 2, 1] == 0.0 and p.contact_rotation[0, 0, 2, 2] == 1.0
    np.testing.assert_allclose(p.contact_rotation[0, 0], rot("z", 0.3), atol=1e-15)


def test_select_keeps_the_frames_and_ankles_follow_the_sole():
    tilted = np.stack([rot("y", 0.2), rot("x", -0.1)])
    p = Problem.from_arrays(**_args(contact_rotation=tilted, ankle_offset=[[0.0, 0.0, 0.06]] * 2))
    q = p.select([1])
    np.testing.assert_array_equal(q.contact_rotation[0], p.contact_rotation[1])
    # ankle 0.06 m along the tilted normal
    np.testing.assert_allclose(p.ankle_points[0, 0], [0.2 + 0.06 * np.sin(0.2), 0.1, 0.06 * np.cos(0.2)])


# ---------------------------------------------------------------- sole-frame judging
def test_friction_cop_margin_and_equivalent_cop_in_the_sole_frame():
    R = rot("y", 0.3)  # normal tilted towards +x
    n = R[:, 2]
    p = Problem.from_arrays(**_args(t=1, contact_rotation=np.stack([R, np.eye(3)])))
    along_normal = 500.0 * n
    assert friction_demand(along_normal[None], n[None])[0] == pytest.approx(0.0, abs=1e-15)
    vertical = np.array([0.0, 0.0, 500.0])  # on the tilted sole: tan(0.3) of friction
    assert friction_demand(vertical[None], n[None])[0] == pytest.approx(np.tan(0.3))
    # a vertical force 0.05 m along the sole x axis from the centre, written with its
    # moment at the centre, moves to that point of the sole plane
    o = p.contact_positions[0, 0]
    point = o + 0.05 * R[:, 0]
    tau = np.cross(point - o, vertical)
    cops, moments = equivalent_cop(vertical[None, None], o[None, None], tau[None, None],
                                   np.ones((1, 1), bool), n[None, None], o[None, None])
    # the line of action meets the sole plane at the point itself
    np.testing.assert_allclose(cops[0, 0], point, atol=1e-15)
    np.testing.assert_allclose(moments[0, 0], 0.0, atol=1e-12)
    margin = cop_margin(p, np.stack([cops[0], p.contact_positions[0, 1:]], axis=1))
    assert margin[0, 0] == pytest.approx(0.05)  # 0.1 - 0.05 along the sole, 0.05 across


# ---------------------------------------------------------------- flat: rotation == yaw
FLAT_TOLERANCE = 1e-12  # relative to the body weight (forces) and weight x 1 m (moments)


def _as_rotation(problem: Problem) -> Problem:
    yaw = problem.contact_yaw
    c, s = np.cos(yaw), np.sin(yaw)
    zero, one = np.zeros_like(c), np.ones_like(c)
    frames = np.stack([c, -s, zero, s, c, zero, zero, zero, one], axis=-1).reshape(yaw.shape + (3, 3))
    return Problem.from_arrays(mass=problem.mass, com=problem.com, com_acc=problem.com_acc,
                               angmom_rate=problem.angmom_rate,
                               contact_positions=problem.contact_positions, support=problem.support,
                               contact_rotation=frames, half_length=problem.half_length,
                               half_width=problem.half_width, friction=problem.friction,
                               ankle_offset=problem.ankle_offset, time=problem.time)


@pytest.mark.parametrize("name", grfdist.available_strategies())
def test_flat_problems_give_the_same_split_with_rotations_as_with_yaw(name):
    rng = np.random.default_rng(5)
    by_yaw = random_problem(rng, 2, angular_momentum=True)
    by_rotation = _as_rotation(by_yaw)
    assert by_rotation.horizontal_soles
    a, b = grfdist.solve(by_yaw, name), grfdist.solve(by_rotation, name)
    weight = by_yaw.weight
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.forces, b.forces, rtol=0, atol=FLAT_TOLERANCE * weight)
    np.testing.assert_allclose(a.cops, b.cops, rtol=0, atol=FLAT_TOLERANCE)
    np.testing.assert_allclose(a.moments, b.moments, rtol=0, atol=FLAT_TOLERANCE * weight)
    sa, sb = summary(by_yaw, a), summary(by_rotation, b)
    for key in ("peak_mu", "min_cop_margin", "peak_ankle_torque", "admissible_fraction"):
        assert sa[key] == pytest.approx(sb[key], rel=1e-12, abs=1e-12), key


# ---------------------------------------------------------------- cone of the corner cones
def corner_generators_world(centre, R, half_length, half_width, mu):
    """(6, 16) centre wrenches (world frame, about ``centre``) of the edge rays of the four
    corner friction pyramids ``|f_x|, |f_y| <= mu f_z`` of a sole with frame R, built
    from the world corners and forces directly: corner ``c = o + R (+-X, +-Y, 0)``, ray
    ``f = R (+-mu, +-mu, 1)``, wrench ``(f, (c - o) x f)``."""
    cols = []
    for cx in (half_length, -half_length):
        for cy in (half_width, -half_width):
            corner = centre + cx * R[:, 0] + cy * R[:, 1]
            for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                f = R @ np.array([sx * mu, sy * mu, 1.0])
                cols.append(np.concatenate([f, np.cross(corner - centre, f)]))
    return np.array(cols).T


def distance_to_span(generators, w) -> float:
    """LP: least max-norm gap between ``w`` and non-negative combinations of the columns."""
    m, k = generators.shape
    # variables: lambda (k) >= 0, t >= 0; minimise t with |G lambda - w| <= t
    c = np.r_[np.zeros(k), 1.0]
    a_ub = np.block([[generators, -np.ones((m, 1))], [-generators, -np.ones((m, 1))]])
    b_ub = np.r_[w, -w]
    res = linprog(c, A_ub=a_ub, b_ub=b_ub, bounds=(0, None), method="highs")
    assert res.status == 0
    return float(res.x[-1])


def test_world_rows_of_a_tilted_sole_match_the_span_of_its_corner_cones():
    rng = np.random.default_rng(8)
    R = rot("z", 0.4) @ rot("x", 0.3) @ rot("y", -0.2)
    mu, X, Y = pyramid_coefficient(0.8), 0.11, 0.05
    rows = world_wrench_cone(mu, X, Y, rotation=R)
    gen = corner_generators_world(np.zeros(3), R, X, Y, mu)
    inside = outside = 0
    for _ in range(300):
        w = gen @ (rng.exponential(size=16) * (rng.random(16) < 0.5))
        w += rng.normal(size=6) * np.array([0.3, 0.3, 0.3, 0.03, 0.03, 0.03]) * np.abs(w).max()
        gap = distance_to_span(gen, w)
        scale = np.abs(w).max()
        if (rows @ w <= -1e-9 * scale).all():
            inside += 1
            assert gap <= 1e-9 * scale
        elif (rows @ w > 1e-6 * scale).any():
            outside += 1
            assert gap > 1e-9 * scale
    assert inside > 20 and outside > 20  # both sides were probed


QP_STRATEGIES = [("min_norm", "batched"), ("min_norm", "daqp"), ("cop_in_foot", "batched"),
                 ("cop_in_foot", "daqp")]


@pytest.mark.parametrize("name, solver", QP_STRATEGIES)
def test_qp_solutions_on_tilted_soles_balance_and_lie_in_the_corner_cones(name, solver):
    rng = np.random.default_rng(11)
    problem = random_problem(rng, 2, angular_momentum=True, tilt=0.35)
    assert not problem.horizontal_soles
    sol = grfdist.solve(problem, name, solver=solver)
    ok = sol.status == Status.OK
    assert ok.mean() > 0.8
    # equilibrium about the origin, from the definition
    force_gap = sol.forces.sum(axis=1) - problem.force
    moment_gap = (np.cross(sol.cops, sol.forces) + sol.moments).sum(axis=1) - problem.moment
    weight = problem.weight
    assert np.abs(force_gap).max() < 1e-9 * weight
    assert np.abs(moment_gap).max() < 1e-9 * weight * 10.0
    mu = pyramid_coefficient(problem.friction)
    flat_rejected = 0
    for t in np.flatnonzero(ok):
        for k in np.flatnonzero(problem.support[t]):
            o, f = problem.contact_positions[t, k], sol.forces[t, k]
            w = np.concatenate([f, np.cross(sol.cops[t, k] - o, f) + sol.moments[t, k]])
            gen = corner_generators_world(o, problem.contact_rotation[t, k], problem.half_length[k],
                                          problem.half_width[k], mu[k])
            assert distance_to_span(gen, w) <= 1e-7 * np.abs(w).max(), (t, k)
            # the same wrench judged as if the sole were horizontal (yaw only)
            flat = corner_generators_world(o, grfdist.rotations.yaw_rotations(
                np.cos(problem.contact_yaw[t, k]), np.sin(problem.contact_yaw[t, k])),
                problem.half_length[k], problem.half_width[k], mu[k])
            flat_rejected += distance_to_span(flat, w) > 1e-6 * np.abs(w).max()
    assert flat_rejected > 0  # the frames matter: the check can fail


def test_min_friction_on_tilted_soles_meets_its_constraints_in_the_sole_frame():
    rng = np.random.default_rng(12)
    problem = random_problem(rng, 2, tilt=0.3).select(np.arange(20))
    sol = grfdist.solve(problem, "min_friction")
    ok = sol.status == Status.OK
    assert ok.any()
    normals = problem.contact_normals
    mu = np.where(problem.support, friction_demand(sol.forces, normals), 0.0).max(axis=1)
    # eq. (16) of the split is within the cone it was chosen in (the corner cones bound it)
    assert (mu[ok] <= sol.extras["split_mu"][ok] * (1 + 1e-7)).all()
    assert (cop_margin(problem, sol.cops)[problem.support & ok[:, None]] >= -1e-7).all()
    # min_norm's split lies inside the 16 rows of the contacts' friction, an inner
    # approximation of their corner cones: where it is ok, that friction suffices
    qp = grfdist.solve(problem, "min_norm")
    both = qp.status == Status.OK
    assert (sol.extras["mu"][both] <= problem.friction.max() + 1e-9).all()


# ---------------------------------------------------------------- closed forms
FLAT_RULES = [n for n in grfdist.available_strategies() if grfdist.strategy_class(n).assumes_flat_coplanar]


def test_the_closed_forms_of_flat_ground_are_declared():
    assert set(FLAT_RULES) == {"zielinska_trojnacki", "kajita_ratio", "smooth_transition", "rocker_lever",
                               "rocker_anchored"}


@pytest.mark.parametrize("name", FLAT_RULES)
def test_flat_rules_mark_tilted_double_support_and_keep_single_support_exact(name):
    rng = np.random.default_rng(13)
    problem = random_problem(rng, 2, tilt=0.3)
    sol = grfdist.solve(problem, name)
    double = problem.n_support == 2
    reason = sol.extras["outside_assumption"]
    assert (reason[double] == 1).all() and (reason[~double] == 0).all()
    assert (sol.status[double] == Status.FALLBACK).all()
    pinv = grfdist.solve(problem, "pseudo_inverse")
    np.testing.assert_allclose(sol.forces[double], pinv.forces[double], atol=1e-9 * problem.weight)
    # single support: the whole demand, CoP on the tilted sole plane, balanced
    single = ~double
    k = np.argmax(problem.support[single], axis=1)
    rows = np.flatnonzero(single)
    np.testing.assert_allclose(sol.forces[rows, k], problem.force[rows], atol=1e-9)
    height = ((sol.cops[rows, k] - problem.contact_positions[rows, k])
              * problem.contact_normals[rows, k]).sum(axis=1)
    assert np.abs(height).max() < 1e-12
    moment_gap = (np.cross(sol.cops, sol.forces) + sol.moments).sum(axis=1) - problem.moment
    assert np.abs(moment_gap).max() < 1e-9 * problem.weight


@pytest.mark.parametrize("flat", [True, False])
def test_a_plug_in_declaring_flat_ground_gets_the_substitute_from_the_base_class(flat):
    """A plug-in that splits every double support 50/50 at the sole centres and knows
    nothing of tilted soles: declaring ``assumes_flat_coplanar`` is enough for
    Strategy.solve to replace its tilted double-support samples by the least-norm
    split (status fallback, reason 1); without the declaration its split is kept."""
    from grfdist.strategy import SolvedArrays, Strategy

    class Halves(Strategy):
        name = "halves_flat" if flat else "halves_any"
        assumes_flat_coplanar = flat

        def _solve(self, problem):
            share = problem.support / problem.support.sum(axis=1, keepdims=True)
            forces = share[..., None] * problem.force[:, None, :]
            cops = np.array(problem.contact_positions)
            moments = np.zeros_like(forces)
            return SolvedArrays(forces, cops, moments, np.zeros(problem.n_samples, np.int8))

    problem = random_problem(np.random.default_rng(13), 2, tilt=0.3)
    sol = Halves().solve(problem)
    double = problem.n_support == 2
    assert double.any() and (~double).any()
    halves = 0.5 * problem.force[double]
    if flat:
        assert (sol.extras["outside_assumption"][double] == 1).all()
        assert (sol.status[double] == Status.FALLBACK).all()
        pinv = grfdist.solve(problem, "pseudo_inverse")
        np.testing.assert_allclose(sol.forces[double], pinv.forces[double], atol=1e-9 * problem.weight)
        assert np.abs(sol.forces[double, 0] - halves).max() > 1e-3 * problem.weight
    else:
        assert "outside_assumption" not in sol.extras
        np.testing.assert_allclose(sol.forces[double, 0], halves, atol=1e-12 * problem.weight)


@pytest.mark.parametrize("name", FLAT_RULES)
def test_flat_rules_keep_their_split_on_horizontal_soles_at_different_heights(name):
    rng = np.random.default_rng(14)
    problem = random_problem(rng, 2)
    stairs = problem.contact_positions.copy()
    stairs[:, 0, 2] += 0.15  # the left tread is 15 cm higher
    raised = Problem.from_arrays(mass=problem.mass, com=problem.com, com_acc=problem.com_acc,
                                 contact_positions=stairs, support=problem.support,
                                 contact_yaw=problem.contact_yaw, half_length=problem.half_length,
                                 half_width=problem.half_width, friction=problem.friction,
                                 ankle_offset=problem.ankle_offset, time=problem.time)
    sol = grfdist.solve(raised, name)
    assert not (sol.extras["outside_assumption"]).any()
    assert not (sol.status == Status.UNBALANCED).any()
    on_plane = sol.cops[..., 2] - stairs[..., 2]
    assert np.abs(on_plane[raised.support & (sol.forces[..., 2] > 1e-6)]).max() < 1e-12


def test_sole_frame_columns_are_the_rows_times_the_block_rotations():
    from grfdist.qp.sole_frame import to_sole_columns, to_world_wrenches
    rng = np.random.default_rng(15)
    frames = np.stack([[rot("z", a) @ rot("x", b) @ rot("y", c) for a, b, c in rng.normal(size=(2, 3))]
                       for _ in range(4)])  # (S, 2, 3, 3)
    frames[0] = [rot("z", 0.3), rot("z", -0.2)]  # yaw-only samples take the same path
    M = rng.normal(size=(4, 5, 12))
    x = rng.normal(size=(4, 12))
    for mixed in (frames, frames[:1]):
        s = mixed.shape[0]
        block = np.zeros((s, 12, 12))
        for k in range(2):
            for part in (0, 3):
                block[:, 6 * k + part:6 * k + part + 3, 6 * k + part:6 * k + part + 3] = mixed[:, k]
        np.testing.assert_allclose(to_sole_columns(M[:s], mixed), M[:s] @ block, atol=1e-14)
        np.testing.assert_allclose(to_world_wrenches(x[:s], mixed), np.einsum("sij,sj->si", block, x[:s]),
                                   atol=1e-14)


def test_sole_equilibrium_matrix_gives_the_net_wrench_of_sole_frame_wrenches():
    """``A_s x_s`` is the net force and the net moment about the mean supporting centre
    of the wrenches ``R_k x_s,k``, summed here directly, on tilted and on flat soles."""
    from grfdist.qp.sole_frame import sole_equilibrium_matrix
    rng = np.random.default_rng(16)
    tilted = np.stack([rot("z", 0.3) @ rot("x", 0.2), rot("z", -0.1) @ rot("y", -0.15)])
    for frames in (tilted, np.stack([rot("z", 0.3), rot("z", -0.1)])):
        p = Problem.from_arrays(**_args(t=5, contact_rotation=frames))
        samples, contacts = np.arange(5), np.array([0, 1])
        A_s, b = sole_equilibrium_matrix(p, samples, contacts)
        x = rng.normal(size=(5, 12))
        centres = p.contact_positions[:, :2]
        mean = centres.mean(axis=1)
        force = sum(x[:, 6 * k:6 * k + 3] @ frames[k].T for k in range(2))
        moment = sum(np.cross(centres[:, k] - mean, x[:, 6 * k:6 * k + 3] @ frames[k].T)
                     + x[:, 6 * k + 3:6 * k + 6] @ frames[k].T for k in range(2))
        np.testing.assert_allclose(np.einsum("sij,sj->si", A_s, x), np.hstack([force, moment]), atol=1e-12)
        np.testing.assert_allclose(b, np.hstack([p.force, p.moment - np.cross(mean, p.force)]), atol=1e-9)


def test_friction_admissibility_ignores_rounding_size_forces_only():
    from grfdist.sole import admissibility
    p = Problem.from_arrays(**_args(t=1))
    noise = np.array([[[3e-14, 0.0, 0.0], [0.0, 0.0, 588.6]]])  # no normal force, 3e-14 N across
    assert friction_demand(noise)[0, 0] == np.inf  # eq. (16) itself is a ratio of noise
    assert admissibility(p, noise, p.contact_positions).friction.all()
    real = np.array([[[1e-3, 0.0, 0.0], [0.0, 0.0, 588.6]]])  # a millinewton without support
    assert not admissibility(p, real, p.contact_positions).friction[0, 0]


def test_select_of_a_tilted_problem_keeps_its_frames_and_flags_flat_parts():
    frames = np.broadcast_to(np.eye(3), (3, 2, 3, 3)).copy()
    frames[2, 0] = rot("y", 0.2)
    p = Problem.from_arrays(**_args(contact_rotation=frames))
    assert not p.horizontal_soles
    assert p.select([0, 1]).horizontal_soles and not p.select([2]).horizontal_soles
    np.testing.assert_array_equal(p.select([2]).contact_rotation[0], frames[2])


def test_cop_admissibility_ignores_rounding_size_moments_only():
    from grfdist.sole import admissibility
    p = Problem.from_arrays(**_args(t=1))
    cops = p.contact_positions + np.array([[[0.101, 0.0, 0.0], [0.101, 0.0, 0.0]]])  # 1 mm past the toes
    forces = np.array([[[0.0, 0.0, 3e-5], [0.0, 0.0, 588.6]]])  # 3e-8 N m of moment vs 0.59 N m
    flags = admissibility(p, forces, cops).cop_in_sole
    assert flags[0, 0] and not flags[0, 1]


@pytest.mark.parametrize("bad", ["tilted", [[[1, 0, 0], [0, 1]]]])
def test_non_numeric_rotations_name_the_field(bad):
    with pytest.raises(ProblemError, match="contact_rotation must be"):
        Problem.from_arrays(**_args(contact_rotation=bad))


@pytest.mark.parametrize("name", grfdist.available_strategies())
def test_splits_on_tilted_soles_do_not_depend_on_where_the_world_is(name):
    from grfdist.testing import _check_translation
    strategy = grfdist.get_strategy(name)
    rng = np.random.default_rng(1)
    problem = random_problem(rng, 2, tilt=0.3)
    _check_translation(strategy, problem, strategy.solve(problem), [1.75, -0.78, -0.47], name, "tilted walk")
