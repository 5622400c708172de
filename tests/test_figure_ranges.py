"""Figures keep a physical range when one strategy diverges at a single sample."""

import dataclasses

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import grfdist  # noqa: E402
from grfdist.demo_problems import double_support_transfer  # noqa: E402
from grfdist.experiment.figures import cop_traces_figure, friction_demand_figure, \
    normal_forces_figure  # noqa: E402
from grfdist.experiment.recorded import trial_figure  # noqa: E402


@pytest.fixture(scope="module")
def problem_and_solutions():
    problem = double_support_transfer(41)  # 60 kg, soles 0.22 m x 0.10 m, friction 0.7
    sane = grfdist.solve(problem, "pseudo_inverse")
    forces, cops = sane.forces.copy(), sane.cops.copy()
    weight = 60.0 * 9.81
    forces[20, 0, 2], forces[20, 1, 2] = 270 * weight, -269 * weight  # +-270 body weights
    forces[20, 0, 0] = 100 * weight  # mu 100 / 270, within the friction range
    forces[10, 0] = [5.0, 0.0, 0.0]  # tangential force without normal force: mu = inf
    forces[30, 1] = [50.0, 0.0, 0.5]  # mu = 100
    cops[20, 1, :2] += 5.0  # 5 m off its sole
    wild = dataclasses.replace(sane, strategy="wild", forces=forces, cops=cops)
    return problem, [sane, wild]


def _legend(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_normal_forces_stay_in_body_weights(problem_and_solutions):
    problem, solutions = problem_and_solutions
    fig = normal_forces_figure(problem, solutions)
    weight = 60.0 * 9.81
    for ax in fig.axes[:2]:
        assert ax.get_ylim() == pytest.approx((-0.2 * weight, 1.6 * weight))
        labels = _legend(ax)
        assert "pseudo_inverse" in labels and "wild (1 off scale)" in labels
    plt.close(fig)


def test_friction_demand_is_capped(problem_and_solutions):
    problem, solutions = problem_and_solutions
    fig = friction_demand_figure(problem, solutions)
    ax = fig.axes[0]
    assert ax.get_ylim() == pytest.approx((0.0, 1.2 * 0.7))
    labels = _legend(ax)
    # wild's off-scale demand is on light contacts: drawn apart from the loaded line, counted
    assert "pseudo_inverse" in labels and "wild: light contacts above (2 samples)" in labels
    plt.close(fig)


def test_cops_stay_on_the_footprints(problem_and_solutions):
    problem, solutions = problem_and_solutions
    fig = cop_traces_figure(problem, solutions)
    sane_ax, wild_ax = fig.axes[:2]
    assert sane_ax.get_xlim() == pytest.approx(wild_ax.get_xlim())
    width = np.diff(wild_ax.get_xlim())[0]
    assert width < 1.0  # the soles and the step, not the 5 m excursion
    assert "CoP R (1 off scale)" in _legend(wild_ax) and "CoP R" in _legend(sane_ax)
    plt.close(fig)


def test_trial_figure_marks_a_diverging_prediction():
    t = np.linspace(0.0, 1.0, 101)
    measured = np.column_stack([np.clip(1.2 - t, 0, None), np.clip(t, 0, None)]) * 700.0
    wild = measured.copy()
    wild[50] = [270 * 700.0, -269 * 700.0]
    trace = {"time": t, "measured": measured, "window": (t > 0.3) & (t < 0.7), "feet": ["L", "R"],
             "weight": 700.0, "predicted": {"good": measured * 1.01, "wild": wild}}
    fig = trial_figure("trial", trace)
    axes = [ax for ax in fig.axes if ax.get_title()]
    assert len(axes) == 2
    for ax in axes:
        assert ax.get_ylim() == pytest.approx((-0.2, 1.6))
        assert "wild (1 off scale)" in _legend(ax) and "good" in _legend(ax)
    plt.close(fig)


def test_long_curves_are_drawn_through_their_envelope_and_counted_whole():
    from grfdist.experiment.axes import MAX_LINE_POINTS, envelope_indices, plot_in_range
    t = np.linspace(0.0, 100.0, 50 * MAX_LINE_POINTS)
    y = np.sin(t)
    y[12345], y[54321], y[77777] = 9.0, -9.0, np.nan  # one spike each way, one gap
    shown = envelope_indices(y)
    assert shown.size <= MAX_LINE_POINTS + 1 and (np.diff(shown) > 0).all()
    assert 12345 in shown and 54321 in shown
    assert np.nanmax(y[shown]) == 9.0 and np.nanmin(y[shown]) == -9.0
    np.testing.assert_array_equal(envelope_indices(y[:100]), np.arange(100))
    fig, ax = plt.subplots()
    y[1000:1500] = 5.0  # 500 samples above the range
    count = plot_in_range(ax, t, y, (-2.0, 2.0), "curve")
    assert count == 502 and len(ax.lines[0].get_xdata()) <= MAX_LINE_POINTS + 1
    plt.close(fig)
