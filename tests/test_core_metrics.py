"""The metrics every strategy is judged by, on hand-made solutions."""

import numpy as np
import pytest

import grfdist
from grfdist import Solution
from grfdist.sole import cop_from_centre_wrench
from grfdist.metrics import SUMMARY_COLUMNS, contact_metrics, summary, summary_table


@pytest.fixture
def problem():
    return grfdist.Problem.from_arrays(
        mass=50.0, gravity=10.0, com=[[0.0, 0.0, 0.8]] * 2, com_acc=[[0, 0, 0]] * 2,
        contact_positions=[[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]] * 2,
        contact_yaw=[[np.pi / 2, 0.0]] * 2, support=[[True, True], [True, False]],
        half_length=0.1, half_width=0.05, friction=0.5, ankle_offset=[[0, 0, 0.06]] * 2)


def _solution(forces, cops, moments=None):
    forces = np.asarray(forces, float)
    return Solution("hand", forces, np.asarray(cops, float),
                    np.zeros_like(forces) if moments is None else np.asarray(moments, float),
                    np.zeros(len(forces), np.int8), solve_seconds=2e-6)


def test_friction_demand_share_margin_and_ankle_torque(problem):
    forces = [[[30, 40, 200], [0, 0, 300]], [[0, 0, 500], [0, 0, 0]]]
    # left sole turned 90 deg: its length runs along world y. CoP 0.02 m along world x
    # is 0.03 m from the side edge (half-width 0.05); right CoP 0.12 m ahead is 0.02 m out.
    cops = [[[0.02, 0.1, 0], [0.12, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]]]
    table = contact_metrics(problem, _solution(forces, cops))
    first = table[table["sample"] == 0].set_index("contact")
    assert first.loc["L", "mu"] == pytest.approx(50 / 200)  # eq. (16): |(30, 40)| / 200
    assert first.loc["L", "normal_share"] == pytest.approx(0.4)
    assert first.loc["L", "cop_margin"] == pytest.approx(0.03)
    assert first.loc["R", "cop_margin"] == pytest.approx(-0.02)
    assert not first.loc["R", "cop_ok"] and first.loc["L", "cop_ok"]
    # ankle torque of the right foot about (0, -0.1, 0.06): lever (0.12, 0, -0.06) x (0, 0, 300)
    assert first.loc["R", "ankle_tau_y"] == pytest.approx(-0.12 * 300)
    # left: lever (0.02, 0, -0.06) x (30, 40, 200) = (0*200 - (-0.06)*40, -0.06*30 - 0.02*200, 0.02*40)
    np.testing.assert_allclose(first.loc["L", ["ankle_tau_x", "ankle_tau_y", "ankle_tau_z"]].astype(float),
                               [2.4, -5.8, 0.8])
    swing = table[(table["sample"] == 1) & (table["contact"] == "R")].iloc[0]
    assert not swing["support"] and np.isnan(swing["cop_margin"]) and swing["mu"] == 0


def test_summary_counts_and_residuals(problem):
    forces = [[[0, 0, 250], [0, 0, 250]], [[0, 0, 490], [0, 0, 0]]]
    cops = [[[0, 0.1, 0], [0, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]]]
    row = summary(problem, _solution(forces, cops))
    assert set(row) == set(SUMMARY_COLUMNS)
    assert row["samples"] == 2 and row["double_support_samples"] == 1
    assert row["max_force_residual"] == pytest.approx(10.0)  # 490 N instead of 500 N
    # the right CoP of sample 2 does not count (swing); left CoP at the centre: margin = 0.05
    assert row["min_cop_margin"] == pytest.approx(0.05)
    assert row["peak_normal_force"] == 490 and row["us_per_sample"] == pytest.approx(1.0)


def test_admissible_fraction_counts_samples_with_any_violation(problem):
    forces = [[[0, 0, 600], [0, 0, -100]], [[200, 0, 500], [0, 0, 0]]]  # pulling; then mu = 0.4 < 0.5
    cops = [[[0, 0.1, 0], [0, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]]]
    assert summary(problem, _solution(forces, cops))["admissible_fraction"] == 0.5


def test_summary_table_has_one_row_per_strategy():
    from grfdist.examples import double_support_transfer
    problem = double_support_transfer(21)
    sols = [grfdist.solve(problem, n) for n in ("pseudo_inverse", "zielinska_trojnacki")]
    table = summary_table(problem, sols)
    assert list(table["strategy"]) == ["pseudo_inverse", "zielinska_trojnacki"]
    assert list(table.columns) == list(SUMMARY_COLUMNS)


def test_cop_form_reproduces_the_centre_moment():
    rng = np.random.default_rng(3)
    f = rng.normal(size=(50, 3)) + [0, 0, 5]
    tau = rng.normal(size=(50, 3))
    centres = rng.normal(size=(50, 3))
    cops, free = cop_from_centre_wrench(centres, f, tau)
    np.testing.assert_allclose(np.cross(cops - centres, f) + free, tau, atol=1e-12)
    assert np.allclose(free[f[:, 2] > 0, :2], 0.0)
