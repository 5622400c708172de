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

QP_STRATEGIES = ["min_norm", "cop_in_foot", "min_friction"]


def _relative_force_gap(a, b):
    scale = np.abs(b.forces).max(axis=(1, 2))
    return (np.abs(a.forces - b.forces).max(axis=(1, 2)) / scale).max()


#: min_friction's split is its corner-cone solve whichever QP backend it is given (the
#: backend solves only the least-violation split of its infeasible samples), so on large
#: problems both backends solve the Problem of every MIN_FRICTION_STRIDE-th sample and
#: every infeasible one (``problem.select``; the batched split of the whole problem is
#: still checked for equilibrium on every sample). The same batch on both
#: sides: the corner-cone split moves with its batch by up to ~1e-5 of the force
MIN_FRICTION_STRIDE = 5


def _assert_same(problem, name, stride=1, **params):
    """The batched split balances the demand on every sample (1e-9 of the weight); on
    every ``stride``-th sample and every infeasible one its statuses equal DAQP's, and so
    do the forces (to 1e-8 of the sample's largest) of both backends solving those
    samples; returns the batched solution and DAQP's (of the compared samples only)."""
    fast = grfdist.solve(problem, name, solver="batched", **params)
    residual = grfdist.equilibrium_residual(problem, fast)
    assert np.abs(residual).max() <= 1e-9 * problem.mass * problem.gravity
    picked = np.union1d(np.arange(0, problem.n_samples, stride),
                        np.flatnonzero(fast.status == Status.INFEASIBLE))
    compared = problem if picked.size == problem.n_samples else problem.select(picked)
    dense = grfdist.solve(compared, name, solver="daqp", **params)
    np.testing.assert_array_equal(fast.status[picked], dense.status)
    same_batch = fast if compared is problem else grfdist.solve(compared, name, solver="batched", **params)
    assert _relative_force_gap(same_batch, dense) <= 1e-8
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
    kernel = _EqualityQP(w, (A, b / scale), G, h_s, KKTTolerance(), P_inv=1.0 / w)
    for i in range(0, 150, 7):
        x, _ = kernel.dense(i)
        np.testing.assert_allclose(result.z[i], x, rtol=1e-8, atol=1e-10)


def _tilted_ankle_problem(n=240, seed=3):
    """Independent double-support samples (no two alike), ankles offset from the sole
    centres in x and y as well as z (an ankle lever with all three components), feet
    turned by random yaws and a demand with tangential force and free moment."""
    rng = np.random.default_rng(seed)
    feet = np.zeros((n, 2, 3))
    feet[:, 0, :2] = np.column_stack([rng.uniform(-0.2, 0.2, n), rng.uniform(0.08, 0.2, n)])
    feet[:, 1, :2] = np.column_stack([rng.uniform(-0.2, 0.2, n), rng.uniform(-0.2, -0.08, n)])
    share = rng.uniform(0.1, 0.9, n)[:, None]
    zmp = share * feet[:, 0, :2] + (1 - share) * feet[:, 1, :2] + rng.normal(0, 0.02, (n, 2))
    acc = np.column_stack([rng.uniform(-2.5, 2.5, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)])
    height = rng.uniform(0.6, 0.9, n)
    com = np.column_stack([zmp + height[:, None] * acc[:, :2] / (acc[:, 2:] + 9.81), height])
    return grfdist.Problem.from_arrays(
        mass=60.0, com=com, com_acc=acc, angmom_rate=rng.normal(0, 2, (n, 3)),
        contact_positions=feet, contact_yaw=rng.uniform(-0.5, 0.5, (n, 2)),
        support=np.ones((n, 2), bool), half_length=0.11, half_width=0.05, friction=0.6,
        ankle_offset=[[0.03, 0.01, 0.06], [-0.02, -0.015, 0.05]], time=np.arange(n) * 0.01)


@pytest.mark.parametrize("name", QP_STRATEGIES)
def test_independent_samples_with_many_active_sets(name):
    """Samples unrelated to their neighbours: the active sets vary from sample to sample
    (the dual steps of the batched rounds have to find each one), same answers."""
    problem = _tilted_ankle_problem()
    fast, dense = _assert_same(problem, name, MIN_FRICTION_STRIDE if name == "min_friction" else 1)
    assert (fast.status == Status.OK).all()
    # constraints engage on some samples and not on others
    c, s = np.cos(problem.contact_yaw), np.sin(problem.contact_yaw)
    f = fast.forces
    tangential = np.maximum(np.abs(c * f[..., 0] + s * f[..., 1]), np.abs(-s * f[..., 0] + c * f[..., 1]))
    at_pyramid = ((tangential >= 0.6 / np.sqrt(2) * f[..., 2] - 1e-6) & (f[..., 2] > 1.0)).any(axis=1)
    on_edge = (np.abs(grfdist.cop_margin(problem, fast.cops)) < 1e-9).any(axis=1)
    engaged = at_pyramid | on_edge
    assert 20 <= engaged.sum() <= problem.n_samples - 20


@pytest.mark.parametrize("name", QP_STRATEGIES)
def test_single_support_samples(name):
    """Single support only, one foot then the other, with one sample whose ZMP leaves the
    sole (infeasible): the same answers and statuses as per-sample DAQP."""
    n = 60
    problem = _sweeping_problem(n=n, outside=[20])
    support = np.zeros((n, 2), bool)
    support[:30, 0] = support[30:, 1] = True
    com = problem.com.copy()
    com[:, :2] = problem.contact_positions[np.arange(n), np.where(support[:, 0], 0, 1), :2]
    com[:, 0] += 0.02 * np.sin(np.arange(n))
    com[20, 1] += 0.5
    one_foot = grfdist.Problem.from_arrays(
        mass=60.0, com=com, com_acc=problem.com_acc * 0.2, contact_positions=problem.contact_positions,
        contact_yaw=problem.contact_yaw, support=support, half_length=0.11, half_width=0.05,
        friction=0.7, time=problem.time)
    fast, dense = _assert_same(one_foot, name)
    assert fast.status[20] == Status.INFEASIBLE and (fast.status != Status.INFEASIBLE).sum() == n - 1


def test_cop_in_foot_margin_and_minimum_normal_force_rows_engage():
    """cop_margin shrinks every cone row and min_normal_force adds a bound per foot: both
    take part in the batched active sets."""
    problem = _sweeping_problem()
    params = dict(cop_margin=0.02, min_normal_force=60.0)
    fast, dense = _assert_same(problem, "cop_in_foot", **params)
    fz = fast.forces[..., 2][fast.status == Status.OK]
    assert (np.abs(fz - 60.0) < 1e-6).any()  # the bound is active somewhere
    margin = grfdist.cop_margin(problem, fast.cops)[fast.status == Status.OK]
    assert (np.abs(margin - 0.02) < 1e-9).any()  # a shrunk CoP edge is active somewhere


def test_cop_in_foot_soft_mode_on_the_sole_frame_kernel(monkeypatch):
    """With net_wrench_weight (no equalities, the soft term in the Hessian and the linear
    term) the sole-frame kernel solves every sample, and equals DAQP; a demand outside
    the cones stays feasible: the cones carry what they can and the rest is unmet."""
    from grfdist.qp.contact_qp import ContactQP
    problem = _sweeping_problem(n=120, outside=[30])
    dense = grfdist.solve(problem, "cop_in_foot", solver="daqp", net_wrench_weight=1e4)
    monkeypatch.setattr(ContactQP, "_solve_chunk", lambda *a, **k: pytest.fail("generic path taken"))
    fast = grfdist.solve(problem, "cop_in_foot", solver="batched", net_wrench_weight=1e4)
    np.testing.assert_array_equal(fast.status, dense.status)
    assert _relative_force_gap(fast, dense) <= 1e-8
    assert not fast.extras["per_sample"].any()
    # the edges of the soles engage on many samples, not on all
    on_edge = (np.abs(grfdist.cop_margin(problem, fast.cops)) < 1e-9).any(axis=1)
    assert 20 <= on_edge.sum() <= problem.n_samples - 20
    # the ZMP 0.6 m off to the side: a CoP sits on a sole edge, and the moment the cones
    # cannot carry is unmet (decimetres of CoP shift times the load), far beyond the
    # price the weights put on the other samples (below a centimetre here)
    assert on_edge[30] and fast.status[30] != Status.OK
    load = problem.force[:, 2]
    assert fast.extras["net_moment_error"][30] > 0.2 * load[30]
    others = np.arange(problem.n_samples) != 30
    assert (fast.extras["net_moment_error"][others] < 0.01 * load[others]).all()


def test_cop_in_foot_soft_mode_hands_what_the_kernel_leaves_to_the_generic_path(monkeypatch):
    """With two batched rounds and no dense solver the sole-frame kernel leaves the
    samples that need more active rows; they, and only they, reach the generic path,
    and every answer still equals DAQP's."""
    import grfdist.qp.sole_frame as sole_frame
    from grfdist.qp.contact_qp import ContactQP
    problem = _sweeping_problem(n=120, outside=[30])
    dense = grfdist.solve(problem, "cop_in_foot", solver="daqp", net_wrench_weight=1e4)
    rounds = sole_frame.active_set_rounds
    monkeypatch.setattr(sole_frame, "active_set_rounds", lambda *a, **k: rounds(*a, **{**k, "max_rounds": 2}))
    monkeypatch.setattr(sole_frame._EqualityQP, "dense", lambda *a, **k: None)
    handed, generic = [], ContactQP._solve_chunk

    def spy(self, problem, contacts, samples=None):
        handed.append(samples)
        return generic(self, problem, contacts, samples)
    monkeypatch.setattr(ContactQP, "_solve_chunk", spy)
    fast = grfdist.solve(problem, "cop_in_foot", solver="batched", net_wrench_weight=1e4)
    np.testing.assert_array_equal(fast.status, dense.status)
    assert _relative_force_gap(fast, dense) <= 1e-8
    assert len(handed) == 1 and 10 <= handed[0].size <= problem.n_samples - 10


def test_cop_in_foot_soft_mode_on_tilted_soles_takes_the_generic_path():
    """Tilted soles have no shared sole-frame cone rows: the generic batched path, which
    equals DAQP too."""
    problem = _sweeping_problem(n=80, outside=[30])
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.15), -np.sin(0.15)], [0.0, np.sin(0.15), np.cos(0.15)]])
    yaw = problem.contact_rotation[0]
    tilted = grfdist.Problem.from_arrays(
        mass=problem.mass, com=problem.com, com_acc=problem.com_acc,
        contact_positions=problem.contact_positions, contact_rotation=np.stack([yaw[0] @ tilt, yaw[1]]),
        support=problem.support, half_length=0.11, half_width=0.05, friction=0.7, time=problem.time)
    assert not tilted.horizontal_soles
    fast = grfdist.solve(tilted, "cop_in_foot", solver="batched", net_wrench_weight=1e4)
    dense = grfdist.solve(tilted, "cop_in_foot", solver="daqp", net_wrench_weight=1e4)
    np.testing.assert_array_equal(fast.status, dense.status)
    assert _relative_force_gap(fast, dense) <= 1e-8
    assert not fast.extras["per_sample"].any()


def test_samples_the_rounds_hand_to_daqp_are_marked_per_sample(monkeypatch):
    """A stationarity tolerance of zero rejects every batched KKT solve, so the rounds
    solve each sample by DAQP: the answers still equal DAQP's and each is marked."""
    import grfdist.qp.batch as batch
    from grfdist.qp.active_set import KKTTolerance, solve_active_set
    from grfdist.strategies.cop_in_foot import CopInFoot
    monkeypatch.setattr(CopInFoot, "_sole_frame_free", lambda *a: None)  # the generic path
    monkeypatch.setattr(batch, "solve_active_set", lambda *a, **k: solve_active_set(
        *a, **k, tol=KKTTolerance(stationarity=0.0)))
    problem = _sweeping_problem(n=60, outside=[])
    fast = grfdist.solve(problem, "cop_in_foot", solver="batched", net_wrench_weight=1e4)
    dense = grfdist.solve(problem, "cop_in_foot", solver="daqp", net_wrench_weight=1e4)
    assert fast.extras["per_sample"][problem.n_support > 0].all()
    assert _relative_force_gap(fast, dense) <= 1e-8


def _random_equality_qps(rng, s, m, e, r, *, rank, spread):
    """``s`` random QPs in ``m`` unknowns: P (s, m, m) = U'U + 1e-2 I with U of ``rank``
    rows, ``e`` equality rows A x = b and ``r`` shared rows G x <= h about a feasible
    point ``inside`` (scale ``spread``), and a null-space pair ``(x0, Z)`` of A (by SVD
    and least squares, independent of the kernel)."""
    U = rng.normal(size=(s, rank, m))
    P = np.swapaxes(U, 1, 2) @ U + 1e-2 * np.eye(m)
    A = rng.normal(size=(s, e, m))
    G = rng.normal(size=(r, m))
    inside = rng.normal(scale=spread, size=(s, m))
    b = (A @ inside[..., None])[..., 0]
    h = inside @ G.T + rng.uniform(0.05, 0.5, size=(s, r))
    _, _, vt = np.linalg.svd(A)
    Z = np.swapaxes(vt[:, e:, :], 1, 2)
    x0 = np.stack([np.linalg.lstsq(A[i], b[i], rcond=None)[0] for i in range(s)])
    return P, A, b, G, h, inside, (x0, Z)


def test_sole_frame_kernel_with_per_sample_hessians():
    """The kernel with a dense P per sample, equalities taken out by a null-space basis
    or by P^-1, against DAQP on the very QP it solves."""
    from grfdist.qp.sole_frame import _EqualityQP, solve_equality_qp
    rng = np.random.default_rng(5)
    s, m, e, r = 200, 10, 3, 16
    P, A, b, G, h, inside, (x0, Z) = _random_equality_qps(rng, s, m, e, r, rank=4, spread=2.0)
    by_basis = solve_equality_qp(P, (A, b), G, h, reduction=(x0, Z))
    by_inverse = solve_equality_qp(P, (A, b), G, h, P_inv=np.linalg.inv(P))
    assert by_basis.resolved.all() and by_inverse.resolved.all()
    # a row that depends on the active ones (here often: seven free variables, optima
    # with up to seven active rows) sends the sample to the dense solver
    assert by_basis.batched.mean() > 0.3 and by_inverse.batched.mean() > 0.3
    assert len(np.unique(by_basis.multipliers > 0, axis=0)) >= 5  # several active sets
    kernel = _EqualityQP(P, (A, b), G, h, KKTTolerance(), P_inv=np.linalg.inv(P))
    for i in range(0, s, 9):
        x, _ = kernel.dense(i)
        np.testing.assert_allclose(by_basis.z[i], x, rtol=1e-8, atol=1e-9)
        np.testing.assert_allclose(by_inverse.z[i], x, rtol=1e-8, atol=1e-9)
    with pytest.raises(ValueError, match="exactly one"):
        solve_equality_qp(P, (A, b), G, h)


def test_sole_frame_kernel_with_a_linear_term_with_and_without_equalities():
    """``1/2 x'Px + q'x`` on all three routes (no equalities; equalities by a null-space
    basis or by P^-1), a dense P per sample, against DAQP called here on the same QP."""
    import daqp
    from grfdist.qp.sole_frame import solve_equality_qp
    rng = np.random.default_rng(11)
    s, m, e, r = 150, 12, 4, 20
    P, A, b, G, h, inside, (x0, Z) = _random_equality_qps(rng, s, m, e, r, rank=5, spread=1.0)
    # the unconstrained optimum -P^-1 q near the feasible point, farther on later samples
    away = inside + rng.normal(size=(s, m)) * np.linspace(0.0, 0.25, s)[:, None]
    q = -(P @ away[..., None])[..., 0]
    free = solve_equality_qp(P, None, G, h, q=q)
    by_basis = solve_equality_qp(P, (A, b), G, h, q=q, reduction=(x0, Z))
    by_inverse = solve_equality_qp(P, (A, b), G, h, q=q, P_inv=np.linalg.inv(P))
    for result in (free, by_basis, by_inverse):
        assert result.resolved.all() and result.batched.mean() > 0.5
    counts = (free.multipliers > 0).sum(axis=1)
    assert (counts == 0).sum() >= 10 and (counts >= 3).sum() >= 50  # constraints engage on some
    for i in range(0, s, 7):
        rows = np.vstack([A[i], G])
        sense = np.r_[np.full(e, 5), np.zeros(r)].astype(np.intc)
        for result, (rows_i, up, lo, sense_i) in (
                (free, (G, h[i], np.full(r, -1e30), np.zeros(r, dtype=np.intc))),
                (by_basis, (rows, np.r_[b[i], h[i]], np.r_[b[i], np.full(r, -1e30)], sense)),
                (by_inverse, (rows, np.r_[b[i], h[i]], np.r_[b[i], np.full(r, -1e30)], sense))):
            x, _, flag, _ = daqp.solve(P[i], q[i], np.ascontiguousarray(rows_i), up, lo, sense_i)
            assert flag == 1
            np.testing.assert_allclose(result.z[i], x, rtol=1e-8, atol=1e-8)
    weights = rng.uniform(0.5, 2.0, size=m)  # a shared diagonal P, no equalities
    diagonal = solve_equality_qp(weights, None, G, h, q=q)
    assert diagonal.resolved.all()
    for i in range(0, s, 13):
        x, _, flag, _ = daqp.solve(np.diag(weights), q[i], G, h[i], np.full(r, -1e30),
                                   np.zeros(r, dtype=np.intc))
        assert flag == 1
        np.testing.assert_allclose(diagonal.z[i], x, rtol=1e-8, atol=1e-8)
    with pytest.raises(ValueError, match="neither"):
        solve_equality_qp(P, None, G, h, q=q, reduction=(x0, Z))


def test_cholesky_factors_solves_and_inverses_of_many_matrices():
    from grfdist.qp.triangular import cholesky_factor, cholesky_solve, lower_inverse
    rng = np.random.default_rng(12)
    U = rng.normal(size=(40, 9, 7))
    P = np.swapaxes(U, 1, 2) @ U + 1e-3 * np.eye(7)
    P[5] = -P[5]  # not positive definite
    P[9, :, 0] = P[9, 0, :] = P[9, 1] = P[9, :, 1] = 0.0  # rows 0 and 1 dependent: singular
    P[9, 0, 0] = P[9, 1, 1] = 1.0
    P[9, 0, 1] = P[9, 1, 0] = 1.0
    L = cholesky_factor(P)
    bad = np.isnan(L).any(axis=(1, 2))
    assert bad[5] and bad[9] and bad.sum() == 2
    good = ~bad
    np.testing.assert_allclose(L[good] @ np.swapaxes(L[good], 1, 2), P[good], rtol=1e-12, atol=1e-12)
    assert (np.triu(L[good], 1) == 0).all()
    rhs = rng.normal(size=(40, 7))
    np.testing.assert_allclose(cholesky_solve(L[good], rhs[good]),
                               np.linalg.solve(P[good], rhs[good][..., None])[..., 0], rtol=1e-9)
    inverse = np.linalg.inv(L[good])
    np.testing.assert_allclose(lower_inverse(L[good]), inverse, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(lower_inverse(L[good], transposed=True), np.swapaxes(inverse, 1, 2),
                               rtol=1e-10, atol=1e-12)


def test_dual_steps_reach_optima_with_many_active_rows():
    """From no active rows, the batched dual steps reach optima with up to five active
    rows on nearly every sample, without the dense solver."""
    from grfdist.qp.active_set import solve_active_set
    rng = np.random.default_rng(7)
    s, n, r = 500, 6, 30
    a = rng.normal(size=(s, n, n))
    P = a @ np.swapaxes(a, 1, 2) + np.eye(n)
    q = rng.normal(scale=4.0, size=(s, n))
    G = rng.normal(size=(s, r, n))
    h = np.ones((s, r))
    result = solve_active_set(P, q, G, h)
    assert result.resolved.all()
    counts = (result.multipliers > 0).sum(axis=1)
    assert counts.max() >= 4 and (counts >= 3).sum() >= 50
    assert result.dense_solves <= 0.02 * s
    tol = KKTTolerance()
    for i in range(0, s, 23):
        z, _ = _dense_solve(P[i], q[i], G[i], h[i], tol)
        np.testing.assert_allclose(result.z[i], z, rtol=1e-8, atol=1e-10)


def _random_four_feet_problem(n=300, seed=11):
    """Independent samples of a quadruped-like stance: four small soles at random places
    around the body, three or four of them down, a demand with large tangential
    acceleration and angular-momentum rate, so that friction, CoP and unloading rows
    engage on many samples and not on others."""
    rng = np.random.default_rng(seed)
    corners = np.array([[0.3, 0.15], [0.3, -0.15], [-0.3, 0.15], [-0.3, -0.15]])
    feet = np.zeros((n, 4, 3))
    feet[..., :2] = corners + rng.uniform(-0.05, 0.05, (n, 4, 2))
    support = np.ones((n, 4), bool)
    support[np.arange(n) % 3 == 0, rng.integers(0, 4, n)[np.arange(n) % 3 == 0]] = False
    acc = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)])
    com = np.column_stack([rng.uniform(-0.15, 0.15, n), rng.uniform(-0.08, 0.08, n),
                           rng.uniform(0.3, 0.5, n)])
    return grfdist.Problem.from_arrays(
        mass=30.0, com=com, com_acc=acc, angmom_rate=rng.normal(0, 0.3, (n, 3)),
        contact_positions=feet, contact_yaw=rng.uniform(-0.6, 0.6, (n, 4)), support=support,
        half_length=0.05, half_width=0.03, friction=0.6, time=np.arange(n) * 0.01)


@pytest.mark.parametrize("name", ["min_norm", "min_friction"])
def test_three_and_four_feet_down(name):
    """Three or four supporting contacts (min_norm's kernel then takes equilibrium out by
    P^-1 rather than by its null space): the same answers and statuses as DAQP, and the
    inequality rows change the answer on many samples but not on all."""
    problem = _random_four_feet_problem()
    assert set(problem.n_support) == {3, 4}
    fast, dense = _assert_same(problem, name, MIN_FRICTION_STRIDE if name == "min_friction" else 1)
    if name == "min_norm":
        free = grfdist.solve(problem, "pseudo_inverse")  # the same QP without inequalities
        ok = fast.status == Status.OK
        changed = (np.abs(fast.forces - free.forces).max(axis=(1, 2)) > 1e-6 * problem.weight)
        assert (changed & ok).sum() >= 30 and (~changed & ok).sum() >= 30


def test_inverse_factor_of_positive_definite_matrices():
    """spd_inverse_factor: lower-triangular W with W'W = M^-1 (checked against LAPACK's
    inverse), NaN for a singular matrix and for one whose last row depends on the others."""
    from grfdist.qp.active_set import spd_inverse_factor
    rng = np.random.default_rng(2)
    for k in (1, 2, 6, 18):
        a = rng.normal(size=(40, k, k))
        M = a @ np.swapaxes(a, 1, 2) + 0.1 * np.eye(k)
        M[0] = 0.0
        if k > 1:
            v = rng.normal(size=(k - 1, k))
            M[1] = v.T @ v  # rank k - 1
        W = spd_inverse_factor(M)
        assert np.isnan(W[:2 if k > 1 else 1]).all()
        good = W[2:] if k > 1 else W[1:]
        assert np.array_equal(np.triu(good, 1), np.zeros_like(good))
        expected = np.linalg.inv(M[2:] if k > 1 else M[1:])
        np.testing.assert_allclose(np.swapaxes(good, 1, 2) @ good, expected, rtol=1e-9,
                                   atol=1e-9 * np.abs(expected).max())


def test_sole_frame_kernel_factors_formed_in_several_calls():
    """The kernel forms F, Y and the row norms of a sample the first time the sample
    needs them; forming them for two sets of samples one after the other gives the same
    KKT answers as forming them for all at once, on both routes."""
    from grfdist.qp.sole_frame import _EqualityQP
    rng = np.random.default_rng(8)
    s, m, e, r = 60, 8, 3, 12
    U = rng.normal(size=(s, 3, m))
    P = np.swapaxes(U, 1, 2) @ U + 0.1 * np.eye(m)
    A = rng.normal(size=(s, e, m))
    b = rng.normal(size=(s, e))
    G = rng.normal(size=(r, m))
    h = rng.uniform(0.1, 1.0, size=(s, r))
    _, _, vt = np.linalg.svd(A)
    Z = np.swapaxes(vt[:, e:, :], 1, 2)
    x0 = np.stack([np.linalg.lstsq(A[i], b[i], rcond=None)[0] for i in range(s)])
    members = np.sort(rng.choice(s, 50, replace=False))  # a subset, as in later rounds
    rows = np.sort(np.stack([rng.choice(r, 2, replace=False) for _ in range(50)]), axis=1)
    for route in ({"reduction": (x0, Z)}, {"P_inv": np.linalg.inv(P)}):
        at_once = _EqualityQP(P, (A, b), G, h, KKTTolerance(), **route)
        in_two = _EqualityQP(P, (A, b), G, h, KKTTolerance(), **route)
        np.testing.assert_array_equal(in_two.row_norms(members[:25]), at_once.row_norms(members)[:25])
        for got, want in zip(in_two.kkt(members, rows), at_once.kkt(members, rows)):  # 25 more
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(in_two.row_norms(members), at_once.row_norms(members), rtol=1e-12)
        x, l_w = in_two.kkt(members, rows)[:2]
        for j in range(0, 50, 7):  # the KKT system of those rows, solved densely
            i, Gw = members[j], G[rows[j]]
            K = np.block([[P[i], A[i].T, Gw.T], [A[i], np.zeros((e, e + 2))],
                          [Gw, np.zeros((2, e + 2))]])
            sol = np.linalg.solve(K, np.concatenate([np.zeros(m), b[i], h[i, rows[j]]]))
            np.testing.assert_allclose(x[j], sol[:m], rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(l_w[j], sol[m + e:], rtol=1e-9, atol=1e-9)
