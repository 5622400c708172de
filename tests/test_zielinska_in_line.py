"""zielinska_trojnacki with the feet nearly in line laterally: the lever rule (10) is
ill-conditioned there, so the sample is singular with bounded shares."""

from __future__ import annotations

import numpy as np
import pytest

import grfdist
from grfdist.equilibrium import equilibrium_residual


def _in_line_problem(lateral_gap: float) -> grfdist.Problem:
    """Double support, the feet 0.3 m apart along x and ``lateral_gap`` apart along y,
    the ZMP 2 cm to the side of the rear foot."""
    return grfdist.Problem.from_arrays(
        mass=70.0, com=[[0.1, 0.02, 0.95]], com_acc=[[0.4, 0.0, 0.2]],
        contact_positions=[[[0.25, 0.5 * lateral_gap, 0.0], [-0.05, -0.5 * lateral_gap, 0.0]]],
        support=[[1, 1]], half_length=0.12, half_width=0.045, friction=0.8)


@pytest.mark.parametrize("gap", [0.0, 0.004, 0.03])
def test_feet_in_line_are_singular_with_bounded_shares(gap):
    problem = _in_line_problem(gap)
    solution = grfdist.solve(problem, "zielinska_trojnacki")
    assert solution.status[0] == grfdist.Status.SINGULAR
    shares = solution.forces[0, :, 2] / problem.force[0, 2]
    assert np.all(shares >= -1e-12) and np.all(shares <= 1 + 1e-12), shares
    assert abs(shares.sum() - 1.0) < 1e-12
    assert np.abs(equilibrium_residual(problem, solution)[0, :3]).max() < 1e-9  # forces, N


def test_the_lever_rule_alone_blows_up_where_the_feet_are_in_line():
    """What the default threshold prevents: with a micrometre threshold, (10) divides a
    2 cm lateral offset by 4 mm."""
    problem = _in_line_problem(0.004)
    solution = grfdist.solve(problem, "zielinska_trojnacki", min_lateral_separation=1e-6)
    shares = solution.forces[0, :, 2] / problem.force[0, 2]
    assert np.abs(shares).max() > 4.0
    assert solution.status[0] != grfdist.Status.OK


def test_well_separated_feet_keep_the_lever_rule():
    problem = _in_line_problem(0.2)
    solution = grfdist.solve(problem, "zielinska_trojnacki")
    lateral = problem.contact_positions[0, :, 1]
    zmp_y = problem.moment[0, 0] / problem.force[0, 2]  # on z = 0
    expected = (zmp_y - lateral[1]) / (lateral[0] - lateral[1])
    assert solution.forces[0, 0, 2] / problem.force[0, 2] == pytest.approx(expected, abs=1e-9)
