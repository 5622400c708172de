"""rocker_anchored: the CoP priors anchored on the demand's ZMP in the single supports
around each double support; the contract, exact equilibrium, independence of where the
soles are drawn, and the fallback to rocker_lever's priors."""

from __future__ import annotations

import numpy as np
import pytest

import grfdist.strategies.rocker_anchored  # noqa: F401  (registered on import)
from grfdist import Problem, StrategyError, equilibrium_residual, get_strategy
from grfdist.testing import check_strategy

DT = 0.01


def walk(centres, belt: float = 0.0) -> Problem:
    """Right foot (1) behind, left (0) ahead; the right foot alone for 10 samples, both
    for 20, the left alone for 10; each foot's CoP moves forward at 0.3 m/s, the share
    ramps linearly over double support (the truth the priors should find)."""
    t = 40
    time = np.arange(t) * DT
    support = np.zeros((t, 2), bool)
    support[:30, 1] = True
    support[10:, 0] = True
    share = np.clip((np.arange(t) - 9.5) / 20.0, 0.0, 1.0)  # leading (left) foot's
    cop_r = np.column_stack([0.10 + 0.3 * time, np.full(t, -0.1), np.zeros(t)])
    cop_l = np.column_stack([0.50 + 0.3 * time, np.full(t, 0.1), np.zeros(t)])
    zmp = (1 - share)[:, None] * cop_r + share[:, None] * cop_l
    zmp[:, 0] -= belt * time
    force = np.column_stack([np.zeros(t), np.zeros(t), np.full(t, 700.0)])
    moment = np.cross(zmp, force)
    positions = np.broadcast_to(np.asarray(centres, float), (t, 2, 3)).copy()
    positions[..., 0] -= belt * time[:, None]
    problem = Problem.from_wrench(force=force, moment=moment, contact_positions=positions,
                                  support=support, half_length=0.13, half_width=0.05,
                                  friction=0.8, mass=70.0, time=time)
    return problem, share


def test_contract_and_parameters():
    check_strategy("rocker_anchored")
    with pytest.raises(StrategyError):
        get_strategy("rocker_anchored", leading_speed_gain=-1.0)


@pytest.mark.parametrize("centres, belt", [
    ([[0.6, 0.1, 0.0], [0.0, -0.1, 0.0]], 0.0),
    ([[0.65, 0.1, 0.0], [-0.04, -0.1, 0.0]], 0.0),  # soles drawn 4-5 cm off
    ([[0.6, 0.1, 0.0], [0.0, -0.1, 0.0]], 1.2)])  # a treadmill belt
def test_share_from_the_demand_whatever_the_soles(centres, belt):
    problem, share = walk(centres, belt)
    strategy = get_strategy("rocker_anchored", trailing_speed_gain=1.0, leading_speed_gain=1.0)
    solution = strategy.solve(problem)
    residual = equilibrium_residual(problem, solution)
    assert np.abs(residual).max() < 1e-9 * 700
    predicted = solution.forces[:, 0, 2] / 700.0
    double = problem.n_support == 2
    assert np.abs(predicted[double] - share[double]).max() < 0.02
    assert (solution.extras["anchored"][double] == 3).all()


def test_cut_double_support_falls_back_to_rocker_lever():
    problem, _ = walk([[0.6, 0.1, 0.0], [0.0, -0.1, 0.0]])
    inside = problem.select(np.arange(12, 28))  # double support only: no anchor
    anchored = get_strategy("rocker_anchored").solve(inside)
    assert not anchored.extras["anchored"].any()
    shared = {name: getattr(get_strategy("rocker_anchored"), name)
              for name in ("pivot_height", "shear_exchange", "exchange_ap_weight", "cop_contraction")}
    np.testing.assert_allclose(anchored.forces, get_strategy("rocker_lever", **shared).solve(inside).forces)
    cut = problem.select(np.arange(10, 40))  # starts in double support: the leading anchor only
    codes = get_strategy("rocker_anchored").solve(cut).extras["anchored"]
    assert set(codes[cut.n_support == 2]) == {2}
