"""grfdist.testing.check_strategy: every registered strategy passes it, and it catches
strategies that break a rule of the contract."""

import numpy as np
import pytest

import grfdist
from grfdist import SolvedArrays, Status
from grfdist.testing import ContractViolation, check_strategy, random_problem


@pytest.mark.parametrize("name", grfdist.available_strategies())
def test_every_registered_strategy_meets_the_contract(name):
    check_strategy(name)


def test_the_random_walk_has_double_and_single_support_and_swing_contacts():
    problem = random_problem(np.random.default_rng(0), 2)
    assert set(problem.n_support) == {1, 2}
    assert (~problem.support).any(axis=0).all()  # each foot swings
    assert (problem.angmom_rate == 0).all()
    quad = random_problem(np.random.default_rng(0), 4, angular_momentum=True)
    assert quad.n_contacts == 4 and (quad.angmom_rate != 0).all()


def _centre_split(problem, moment_share=None):
    """F / n at the sole centres and the rest of the moment shared likewise (balanced)."""
    on = problem.support[..., None]
    n = problem.n_support[:, None, None]
    forces = np.where(on, problem.force[:, None, :] / n, 0.0)
    cops = np.array(problem.contact_positions)
    rest = problem.moment - np.cross(cops, forces).sum(axis=1)
    moments = np.where(on, rest[:, None, :] / n, 0.0)
    return forces, cops, moments


class CentreShares(grfdist.Strategy):
    """Balanced, horizontal moments left at the sole centres (solve moves them)."""

    name = "centre_shares_test_only"

    def _solve(self, problem):
        f, p, tau = _centre_split(problem)
        return SolvedArrays(f, p, tau, np.zeros(problem.n_samples, np.int8))


def test_horizontal_moments_left_to_the_contract_pass():
    check_strategy(CentreShares())


def test_zeros_with_status_ok_fail_the_equilibrium_rule():
    class Zeros(grfdist.Strategy):
        name = "zeros_test_only"

        def _solve(self, problem):
            z = np.zeros(problem.contact_positions.shape)
            return SolvedArrays(z, np.array(problem.contact_positions), z, np.zeros(problem.n_samples))

    with pytest.raises(ContractViolation, match=r"'zeros_test_only'.*equilibrium.*every sample "
                                                r"balanced.*sample 0 \(unbalanced\)"):
        check_strategy(Zeros())


def test_a_status_outside_status_fails():
    class Nine(CentreShares):
        name = "nine_test_only"

        def _solve(self, problem):
            return super()._solve(problem)._replace(status=np.full(problem.n_samples, 9))

    with pytest.raises(ContractViolation, match=r"\(solve\).*status 9"):
        check_strategy(Nine())


def test_a_split_that_depends_on_where_the_world_is_fails():
    class Absolute(CentreShares):
        """Shares of the normal force from the world x of the soles: not invariant."""

        name = "absolute_test_only"

        def _solve(self, problem):
            f, p, tau = _centre_split(problem)
            double = problem.n_support == 2
            if problem.n_contacts == 2 and double.any():
                x = np.abs(problem.contact_positions[double, :, 0]) + 1.0
                share = x / x.sum(axis=1, keepdims=True)
                f[double] = share[..., None] * problem.force[double, None, :]
                tau[double] = 0.0
                rest = problem.moment[double] - np.cross(p[double], f[double]).sum(axis=1)
                tau[double] = 0.5 * rest[:, None, :]
            return SolvedArrays(f, p, tau, np.zeros(problem.n_samples, np.int8))

    with pytest.raises(ContractViolation, match=r"translation invariance.*shifted by"):
        check_strategy(Absolute())


def test_a_cop_off_the_sole_plane_fails():
    class Lifted(CentreShares):
        name = "lifted_test_only"

        def _solve(self, problem):
            f, p, tau = _centre_split(problem)
            p = p + [0.0, 0.0, 0.01]
            tau = tau - np.cross([0.0, 0.0, 0.01], f)  # same wrench, CoP 1 cm above the sole
            tau[~problem.support] = 0.0
            return SolvedArrays(f, p, tau, np.zeros(problem.n_samples, np.int8))

    with pytest.raises(ContractViolation, match=r"equivalent CoP.*off its sole plane by 0.01 m"):
        check_strategy(Lifted())


def test_marking_balanced_samples_unbalanced_fails():
    class Gloomy(CentreShares):
        name = "gloomy_test_only"

        def _solve(self, problem):
            return super()._solve(problem)._replace(status=np.full(problem.n_samples, Status.UNBALANCED))

    with pytest.raises(ContractViolation, match=r"unbalanced only beyond tolerance"):
        check_strategy(Gloomy())


def test_an_unchecked_or_unstored_parameter_fails():
    class Hidden(CentreShares):
        name = "hidden_test_only"

        def __init__(self, *, gain: float = 1.0):
            self._gain = gain

    with pytest.raises(ContractViolation, match=r"parameters stored as attributes.*gain"):
        check_strategy(Hidden())

    class BadDefault(CentreShares):
        name = "bad_default_test_only"

        def __init__(self, *, gain: float = float("inf")):
            self.gain = gain

    with pytest.raises(ContractViolation, match=r"parameter defaults.*'gain' must be a finite number"):
        check_strategy(BadDefault())

    class Swallows(CentreShares):
        """Turns any value into a flag: the base class refuses 'yes' before it does."""

        name = "swallows_test_only"

        def __init__(self, *, flag: bool = False):
            self.flag = bool(flag)

    check_strategy(Swallows())  # the generic check protects it


def test_a_failing_solve_fails_with_the_reason():
    class Broken(CentreShares):
        name = "broken_test_only"

        def _solve(self, problem):
            raise ZeroDivisionError("oops")

    with pytest.raises(ContractViolation, match=r"'broken_test_only'.*\(solve\).*ZeroDivisionError: oops"):
        check_strategy(Broken())
