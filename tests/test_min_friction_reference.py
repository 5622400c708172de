"""min_friction against an independent bisection on random coplanar, non-coplanar and
three/four-foot samples.

The reference is written here from the definitions only: per foot four corner forces at
``o_k + Rz(yaw_k) (+-X, +-Y, 0)`` with exact circular cones ``||(g_x, g_y)|| <= mu g_z``,
equilibrium ``sum g = F``, ``sum (c_i x g_i) = M_O`` (about the mean sole centre, to keep
the numbers small), solved by Clarabel and bisected on mu from 0.
"""

import numpy as np
import pytest
import scipy.sparse as sp

import grfdist
from grfdist import Problem, Status
from grfdist.sole import cop_margin

clarabel = pytest.importorskip("clarabel")

from test_min_friction_corners import _stack, battery  # noqa: E402 (the tilted battery)

X, Y = 0.11, 0.05  # m, sole half length and half width


def random_samples(rng, count, n_feet, height_spread, floor=0.0, pinch=None):
    """``count`` one-sample problems with ``n_feet`` supporting feet (choices), sole
    heights uniform in [0, height_spread] m (0: coplanar, at a common random height).
    The demand is the sum of random wrenches with the CoP inside each sole and a
    tangential ratio up to 0.9, so a split with mu <= 0.9 exists; a foot's share is
    sometimes tiny, so optima that unload a foot occur.

    A pinching sample (every one when ``pinch`` is None and ``floor`` > 0, else with
    probability ``pinch``) has soles alternating between heights 0 and ``height_spread``
    and feet pushing against each other (opposed tangential forces, ratio 0.5 to 0.9):
    parallel splits then often fail and the optimum lies above ``|F_t| / F_z``. With
    ``floor`` > 0 [N] (used with ``min_normal_force = floor``) every foot generates 1 to
    1.1 times floor of normal force."""
    pinch = (1.0 if floor > 0 else 0.0) if pinch is None else pinch
    problems = []
    for _ in range(count):
        n = int(rng.choice(n_feet))
        pos = np.column_stack([rng.uniform(-0.4, 0.4, n), rng.uniform(-0.3, 0.3, n), np.zeros(n)])
        pos[:, 2] = rng.uniform(0, height_spread, n) if height_spread > 0 else rng.uniform(-0.1, 0.1)
        pinching = rng.uniform() < pinch
        if pinching:
            pos[:, 2] = height_spread * (np.arange(n) % 2)
        yaw = rng.uniform(-0.8, 0.8, n)
        heading = rng.uniform(0, 2 * np.pi)
        force, moment = np.zeros(3), np.zeros(3)
        for k in range(n):
            if floor > 0:
                fz = floor * rng.uniform(1.0, 1.1)
            else:
                fz = rng.uniform(10, 400) * (rng.uniform(0.001, 0.05) if rng.uniform() < 0.25 else 1.0)
            if pinching:
                angle, ratio = heading + np.pi * k + rng.uniform(-0.3, 0.3), rng.uniform(0.5, 0.9)
            else:
                angle, ratio = rng.uniform(0, 2 * np.pi), rng.uniform(0, 0.9)
            f = np.array([ratio * fz * np.cos(angle), ratio * fz * np.sin(angle), fz])
            u, v = rng.uniform(-0.95, 0.95) * X, rng.uniform(-0.95, 0.95) * Y
            c, s = np.cos(yaw[k]), np.sin(yaw[k])
            cop = pos[k] + [c * u - s * v, s * u + c * v, 0.0]
            force += f
            moment += np.cross(cop, f) + [0.0, 0.0, rng.uniform(-1, 1) * 0.02 * fz]
        problems.append(Problem.from_wrench(
            force=force[None], moment=moment[None], contact_positions=pos[None],
            support=np.ones((1, n), bool), contact_yaw=yaw[None], half_length=X, half_width=Y,
            friction=0.9, ankle_offset=[[0, 0, 0.05]] * n))
    return problems


def reference_mu(problem, rel_tol=1e-7, floor=0.0):
    """Least mu of the (single) sample on the corner-cone sole model, by bisection on
    SOCP feasibility, with ``f_z,k >= floor`` [N] when floor > 0: per foot four corner
    forces (world frame, horizontal soles here) at ``o_k + Rz(yaw_k) (+-X, +-Y, 0)``, each
    with ``||(g_x, g_y)|| <= mu g_z``; equilibrium about the mean sole centre."""
    pos = problem.contact_positions[0]
    yaw = problem.contact_yaw[0]
    n = pos.shape[0]
    scale = problem.force[0, 2]
    centre = pos.mean(axis=0)
    corners = []
    for k in range(n):
        c, s = np.cos(yaw[k]), np.sin(yaw[k])
        for u, v in ((X, Y), (-X, Y), (-X, -Y), (X, -Y)):
            corners.append(pos[k] - centre + [c * u - s * v, s * u + c * v, 0.0])
    nc = len(corners)
    a_eq = np.zeros((6, 3 * nc))
    for i, (rx, ry, rz) in enumerate(corners):
        a_eq[0:3, 3 * i:3 * i + 3] = np.eye(3)
        a_eq[3:6, 3 * i:3 * i + 3] = [[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]]  # r x g
    b_eq = np.concatenate([problem.force[0], problem.moment[0] - np.cross(centre, problem.force[0])])
    g = np.zeros((n, 3 * nc))
    for k in range(n):
        g[k, 3 * 4 * k + 2:3 * 4 * (k + 1):3] = -1.0  # -sum f_z <= -floor
    g_rhs = np.full(n, -floor / scale)
    m = 3 * nc + 1  # the corner forces and a slack s added to every cone

    def feasible(mu):
        """min s  s.t.  ||g_t,i|| <= mu g_z,i + s, s >= 0, floors, equilibrium:
        always solvable, and mu is feasible when the least slack vanishes."""
        cone = np.zeros((3 * nc, m))  # (mu g_z + s, g_x, g_y) in the second-order cone
        for i in range(nc):
            cone[3 * i, 3 * i + 2], cone[3 * i, -1] = -mu, -1.0
            cone[3 * i + 1, 3 * i] = -1.0
            cone[3 * i + 2, 3 * i + 1] = -1.0
        slack = np.zeros((1, m))
        slack[0, -1] = -1.0
        a = sp.csc_matrix(np.vstack([np.pad(a_eq, ((0, 0), (0, 1))), np.pad(g, ((0, 0), (0, 1))),
                                     slack, cone]))
        b = np.concatenate([b_eq / scale, g_rhs, np.zeros(1 + 3 * nc)])
        cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(n + 1)] + \
            [clarabel.SecondOrderConeT(3)] * nc
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-11
        q = np.zeros(m)
        q[-1] = 1.0
        result = clarabel.DefaultSolver(sp.csc_matrix((m, m)), q, a, b, cones, settings).solve()
        assert str(result.status) in ("Solved", "AlmostSolved"), result.status
        return result.x[-1] <= 1e-10

    lo, hi = 0.0, 1.0
    while not feasible(hi):
        lo, hi = hi, 2 * hi
        assert hi < 1e4, "the CoP rows alone are infeasible"
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


def agreement(problems, rel=1e-4, floor=0.0):
    """How many samples report mu within ``rel`` of the reference, the misses as
    (reported, reference, status) triples, and how many contacts were unloaded."""
    misses, unloaded = [], 0
    for problem in problems:
        sol = grfdist.solve(problem, "min_friction", min_normal_force=floor)
        ours, ref = float(sol.extras["mu"][0]), reference_mu(problem, floor=floor)
        if not abs(ours - ref) <= rel * ref:
            misses.append((ours, ref, Status(sol.status[0]).name))
        assert_solution_meets_the_constraints(problem, sol)
        light = sol.extras["unloaded"][0]
        assert (sol.forces[0, light] == 0).all() and (sol.moments[0, light] == 0).all()
        unloaded += int(light.sum())
    return len(problems) - len(misses), misses, unloaded


def assert_solution_meets_the_constraints(problem, sol):
    """Equilibrium (independent residual) and CoPs in the soles."""
    assert sol.status[0] in (Status.OK, Status.INADMISSIBLE), Status(sol.status[0]).name
    residual = grfdist.equilibrium_residual(problem, sol)
    assert np.abs(residual).max() <= 1e-9 * problem.force[0, 2]
    margin = cop_margin(problem, sol.cops)[problem.support]
    assert (margin >= -1e-7).all()


CASES = {  # count, feet, sole height spread [m], min_normal_force [N], pinching share
    "coplanar": (80, [2], 0.0, 0.0, 0.0),
    "non_coplanar": (40, [2], 0.3, 0.0, 0.5),
    "three_four_feet": (40, [3, 4], 0.3, 0.0, 0.5),
    # a floor on f_z makes parallel splits mostly infeasible: the conic bisection runs
    "floor_non_coplanar": (30, [2, 3, 4], 0.3, 100.0, 1.0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_reported_mu_equals_an_independent_bisection(case):
    count, feet, spread, floor, pinch = CASES[case]
    rng = np.random.default_rng(list(CASES).index(case) + 11)
    problems = random_samples(rng, count, feet, spread, floor, pinch)
    agreed, misses, unloaded = agreement(problems, floor=floor)
    assert agreed == count, misses
    if case == "three_four_feet":
        assert unloaded > 0  # the case of a foot left at rounding-level load does occur


def _compiled_declines(monkeypatch, which=lambda code: np.ones(code.size, bool)):
    """Make the compiled solver hand the samples ``which(code)`` to the Clarabel path."""
    from grfdist.kernels import corner_friction

    real = corner_friction.least_friction_batch

    def declining(*args):
        real(*args)
        code = args[13]
        code[which(code)] = corner_friction.FAILED

    monkeypatch.setattr(corner_friction, "least_friction_batch", declining)


def test_samples_the_compiled_solver_declines_take_the_clarabel_path(monkeypatch):
    """Every other sample declined by the compiled solver: those are solved by the
    Clarabel bisection, counted in ``extras["clarabel"]``, with the same mu (to the
    bisection's accuracy), statuses and split (to 1e-5 of F_z, as in the battery test
    below) as the compiled path."""
    problems = battery(11, 8)
    fast = [grfdist.solve(p, "min_friction") for p in problems]
    forced = [True, False] * (len(problems) // 2) + [True] * (len(problems) % 2)
    flags = iter(forced)
    _compiled_declines(monkeypatch, lambda code: np.full(code.size, next(flags)))
    for problem, ours, force in zip(problems, fast, forced):
        sol = grfdist.solve(problem, "min_friction")
        assert bool(sol.extras["clarabel"][0]) == (force or bool(ours.extras["clarabel"][0]))
        assert sol.status[0] == ours.status[0]
        assert abs(sol.extras["mu"][0] - ours.extras["mu"][0]) <= 1e-6
        assert np.abs(sol.forces - ours.forces).max() <= 1e-5 * problem.force[0, 2]
        assert_solution_meets_the_constraints(problem, sol)
    assert sum(not s.extras["clarabel"][0] for s in fast) >= 4  # the compiled path solved most


def _paths(solution):
    from grfdist.corner_cones import PATH_CLARABEL, PATH_INTERIOR, PATH_NEWTON

    path = solution.extras["path"]
    return {name: int((path == code).sum()) for name, code in
            (("newton", PATH_NEWTON), ("interior", PATH_INTERIOR), ("clarabel", PATH_CLARABEL))}


@pytest.mark.parametrize("seed", [21, 22])
def test_the_compiled_paths_give_the_clarabel_answers_on_a_tilted_battery(monkeypatch, seed):
    """Tilted feet with a hand on a wall and four tilted contacts, each contact count as
    one trajectory: the compiled solver (interior point, Newton's method where a warm
    start passes its KKT test) against the Clarabel bisection on every sample, mu to
    1e-6 and forces to 1e-5 of F_z, statuses equal. (The bisection's extrapolated mu is
    accurate to ~1e-8, and the split at ``mu + 2e-5`` moves ~100 times faster than its
    cone: measured differences up to 3e-6 of F_z, most below 1e-8.)"""
    problems = battery(seed, 16)
    batches = [_stack([p for p in problems if p.n_contacts == n]) for n in (3, 4)]
    fast = [grfdist.solve(b, "min_friction") for b in batches]
    _compiled_declines(monkeypatch)
    for batch, ours in zip(batches, fast):
        ref = grfdist.solve(batch, "min_friction")
        assert ref.extras["clarabel"].all()
        assert _paths(ours)["clarabel"] <= batch.n_samples // 4, _paths(ours)
        assert (ref.status == ours.status).all()
        assert np.abs(ref.extras["mu"] - ours.extras["mu"]).max() <= 1e-6
        scale = batch.force[:, 2][:, None, None]
        assert (np.abs(ref.forces - ours.forces) <= 1e-5 * scale).all()


def test_a_repeated_sample_takes_the_newton_path_and_keeps_its_answer():
    """Each sample of a tilted battery twice in a row: the second starts from the first's
    answer, Newton's method on its active set passes the KKT test there (no
    interior-point solve), and both answers equal the sample's own alone (mu to 1e-8,
    forces to 1e-6 of F_z)."""
    problems = [p for p in battery(7, 16) if p.n_contacts == 3]
    twice = _stack([p for p in problems for _ in range(2)])
    sol = grfdist.solve(twice, "min_friction")
    paths = _paths(sol)
    assert paths["newton"] >= len(problems) // 2, paths
    for t, problem in enumerate(problems):
        alone = grfdist.solve(problem, "min_friction")
        for r in (2 * t, 2 * t + 1):
            assert abs(sol.extras["mu"][r] - alone.extras["mu"][0]) <= 1e-8
            assert np.abs(sol.forces[r] - alone.forces[0]).max() <= 1e-6 * problem.force[0, 2]


def test_a_failed_least_norm_solve_widens_the_margin(monkeypatch):
    """When the least-norm solve at the bisection's end fails, the cones are widened
    (tenfold margin) and solved again: the split meets the constraints and the reported
    mu, the one of the cones used, is still within 1e-4 of the minimum and not below it
    (on the Clarabel path, which the compiled solver's declined samples take)."""
    from grfdist import corner_cones

    _compiled_declines(monkeypatch)
    real = corner_cones.LeastFriction.least_norm
    calls = []

    def failing_once(self, mu, index):
        calls.append(mu.size)
        if len(calls) == 1:
            return np.zeros((index.size, 12 * self.n)), np.zeros(index.size, bool)
        return real(self, mu, index)

    monkeypatch.setattr(corner_cones.LeastFriction, "least_norm", failing_once)
    rng = np.random.default_rng(5)
    for problem in random_samples(rng, 6, [2, 3], 0.3, floor=100.0):
        calls.clear()
        sol = grfdist.solve(problem, "min_friction", min_normal_force=100.0)
        mu, ref = float(sol.extras["mu"][0]), reference_mu(problem, floor=100.0)
        assert len(calls) == 2
        assert_solution_meets_the_constraints(problem, sol)
        assert ref * (1 - 1e-6) <= mu <= ref * (1 + 1e-4)


def test_unloaded_share_must_be_a_fraction():
    with pytest.raises(grfdist.StrategyError, match="unloaded_share"):
        grfdist.get_strategy("min_friction", unloaded_share=1.0)


@pytest.mark.parametrize("seed, n_contacts", [(2, 2), (4, 4), (5, 4), (7, 2)])
def test_tilted_walks_give_the_same_split_in_a_shifted_world(seed, n_contacts):
    """Tilted walks on which an interior-point solve breaks down in one world frame and
    not in the other (a split at a widened margin, 0.65-13.6 N away, or a least mu off
    by 5e-8): the contract's translation check holds."""
    from grfdist.testing import _check_translation, random_problem

    strategy = grfdist.get_strategy("min_friction")
    problem = random_problem(np.random.default_rng(seed), n_contacts, tilt=0.3)
    _check_translation(strategy, problem, strategy.solve(problem), [1.75, -0.78, -0.47],
                       "min_friction", f"tilted walk, seed {seed}")
