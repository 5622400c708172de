"""min_friction on tilted and multi-contact samples (tilted feet, a hand on a wall, four
tilted contacts) against a bisection written here from the corner-cone definition.

The reference uses cvxpy with world-frame corner forces: at each corner
``c = o + R (+-X, +-Y, 0)`` a force ``g`` with ``||g - (g . n) n|| <= mu (g . n)``
(``n`` the sole normal), ``sum g = F`` and ``sum c x g = M_O`` about the world origin
(written about the mean sole centre for conditioning); the least mu is bisected to 1e-7.
"""

import numpy as np
import pytest

import grfdist
from grfdist import Problem, Status
from grfdist.sole import cop_margin, normal_force

cp = pytest.importorskip("cvxpy")

X, Y = 0.1, 0.05


def _repro():
    R = np.array([[[-.9469, -.0208, -.3208], [.0342, -.9988, -.0363], [-.3197, -.0454, .9464]],
                  [[-.5296, .83, -.1752], [-.8463, -.5311, .0422], [-.0581, .1706, .9836]],
                  [[0, .0118, -.9999], [0, .9999, .0118], [1, 0, 0]]])
    U, _, Vt = np.linalg.svd(R)
    return Problem.from_arrays(
        mass=30, com=[[.1293, .0129, .7542]], com_acc=[[-1.5301, -.4778, -.9785]],
        angmom_rate=[[-1.6177, 2.1218, -1.6151]],
        contact_positions=[[[0, .129, -.0134], [.0233, -.1336, -.0613], [.4518, .0402, 1.0498]]],
        support=[[1, 1, 1]], half_length=X, half_width=Y, friction=.8, contact_rotation=U @ Vt)


def _rotation(normal, rng):
    """A proper rotation whose third column is ``normal``, random heading."""
    n = normal / np.linalg.norm(normal)
    helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, n)
    x /= np.linalg.norm(x)
    y = np.cross(n, x)
    a = rng.uniform(-np.pi, np.pi)
    x, y = np.cos(a) * x + np.sin(a) * y, -np.sin(a) * x + np.cos(a) * y
    return np.column_stack([x, y, n])


def _tilted_normal(rng, low=5, high=30):
    tilt, azimuth = np.radians(rng.uniform(low, high)), rng.uniform(0, 2 * np.pi)
    return np.array([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])


def battery(seed, count=8):
    """One-sample problems: two tilted feet and a hand on a wall, or four tilted contacts;
    the demand is a sum of random corner forces inside cones of mu <= 0.7, so a split exists."""
    rng = np.random.default_rng(seed)
    problems = []
    for i in range(count):
        com = np.array([rng.uniform(-.1, .1), rng.uniform(-.1, .1), 0.8])
        if i % 2 == 0:
            pos = np.array([[0.0, 0.12, 0.0], [0.05, -0.12, -0.05], [0.45, 0.0, 1.0]])
            pos[:2] += rng.uniform(-0.05, 0.05, (2, 3))
            normals = [_tilted_normal(rng), _tilted_normal(rng), np.array([-1.0, 0, 0])]
        else:
            pos = np.column_stack([rng.choice([-.3, .3], 4) + rng.uniform(-.05, .05, 4),
                                   np.array([-.2, -.2, .2, .2]) + rng.uniform(-.05, .05, 4),
                                   rng.uniform(-.1, .1, 4)])
            normals = [_tilted_normal(rng) for _ in range(4)]
        R = np.stack([_rotation(n, rng) for n in normals])
        force, moment = np.zeros(3), np.zeros(3)
        for k in range(len(normals)):
            share = rng.uniform(10, 200) * (0.02 if rng.uniform() < 0.2 else 1.0)
            for u, v in ((X, Y), (-X, Y), (-X, -Y), (X, -Y)):
                gn = share * rng.uniform(0, 1)
                angle, ratio = rng.uniform(0, 2 * np.pi), rng.uniform(0, 0.7)
                g = R[k] @ [ratio * gn * np.cos(angle), ratio * gn * np.sin(angle), gn]
                c = pos[k] + R[k] @ [u, v, 0.0]
                force += g
                moment += np.cross(c, g)
        if force[2] <= 20:
            continue
        problems.append(Problem.from_wrench(
            force=force[None], moment=moment[None], contact_positions=pos[None],
            support=np.ones((1, len(normals)), bool), contact_rotation=R, half_length=X,
            half_width=Y, friction=0.9))
    return problems


def _corner_programs(problem, t, wrench=None):
    """cvxpy programs (one, or one per contact with ``wrench`` (N, 6) about the sole
    centres) of the least common slack ``s`` of ``||g - (g . n) n|| <= mu (g . n) + s``
    over corner forces ``g`` (in units of F_z) adding up to the demand of sample ``t``
    (or to each contact's own wrench); ``mu`` is a parameter."""
    contacts = np.flatnonzero(problem.support[t])
    ref = problem.contact_positions[t, contacts].mean(axis=0)
    scale = problem.force[t, 2]
    mu = cp.Parameter(nonneg=True)
    programs = []
    for group in ([contacts] if wrench is None else [[k] for k in contacts]):
        s = cp.Variable(nonneg=True)
        cons, total_f, total_m = [], 0, 0
        for k in group:
            R, o = problem.contact_rotation[t, k], problem.contact_positions[t, k]
            n = R[:, 2]
            for u, v in ((X, Y), (-X, Y), (-X, -Y), (X, -Y)):
                g = cp.Variable(3)
                c = o + R @ [u, v, 0.0] - (ref if wrench is None else o)
                gn = n @ g
                cons.append(cp.norm(g - gn * n) <= mu * gn + s)
                total_f = total_f + g
                total_m = total_m + cp.hstack([c[1] * g[2] - c[2] * g[1], c[2] * g[0] - c[0] * g[2],
                                               c[0] * g[1] - c[1] * g[0]])
        if wrench is None:
            F = problem.force[t]
            M = problem.moment[t] - np.cross(ref, F)
        else:
            F, M = wrench[group[0], :3], wrench[group[0], 3:]
        cons += [total_f == F / scale, total_m == M / scale]
        programs.append((s, cp.Problem(cp.Minimize(s), cons)))
    return mu, programs


def _feasible(programs, value, slack):
    mu, problems = programs
    mu.value = value
    for s, prob in problems:
        prob.solve(solver="CLARABEL", tol_feas=1e-10, tol_gap_abs=1e-10, tol_gap_rel=1e-10)
        assert prob.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE), prob.status
        if s.value > slack:
            return False
    return True


def _corner_feasible(problem, t, mu, wrench=None, slack=1e-9):
    """Whether the demand of sample ``t`` (or, with ``wrench``, each contact's own
    wrench) is a sum of corner forces in cones of ``mu``: the least slack is at most
    ``slack`` F_z."""
    return _feasible(_corner_programs(problem, t, wrench), mu, slack)


def assert_least(problem, mu, t=0):
    """``mu`` is the least mu to 1e-6: the demand fits the corner cones of ``mu`` and not
    those of ``mu - 1e-6`` (the two checks that define it; the bisection below is
    compared more loosely, its steps being noisy at the solver's 1e-9)."""
    assert _corner_feasible(problem, t, mu, slack=1e-8)
    if mu > 1e-6:  # (a demand met by normal forces alone needs mu 0)
        assert not _corner_feasible(problem, t, mu - 1e-6, slack=1e-10)


def reference_mu(problem, t=0, tol=1e-7):
    programs = _corner_programs(problem, t)
    lo, hi = 0.0, 1.0
    while not _feasible(programs, hi, 1e-9):
        lo, hi = hi, 2 * hi
        assert hi < 1e3
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _feasible(programs, mid, 1e-9) else (mid, hi)
    return hi


def _centre_wrenches(problem, sol):
    """(T, N, 6) wrenches about each sole centre (from the returned CoPs and moments)."""
    lever = sol.cops - problem.contact_positions
    return np.concatenate([sol.forces, sol.moments + np.cross(lever, sol.forces)], axis=-1)


def _check_ok_sample(problem, sol, t):
    """CoP in the sole, each contact's wrench in its corner cones of the split's mu
    (``split_mu``, the least mu plus the documented margin), equilibrium."""
    mu = float(sol.extras["split_mu"][t])
    assert 0 < mu - sol.extras["mu"][t] <= 2.1e-5
    assert sol.status[t] in (Status.OK, Status.INADMISSIBLE), Status(sol.status[t]).name
    assert (cop_margin(problem, sol.cops)[t][problem.support[t]] >= -1e-6).all()
    assert (normal_force(sol.forces, problem.contact_normals)[t] >= -1e-6).all()
    assert _corner_feasible(problem, t, mu, _centre_wrenches(problem, sol)[t], slack=1e-8)
    residual = grfdist.centroidal_residual(problem, sol)[t]
    assert np.abs(residual).max() <= 1e-6 * problem.force[t, 2]


def test_the_reported_repro_answer():
    problem = _repro()
    sol = grfdist.solve(problem, "min_friction")
    mu, ref = float(sol.extras["mu"][0]), reference_mu(problem)
    assert abs(mu - ref) <= 5e-5
    assert_least(problem, mu)
    assert sol.status[0] == Status.OK
    _check_ok_sample(problem, sol, 0)


@pytest.mark.parametrize("seed", [3, 4])
def test_reported_mu_equals_an_independent_corner_cone_bisection(seed):
    problems = battery(seed)
    assert len(problems) >= 6
    for problem in problems:
        sol = grfdist.solve(problem, "min_friction")
        mu, ref = float(sol.extras["mu"][0]), reference_mu(problem)
        assert abs(mu - ref) <= 5e-5, (mu, ref)
        assert_least(problem, mu)
        _check_ok_sample(problem, sol, 0)


def _stack(problems):
    """The one-sample problems of equal contact count as one trajectory."""
    return Problem.from_wrench(
        force=np.concatenate([p.force for p in problems]),
        moment=np.concatenate([p.moment for p in problems]),
        contact_positions=np.concatenate([p.contact_positions for p in problems]),
        support=np.concatenate([p.support for p in problems]),
        contact_rotation=np.concatenate([p.contact_rotation for p in problems]),
        half_length=X, half_width=Y, friction=0.9)


def test_the_answer_is_the_same_alone_in_a_batch_and_shifted():
    problems = [p for p in battery(7, 16) if p.n_contacts == 3]
    batch = _stack(problems)
    together = grfdist.solve(batch, "min_friction")
    reversed_batch = grfdist.solve(_stack(problems[::-1]), "min_friction")
    shift = np.array([3.7, -12.5, 0.8])
    from grfdist.testing import shifted_problem
    shifted = grfdist.solve(shifted_problem(batch, shift), "min_friction")
    scale = batch.force[:, 2][:, None, None]
    for t, problem in enumerate(problems):
        alone = grfdist.solve(problem, "min_friction")
        assert abs(alone.extras["mu"][0] - together.extras["mu"][t]) <= 1e-8
        assert np.abs(alone.forces[0] - together.forces[t]).max() <= 1e-6 * scale[t, 0, 0]
    assert np.abs(reversed_batch.extras["mu"][::-1] - together.extras["mu"]).max() <= 1e-8
    assert np.abs(reversed_batch.forces[::-1] - together.forces).max() <= (1e-6 * scale).max()
    assert np.abs(shifted.extras["mu"] - together.extras["mu"]).max() <= 1e-8
    assert (np.abs(shifted.forces - together.forces) <= 1e-6 * scale).all()


def test_parallel_soles_carry_bounded_yaw_moments():
    """Two parallel tilted soles (the null space of equal and opposite normal moments):
    every moment stays within what the corner cones allow, mu (X + Y) f_n."""
    rng = np.random.default_rng(2)
    R = _rotation(_tilted_normal(rng, 10, 10), rng)
    T = 20
    pos = np.zeros((T, 2, 3))
    pos[:, 0] = [0, 0.1, 0]
    pos[:, 1] = R @ [0.3, 0, 0] + [0, -0.1, 0]
    force = np.tile(R[:, 2] * 600, (T, 1)) + rng.normal(0, 20, (T, 3))
    moment = np.cross(pos.mean(axis=1), force) + rng.normal(0, 5, (T, 3))
    problem = Problem.from_wrench(force=force, moment=moment, contact_positions=pos,
                                  support=np.ones((T, 2), bool), contact_rotation=np.stack([R, R]),
                                  half_length=X, half_width=Y, friction=1.0)
    sol = grfdist.solve(problem, "min_friction")
    fn = normal_force(sol.forces, problem.contact_normals)
    yaw = (sol.moments * problem.contact_normals).sum(axis=-1)
    mu = sol.extras["split_mu"][:, None]
    ok = sol.status == Status.OK
    assert ok.sum() >= T // 2
    assert (np.abs(yaw[ok]) <= (mu * (X + Y) * fn)[ok] + 1e-6).all()


@pytest.mark.parametrize("contacts", [2, 4])
def test_tilted_walks_stay_on_the_compiled_path(contacts):
    """Random tilted walks: the compiled slack solve does not break down near the
    solution (a pivot lost to rounding is regularised, a stalled dual residual keeps the
    best iterate), so at most 2 % of the samples take the Clarabel bisection (3-5 % of
    these did while a lost pivot failed the solve); the compiled answers stay in
    equilibrium."""
    from grfdist.corner_cones import PATH_CLARABEL
    from grfdist.testing import random_problem

    rng = np.random.default_rng(11)
    problem = random_problem(rng, contacts, tilt=0.3)
    while problem.n_samples < 150:
        more = random_problem(rng, contacts, tilt=0.3)
        problem = Problem.from_wrench(
            force=np.concatenate([problem.force, more.force]),
            moment=np.concatenate([problem.moment, more.moment]),
            contact_positions=np.concatenate([problem.contact_positions, more.contact_positions]),
            support=np.concatenate([problem.support, more.support]),
            contact_rotation=np.concatenate([problem.contact_rotation, more.contact_rotation]),
            half_length=problem.half_length, half_width=problem.half_width,
            friction=problem.friction)
    sol = grfdist.solve(problem, "min_friction")
    path = sol.extras["path"]
    assert (path == PATH_CLARABEL).sum() <= 0.02 * problem.n_samples, np.bincount(path)
    compiled = np.flatnonzero(path != PATH_CLARABEL)
    force = sol.forces[compiled].sum(axis=1)
    assert np.abs(force - problem.force[compiled]).max() <= 1e-6 * problem.force[:, 2].max()
    assert np.isfinite(sol.extras["mu"][compiled]).all()


def test_cholesky_regularises_a_pivot_lost_to_rounding():
    """The factor of the interior-point blocks: a pivot at or below ``relative`` of the
    largest diagonal term fails the factor, or with ``regularize`` is replaced by that
    bound, the factor then being that of the matrix with the bound added on the pivot."""
    from grfdist.kernels.active_set import cholesky

    S = np.array([[4.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 3.0]])  # second pivot 0
    assert not cholesky(S.copy(), 3, 1e-13, False)
    L = S.copy()
    assert cholesky(L, 3, 1e-13, True)
    L = np.tril(L)
    expected = S.copy()
    expected[1, 1] += 4.0 * 1e-13
    assert np.allclose(L @ L.T, expected, rtol=0, atol=1e-15)


def test_a_smooth_walk_s_warm_started_answers_equal_each_sample_alone():
    """Along a smooth tilted walk each sample is warm-started from the previous one's
    active set (the least mu, then the split); where that start is accepted (on the KKT
    test), and where the split is polished from an interior-point answer, the answer
    is the same point as the sample's own cold solve, to rounding, not to a solver's
    tolerance: in double support the split is unique through its tie-break."""
    from pathlib import Path

    from grfdist.experiment.config import load_config

    cfg = load_config(Path(__file__).resolve().parents[1] / "configs" / "slope_walk.yaml")[0]
    walk = cfg.motion.build(cfg.robot, cfg.contacts)
    window = walk.select(np.arange(120, 480))
    together = grfdist.solve(window, "min_friction")
    assert (together.status == Status.OK).all()
    double = np.flatnonzero(window.support.sum(axis=1) == 2)
    assert double.size >= 60
    for t in double[::4]:
        alone = grfdist.solve(window.select(np.array([t])), "min_friction")
        assert abs(alone.extras["mu"][0] - together.extras["mu"][t]) <= 1e-10
        assert np.abs(alone.forces[0] - together.forces[t]).max() <= 1e-10 * window.force[t, 2], t
        assert np.abs(alone.moments[0] - together.moments[t]).max() <= 1e-10 * window.force[t, 2], t

