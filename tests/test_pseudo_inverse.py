"""pseudo_inverse against a generic weighted least-norm solve of the full system."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import grfdist
from states import double_support_states, problem_from_states


def _reference(problem, t, wf, wm):
    """argmin sum wf|f|^2 + wm|tau|^2 s.t. A x = b, by a weighted pseudo-inverse of the
    full 6 x 6n matrix about the world origin (wrenches at the sole centres)."""
    idx = np.flatnonzero(problem.support[t])
    blocks = []
    for k in idx:
        p = problem.contact_positions[t, k]
        skew = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        blocks.append(np.block([[np.eye(3), np.zeros((3, 3))], [skew, np.eye(3)]]))
    a = np.hstack(blocks)
    w_half = np.sqrt(np.tile([wf] * 3 + [wm] * 3, len(idx)))
    b = np.concatenate([problem.force[t], problem.moment[t]])
    x = np.linalg.pinv(a / w_half) @ b / w_half
    return idx, x.reshape(-1, 6)


@settings(max_examples=20, deadline=None)
@given(states=st.lists(double_support_states(angular_momentum=True), min_size=1, max_size=4),
       wm=st.floats(0.5, 500.0))
def test_matches_the_weighted_pseudo_inverse(states, wm):
    problem = problem_from_states(states)
    sol = grfdist.solve(problem, "pseudo_inverse", moment_weight=wm)
    for t in range(problem.n_samples):
        idx, ref = _reference(problem, t, 1.0, wm)
        np.testing.assert_allclose(sol.forces[t, idx], ref[:, :3], rtol=1e-8, atol=1e-8)
        # the wrench at the sole centre equals the CoP form's moment about the centre
        lever = sol.cops[t, idx] - problem.contact_positions[t, idx]
        centre_moment = np.cross(lever, sol.forces[t, idx]) + sol.moments[t, idx]
        np.testing.assert_allclose(centre_moment, ref[:, 3:], rtol=1e-8, atol=1e-8)


def test_three_contacts():
    problem = grfdist.Problem.from_arrays(
        mass=12.0, com=[[0.05, 0.02, 0.3]], com_acc=[[0.4, 0.0, 0.0]],
        contact_positions=[[[0.2, 0.1, 0], [0.2, -0.1, 0], [-0.2, 0.0, 0]]],
        support=[[True, True, True]], half_length=0.02, half_width=0.02, friction=0.6)
    sol = grfdist.solve(problem, "pseudo_inverse")
    idx, ref = _reference(problem, 0, 1.0, 100.0)
    np.testing.assert_allclose(sol.forces[0], ref[:, :3], rtol=1e-9, atol=1e-9)
    assert np.abs(grfdist.equilibrium_residual(problem, sol)).max() < 1e-9 * 12 * 9.81
