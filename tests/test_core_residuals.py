"""Every registered strategy satisfies the equilibrium equations on random admissible
double-support states (property-based)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import grfdist
from states import double_support_states, problem_from_states

G = 9.81


def _bound(problem):
    return 1e-9 * problem.mass * problem.gravity  # N (force) and N m (moment, with 1 m)


def _biped_strategies():
    return [name for name in grfdist.available_strategies()
            if grfdist.strategy_class(name).supports(2)]


@pytest.mark.parametrize("name", _biped_strategies())
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(states=st.lists(double_support_states(), min_size=1, max_size=6))
def test_residual_bound_without_angular_momentum(name, states):
    problem = problem_from_states(states)
    solution = grfdist.solve(problem, name)
    residual = grfdist.equilibrium_residual(problem, solution)
    assert np.abs(residual[:, :3]).max() <= _bound(problem)
    assert np.abs(residual[:, 3:]).max() <= _bound(problem)


@pytest.mark.parametrize("name", [n for n in _biped_strategies() if n != "zielinska_trojnacki"])
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(states=st.lists(double_support_states(angular_momentum=True), min_size=1, max_size=6))
def test_residual_bound_with_angular_momentum(name, states):
    """The paper's point-contact split is exempt: it documents a yaw residual when
    Ldot_G != 0 (see test_zielinska_trojnacki.py)."""
    problem = problem_from_states(states)
    residual = grfdist.equilibrium_residual(problem, grfdist.solve(problem, name))
    assert np.abs(residual).max() <= _bound(problem)


@settings(max_examples=25, deadline=None)
@given(states=st.lists(double_support_states(angular_momentum=True), min_size=1, max_size=6))
def test_paper_yaw_residual_is_the_documented_one(states):
    problem = problem_from_states(states)
    residual = grfdist.equilibrium_residual(problem, grfdist.solve(problem, "zielinska_trojnacki"))
    ldot = np.array([s["angmom_rate"] for s in states])
    acc = np.array([s["com_acc"] for s in states])
    expected_yaw = -(ldot * (acc - [0, 0, -G])).sum(axis=1) / (acc[:, 2] + G)
    assert np.abs(residual[:, :5]).max() <= _bound(problem)
    np.testing.assert_allclose(residual[:, 5], expected_yaw, rtol=1e-9, atol=_bound(problem))
    # the contract shows it: beyond 1e-6 m g L (L >= 1 m) the sample is unbalanced
    solution = grfdist.solve(problem, "zielinska_trojnacki")
    moment_tol = 1e-6 * problem.mass * problem.gravity * grfdist.equilibrium.trajectory_size(problem)
    beyond = np.abs(expected_yaw) > moment_tol
    np.testing.assert_array_equal(solution.status == grfdist.Status.UNBALANCED, beyond)
    closed = grfdist.solve(problem, "zielinska_trojnacki", yaw_moment=True)
    assert np.abs(grfdist.equilibrium_residual(problem, closed)).max() <= _bound(problem)
    assert not (closed.status == grfdist.Status.UNBALANCED).any()


@pytest.mark.parametrize("name", _biped_strategies())
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(states=st.lists(double_support_states(), min_size=4, max_size=4))
def test_swing_contacts_carry_exactly_zero(name, states):
    """Samples 1 and 2 lose one foot each; the demand stays the same."""
    base = problem_from_states(states)
    support = np.ones((4, 2), dtype=bool)
    support[1, 0] = False
    support[2, 1] = False
    problem = grfdist.Problem.from_wrench(
        force=base.force, moment=base.moment, contact_positions=base.contact_positions,
        contact_yaw=base.contact_yaw, support=support, half_length=base.half_length,
        half_width=base.half_width, friction=base.friction, ankle_offset=base.ankle_offset,
        time=base.time, mass=base.mass)
    solution = grfdist.solve(problem, name)
    assert (solution.forces[~support] == 0).all()
    assert (solution.moments[~support] == 0).all()
    residual = grfdist.equilibrium_residual(problem, solution)
    assert np.abs(residual).max() <= _bound(problem)
