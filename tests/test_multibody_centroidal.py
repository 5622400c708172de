"""Centroidal dynamics of a joint trajectory: pinocchio's momentum rate against finite
differences of its momentum, and the manifold finite differences against analytic rates."""

import numpy as np
import pinocchio as pin
import pytest

from grfdist.motion.biped_model import build_biped
from grfdist.motion.multibody import centroidal_motion, finite_difference_motion

ROBOT = build_biped()
MODEL = ROBOT.model
AXIS = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
AMPLITUDES = np.linspace(0.1, 0.3, 12)  # rad
RATES = np.linspace(1.0, 3.0, 12)  # rad/s
PHASES = np.linspace(0.0, 2.0, 12)


def analytic_motion(t: float):
    """Configuration q(t) and its exact v(t), a(t) in pinocchio's convention: the
    free-flyer translates along p(t) and turns about the fixed axis u by theta(t);
    body twist (R^T p', theta' u), derivative (R^T p'' - theta' u x R^T p', theta'' u)."""
    p = np.array([0.1 * np.sin(2 * t), 0.05 * np.cos(3 * t), 0.3 + 0.02 * np.sin(t)])
    dp = np.array([0.2 * np.cos(2 * t), -0.15 * np.sin(3 * t), 0.02 * np.cos(t)])
    ddp = np.array([-0.4 * np.sin(2 * t), -0.45 * np.cos(3 * t), -0.02 * np.sin(t)])
    theta, dtheta, ddtheta = 0.3 * np.sin(1.5 * t), 0.45 * np.cos(1.5 * t), -0.675 * np.sin(1.5 * t)
    rotation = pin.exp3(theta * AXIS)
    q = np.array(ROBOT.q_reference)
    q[0:3] = p
    q[3:7] = pin.Quaternion(rotation).coeffs()
    phase = RATES * t + PHASES
    q[7:] += AMPLITUDES * np.sin(phase)
    v = np.zeros(MODEL.nv)
    a = np.zeros(MODEL.nv)
    body_dp = rotation.T @ dp
    v[0:3], v[3:6] = body_dp, dtheta * AXIS
    a[0:3] = rotation.T @ ddp - np.cross(dtheta * AXIS, body_dp)
    a[3:6] = ddtheta * AXIS
    v[6:] = AMPLITUDES * RATES * np.cos(phase)
    a[6:] = -AMPLITUDES * RATES**2 * np.sin(phase)
    return q, v, a


def test_analytic_velocity_is_pinocchios_convention():
    h = 1e-6
    q, v, _ = analytic_motion(0.4)
    numeric = pin.difference(MODEL, analytic_motion(0.4 - h)[0], analytic_motion(0.4 + h)[0]) / (2 * h)
    np.testing.assert_allclose(numeric, v, atol=1e-7)


@pytest.mark.parametrize("t", [0.0, 0.37, 1.2])
def test_momentum_rate_matches_a_finite_difference_of_the_momentum(t):
    """hdot_G from computeCentroidalMomentumTimeVariation vs (h_G(t+h) - h_G(t-h)) / 2h;
    the central difference's error is O(h^2) (~1e-10 here), the bound 1e-7 N / N m."""
    data = MODEL.createData()
    h = 1e-5
    q, v, a = analytic_motion(t)
    rate = pin.computeCentroidalMomentumTimeVariation(MODEL, data, q, v, a).vector.copy()
    ahead = pin.computeCentroidalMomentum(MODEL, data, *analytic_motion(t + h)[:2]).vector.copy()
    behind = pin.computeCentroidalMomentum(MODEL, data, *analytic_motion(t - h)[:2]).vector.copy()
    numeric = (ahead - behind) / (2 * h)
    assert np.abs(rate[3:]).max() > 1e-3  # the motion does change the angular momentum
    np.testing.assert_allclose(rate, numeric, atol=1e-7)

    motion = centroidal_motion(MODEL, q[None], v[None], a[None])
    np.testing.assert_allclose(motion.angmom_rate[0], numeric[3:], atol=1e-7)
    np.testing.assert_allclose(ROBOT.mass * motion.com_acc[0], numeric[:3], atol=1e-7)
    np.testing.assert_allclose(motion.com[0], ROBOT.center_of_mass(q), atol=1e-14)


def test_finite_difference_motion_matches_the_analytic_rates():
    dt = 1e-3
    time = np.arange(0.0, 0.2, dt)
    samples = [analytic_motion(t) for t in time]
    q = np.array([s[0] for s in samples])
    v_exact = np.array([s[1] for s in samples])
    a_exact = np.array([s[2] for s in samples])
    v, a = finite_difference_motion(MODEL, q, time)
    # interior: central differences, error ~ dt^2/6 |q'''| (v) and dt^2/12 |q''''| (a), ~1e-6
    np.testing.assert_allclose(v[1:-1], v_exact[1:-1], atol=1e-5)
    np.testing.assert_allclose(a[1:-1], a_exact[1:-1], atol=1e-4)
    # ends: one-sided three-point formulas, v second order, a first order (~dt |q'''|)
    np.testing.assert_allclose(v[[0, -1]], v_exact[[0, -1]], atol=1e-4)
    np.testing.assert_allclose(a[[0, -1]], a_exact[[0, -1]], atol=3e-2)


def test_a_rigid_translation_has_the_base_acceleration_and_no_angular_momentum():
    dt = 0.01
    time = np.arange(0.0, 0.1, dt)
    acc = np.array([0.5, -0.2, 0.1])
    q = np.repeat(np.array(ROBOT.q_reference)[None], time.size, axis=0)
    q[:, 0:3] += 0.5 * time[:, None] ** 2 * acc + time[:, None] * [0.1, 0.0, 0.0]
    v, a = finite_difference_motion(MODEL, q, time)
    motion = centroidal_motion(MODEL, q, v, a)
    np.testing.assert_allclose(motion.com_acc, np.broadcast_to(acc, (time.size, 3)), atol=1e-9)
    np.testing.assert_allclose(motion.angmom_rate, 0.0, atol=1e-12)
    np.testing.assert_allclose(motion.angular_momentum, 0.0, atol=1e-12)


def test_non_uniform_time_is_an_error_naming_the_sample():
    q = np.repeat(np.array(ROBOT.q_reference)[None], 5, axis=0)
    with pytest.raises(ValueError, match="sample 3"):
        finite_difference_motion(MODEL, q, [0.0, 0.1, 0.2, 0.35, 0.4])
    with pytest.raises(ValueError, match="shape"):
        finite_difference_motion(MODEL, q[:, :7], np.arange(5.0))
