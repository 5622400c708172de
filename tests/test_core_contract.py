"""The contract Strategy.solve holds every strategy to: equivalent CoP, equilibrium
verdict (status unbalanced), status codes, parameter checks; and the CoM residual."""

import numpy as np
import pytest

import grfdist
from grfdist import Status, StrategyError
from grfdist.equilibrium import centroidal_residual, equilibrium_tolerance, trajectory_size
from grfdist.demo_problems import double_support_transfer
from grfdist.sole import cop_margin

MASS, G = 60.0, 9.81
W = MASS * G


class Fixed(grfdist.Strategy):
    """Returns the arrays it was given (for one problem), whatever the problem."""

    name = "fixed_test_only"

    def __init__(self, *, arrays=None):
        self.arrays = arrays

    def _solve(self, problem):
        return self.arrays


def _standing(zmp_x: float, n_samples: int = 1) -> grfdist.Problem:
    """One sole at the origin (half-length 0.11 m), demand with its ZMP at (zmp_x, 0, 0)."""
    return grfdist.Problem.from_arrays(
        mass=MASS, com=[[zmp_x, 0.0, 0.9]] * n_samples, com_acc=[[0.0, 0.0, 0.0]] * n_samples,
        contact_positions=[[[0.0, 0.0, 0.0]]] * n_samples, support=[[True]] * n_samples,
        half_length=0.11, half_width=0.05, friction=0.8)


def test_a_horizontal_moment_on_a_pressing_sole_is_judged_at_the_equivalent_cop():
    """The demand's CoP is 5 cm beyond the toe; the strategy reports a point 5 cm inside
    the sole with the horizontal moment that makes the wrench right, and says ok: the
    equivalent CoP is outside the sole, so the sample is inadmissible."""
    problem = _standing(0.16)
    f = np.array([[[0.0, 0.0, W]]])
    p = np.array([[[0.06, 0.0, 0.0]]])
    tau = np.array([[[0.0, -(0.16 - 0.06) * W, 0.0]]])  # the moment of W at 0.16 about 0.06
    solution = Fixed(arrays=grfdist.SolvedArrays(f, p, tau, np.array([Status.OK]))).solve(problem)
    np.testing.assert_allclose(solution.cops[0, 0], [0.16, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(solution.moments[0, 0], [0.0, 0.0, 0.0], atol=1e-12)
    assert cop_margin(problem, solution.cops)[0, 0] == pytest.approx(-0.05)
    assert np.abs(grfdist.equilibrium_residual(problem, solution)).max() < 1e-9 * W
    assert solution.status[0] == Status.INADMISSIBLE  # balanced, but ok needs the CoP in the sole


def test_the_equivalent_cop_keeps_the_wrench_and_leaves_the_free_moment_normal():
    rng = np.random.default_rng(3)
    f = rng.uniform(-50, 50, (5, 2, 3))
    f[..., 2] = rng.uniform(1, 400, (5, 2))
    p = rng.uniform(-0.3, 0.3, (5, 2, 3))
    p[..., 2] = 0.02
    tau = rng.uniform(-20, 20, (5, 2, 3))
    cops, moments = grfdist.equivalent_cop(f, p, tau, np.ones((5, 2), bool))
    # the moment about any point is unchanged: compare about the origin by hand
    before = np.cross(p, f) + tau
    after = np.cross(cops, f) + moments
    np.testing.assert_allclose(after, before, atol=1e-10)
    assert (moments[..., :2] == 0).all()
    np.testing.assert_allclose(cops[..., 2], 0.02)
    # p' = p + (n x tau) / (n . f) with n = z
    np.testing.assert_allclose(cops[..., 0], p[..., 0] - tau[..., 1] / f[..., 2])
    np.testing.assert_allclose(cops[..., 1], p[..., 1] + tau[..., 0] / f[..., 2])


def test_a_horizontal_moment_on_a_sole_that_does_not_press_makes_the_sample_inadmissible():
    problem = grfdist.Problem.from_arrays(
        mass=MASS, com=[[0.0, 0.0, 0.9]], com_acc=[[0.0, 0.0, 0.0]],
        contact_positions=[[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]], support=[[True, True]],
        half_length=0.11, half_width=0.05, friction=0.8)
    f = np.array([[[0.0, 0.0, W], [0.0, 0.0, 0.0]]])
    p = np.array([[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]])
    # contact 1 takes all of F at (0, 0.1): moment 0.1 W about x, which contact 2 cancels
    tau = np.array([[[0.0, 0.0, 0.0], [-0.1 * W, 0.0, 0.0]]])
    solution = Fixed(arrays=grfdist.SolvedArrays(f, p, tau, np.array([Status.OK]))).solve(problem)
    assert np.abs(grfdist.equilibrium_residual(problem, solution)).max() < 1e-9 * W
    assert solution.status[0] == Status.INADMISSIBLE
    np.testing.assert_array_equal(solution.moments, tau)  # nothing to move it into


def test_zeros_with_status_ok_are_unbalanced_and_kept():
    problem = double_support_transfer(11)
    zeros = np.zeros(problem.contact_positions.shape)
    arrays = grfdist.SolvedArrays(zeros, np.array(problem.contact_positions), zeros,
                                  np.zeros(11, np.int8))
    solution = Fixed(arrays=arrays).solve(problem)
    assert (solution.status == Status.UNBALANCED).all()
    assert (solution.forces == 0).all()
    assert "unbalanced" in solution.status_counts()


def test_a_residual_within_tolerance_keeps_its_status_and_one_beyond_does_not():
    problem = _standing(0.05, n_samples=2)
    tol = equilibrium_tolerance(problem)
    assert tol.force == pytest.approx(1e-6 * W) and tol.moment == pytest.approx(1e-6 * W * 1.0)
    f = np.array([[[0.0, 0.0, W + 0.5 * tol.force]], [[0.0, 0.0, W + 2 * tol.force]]])
    p = np.array([[[0.05, 0.0, 0.0]]] * 2)
    arrays = grfdist.SolvedArrays(f, p, np.zeros((2, 1, 3)), np.array([Status.OK, Status.SINGULAR]))
    solution = Fixed(arrays=arrays).solve(problem)
    np.testing.assert_array_equal(solution.status, [Status.OK, Status.UNBALANCED])


def test_failed_samples_stay_failed():
    problem = double_support_transfer(3)
    nan = np.full(problem.contact_positions.shape, np.nan)
    solution = Fixed(arrays=grfdist.SolvedArrays(nan, nan, nan, np.full(3, Status.FAILED))).solve(problem)
    assert (solution.status == Status.FAILED).all()


@pytest.mark.parametrize("status, match", [
    (np.array([9, 0, 0]), r"'fixed_test_only' returned status 9 at sample 0, not a grfdist.Status"),
    (np.array([0, -1, 0]), r"status -1 at sample 1"),
    (np.array([0, 0, 0.5]), r"status 0.5 at sample 2"),
    (np.array([True, False, True]), r"dtype bool"),
])
def test_status_codes_outside_status_are_an_error_naming_the_strategy(status, match):
    problem = double_support_transfer(3)
    pi = grfdist.solve(problem, "pseudo_inverse")
    arrays = grfdist.SolvedArrays(pi.forces, pi.cops, pi.moments, status)
    with pytest.raises(StrategyError, match=match):
        Fixed(arrays=arrays).solve(problem)


def test_the_centroidal_residual_does_not_depend_on_where_the_world_is():
    problem = double_support_transfer(11)
    solution = grfdist.solve(problem, "pseudo_inverse")
    solution.forces[:, 0, 0] += 3.0  # an unbalanced split: the force residual is 3 N along x
    shift = np.array([120.0, -45.0, 2.0])
    moved = grfdist.testing.shifted_problem(problem, shift)
    moved_solution = grfdist.Solution("x", solution.forces, solution.cops + shift, solution.moments,
                                      solution.status)
    np.testing.assert_allclose(centroidal_residual(moved, moved_solution),
                               centroidal_residual(problem, solution), atol=1e-9)
    # about the origin it does depend on it: the lever of the shift times the 3 N
    origin = grfdist.equilibrium_residual(moved, moved_solution) - grfdist.equilibrium_residual(problem, solution)
    np.testing.assert_allclose(origin[:, 3:], np.cross(shift, [3.0, 0.0, 0.0]) * np.ones((11, 1)), atol=1e-8)
    # by hand at sample 0: (p - c) x f + tau summed, minus (M_O - c x F)
    c = problem.com[0]
    by_hand = sum(np.cross(solution.cops[0, k] - c, solution.forces[0, k]) + solution.moments[0, k]
                  for k in range(2)) - (problem.moment[0] - np.cross(c, problem.force[0]))
    np.testing.assert_allclose(centroidal_residual(problem, solution)[0, 3:], by_hand, atol=1e-9)
    assert trajectory_size(moved) == trajectory_size(problem)


def test_without_a_com_moments_are_taken_about_the_supporting_soles():
    problem = double_support_transfer(5)
    wrench = grfdist.Problem.from_wrench(
        force=problem.force, moment=problem.moment, contact_positions=problem.contact_positions,
        support=problem.support, half_length=0.11, half_width=0.05, friction=0.7)
    np.testing.assert_allclose(grfdist.equilibrium.reference_points(wrench),
                               problem.contact_positions.mean(axis=1))
    tol = equilibrium_tolerance(wrench)  # no mass: the largest demand force
    assert tol.force == pytest.approx(1e-6 * np.linalg.norm(problem.force, axis=1).max())


def test_the_trajectory_size_is_the_box_diagonal_and_at_least_one_metre():
    small = _standing(0.0)
    assert trajectory_size(small) == 1.0
    problem = double_support_transfer(5, step_length=2.0, step_width=1.0)
    box = np.ptp(np.concatenate([problem.contact_positions.reshape(-1, 3), problem.com]), axis=0)
    assert trajectory_size(problem) == pytest.approx(np.linalg.norm(box))
    assert trajectory_size(problem) > 2.0


# ---------------------------------------------------------------- parameters
@pytest.mark.parametrize("name, params, match", [
    ("min_norm", {"moment_weight": float("inf")}, r"'min_norm'.*'moment_weight' must be a finite number"),
    ("min_norm", {"force_weight": "abc"}, r"'min_norm'.*'force_weight'.*'abc'"),
    ("pseudo_inverse", {"moment_weight": float("nan")}, r"'moment_weight'"),
    ("zielinska_trojnacki", {"yaw_moment": "yes"}, r"'yaw_moment' must be true or false"),
    ("smooth_transition", {"reference": 3}, r"'reference' must be a string"),
    ("cop_in_foot", {"net_wrench_weight": float("inf")}, r"'net_wrench_weight' must be a finite number or None"),
    ("min_norm", {"solver": None}, r"'solver' must be a string"),
])
def test_parameters_are_checked_when_the_strategy_is_built(name, params, match):
    with pytest.raises(StrategyError, match=match):
        grfdist.get_strategy(name, **params)


def test_a_number_written_as_text_is_read_as_a_number():
    """YAML 1.1 reads 1e-3 as a string."""
    strategy = grfdist.get_strategy("min_norm", moment_weight="1e-3")
    assert strategy.moment_weight == 1e-3
    assert grfdist.get_strategy("cop_in_foot", net_wrench_weight=None).net_wrench_weight is None


def test_plug_in_parameters_are_checked_from_annotations_or_defaults():
    class Plug(grfdist.Strategy):
        name = "plug_params_test_only"

        def __init__(self, *, gain: float = 1.0, steps: int = 3, label="x", offset=0.5, extra=None):
            self.gain, self.steps, self.label, self.offset, self.extra = gain, steps, label, offset, extra

        def _solve(self, problem):
            raise AssertionError

    with pytest.raises(StrategyError, match=r"'plug_params_test_only': parameter 'gain'"):
        Plug(gain=float("-inf"))
    with pytest.raises(StrategyError, match=r"'steps' must be an integer"):
        Plug(steps=2.5)
    with pytest.raises(StrategyError, match=r"'offset' must be a finite number"):  # from the default
        Plug(offset="abc")
    with pytest.raises(StrategyError, match=r"'label' must be a string"):
        Plug(label=1)
    plug = Plug(gain=2, steps=np.int64(4), extra=[1, 2])  # an int is a number; None default: free
    assert plug.params == {"gain": 2, "steps": 4, "label": "x", "offset": 0.5, "extra": [1, 2]}


def test_a_config_with_an_infinite_weight_is_refused_naming_the_parameter(tmp_path):
    from grfdist.experiment.config import load_config
    from grfdist.experiment.loading import ConfigError
    path = tmp_path / "c.yaml"
    path.write_text("name: x\nstrategies:\n  - name: min_norm\n    params: {moment_weight: .inf}\n")
    with pytest.raises(ConfigError, match="moment_weight"):
        load_config(path, [])
