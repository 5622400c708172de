"""The metrics every strategy is judged by, on hand-made solutions."""

import numpy as np
import pytest

import grfdist
from grfdist import Solution
from grfdist.sole import cop_from_centre_wrench
from grfdist.metrics import SUMMARY_COLUMNS, contact_metrics, crossing_wrenches, loaded_contacts, summary, \
    summary_table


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
    # = (2.4, -5.8, 0.8) in the world; the sole frame of the left foot (turned 90 deg:
    # sole x = world y, sole y = -world x) gives (-5.8, -2.4, 0.8)
    np.testing.assert_allclose(first.loc["L", ["ankle_tau_x", "ankle_tau_y", "ankle_tau_z"]].astype(float),
                               [-5.8, -2.4, 0.8])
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


def _balanced(problem, solution):
    """The problem whose demand is the solution's own total wrench (equilibrium holds)."""
    f, p, tau = solution.forces, solution.cops, solution.moments
    return grfdist.Problem.from_wrench(
        force=f.sum(axis=1), moment=(np.cross(p, f) + tau).sum(axis=1),
        contact_positions=problem.contact_positions, support=problem.support,
        contact_rotation=problem.contact_rotation, half_length=problem.half_length,
        half_width=problem.half_width, friction=problem.friction, ankle_offset=problem.ankle_offset,
        mass=problem.mass, gravity=problem.gravity)


def test_admissible_fraction_counts_samples_with_any_violation(problem):
    forces = [[[0, 0, 600], [0, 0, -100]], [[200, 0, 500], [0, 0, 0]]]  # pulling; then mu = 0.4 < 0.5
    cops = [[[0, 0.1, 0], [0, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]]]
    solution = _solution(forces, cops)
    assert summary(_balanced(problem, solution), solution)["admissible_fraction"] == 0.5
    # the same splits against a demand they do not meet (500 N, not 700 N): none admissible
    assert summary(problem, solution)["admissible_fraction"] == 0.0


def test_admissible_fraction_judges_the_yaw_moment(problem):
    """A free normal moment beyond what the four corner cones allow: centred load, each
    corner 125 N with 0.5 x 125 N across its radius sqrt(0.1^2 + 0.05^2) m, so
    mu f_z r = 27.95 N m at most; 25 N m passes and 30 N m does not (the corner pyramids'
    bound mu (X + Y) f_z = 37.5 N m would pass it)."""
    forces = [[[0, 0, 250], [0, 0, 250]], [[0, 0, 500], [0, 0, 0]]]
    cops = [[[0, 0.1, 0], [0, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]]]
    for yaw, expected in ((25.0, 1.0), (30.0, 0.5)):
        moments = np.zeros((2, 2, 3))
        moments[1, 0, 2] = yaw
        solution = _solution(forces, cops, moments)
        assert summary(_balanced(problem, solution), solution)["admissible_fraction"] == expected


def test_summary_table_has_one_row_per_strategy():
    from grfdist.demo_problems import double_support_transfer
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


def _two_soles(support):
    """Axis-aligned soles L, R (half 0.1 x 0.05 m) at y = +-0.1 m, demand 100 N."""
    t = len(support)
    return grfdist.Problem.from_arrays(
        mass=10.0, gravity=10.0, com=[[0.0, 0.0, 0.8]] * t, com_acc=[[0, 0, 0]] * t,
        contact_positions=[[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]]] * t,
        contact_yaw=[[0.0, 0.0]] * t, support=support,
        half_length=0.1, half_width=0.05, friction=0.5, ankle_offset=[[0, 0, 0.06]] * 2)


@pytest.fixture
def double_support():
    return _two_soles([[True, True], [True, True]])


def test_loaded_contacts_need_the_share_and_more_than_rounding_noise(double_support):
    # shares 0.04 / 0.96, then 0.05 / 0.95 (exactly at the default 5 %)
    forces = np.zeros((2, 2, 3))
    forces[:, :, 2] = [[4.0, 96.0], [5.0, 95.0]]
    np.testing.assert_array_equal(loaded_contacts(double_support, forces),
                                  [[False, True], [True, True]])
    # without a share, a force of rounding-noise size is still not loaded (100 N demand)
    forces[0, 0, 2] = 1e-13
    assert not loaded_contacts(double_support, forces, load_share=0.0)[0, 0]
    assert loaded_contacts(double_support, forces, load_share=0.0)[1, 0]
    with pytest.raises(ValueError, match="load_share"):
        loaded_contacts(double_support, forces, load_share=1.0)


def test_summary_judges_friction_and_cops_over_loaded_contacts():
    # sample 0: L light (1 N of 100 N) with mu 3 and its CoP 0.3 m ahead of the centre
    # (0.2 m beyond the toe); R loaded, mu 0.1, CoP 0.02 m ahead (margin min(0.08, 0.05)).
    # sample 1: L in swing (so no threshold crossing); R 100 N, mu 0.
    # sample 2: L 40 N, mu 0.25, CoP at its centre; R 60 N, mu 0.
    problem = _two_soles([[True, True], [False, True], [True, True]])
    forces = [[[3, 0, 1], [9.9, 0, 99]], [[0, 0, 0], [0, 0, 100]], [[10, 0, 40], [0, 0, 60]]]
    cops = [[[0.3, 0.1, 0], [0.02, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]],
            [[0, 0.1, 0], [0, -0.1, 0]]]
    row = summary(_balanced(problem, _solution(forces, cops)), _solution(forces, cops))
    assert row["light_contact_samples"] == 1
    assert row["peak_mu"] == pytest.approx(0.25)
    assert row["mu_p99"] == pytest.approx(np.percentile([0.1, 0.0, 0.25, 0.0], 99))
    # the double-support samples' largest loaded mu: 0.1, then 0.25
    assert row["mean_mu_double_support"] == pytest.approx((0.1 + 0.25) / 2)
    assert row["min_cop_margin"] == pytest.approx(0.05)
    # admissibility still judges the light contact: its CoP is off the sole, mu 3 > 0.5
    assert row["admissible_fraction"] == pytest.approx(2 / 3)
    table = contact_metrics(problem, _solution(forces, cops))
    assert list(table["loaded"]) == [False, True, False, True, True, True]


def test_threshold_crossing_interpolates_the_wrench(double_support):
    # L unloads linearly 10 N -> 0 N of 100 N with a constant moment about its centre
    # (M_y = -0.75 N m, f_x = 2 N): its CoP offset 0.75 / f_z grows without bound. The
    # share crosses 5 % half way, at f_z = 5 N: CoP 0.15 m ahead (0.05 m beyond the toe),
    # mu = 2 / 5.
    forces = [[[2, 0, 10], [0, 0, 90]], [[2, 0, 0], [0, 0, 100]]]
    cops = [[[0.075, 0.1, 0], [0, -0.1, 0]], [[0, 0.1, 0], [0, -0.1, 0]]]
    moments = [[[0, 0, 0], [0, 0, 0]], [[0, -0.75, 0], [0, 0, 0]]]
    solution = _solution(forces, cops, moments)
    crossing_forces, crossing_cops = crossing_wrenches(double_support, solution)
    np.testing.assert_allclose(crossing_forces[0, 0], [2, 0, 5])
    np.testing.assert_allclose(crossing_cops[0, 0], [0.15, 0.1, 0])
    assert np.isnan(crossing_forces[0, 1]).all() and np.isnan(crossing_forces[1]).all()
    row = summary(double_support, solution)
    assert row["min_cop_margin"] == pytest.approx(-0.05)
    assert row["peak_mu"] == pytest.approx(0.4)
    assert row["light_contact_samples"] == 1
