"""The compiled kernels of the rules that read time within double support
(smooth_transition, rocker_lever, rocker_anchored): Distributor.step against
Strategy.solve on the same sample, every support pattern and status, and what a tick
can know (the rule on every tick's past)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from grfdist import Distributor, Problem
from grfdist.kernels import compiled_strategies
from grfdist.motion import FootstepPlan, lipm_walk
from states import FRICTION, HALF_LENGTH, HALF_WIDTH, double_support_states

ROBOT = dict(mass=60.0, half_length=HALF_LENGTH, half_width=HALF_WIDTH, friction=FRICTION,
             ankle_offset=[[0.01, 0.0, 0.05], [0.01, 0.0, 0.05]])
RULES = [("smooth_transition", {}), ("smooth_transition", {"reference": "heel_strike"}),
         ("smooth_transition", {"anterior": "exponential", "min_normal_share": 0.6}),
         ("rocker_lever", {}), ("rocker_lever", {"phase_weight": 0.4, "pivot_height": 0.9}),
         ("rocker_lever", {"trailing_cop": 0.5, "leading_cop_start": 0.4, "min_separation": 0.05}),
         ("rocker_anchored", {}), ("rocker_anchored", {"trailing_speed_gain": 0.5})]
SUPPORT = [(True, True), (True, False), (False, True)]


def _rotations(rng, yaw, tilt):
    from scipy.spatial.transform import Rotation
    return np.array([Rotation.from_rotvec([rng.normal(0, tilt), rng.normal(0, tilt), psi]).as_matrix()
                     for psi in yaw])


def _solve(strategy, com, acc, pos, support, angmom, rotation):
    problem = Problem.from_arrays(
        com=com[None], com_acc=acc[None], contact_positions=pos[None], support=np.array(support)[None],
        angmom_rate=angmom[None], contact_rotation=None if rotation is None else rotation[None], **ROBOT)
    return strategy.solve(problem)


def _same(step, ref, t=0):
    assert step.status == ref.status[t]
    for got, want in zip(step[:3], (ref.forces[t], ref.cops[t], ref.moments[t])):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name, params", RULES)
def test_the_rules_are_compiled(name, params):
    assert name in compiled_strategies()
    assert Distributor(name, n_contacts=2, **ROBOT, **params).compiled


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(state=double_support_states(angular_momentum=True), rule=st.sampled_from(RULES),
       support=st.sampled_from(SUPPORT), tilt=st.sampled_from([0.0, 0.1]),
       seed=st.integers(0, 2**16), push=st.floats(-300.0, 300.0))
def test_a_step_is_the_rule_on_a_one_sample_problem(state, rule, support, tilt, seed, push):
    name, params = rule
    dist = _distributor(name, params)
    rng = np.random.default_rng(seed)
    rotation = _rotations(rng, state["yaw"], tilt) if tilt else None
    pos = state["feet"] + ([0.0, 0.0, 0.0] if not tilt else rng.uniform(0.0, 0.02, (2, 3)) * [0, 0, 1])
    acc = state["com_acc"] + [push / 60.0, 0.0, 0.0]  # pushed: CoPs leave the soles, friction fails
    args = (state["com"], acc, pos, np.array(support), state["angmom_rate"], rotation)
    _same(dist.step(*args), _solve(dist.strategy, *args))


_BUILT = {}


def _distributor(name, params):
    key = (name, tuple(sorted(params.items())))
    if key not in _BUILT:
        _BUILT[key] = Distributor(name, n_contacts=2, **ROBOT, **params)
    return _BUILT[key]


@pytest.mark.parametrize("name, params, wanted", [
    ("smooth_transition", {}, {0, 1, 4}),
    ("smooth_transition", {"min_normal_share": 0.6}, {0, 1, 2, 4}),
    ("rocker_lever", {}, {0, 1, 2, 4}), ("rocker_anchored", {}, {0, 1, 2, 4})])
def test_every_status_and_support_pattern(name, params, wanted):
    dist = _distributor(name, params)
    rng = np.random.default_rng(5)
    seen = set()
    for i in range(240):
        yaw = rng.uniform(-0.4, 0.4, 2)
        tilt = 0.1 if i % 5 == 4 else 0.0
        rotation = _rotations(rng, yaw, tilt) if tilt else None
        pos = np.array([[rng.uniform(-0.3, 0.3), rng.uniform(0.06, 0.25), 0.0],
                        [rng.uniform(-0.3, 0.3), rng.uniform(-0.25, -0.06), 0.0]])
        if i % 7 == 0:
            pos[1] = pos[0] + [0.02, -0.01, 0.0]  # soles on top of each other
        com = np.array([*(rng.uniform(-0.2, 0.2, 2) + pos[:, :2].mean(axis=0)), 0.8])
        acc = rng.normal(0, [1.5, 1.5, 2.0])
        support = np.array(SUPPORT[i % 3])
        args = (com, acc, pos, support, rng.normal(0, [2, 2, 10]), rotation)
        step = dist.step(*args)
        _same(step, _solve(dist.strategy, *args))
        seen.add(step.status)
    assert seen >= wanted


def _walk():
    gait = lipm_walk(FootstepPlan(n_steps=2, initial_standing=0.1, final_standing=0.1), dt=0.01)
    return gait.to_problem(half_length=HALF_LENGTH, half_width=HALF_WIDTH, friction=FRICTION,
                           ankle_offset=[[0.01, 0.0, 0.05]] * 2)


@pytest.mark.parametrize("name, params", [("smooth_transition", {"reference": "heel_strike"}),
                                          ("rocker_lever", {"phase_weight": 0.4})])
def test_a_tick_gets_what_the_rule_gives_on_the_past_up_to_it(name, params):
    """The curves of time need the toe off that ends a double support: on every tick's
    past the rule never has it, and gives what the lone sample gets."""
    problem = _walk()
    assert (problem.n_support == 1).any() and (problem.n_support == 2).any()
    dist = Distributor(name, n_contacts=2, mass=problem.mass, half_length=HALF_LENGTH,
                       half_width=HALF_WIDTH, friction=FRICTION, ankle_offset=problem.ankle_offset,
                       **params)
    whole = dist.strategy.solve(problem)
    changed = 0
    for t in range(0, problem.n_samples, 3):
        past = dist.strategy.solve(problem.select(slice(0, t + 1)))
        step = dist.step(problem.com[t], problem.com_acc[t], np.array(problem.contact_positions[t]),
                         np.array(problem.support[t]), problem.angmom_rate[t],
                         np.array(problem.contact_rotation[t]))
        _same(step, past, t)
        changed += not np.allclose(step.forces, whole.forces[t], atol=1e-6)
    assert changed  # the whole trajectory's transitions differ: they know their toe off


@pytest.mark.parametrize("threads", [1, 3])
@pytest.mark.parametrize("name, params", RULES)
def test_the_batched_kernels_read_the_whole_trajectory(name, params, threads):
    """The transition clock, the phase prior and the anchored priors of the whole
    trajectory (a walk: transitions and anchoring single supports to use)."""
    from grfdist.strategies.transition_clock import transition_clock
    from grfdist.kernels import solve_batched
    problem = _walk()
    assert (transition_clock(problem, name)[1].reason == 0).any()
    strategy = Distributor(name, n_contacts=2, **ROBOT, **params).strategy
    forces, cops, moments, status = solve_batched(strategy, problem, threads=threads)
    ref = strategy.solve(problem)
    for got, want in ((forces, ref.forces), (cops, ref.cops), (moments, ref.moments)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(status, ref.status)
    if name == "rocker_anchored":
        assert (ref.extras["anchored"] == 3).any()
