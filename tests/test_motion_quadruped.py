"""Trotting quadruped: four feet, diagonal support, ZMP inside the support polygon,
every strategy that handles four contacts balances it, biped-only strategies refuse."""

import dataclasses

import numpy as np
import pytest

from grfdist import StrategyError, available_strategies, equilibrium_residual, solve, strategy_class
from grfdist.motion.quadruped import QUADRUPED, QUADRUPED_NAMES, TROT_PLAN, trot
from test_motion_lipm import cart_table_zmp, support_polygon_margin

SHORT_TROT = dataclasses.replace(TROT_PLAN, n_steps=4, final_standing=0.5)


@pytest.fixture(scope="module")
def gait():
    return trot()


@pytest.fixture(scope="module")
def short_problem():
    g = trot(SHORT_TROT)
    return g.to_problem(**g.info["contact"])


def test_four_feet_in_diagonal_pairs(gait):
    assert gait.names == QUADRUPED_NAMES and gait.feet.shape[1] == 4
    n_support = gait.support.sum(axis=1)
    assert set(np.unique(n_support)) == {2, 4}
    pairs = gait.support[n_support == 2]
    lf_rh, rf_lh = np.array([1, 0, 0, 1], bool), np.array([0, 1, 1, 0], bool)
    assert np.all((pairs == lf_rh).all(axis=1) | (pairs == rf_lh).all(axis=1))
    # RF/LH lift first (first_swing "R"): LF/RH support the first swing
    first_swing = np.argmax(n_support == 2)
    np.testing.assert_array_equal(gait.support[first_swing], lf_rh)
    assert int((np.diff(np.r_[0, (n_support == 2).astype(int)]) == 1).sum()) == TROT_PLAN.n_steps


def test_zmp_tracks_and_stays_in_the_diagonal_support_strip(gait):
    error = np.abs(cart_table_zmp(gait) - gait.zmp_ref[:, :2]).max()
    assert error < 4e-3  # measured 3.6 mm
    problem = gait.to_problem(**gait.info["contact"])
    assert support_polygon_margin(problem, problem.zmp[:, :2]).min() > 0.02  # measured 2.5 cm
    # reference on the diagonal: midpoint of the supporting pair during diagonal support
    two = problem.n_support == 2
    mid = (problem.contact_positions[two][problem.support[two]].reshape(-1, 2, 3)[..., :2]).mean(axis=1)
    np.testing.assert_allclose(gait.zmp_ref[two, :2], mid, atol=1e-12)


def test_trot_walks_and_turns():
    g = trot(dataclasses.replace(SHORT_TROT, turn=0.1))
    np.testing.assert_allclose(g.foot_yaw[-1], [0.3] * 4)
    assert g.com[-1, 0] > 0.15 and g.com[-1, 1] > 0.0  # forward and to the left
    assert g.mass == QUADRUPED.mass


FOUR_FEET = [name for name in available_strategies() if strategy_class(name).supports(4)]
BIPED_ONLY = [name for name in available_strategies() if not strategy_class(name).supports(4)]


def test_pseudo_inverse_handles_four_feet():
    assert "pseudo_inverse" in FOUR_FEET


@pytest.mark.parametrize("strategy", FOUR_FEET)
def test_every_four_contact_strategy_balances_the_trot(short_problem, strategy):
    solution = solve(short_problem, strategy)
    residual = equilibrium_residual(short_problem, solution)
    mg = short_problem.weight
    assert np.abs(residual[:, :3]).max() <= 1e-9 * mg
    assert np.abs(residual[:, 3:]).max() <= 1e-9 * mg * 1.0


@pytest.mark.parametrize("strategy", BIPED_ONLY)
def test_biped_only_strategies_refuse_four_feet(short_problem, strategy):
    with pytest.raises(StrategyError, match="at most"):
        solve(short_problem, strategy)
