"""The IK step without an SVD: the KKT posture step equals the least-squares step in an
orthonormal null-space basis, and a rank-deficient Jacobian falls back to that form."""

import numpy as np
import pinocchio as pin
import pytest

from grfdist.motion.ik import _rot_z, _Tracker
from grfdist.motion.robot import load_talos, talos_available

pytestmark = pytest.mark.skipif(not talos_available(), reason="needs example-robot-data (Talos)")


def _null_space_reference(tracker, q, damping):
    """The step of the module docstring, written out with an SVD of J."""
    j, e = tracker.jacobian, tracker.error
    u, sigma, vt = np.linalg.svd(j)
    lam2 = e @ e + damping**2
    task = vt[:sigma.size].T @ (sigma / (sigma**2 + lam2) * (u.T @ e))
    rank = int((sigma > 1e-10 * sigma[0]).sum())
    basis = vt[rank:].T
    target = pin.difference(tracker.model, q, tracker.q_reference) - task
    mask = tracker.posture_mask
    y = np.linalg.lstsq(mask[:, None] * basis, mask * target, rcond=None)[0]
    return task + basis @ y


@pytest.fixture(scope="module")
def talos_state():
    robot = load_talos()
    tracker = _Tracker(robot)
    rng = np.random.default_rng(3)
    q = pin.integrate(robot.model, np.array(robot.q_reference), 0.05 * rng.standard_normal(robot.model.nv))
    feet = np.array([[0.0, 0.09, 0.0], [0.0, -0.09, 0.0]])
    tracker.evaluate(q, np.array([0.02, 0.0, 0.85]), feet, [_rot_z(0.0), _rot_z(0.1)], _rot_z(0.05))
    return tracker, q


def test_kkt_step_equals_the_null_space_least_squares_step(talos_state):
    tracker, q = talos_state
    expected = _null_space_reference(tracker, q, 1e-6)
    step = tracker.step(q, 1e-6)
    assert np.abs(tracker.jacobian @ (step - expected)).max() < 1e-10
    np.testing.assert_allclose(step, expected, atol=1e-10, rtol=0)
    assert np.abs(expected).max() > 1e-3  # a real step, not a trivial agreement at zero


def test_rank_deficient_jacobian_falls_back_to_the_svd_form(talos_state):
    tracker, q = talos_state
    saved = tracker.jacobian.copy(), tracker.error.copy()
    try:
        tracker.jacobian[-3:] = tracker.jacobian[:3]  # trunk rows repeat the CoM rows: rank 15
        tracker.error[-3:] = tracker.error[:3]
        expected = _null_space_reference(tracker, q, 1e-6)
        np.testing.assert_allclose(tracker.step(q, 1e-6), expected, atol=1e-9, rtol=0)
    finally:
        tracker.jacobian[:], tracker.error[:] = saved
