"""QP strategies (min_norm, cop_in_foot, min_friction) and their solver adapter."""

import numpy as np
import pytest

import grfdist
from grfdist import Problem, Status
from grfdist.sole import cop_margin, friction_demand
from grfdist.demo_problems import double_support_transfer
from grfdist.metrics import summary
from grfdist.qp import UnknownSolverError, installed_solvers
from grfdist.qp import backends, sessions

QP_STRATEGIES = ("min_norm", "cop_in_foot", "min_friction")
MASS, G = 60.0, 9.81
WEIGHT = MASS * G
DENSE = [s for s in ("daqp", "quadprog") if s in installed_solvers()]


def assert_equilibrium(problem, solution):
    res = grfdist.equilibrium_residual(problem, solution)
    assert np.abs(res[:, :3]).max() <= 1e-9 * WEIGHT
    assert np.abs(res[:, 3:]).max() <= 1e-9 * WEIGHT * 1.0


def random_admissible_problem(seed=0, samples=24):
    """Two horizontal coplanar soles with random yaw and placement; the demand is the
    sum of random centre wrenches strictly inside each sole's contact wrench cone
    (CoP well inside, friction well below mu / sqrt 2, |yaw moment| small), so every
    sample is feasible. Every sixth sample is in single support."""
    rng = np.random.default_rng(seed)
    X, Y, mu = 0.11, 0.05, 0.8
    pos = np.zeros((samples, 2, 3))
    pos[:, 0, :2] = rng.uniform([0.0, 0.05], [0.4, 0.2], size=(samples, 2))
    pos[:, 1, :2] = rng.uniform([-0.2, -0.2], [0.1, -0.05], size=(samples, 2))
    pos[:, :, 2] = rng.uniform(-0.02, 0.02, size=(samples, 1))
    yaw = rng.uniform(-0.4, 0.4, size=(samples, 2))
    support = np.ones((samples, 2), dtype=bool)
    support[::6, 1] = False
    force = np.zeros((samples, 3))
    moment = np.zeros((samples, 3))
    for k in range(2):
        fz = rng.uniform(100, 400, size=samples)
        ft = rng.uniform(-0.25, 0.25, size=(samples, 2)) * mu * fz[:, None]
        cop_local = rng.uniform(-0.6, 0.6, size=(samples, 2)) * [X, Y]
        c, s = np.cos(yaw[:, k]), np.sin(yaw[:, k])
        cop = pos[:, k].copy()
        cop[:, 0] += c * cop_local[:, 0] - s * cop_local[:, 1]
        cop[:, 1] += s * cop_local[:, 0] + c * cop_local[:, 1]
        f = np.column_stack([ft, fz])
        tau = np.zeros((samples, 3))
        tau[:, 2] = rng.uniform(-0.02, 0.02, size=samples) * fz * 0.1
        on = support[:, k][:, None]
        force += np.where(on, f, 0.0)
        moment += np.where(on, np.cross(cop, f) + tau, 0.0)
    return Problem.from_wrench(force=force, moment=moment, contact_positions=pos,
                               support=support, half_length=X, half_width=Y, friction=mu,
                               contact_yaw=yaw, ankle_offset=[[0, 0, 0.05]] * 2, mass=MASS)


@pytest.fixture(scope="module")
def shared_problem():
    return random_admissible_problem()


def test_strategies_are_registered():
    assert set(QP_STRATEGIES) <= set(grfdist.available_strategies())
    for name in QP_STRATEGIES:
        assert grfdist.strategy_class(name).parameters()["solver"] == "batched"


def test_unknown_solver_lists_installed_ones():
    with pytest.raises(UnknownSolverError) as info:
        grfdist.get_strategy("min_norm", solver="nosuchsolver")
    for name in installed_solvers():
        assert name in str(info.value)
    with pytest.raises(UnknownSolverError):
        grfdist.get_strategy("cop_in_foot", solver="cvxpy:nosuch")


def test_backend_table_rows(monkeypatch):
    monkeypatch.setattr(backends, "BACKENDS", dict(backends.BACKENDS))
    before = installed_solvers()
    absent = backends.SolverBackend("absent", "raw", installed=backends.importable("no_such_module_here"),
                                    session=backends.DenseSession)
    backends.register_backend(absent)
    assert installed_solvers() == before  # not installed: neither listed nor accepted
    with pytest.raises(UnknownSolverError, match=r"'absent'; installed solvers: ") as info:
        grfdist.get_strategy("min_norm", solver="absent")
    assert "absent" not in str(info.value).split("installed solvers:")[1]
    with pytest.raises(grfdist.StrategyError, match=r"'daqp' is already taken"):
        backends.register_backend(backends.SolverBackend("daqp", "raw", lambda: True, backends.DenseSession))
    with pytest.raises(ValueError, match=r"kind must be one of"):
        backends.SolverBackend("odd", "sparse", lambda: True, backends.DenseSession)
    with pytest.raises(UnknownSolverError):  # only parallel rows take ":<k>" processes
        grfdist.get_strategy("min_norm", solver="daqp:2")
    assert grfdist.get_strategy("min_norm", solver="cvxpy:osqp")._backend.name == "osqp"


@pytest.mark.parametrize("name", QP_STRATEGIES)
def test_qpsolvers_and_cvxpy_paths_agree(shared_problem, name):
    problem = shared_problem
    reference = grfdist.solve(problem, name, solver="cvxpy:clarabel")
    assert (reference.status == Status.OK).all(), reference.status_counts()
    assert_equilibrium(problem, reference)
    for solver in [s for s in installed_solvers() if s != "cvxpy:clarabel"]:
        sol = grfdist.solve(problem, name, solver=solver)
        assert (sol.status == Status.OK).all(), (solver, sol.status_counts())
        assert_equilibrium(problem, sol)
        np.testing.assert_allclose(sol.forces / WEIGHT, reference.forces / WEIGHT, rtol=0, atol=1e-6)
        np.testing.assert_allclose(sol.moments / WEIGHT, reference.moments / WEIGHT, rtol=0, atol=1e-6)
        np.testing.assert_allclose(sol.cops, reference.cops, rtol=0, atol=1e-6)


def test_min_norm_equals_pseudo_inverse_where_constraints_are_slack():
    problem = double_support_transfer(n_samples=41)
    pinv = grfdist.solve(problem, "pseudo_inverse")
    qp = grfdist.solve(problem, "min_norm")
    assert_equilibrium(problem, qp)
    # pseudo_inverse samples whose CoPs are well inside the soles and friction is low:
    # the cone is not active, so the QP must return the closed form
    margin = cop_margin(problem, pinv.cops).min(axis=1)
    slack = (margin > 0.01) & (friction_demand(pinv.forces).max(axis=1) < 0.3) & \
        (np.abs(pinv.moments[..., 2]).max(axis=1) < 1.0)
    assert slack.sum() >= 5
    np.testing.assert_allclose(qp.forces[slack], pinv.forces[slack], atol=1e-7 * WEIGHT)
    # elsewhere the split differs and the QP keeps every CoP in its sole
    assert (cop_margin(problem, qp.cops) >= -1e-9).all()
    assert (qp.forces[..., 2] >= -1e-9).all()


def test_min_normal_force_is_respected():
    problem = double_support_transfer(n_samples=41)
    for name in QP_STRATEGIES:
        sol = grfdist.solve(problem, name, min_normal_force=30.0)
        ok = sol.status == Status.OK
        assert ok.sum() >= 30, (name, sol.status_counts())
        assert (sol.forces[ok, :, 2] >= 30.0 - 1e-6).all()
        assert_equilibrium(problem, sol)


def test_min_friction_matches_the_seed_paper_on_coplanar_feet():
    problem = double_support_transfer(n_samples=61)
    paper = grfdist.solve(problem, "zielinska_trojnacki")
    ours = grfdist.solve(problem, "min_friction")
    assert_equilibrium(problem, ours)
    admissible = paper.status == Status.OK
    assert admissible.sum() >= 20
    paper_mu = friction_demand(paper.forces).max(axis=1)
    np.testing.assert_allclose(ours.extras["mu"][admissible], paper_mu[admissible], rtol=1e-9)
    # and on every sample the optimum is at least the demand's own ratio |F_t| / F_z
    bound = np.hypot(problem.force[:, 0], problem.force[:, 1]) / problem.force[:, 2]
    assert (ours.extras["mu"] >= bound * (1 - 1e-9)).all()
    # eq. (16) of the split lies between the least mu and the cone it was chosen in
    ratio = friction_demand(ours.forces).max(axis=1)
    assert (ratio >= bound * (1 - 1e-9)).all()
    assert (ratio <= ours.extras["split_mu"] * (1 + 1e-7)).all()
    assert (ours.status == Status.OK).all()


def outer_polygon_lp_feasible(problem, t, mu, min_normal_force, sides=64):
    """LP (scipy, independent of grfdist's solvers): is there a split of sample t with
    CoPs in the (unrotated) soles, f_z >= min_normal_force and every tangential force
    inside the polygon cos(a) f_x + sin(a) f_y <= mu f_z, which contains the circular
    cone of coefficient mu? Infeasible LP => no split needs at most mu."""
    from scipy.optimize import linprog

    centres = problem.contact_positions[t]
    n = centres.shape[0]
    a_eq = np.zeros((6, 6 * n))
    for k in range(n):
        o = centres[k]
        a_eq[0:3, 6 * k:6 * k + 3] = np.eye(3)
        # o x f spelled out, plus tau
        a_eq[3:6, 6 * k:6 * k + 3] = [[0, -o[2], o[1]], [o[2], 0, -o[0]], [-o[1], o[0], 0]]
        a_eq[3:6, 6 * k + 3:6 * k + 6] = np.eye(3)
    b_eq = np.concatenate([problem.force[t], problem.moment[t]])
    rows, rhs = [], []
    for k in range(n):
        X, Y = problem.half_length[k], problem.half_width[k]
        def row(**coef):
            r = np.zeros(6 * n)
            for name, value in coef.items():
                r[6 * k + "fx fy fz tx ty tz".split().index(name)] = value
            return r
        for sign in (1, -1):
            rows += [row(tx=sign, fz=-Y), row(ty=sign, fz=-X)]
            rhs += [0.0, 0.0]
        rows.append(row(fz=-1.0))
        rhs.append(-min_normal_force)
        for a in np.linspace(0, 2 * np.pi, sides, endpoint=False):
            rows.append(row(fx=np.cos(a), fy=np.sin(a), fz=-mu))
            rhs.append(0.0)
    res = linprog(np.zeros(6 * n), A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=a_eq,
                  b_eq=b_eq, bounds=(None, None), method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0


def test_min_friction_bisection_on_a_step():
    """Left foot 0.3 m higher, strong forward acceleration and 200 N per foot: no split
    with parallel forces exists, so the optimum lies above |F_t| / F_z. An independent
    LP with an outer polygon of the friction cone and a free yaw moment (a relaxation)
    finds a split at the reported mu."""
    base = double_support_transfer(n_samples=5)
    pos = np.array(base.contact_positions)
    pos[:, 0, 2] = 0.3
    problem = Problem.from_arrays(mass=MASS, com=base.com + [0, 0, 0.1],
                                  com_acc=base.com_acc + [3.0, 0.0, 0.0], contact_positions=pos,
                                  support=base.support, half_length=0.11, half_width=0.05,
                                  friction=2.0)
    sol = grfdist.solve(problem, "min_friction", min_normal_force=200.0)
    assert (sol.status == Status.OK).all(), sol.status_counts()
    assert_equilibrium(problem, sol)
    mu = sol.extras["mu"]
    assert (mu > sol.extras["mu_bound"] + 1e-3).all()
    assert (friction_demand(sol.forces).max(axis=1) <= sol.extras["split_mu"] * (1 + 1e-7)).all()
    assert (sol.forces[..., 2] >= 200.0 - 1e-6).all()
    assert (cop_margin(problem, sol.cops) >= -1e-7).all()
    for t in range(problem.n_samples):
        # the LP leaves the yaw moment free and contains the cones: a relaxation of the
        # corner-cone model, feasible at the least mu (its own least mu is at most ours;
        # the corner model's lower side is tested in test_min_friction_corners.py)
        assert outer_polygon_lp_feasible(problem, t, mu[t] * (1 + 3e-3), 200.0)


def test_single_support_is_the_demand_itself():
    problem = random_admissible_problem(samples=12)
    single = problem.n_support == 1
    for name in QP_STRATEGIES:
        sol = grfdist.solve(problem, name)
        np.testing.assert_allclose(sol.forces[single, 0], problem.force[single], atol=1e-9)
        np.testing.assert_allclose(sol.forces[single, 1], 0.0, atol=0)
        assert (sol.status[single] == Status.OK).all()


def zmp_outside_problem():
    """Double support transfer whose last four samples move the ZMP 0.35 m forward,
    about 0.16 m beyond the leading (left) sole's front edge: no split keeps the CoPs
    in the soles."""
    base = double_support_transfer(n_samples=21)
    moment = np.array(base.moment)
    # shift the ZMP along x by dx: M_y -= F_z dx (x_zmp = (z F_x - M_y) / F_z)
    dx = np.where(np.arange(21) >= 17, 0.35, 0.0)
    moment[:, 1] -= base.force[:, 2] * dx
    return Problem.from_wrench(force=base.force, moment=moment,
                               contact_positions=base.contact_positions, support=base.support,
                               half_length=0.11, half_width=0.05, friction=0.7,
                               ankle_offset=base.ankle_offset, mass=MASS)


@pytest.mark.parametrize("name", QP_STRATEGIES)
@pytest.mark.parametrize("solver", DENSE[:1] + ["cvxpy:clarabel"])
def test_infeasible_demand_is_data(name, solver):
    problem = zmp_outside_problem()
    sol = grfdist.solve(problem, name, solver=solver)
    bad = np.arange(21) >= 17
    assert (sol.status[bad] == Status.INFEASIBLE).all(), sol.status
    assert (sol.status[~bad] == Status.OK).all(), sol.status
    assert_equilibrium(problem, sol)  # the least-violation solution keeps equilibrium
    assert np.isfinite(sol.forces).all()
    assert summary(problem, sol)["infeasible_samples"] == bad.sum()
    # least violation: the CoP of the front foot goes to (about) its front edge, not wild
    assert cop_margin(problem, sol.cops)[bad].min() > -0.3


def leaning_problem(lean):
    """double_support_transfer with ``lean * F_z`` added to F_x on samples 8-10, acting
    at the ZMP (the ZMP does not move)."""
    base = double_support_transfer(n_samples=11)
    force = np.array(base.force)
    force[:, 0] += np.where(np.arange(11) >= 8, lean, 0.0) * force[:, 2]
    moment = np.array(base.moment) + np.cross(base.zmp, force - base.force)
    return Problem.from_wrench(force=force, moment=moment,
                               contact_positions=base.contact_positions, support=base.support,
                               half_length=0.11, half_width=0.05, friction=0.7,
                               ankle_offset=base.ankle_offset, mass=MASS)


@pytest.mark.parametrize("name", ["min_norm", "cop_in_foot"])
def test_friction_demand_above_the_pyramid_is_infeasible(name):
    """Leaning 0.6 > 0.7 / sqrt(2) (the inner pyramid along x): no split inside the
    cones. min_friction (exact circular cones, mu = 0.7) still finds one."""
    problem = leaning_problem(0.6)
    sol = grfdist.solve(problem, name)
    assert (sol.status[8:] == Status.INFEASIBLE).all() and (sol.status[:8] == Status.OK).all()
    assert_equilibrium(problem, sol)
    exact = grfdist.solve(problem, "min_friction")
    assert (exact.status == Status.OK).all()
    assert (exact.extras["mu"][8:] > 0.6).all() and (exact.extras["mu"] < 0.7).all()


def test_min_friction_flags_demand_above_the_coefficient():
    problem = leaning_problem(0.8)
    sol = grfdist.solve(problem, "min_friction")
    assert (sol.status[8:] == Status.INADMISSIBLE).all() and (sol.status[:8] == Status.OK).all()
    assert (sol.extras["mu"][8:] > 0.8).all()
    assert_equilibrium(problem, sol)


def test_solver_error_on_one_sample_falls_back(monkeypatch):
    problem = double_support_transfer(n_samples=21)
    calls = {"n": 0}
    original = sessions._QpsolversSession.solve

    def flaky(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 8:
            raise RuntimeError("simulated solver crash")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(sessions._QpsolversSession, "solve", flaky)
    sol = grfdist.solve(problem, "min_norm", solver="daqp")  # the per-sample path
    assert sol.status[7] == Status.FALLBACK
    assert (np.delete(sol.status, 7) == Status.OK).all()
    assert_equilibrium(problem, sol)
    clean = grfdist.solve(problem, "min_norm", solver="daqp")  # the crash fired once only
    # the least-violation problem solved the sample: same split as a clean solve
    np.testing.assert_allclose(sol.forces, clean.forces, atol=1e-6 * WEIGHT)


def test_double_solver_failure_uses_pseudo_inverse(monkeypatch):
    problem = double_support_transfer(n_samples=11)

    def broken(self, *args, **kwargs):
        raise RuntimeError("simulated solver crash")

    monkeypatch.setattr(sessions._QpsolversSession, "solve", broken)
    monkeypatch.setattr(sessions._QpsolversSession, "solve_least_violation", broken)
    sol = grfdist.solve(problem, "cop_in_foot", solver="daqp")
    assert (sol.status == Status.FALLBACK).all()
    pinv = grfdist.solve(problem, "pseudo_inverse")
    np.testing.assert_allclose(sol.forces, pinv.forces, atol=1e-9)
    assert_equilibrium(problem, sol)


def test_cop_in_foot_margin_and_pressure_ratio():
    problem = double_support_transfer(n_samples=41)
    sol = grfdist.solve(problem, "cop_in_foot", cop_margin=0.02)
    ok = sol.status == Status.OK
    assert ok.sum() >= 20
    assert (cop_margin(problem, sol.cops)[ok] >= 0.02 - 1e-9).all()
    assert_equilibrium(problem, sol)
    # pressure ratio only (ankle torques not weighted): the normal-force share of the
    # left foot follows the ZMP's projection on the right-to-left ankle segment
    ratio_only = grfdist.solve(problem, "cop_in_foot", ankle_torque_weight=0.0, wrench_weight=1e-6)
    a_left, a_right = problem.ankle_points[:, 0, :2], problem.ankle_points[:, 1, :2]
    u = a_left - a_right
    share = np.clip(((problem.zmp[:, :2] - a_right) * u).sum(axis=1) / (u * u).sum(axis=1), 0, 1)
    fz = ratio_only.forces[..., 2]
    inner = (share > 0.2) & (share < 0.8) & (ratio_only.status == Status.OK)
    assert inner.sum() >= 10
    np.testing.assert_allclose((fz[:, 0] / fz.sum(axis=1))[inner], share[inner], atol=1e-4)


def test_cop_in_foot_reduces_ankle_torque_against_min_norm():
    problem = double_support_transfer(n_samples=41)
    ankles = problem.ankle_points

    def ankle_cost(sol):
        tau = np.cross(sol.cops - ankles, sol.forces) + sol.moments
        return (tau[..., :2] ** 2).sum()

    assert ankle_cost(grfdist.solve(problem, "cop_in_foot")) < ankle_cost(grfdist.solve(problem, "min_norm"))


def test_cop_in_foot_soft_net_wrench_as_in_mc_rtc():
    """net_wrench_weight turns equilibrium into mc_rtc's soft term: CoPs stay in the
    soles even for the unreachable demand, the unmet wrench is reported, and a large
    weight approaches the hard-equality answer."""
    problem = zmp_outside_problem()
    hard = grfdist.solve(problem, "cop_in_foot")
    soft = grfdist.solve(problem, "cop_in_foot", net_wrench_weight=1e4)
    full = grfdist.equilibrium_residual(problem, soft)
    residual = np.abs(full).max(axis=1)
    # no CoM in this problem: the moment error is taken about the mean sole centre
    centre = problem.contact_positions.mean(axis=1)
    moment_error = np.linalg.norm(full[:, 3:] - np.cross(centre, full[:, :3]), axis=1)
    np.testing.assert_allclose(soft.extras["net_force_error"], np.linalg.norm(full[:, :3], axis=1))
    np.testing.assert_allclose(soft.extras["net_moment_error"], moment_error)
    # every residual here exceeds the contract's 1e-6 m g: Strategy.solve marks them unbalanced
    assert (residual > 1e-6 * WEIGHT).all()
    assert (soft.status == Status.UNBALANCED).all()
    assert (cop_margin(problem, soft.cops) >= -1e-7).all()
    bad = np.arange(21) >= 17
    assert (residual[bad] > 10.0).all() and (residual[~bad] < 1e-3 * WEIGHT).all()
    stiff = grfdist.solve(problem, "cop_in_foot", net_wrench_weight=1e7)
    np.testing.assert_allclose(stiff.forces[~bad], hard.forces[~bad], atol=1e-5 * WEIGHT)


def _shifted(problem, shift):
    """The same motion with every position (sole centres, CoM) moved by ``shift`` [m];
    from_arrays recomputes M_O = c x F + Ldot_G about the unmoved origin."""
    return Problem.from_arrays(
        mass=problem.mass, com=problem.com + shift, com_acc=problem.com_acc,
        angmom_rate=problem.angmom_rate, contact_positions=problem.contact_positions + shift,
        support=problem.support, half_length=problem.half_length, half_width=problem.half_width,
        friction=problem.friction, contact_yaw=problem.contact_yaw,
        ankle_offset=problem.ankle_offset, gravity=problem.gravity, time=problem.time)


def test_cop_in_foot_soft_mode_is_translation_invariant():
    from grfdist.experiment.config import load_config
    cfg, _ = load_config(None)
    problem = cfg.motion.build(cfg.robot, cfg.contacts).select(np.arange(0, 1721, 4))
    shift = np.array([100.0, 100.0, 100.0])
    moved = _shifted(problem, shift)
    a = grfdist.solve(problem, "cop_in_foot", net_wrench_weight=1e4)
    b = grfdist.solve(moved, "cop_in_foot", net_wrench_weight=1e4)
    counts = a.status_counts()
    assert counts["ok"] > 20 and counts["unbalanced"] > 20, counts  # both outcomes occur
    np.testing.assert_array_equal(a.status, b.status)
    load = problem.force[:, 2].max()
    np.testing.assert_allclose(b.forces, a.forces, atol=1e-6 * load)
    np.testing.assert_allclose(b.moments, a.moments, atol=1e-6 * load)
    supported = problem.support
    np.testing.assert_allclose(b.cops[supported], a.cops[supported] + shift, atol=1e-7)
    for key in ("net_force_error", "net_moment_error"):
        np.testing.assert_allclose(b.extras[key], a.extras[key], atol=1e-9 * load)
    # the strategy's own tolerances can only tighten the contract's (1e-6 m g, 1e-6 m g L):
    # loosened, the samples beyond the contract stay unbalanced
    loose = grfdist.solve(problem, "cop_in_foot", net_wrench_weight=1e4,
                          net_force_tolerance=1.0, net_moment_tolerance=1.0)
    np.testing.assert_array_equal(loose.status, a.status)
    tight = grfdist.solve(problem, "cop_in_foot", net_wrench_weight=1e4,
                          net_force_tolerance=1e-12, net_moment_tolerance=1e-12)
    assert tight.status_counts()["ok"] < counts["ok"]
    with pytest.raises(grfdist.StrategyError, match="net_moment_tolerance"):
        grfdist.get_strategy("cop_in_foot", net_moment_tolerance=-1.0)
