"""min_friction against an independent bisection on random coplanar, non-coplanar and
three/four-foot samples.

The reference is written here from the definitions only: per foot the wrench
(f, tau) at the sole centre o_k, equilibrium ``sum f = F``, ``sum (o_k x f + tau) = M_O``
(about the mean sole centre, to keep the numbers small), the CoP rows in each sole
frame ``|tau_u| <= Y f_z``, ``|tau_v| <= X f_z`` and the exact circular cones
``||(f_x, f_y)|| <= mu f_z``, solved by Clarabel's own interface (not cvxpy, which the
strategy uses) and bisected on mu from 0.
"""

import numpy as np
import pytest
import scipy.sparse as sp

import grfdist
from grfdist import Problem, Status
from grfdist.sole import cop_margin

clarabel = pytest.importorskip("clarabel")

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
    """Least max_k mu_k of the (single) sample by bisection on SOCP feasibility, with
    ``f_z,k >= floor`` [N] when floor > 0."""
    pos = problem.contact_positions[0]
    yaw = problem.contact_yaw[0]
    n = pos.shape[0]
    scale = problem.force[0, 2]
    centre = pos.mean(axis=0)
    r = pos - centre
    a_eq = np.zeros((6, 6 * n))
    for k in range(n):
        rx, ry, rz = r[k]
        a_eq[0:3, 6 * k:6 * k + 3] = np.eye(3)
        a_eq[3:6, 6 * k:6 * k + 3] = [[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]]  # r x f
        a_eq[3:6, 6 * k + 3:6 * k + 6] = np.eye(3)
    b_eq = np.concatenate([problem.force[0], problem.moment[0] - np.cross(centre, problem.force[0])])
    rows = []
    for k in range(n):
        c, s = np.cos(yaw[k]), np.sin(yaw[k])
        for tau_row, half in (([c, s], Y), ([-s, c], X)):  # (tau_u, tau_v) = Rz(-yaw) tau_xy
            for sign in (1.0, -1.0):
                row = np.zeros(6 * n)
                row[6 * k + 3:6 * k + 5] = sign * np.array(tau_row)
                row[6 * k + 2] = -half
                rows.append(row)
        row = np.zeros(6 * n)
        row[6 * k + 2] = -1.0
        rows.append(row)  # -f_z <= -floor
    g = np.array(rows)
    g_rhs = np.tile(np.r_[np.zeros(4), -floor / scale], n)

    m = 6 * n + 1  # the wrenches and a slack s added to every cone

    def feasible(mu):
        """min s  s.t.  ||f_t,k|| <= mu f_z,k + s, s >= 0, CoP rows, equilibrium:
        always solvable, and mu is feasible when the least slack vanishes."""
        cone = np.zeros((3 * n, m))  # (mu f_z + s, f_x, f_y) in the second-order cone
        for k in range(n):
            cone[3 * k, 6 * k + 2], cone[3 * k, -1] = -mu, -1.0
            cone[3 * k + 1, 6 * k] = -1.0
            cone[3 * k + 2, 6 * k + 1] = -1.0
        slack = np.zeros((1, m))
        slack[0, -1] = -1.0
        a = sp.csc_matrix(np.vstack([np.pad(a_eq, ((0, 0), (0, 1))), np.pad(g, ((0, 0), (0, 1))),
                                     slack, cone]))
        b = np.concatenate([b_eq / scale, g_rhs, np.zeros(1 + 3 * n)])
        cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(len(g) + 1)] + \
            [clarabel.SecondOrderConeT(3)] * n
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        q = np.zeros(m)
        q[-1] = 1.0
        result = clarabel.DefaultSolver(sp.csc_matrix((m, m)), q, a, b, cones, settings).solve()
        assert str(result.status) in ("Solved", "AlmostSolved"), result.status
        return result.x[-1] <= 1e-9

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


def test_a_failed_last_step_keeps_the_feasible_split(monkeypatch):
    """When the least-norm solve at the bisection's end fails, the split found feasible
    there is kept: it meets the constraints, so its mu is not below the minimum."""
    from grfdist.strategies import min_friction

    real = min_friction._ConicFriction.least_norm
    monkeypatch.setattr(min_friction._ConicFriction, "least_norm",
                        lambda self, mu: real(self, mu) if mu is None else None)
    rng = np.random.default_rng(5)
    checked = 0
    for problem in random_samples(rng, 20, [2, 3], 0.3, floor=100.0):
        sol = grfdist.solve(problem, "min_friction", min_normal_force=100.0)
        mu, ref = float(sol.extras["mu"][0]), reference_mu(problem, floor=100.0)
        if mu <= sol.extras["mu_bound"][0] * (1 + 1e-9):
            continue  # parallel split (step 1): the conic step did not run
        checked += 1
        assert_solution_meets_the_constraints(problem, sol)
        assert ref * (1 - 1e-6) <= mu <= ref * (1 + 1e-4)
    assert checked >= 5


def test_unloaded_share_must_be_a_fraction():
    with pytest.raises(grfdist.StrategyError, match="unloaded_share"):
        grfdist.get_strategy("min_friction", unloaded_share=1.0)
