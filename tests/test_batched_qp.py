"""The batched active-set path equals the per-sample dense path (DAQP) sample by sample."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import grfdist
from grfdist import Status
from grfdist.motion import FootstepPlan, lipm_walk
from grfdist.qp import resolve_solver
from grfdist.qp.active_set import KKTTolerance, _dense_solve, solve_active_set
from states import double_support_states, problem_from_states

QP_STRATEGIES = ["min_norm", "cop_in_foot"]


def _relative_force_gap(a, b):
    scale = np.abs(b.forces).max(axis=(1, 2))
    return (np.abs(a.forces - b.forces).max(axis=(1, 2)) / scale).max()


def _assert_same(problem, name, **params):
    fast = grfdist.solve(problem, name, solver="batched", **params)
    dense = grfdist.solve(problem, name, solver="daqp", **params)
    np.testing.assert_array_equal(fast.status, dense.status)
    assert _relative_force_gap(fast, dense) <= 1e-8
    residual = grfdist.equilibrium_residual(problem, fast)
    assert np.abs(residual).max() <= 1e-9 * problem.mass * problem.gravity
    return fast, dense


@pytest.mark.parametrize("name", QP_STRATEGIES)
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(states=st.lists(double_support_states(angular_momentum=True), min_size=2, max_size=12))
def test_random_samples(name, states):
    _assert_same(problem_from_states(states), name)


@pytest.mark.parametrize("name", QP_STRATEGIES)
def test_walking_gait_with_support_switches(name):
    gait = lipm_walk(FootstepPlan(n_steps=3, initial_standing=0.3, final_standing=0.3), dt=0.01)
    problem = gait.to_problem(**gait.info["contact"])
    assert len(set(map(tuple, problem.support))) == 3  # both, left only, right only
    _assert_same(problem, name)


def _sweeping_problem(n=300, outside=()):
    """Double support with the ZMP sweeping across both soles (active sets change as
    the CoP constraints engage); samples in ``outside`` get an impossible demand."""
    t = np.linspace(0.0, 1.0, n)
    zmp_y = 0.14 * np.sin(2 * np.pi * t)  # soles span |y| in [0.05, 0.15]: crosses every edge
    zmp_x = 0.09 * np.cos(3 * np.pi * t)
    acc = np.column_stack([0.5 * np.sin(5 * t), 0.3 * np.cos(4 * t), np.zeros(n)])
    height = 0.8
    com = np.column_stack([zmp_x + height * acc[:, 0] / 9.81, zmp_y + height * acc[:, 1] / 9.81,
                           np.full(n, height)])
    com[list(outside), 1] += 0.6  # ZMP far outside the support polygon
    return grfdist.Problem.from_arrays(
        mass=60.0, com=com, com_acc=acc,
        contact_positions=np.broadcast_to([[0.0, 0.1, 0.0], [0.05, -0.1, 0.0]], (n, 2, 3)),
        contact_yaw=np.broadcast_to([0.1, -0.15], (n, 2)), support=np.ones((n, 2), bool),
        half_length=0.11, half_width=0.05, friction=0.7, time=np.arange(n) * 0.01)


@pytest.mark.parametrize("name", QP_STRATEGIES)
def test_changing_active_sets_and_infeasible_demand(name):
    outside = [40, 41, 42, 150, 151]
    problem = _sweeping_problem(outside=outside)
    fast, dense = _assert_same(problem, name)
    assert (fast.status[outside] == Status.INFEASIBLE).all()
    assert (fast.status != Status.INFEASIBLE).sum() >= 250  # most samples are feasible
    margin = grfdist.cop_margin(problem, fast.cops)[fast.status == Status.OK].min(axis=1)
    assert (np.abs(margin) < 1e-9).sum() >= 50 and (margin > 1e-4).sum() >= 20  # edges engage and release


def test_the_trajectory_really_changes_active_set():
    """The sweep used above visits several active sets, and most samples are still
    accepted from the batched KKT solves."""
    rng = np.random.default_rng(1)
    s, n, r = 2000, 6, 24
    a = rng.normal(size=(n, n))
    P = np.broadcast_to(a @ a.T + np.eye(n), (s, n, n)).copy()
    G = np.broadcast_to(rng.normal(size=(r, n)), (s, r, n)).copy()
    t = np.linspace(0, 4, s)
    q = np.stack([3 * np.sin((k + 1) * 0.7 * t) for k in range(n)], axis=1)
    h = np.ones((s, r))
    result = solve_active_set(P, q, G, h)
    assert result.resolved.all()
    active = np.unique(result.multipliers > 0, axis=0)
    assert len(active) >= 5
    assert result.batched.mean() > 0.9
    tol = KKTTolerance()
    for i in range(0, s, 37):
        z, _ = _dense_solve(P[i], q[i], G[i], h[i], tol)
        np.testing.assert_allclose(result.z[i], z, rtol=1e-8, atol=1e-10)


def test_process_chunks_give_the_same_answer():
    problem = _sweeping_problem(n=200)
    one = grfdist.solve(problem, "min_norm", solver="batched")
    two = grfdist.solve(problem, "min_norm", solver="batched:2")
    np.testing.assert_array_equal(one.status, two.status)
    assert _relative_force_gap(two, one) <= 1e-8


def test_solver_names():
    assert resolve_solver("batched").label == "batched"
    assert resolve_solver("batched:3").workers == 3
    assert resolve_solver("daqp-raw").label == "daqp-raw"
    with pytest.raises(grfdist.StrategyError, match="installed solvers: .*batched"):
        resolve_solver("batched:zero")


def test_samples_the_batched_path_cannot_take_go_to_the_per_sample_solver(monkeypatch):
    """With the dense seed solver out of action the batched rounds still solve what their
    KKT check accepts, and the rest reach the per-sample path: same answers."""
    import grfdist.qp.active_set as active_set
    import grfdist.qp.sole_frame as sole_frame
    problem = _sweeping_problem(n=120, outside=[30])
    dense = grfdist.solve(problem, "min_norm", solver="daqp")
    monkeypatch.setattr(active_set, "_dense_solve", lambda *a, **k: None)
    monkeypatch.setattr(sole_frame._EqualityQP, "dense", lambda *a, **k: None)
    fast = grfdist.solve(problem, "min_norm", solver="batched")
    np.testing.assert_array_equal(fast.status, dense.status)
    assert _relative_force_gap(fast, dense) <= 1e-8
    left = fast.extras["per_sample"]
    assert left[30] and 0 < left.sum() < problem.n_samples


def test_sole_frame_path_matches_dense_solves_of_the_same_qp():
    """The sole-frame kernel against DAQP on the very QP it solves (equalities as DAQP
    equality rows), on random rotated soles."""
    from grfdist.qp.contact_qp import equilibrium_rows
    from grfdist.qp.sole_frame import _EqualityQP, solve_weighted_min_norm, to_sole_columns
    from grfdist.wrench_cone import sole_inequalities
    problem = _sweeping_problem(n=150)
    samples, contacts = np.arange(150), np.array([0, 1])
    A, b = equilibrium_rows(problem, samples, contacts)
    A = to_sole_columns(A, problem.contact_rotation[:, :2])
    G, h = sole_inequalities(problem, contacts)
    scale = problem.force[:, 2:3]
    w = np.tile([1.0] * 3 + [100.0] * 3, 2)
    h_s = np.broadcast_to(h, (150, h.size)) / scale
    result = solve_weighted_min_norm(w, A, b / scale, G, h_s)
    assert result.resolved.all() and result.batched.mean() > 0.9
    kernel = _EqualityQP(w, A, b / scale, G, h_s, KKTTolerance())
    for i in range(0, 150, 7):
        x, _ = kernel.dense(i)
        np.testing.assert_allclose(result.z[i], x, rtol=1e-8, atol=1e-10)
