"""The judging rules of DESIGN section 7 that every strategy and table meets: contact
frames refused when they are not proper rotations or their normal points away from the
body, ok only when admissible, substitutes and non-ok rows marked where ranked, and the
friction-demand figure over loaded contacts."""

import numpy as np
import pandas as pd
import pytest

import grfdist
from grfdist import Problem, ProblemError, Status
from grfdist.experiment.tables import NON_OK_MARK, SUBSTITUTED_MARK, markdown_table
from grfdist.metrics import summary


def _standing(rotation, com_z=0.9):
    return Problem.from_arrays(mass=60, com=[[0, 0, com_z], [0, 0, com_z]], com_acc=[[0, 0, 0]] * 2,
                               contact_positions=[[[0, 0.1, 0], [0, -0.1, 0]]] * 2,
                               support=[[1, 1], [1, 1]], half_length=0.1, half_width=0.05,
                               friction=0.8, contact_rotation=rotation)


def test_a_proper_rotation_whose_normal_points_into_the_ground_is_refused():
    flipped = np.diag([1.0, -1.0, -1.0])  # det +1, normal (0, 0, -1)
    rotation = np.stack([np.stack([np.eye(3), np.eye(3)])] * 2)
    rotation[1, 1] = flipped
    with pytest.raises(ProblemError, match=r"sample 1, contact 1: the sole normal .* points away from the body"):
        _standing(rotation)


def test_from_wrench_checks_the_body_side_when_given_the_com():
    flipped = np.diag([1.0, -1.0, -1.0])
    rotation = np.stack([np.stack([np.eye(3), np.eye(3)])] * 2)
    rotation[1, 0] = flipped
    args = dict(force=[[0, 0, 600.0]] * 2, moment=[[0, 0, 0]] * 2,
                contact_positions=[[[0, 0.1, 0], [0, -0.1, 0]]] * 2, support=[[1, 1], [1, 1]],
                half_length=0.1, half_width=0.05, friction=0.8, contact_rotation=rotation)
    Problem.from_wrench(**args)  # no CoM: the body side cannot be checked
    with pytest.raises(ProblemError, match=r"sample 1, contact 0: the sole normal .* points away from the body"):
        Problem.from_wrench(**args, com=[[0, 0, 0.9]] * 2)
    with pytest.raises(ProblemError, match=r"com must have shape \(T, 3\)"):
        Problem.from_wrench(**args, com=[[0, 0, 0.9]])
    rotation[1, 0] = np.eye(3)
    assert Problem.from_wrench(**args, com=[[0, 0, 0.9]] * 2).com is None


def test_from_wrench_checks_the_ankles_below_the_com_when_given_it():
    """An ankle height beyond the CoM along the sole normal (metres given in centimetres)
    is refused by from_wrench as by from_arrays, once the CoM is known; at a height
    below the CoM the same problem is built."""
    args = dict(force=[[0, 0, 600.0]] * 2, moment=[[0, 0, 0]] * 2,
                contact_positions=[[[0, 0.1, 0], [0, -0.1, 0]]] * 2, support=[[1, 1], [1, 0]],
                half_length=0.1, half_width=0.05, friction=0.8)
    high = np.array([[0.0, 0.0, 0.08], [0.0, 0.0, 8.0]])
    Problem.from_wrench(**args, ankle_offset=high)  # no CoM: the ankles cannot be checked
    with pytest.raises(ProblemError, match=r"ankle_offset of contact 1 at sample 0: .* beyond the CoM"):
        Problem.from_wrench(**args, ankle_offset=high, com=[[0, 0, 0.9]] * 2)
    low = high.copy()
    low[1, 2] = 0.08
    Problem.from_wrench(**args, ankle_offset=low, com=[[0, 0, 0.9]] * 2)


def test_a_wall_contact_whose_normal_faces_the_body_is_accepted():
    wall = np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]])  # normal -x, the body at x < 0.5
    rotation = np.stack([np.stack([np.eye(3), np.eye(3), wall])] * 1)
    p = Problem.from_arrays(mass=60, com=[[0, 0, 0.9]], com_acc=[[0, 0, 0]],
                            contact_positions=[[[0, 0.1, 0], [0, -0.1, 0], [0.5, 0, 1.0]]],
                            support=[[1, 1, 1]], half_length=0.1, half_width=0.05, friction=0.8,
                            contact_rotation=rotation)
    assert not p.horizontal_soles
    with pytest.raises(ProblemError, match="sample 0, contact 2"):
        Problem.from_arrays(mass=60, com=[[0, 0, 0.9]], com_acc=[[0, 0, 0]],
                            contact_positions=[[[0, 0.1, 0], [0, -0.1, 0], [-0.5, 0, 1.0]]],
                            support=[[1, 1, 1]], half_length=0.1, half_width=0.05, friction=0.8,
                            contact_rotation=rotation)


@pytest.mark.parametrize("bad, why", [(np.diag([1.0, 1.0, 1.0 + 1e-5]), "not orthonormal"),
                                      (np.diag([1.0, -1.0, 1.0]), "not \\+1")])
def test_rotations_are_orthonormal_with_determinant_one(bad, why):
    rotation = np.stack([np.stack([np.eye(3), bad])] * 2)
    with pytest.raises(ProblemError, match=f"sample 0, contact 1 .*{why}"):
        _standing(rotation)


def test_a_downward_normal_is_never_a_horizontal_sole():
    from grfdist.rotations import is_horizontal
    assert not is_horizontal(np.diag([1.0, -1.0, -1.0]))
    assert is_horizontal(np.eye(3))


class _Twisting(grfdist.Strategy):
    """Half the load on each foot at its centre, plus a free yaw moment on the left foot
    and the opposite one on the right (the demand is unchanged): says ok."""

    name = "twisting_test_only"

    def __init__(self, *, yaw: float = 0.0):
        self.yaw = yaw

    def _solve(self, problem):
        forces = np.repeat(problem.force[:, None, :] / 2, 2, axis=1)
        cops = np.array(problem.contact_positions)
        moments = np.zeros_like(forces)
        moments[:, 0, 2], moments[:, 1, 2] = self.yaw, -self.yaw
        # the centres' levers are balanced by the demand's own moment in _standing
        return grfdist.SolvedArrays(forces, cops, moments, np.zeros(problem.n_samples, np.int8))


@pytest.mark.parametrize("yaw, ok", [(10.0, True), (30.0, False)])
def test_solve_calls_ok_only_what_is_admissible_yaw_included(yaw, ok):
    """294 N per foot, mu 0.8, corners at 0.1118 m: at most 0.8 x 294 x 0.1118 = 26.3 N m."""
    problem = _standing(np.stack([np.eye(3)] * 2))
    sol = _Twisting(yaw=yaw).solve(problem)
    assert (sol.status == (Status.OK if ok else Status.INADMISSIBLE)).all()
    assert summary(problem, sol)["admissible_fraction"] == (1.0 if ok else 0.0)
    assert summary(problem, sol)["non_ok_fraction"] == (0.0 if ok else 1.0)


def test_ranked_tables_mark_substituted_and_non_ok_rows():
    table = pd.DataFrame({"strategy": ["own", "substituted", "half", "broken"],
                          "fallback_fraction": [0.0, 1.0, 0.5, 0.0],
                          "non_ok_fraction": [0.0, 0.0, 0.0, 0.2]})
    text = markdown_table(table)
    rows = text.splitlines()
    assert rows[2].startswith("| own |")
    assert f"| substituted {SUBSTITUTED_MARK} |" in text
    assert "| half |" in text  # not more than half
    assert f"| broken {NON_OK_MARK} |" in text
    assert "fallback_fraction" in text.split("\n\n")[-1] and "non_ok_fraction" in text.split("\n\n")[-1]


def test_flat_rules_on_tilted_double_support_count_as_substituted():
    from grfdist.testing import random_problem
    problem = random_problem(np.random.default_rng(13), 2, tilt=0.3)
    row = summary(problem, grfdist.solve(problem, "kajita_ratio"))
    assert row["fallback_fraction"] == 1.0
    assert summary(problem, grfdist.solve(problem, "min_norm"))["fallback_fraction"] == 0.0


def test_the_friction_figure_draws_light_contacts_apart():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from grfdist.experiment.figures import friction_demand_figure
    problem = _standing(np.stack([np.eye(3)] * 2))
    forces = np.array([[[0, 0, 580.0], [0.5, 0, 8.6]], [[10, 0, 300], [0, 0, 288.6]]])
    sol = grfdist.Solution("hand", forces, np.array(problem.contact_positions), np.zeros_like(forces),
                           np.zeros(2, np.int8))
    fig = friction_demand_figure(problem, [sol])
    labels = [line.get_label() for line in fig.axes[0].lines]
    assert any("light contacts above (1 samples)" in label for label in labels)
    main = [line for line in fig.axes[0].lines if line.get_label().startswith("hand")][0]
    np.testing.assert_allclose(main.get_ydata(), [0.0, 10 / 300])
