"""The online interface: Distributor.step against Strategy.solve on the same sample."""

import numpy as np
import pytest

import grfdist
from grfdist import Distributor, DistributorError, GrfdistError, Problem

ROBOT = dict(mass=60.0, half_length=0.1, half_width=0.05, friction=0.8,
             ankle_offset=[[0.01, 0.0, 0.05], [0.01, 0.0, 0.05]])
BUILT_IN = ["pseudo_inverse", "zielinska_trojnacki", "kajita_ratio", "smooth_transition",
            "rocker_lever", "min_norm", "cop_in_foot", "min_friction"]


def _rotation(rng, tilt):
    from scipy.spatial.transform import Rotation
    return Rotation.from_rotvec([rng.normal(0, tilt), rng.normal(0, tilt), rng.uniform(-1, 1)]).as_matrix()


def _sample(rng, n=2, tilted=False, single=False):
    com = np.array([rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), 0.8])
    acc = rng.normal(0, 1, 3)
    pos = np.array([[rng.uniform(-0.1, 0.1), 0.1 * (1 - 2 * k) + rng.uniform(-0.02, 0.02),
                     rng.uniform(0, 0.02) if tilted else 0.0] for k in range(n)])
    support = np.ones(n, bool)
    if single:
        support[rng.integers(n)] = False
    rotation = np.array([_rotation(rng, 0.1) for _ in range(n)]) if tilted else None
    return com, acc, pos, support, rng.normal(0, 2, 3), rotation


def _reference(strategy, com, acc, pos, support, angmom, rotation, robot=ROBOT):
    problem = Problem.from_arrays(
        com=com[None], com_acc=acc[None], contact_positions=pos[None], support=support[None],
        angmom_rate=angmom[None], contact_rotation=None if rotation is None else rotation[None], **robot)
    return strategy.solve(problem)


def assert_step_is_solve(dist, args) -> None:
    """The step of ``args`` equals Strategy.solve on their one-sample Problem: status,
    forces, CoPs and free moments to 1e-9."""
    step = dist.step(*args)
    ref = _reference(dist.strategy, *args)
    assert step.status == ref.status[0]
    np.testing.assert_allclose(step.forces, ref.forces[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(step.cops, ref.cops[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(step.moments, ref.moments[0], rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", BUILT_IN)
def test_a_step_is_the_strategy_on_a_one_sample_problem(name):
    rng = np.random.default_rng(sum(map(ord, name)))
    dist = Distributor(name, n_contacts=2, **ROBOT)
    for tilted in (False, True):
        for single in (False, True):
            for _ in range(3):
                args = _sample(rng, 2, tilted, single)
                assert_step_is_solve(dist, args)


COMPILED = [("pseudo_inverse", {}), ("kajita_ratio", {}), ("zielinska_trojnacki", {}),
            ("zielinska_trojnacki", {"yaw_moment": True}), ("min_norm", {}),
            ("min_norm", {"min_normal_force": 100.0}), ("cop_in_foot", {}),
            ("cop_in_foot", {"min_normal_force": 50.0, "cop_margin": 0.01}), ("rocker_lever", {})]


@pytest.mark.parametrize("name, params", COMPILED)
def test_touching_soles_and_a_foot_that_carries_nothing(name, params):
    dist = Distributor(name, n_contacts=2, **ROBOT, **params)
    assert dist.compiled
    com, acc, pos, support, angmom, _ = _sample(np.random.default_rng(8))
    pos[1] = pos[0] + [0.05, 0.02, 0.0]  # overlapping soles: kajita_ratio is singular
    far = pos.copy()
    far[1] = pos[0] + [0.0, -2.0, 0.0]  # the ZMP beyond sole 0: sole 1 carries nothing
    for args in ((com, acc, pos, support, angmom, None), (com, acc, far, support, np.zeros(3), None)):
        assert_step_is_solve(dist, args)


@pytest.mark.parametrize("name", ["pseudo_inverse", "min_norm"])
def test_three_contacts_and_the_default_arguments(name):
    rng = np.random.default_rng(3)
    robot = {**ROBOT, "ankle_offset": None}
    dist = Distributor(name, n_contacts=3, **robot)
    com, acc, pos, support, _, _ = _sample(rng, 3)
    step = dist.step(com, acc, pos, support)
    ref = _reference(dist.strategy, com, acc, pos, support, np.zeros(3), None, robot)
    assert step.status == ref.status[0]
    np.testing.assert_allclose(step.forces, ref.forces[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(step.cops, ref.cops[0], rtol=0, atol=1e-9)


@pytest.mark.parametrize("name, params", COMPILED)
def test_random_samples_through_the_kernels_with_their_parameters(name, params):
    rng = np.random.default_rng(11)
    dist = Distributor(name, n_contacts=2, **ROBOT, **params)
    for tilted in (False, True):
        for single in (False, True):
            args = _sample(rng, 2, tilted, single)
            step = dist.step(*args)
            ref = _reference(dist.strategy, *args)
            assert step.status == ref.status[0]
            for got, want in zip(step[:3], (ref.forces[0], ref.cops[0], ref.moments[0])):
                np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def test_the_closed_form_kernels_are_compiled_and_the_parameters_reach_them():
    assert not Distributor("cop_in_foot", n_contacts=2, net_wrench_weight=1e4, **ROBOT).compiled
    assert not Distributor("min_norm", n_contacts=2, solver="daqp", **ROBOT).compiled
    dist = Distributor("pseudo_inverse", n_contacts=2, moment_weight=10.0, **ROBOT)
    assert dist.compiled and dist.strategy.moment_weight == 10.0
    args = _sample(np.random.default_rng(5))
    np.testing.assert_allclose(dist.step(*args).forces, _reference(dist.strategy, *args).forces[0],
                               rtol=0, atol=1e-9)


def test_a_kernel_hands_frames_within_the_tolerance_to_the_generic_path():
    dist = Distributor("pseudo_inverse", n_contacts=2, **ROBOT)
    com, acc, pos, support, angmom, _ = _sample(np.random.default_rng(6))
    rotation = np.broadcast_to(np.eye(3), (2, 3, 3)).copy()
    rotation[:, 0, 2], rotation[:, 2, 0] = 1e-12, -1e-12  # horizontal within 1e-9
    step = dist.step(com, acc, pos, support, angmom, rotation)
    ref = _reference(dist.strategy, com, acc, pos, support, angmom, rotation)
    np.testing.assert_allclose(step.forces, ref.forces[0], rtol=0, atol=1e-9)
    assert step.status == ref.status[0]


@pytest.mark.parametrize("name", ["pseudo_inverse", "kajita_ratio"])
def test_bad_inputs_name_the_argument(name):
    dist = Distributor(name, n_contacts=2, **ROBOT)
    com, acc, pos, support, angmom, _ = _sample(np.random.default_rng(7))
    with pytest.raises(DistributorError, match="contact_positions must have shape"):
        dist.step(com, acc, pos[:1], support)
    with pytest.raises(DistributorError, match="com_acc must be finite"):
        dist.step(com, np.array([0.0, np.nan, 0.0]), pos, support)
    with pytest.raises(DistributorError, match="angmom_rate must be finite"):
        dist.step(com, acc, pos, support, np.array([np.inf, 0, 0]))
    with pytest.raises(DistributorError, match="support must"):
        dist.step(com, acc, pos, [2, 0])
    with pytest.raises(DistributorError, match="no supporting contact"):
        dist.step(com, acc, pos, [False, False])
    with pytest.raises(DistributorError, match="normal component"):
        dist.step(com, np.array([0, 0, -20.0]), pos, support)
    with pytest.raises(GrfdistError, match="contact_rotation"):
        dist.step(com, acc, pos, support, None, np.full((2, 3, 3), 2.0))


@pytest.mark.parametrize("name", ["pseudo_inverse", "min_norm", "rocker_lever", "min_friction"])
def test_a_sole_normal_pointing_away_from_the_body_is_refused(name):
    """diag(1, -1, -1) is a proper rotation whose normal points into the ground under a
    standing body: refused on the compiled and the generic path alike, as
    Problem.from_arrays refuses it; the same contact unloaded is not checked."""
    dist = Distributor(name, n_contacts=2, **ROBOT)
    com, acc, pos = np.array([0.0, 0.0, 0.9]), np.zeros(3), np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]])
    down = np.array([np.eye(3), np.diag([1.0, -1.0, -1.0])])
    with pytest.raises(DistributorError, match="contact 1: the sole normal .* points away from the body"):
        dist.step(com, acc, pos, [True, True], None, down)
    step = dist.step(np.array([0.0, 0.1, 0.9]), acc, pos, [True, False], None, down)  # over contact 0
    assert step.status == grfdist.Status.OK and not step.forces[1].any()


def test_the_robot_is_checked_when_the_distributor_is_built():
    with pytest.raises(GrfdistError, match="mass"):
        Distributor("pseudo_inverse", n_contacts=2, **{**ROBOT, "mass": -1})
    with pytest.raises(DistributorError, match="at most 2 contacts"):
        Distributor("kajita_ratio", n_contacts=3, **ROBOT)
    with pytest.raises(GrfdistError, match="no parameter"):
        Distributor("pseudo_inverse", n_contacts=2, weight=3, **ROBOT)


def test_import_grfdist_does_not_import_numba():
    import subprocess
    import sys
    code = "import grfdist, sys; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    assert grfdist.Distributor is Distributor


def test_the_compiled_batched_kernel_gives_the_numpy_path_answers():
    from grfdist.demo_problems import random_double_support
    from grfdist.kernels import solve_batched
    problem = random_double_support(200, seed=4)
    for (name, params), threads in zip(COMPILED, [1, 2] * len(COMPILED)):
        strategy = grfdist.get_strategy(name, **params)
        forces, cops, moments, status = solve_batched(strategy, problem, threads=threads)
        ref = strategy.solve(problem)
        for got, want in ((forces, ref.forces), (cops, ref.cops), (moments, ref.moments)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
        np.testing.assert_array_equal(status, ref.status)
    assert solve_batched(grfdist.get_strategy("min_friction"), problem) is None


@pytest.mark.parametrize("name, params", [("pseudo_inverse", {}), ("kajita_ratio", {}),
                                          ("zielinska_trojnacki", {"yaw_moment": True})])
def test_a_yaw_moment_beyond_the_sole_cone_is_inadmissible_as_in_solve(name, params):
    dist = Distributor(name, n_contacts=2, **ROBOT, **params)
    com, acc = np.array([0.0, 0.0, 0.8]), np.zeros(3)
    pos, support = np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]), np.ones(2, bool)
    statuses = set()
    for yaw in np.linspace(0.0, 200.0, 41):
        angmom = np.array([0.0, 0.0, yaw])
        step = dist.step(com, acc, pos, support, angmom)
        ref = _reference(dist.strategy, com, acc, pos, support, angmom, None)
        assert step.status == ref.status[0], yaw
        statuses.add(step.status)
    assert statuses >= {0, 1}


def test_any_array_like_gives_the_same_step_and_a_bad_shape_is_named():
    dist = Distributor("kajita_ratio", n_contacts=2, **ROBOT)
    com, acc, pos, support, angmom, _ = _sample(np.random.default_rng(9))
    rotation = np.broadcast_to(np.eye(3), (2, 3, 3)).copy()
    want = [a.copy() for a in dist.step(com, acc, pos, support, angmom, rotation)[:3]]
    frozen = [a.copy() for a in (com, acc, pos, support, angmom, rotation)]
    for a in frozen:
        a.setflags(write=False)
    strided = np.zeros((2, 6))
    strided[:, ::2] = pos
    for args in (frozen, [a.tolist() for a in (com, acc, pos, support, angmom, rotation)],
                 [com.astype(np.float32).astype(float), acc, strided[:, ::2], support.astype(int), angmom,
                  np.asfortranarray(rotation)]):
        step = dist.step(*args)
        for got, expected in zip(step[:3], want):
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)
    good = (com, acc, pos, support, angmom, rotation)
    for i, name in enumerate(("com", "com_acc", "contact_positions", "support", "angmom_rate",
                              "contact_rotation")):
        bad = list(good)
        bad[i] = np.concatenate([good[i], good[i][:1]])
        with pytest.raises(DistributorError, match=f"{name} must have shape"):
            dist.step(*bad)
