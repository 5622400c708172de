"""Multibody demand: a gait tracked by a robot model, and the centroidal dynamics of
the resulting joint motion (the seed paper's eq. 2 without the point-mass simplification).

Pipeline of :func:`multibody_gait`:

1. inverse kinematics (:func:`grfdist.motion.ik.track`) gives q_t tracking the gait's
   CoM and feet;
2. joint velocities and accelerations by central differences on the configuration
   manifold (:func:`finite_difference_motion`, the only numerical differentiation);
3. pinocchio's ``computeCentroidalMomentumTimeVariation`` gives, per sample, the CoM c,
   the centroidal momentum h_G = (m c', L_G) and its rate hdot_G = (m c'', Ldot_G)
   about the CoM (world-aligned axes).

The returned :class:`~grfdist.motion.Gait` carries the model's c, c'' and Ldot_G, so its
Problem, ``F = m (c'' - g)`` and ``M_O = c x F + Ldot_G``, is solved by every strategy
unchanged. :func:`demand_gap` reports how far the point-mass demand (Ldot_G = 0) is
from the multibody one.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ..problem import Problem
from .gait import Gait
from .ik import IKResult, track
from .robot import RobotModel

__all__ = ["CentroidalMotion", "DemandGap", "centroidal_motion", "demand_gap",
           "finite_difference_motion", "multibody_gait"]


def _uniform_step(time) -> float:
    """The sampling period [s] of ``time`` (T,), which must be uniform (to 1e-9 relative)."""
    time = np.asarray(time, dtype=float)
    if time.ndim != 1 or time.size < 3:
        raise ValueError(f"time must have at least 3 samples for central differences, got shape {time.shape}")
    steps = np.diff(time)
    dt = float(steps.mean())
    off = np.abs(steps - dt) > 1e-9 * max(dt, 1e-300)
    if not dt > 0 or off.any():
        k = int(np.argmax(off)) + 1 if off.any() else 1
        raise ValueError(f"time must be uniformly sampled and increasing; the step before sample {k} is "
                         f"{steps[k - 1]:.9g} s, the mean step {dt:.9g} s")
    return dt


def finite_difference_motion(model: pin.Model, q, time) -> tuple[np.ndarray, np.ndarray]:
    """Velocities v (T, nv) and accelerations a (T, nv) of the configurations q (T, nq)
    sampled at uniform ``time`` (T,) [s], by differences on the configuration manifold.

    With d+ = q_t (-) q_{t+1} and d- = q_t (-) q_{t-1} (``pin.difference``, tangent
    space at q_t), the interior samples use the central formulas
    ``v_t = (d+ - d-) / (2 dt)`` and ``a_t = (d+ + d-) / dt^2`` (error O(dt^2)); the two end
    samples use the one-sided three-point formulas ``v_0 = (4 d1 - d2) / (2 dt)`` and
    ``a_0 = (d2 - 2 d1) / dt^2`` with d1 = q_0 (-) q_1, d2 = q_0 (-) q_2 (velocity O(dt^2),
    acceleration O(dt)), and likewise backwards at the last sample. For the free-flyer
    these are the body-frame twist and its time derivative, pinocchio's convention.
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != model.nq:
        raise ValueError(f"q must have shape (T, nq) = (T, {model.nq}), got {q.shape}")
    dt = _uniform_step(time)
    if q.shape[0] != len(time):
        raise ValueError(f"q has {q.shape[0]} samples but time has {len(time)}")
    n = q.shape[0]
    v = np.empty((n, model.nv))
    a = np.empty((n, model.nv))
    for t in range(1, n - 1):
        forward = pin.difference(model, q[t], q[t + 1])
        backward = pin.difference(model, q[t], q[t - 1])
        v[t] = (forward - backward) / (2 * dt)
        a[t] = (forward + backward) / dt**2
    for t, step in ((0, 1), (n - 1, -1)):
        d1 = pin.difference(model, q[t], q[t + step])
        d2 = pin.difference(model, q[t], q[t + 2 * step])
        v[t] = step * (4 * d1 - d2) / (2 * dt)
        a[t] = (d2 - 2 * d1) / dt**2
    return v, a


class CentroidalMotion(NamedTuple):
    """Centroidal quantities of a joint trajectory (world-aligned axes, about the CoM)."""

    com: np.ndarray  # (T, 3) m
    com_vel: np.ndarray  # (T, 3) m/s
    com_acc: np.ndarray  # (T, 3) m/s^2
    angular_momentum: np.ndarray  # (T, 3) kg m^2/s, L_G
    angmom_rate: np.ndarray  # (T, 3) N m, Ldot_G
    mass: float  # kg


def centroidal_motion(model: pin.Model, q, v, a) -> CentroidalMotion:
    """c, c', c'', L_G and Ldot_G of the motion (q, v, a) (T, nq / nv / nv).

    pinocchio's ``computeCentroidalMomentumTimeVariation`` returns
    hdot_G = (m c'', Ldot_G) and fills h_G = (m c', L_G) and the CoM; c' and c'' are the
    linear parts divided by the total mass m.
    """
    q, v, a = (np.asarray(x, dtype=float) for x in (q, v, a))
    n = q.shape[0]
    if q.shape != (n, model.nq) or v.shape != (n, model.nv) or a.shape != (n, model.nv):
        raise ValueError(f"q, v, a must have shapes (T, {model.nq}), (T, {model.nv}), (T, {model.nv}); "
                         f"got {q.shape}, {v.shape}, {a.shape}")
    data = model.createData()
    mass = float(pin.computeTotalMass(model))
    com = np.empty((n, 3))
    momentum = np.empty((n, 6))
    rate = np.empty((n, 6))
    for t in range(n):
        dh = pin.computeCentroidalMomentumTimeVariation(model, data, q[t], v[t], a[t])
        rate[t] = dh.vector
        momentum[t] = data.hg.vector
        com[t] = data.com[0]
    return CentroidalMotion(com=com, com_vel=momentum[:, 0:3] / mass, com_acc=rate[:, 0:3] / mass,
                            angular_momentum=momentum[:, 3:6], angmom_rate=rate[:, 3:6], mass=mass)


def _robot_foot_order(gait: Gait, robot: RobotModel) -> list[int]:
    """Index into the gait's contacts of each of the robot's feet (matched by name)."""
    if sorted(gait.names) != sorted(robot.names):
        raise ValueError(f"gait contacts {gait.names} do not match the feet {robot.names} of "
                         f"{robot.label}; the multibody demand needs one gait contact per robot foot")
    return [gait.names.index(name) for name in robot.names]


def multibody_gait(gait: Gait, robot: RobotModel, **ik_options) -> Gait:
    """The gait's demand from a multibody model: ``robot`` tracks the gait's CoM and
    feet (inverse kinematics, ``ik_options`` go to :func:`~grfdist.motion.ik.track`),
    and the returned Gait has the model's ``com``, ``com_acc`` and ``angmom_rate``
    (Ldot_G), the robot's total mass and its sole frames as ``foot_rotation`` (forward
    kinematics of the tracked configurations: Rz(yaw) to the tracking tolerance on flat
    ground); time, feet, yaw, support, names, zmp_ref and gravity are the input's. ``info`` adds ``"source": "multibody"``, ``"robot"``,
    ``"input_mass"``, ``"ik"`` (:class:`~grfdist.motion.ik.IKResult`), ``"v"`` and ``"a"``
    (T, nv) and ``"angular_momentum"`` (T, 3) kg m^2/s.

    The gait must be sampled uniformly (central differences) and its CoM height
    reachable by the robot's legs; an unreachable sample raises IKError naming it.
    """
    order = _robot_foot_order(gait, robot)
    feet = np.asarray(gait.feet, dtype=float)[:, order]
    foot_yaw = np.asarray(gait.foot_yaw, dtype=float)[:, order]
    _uniform_step(gait.time)
    ik: IKResult = track(robot, gait.com, feet, foot_yaw, **ik_options)
    v, a = finite_difference_motion(robot.model, ik.q, gait.time)
    motion = centroidal_motion(robot.model, ik.q, v, a)
    info = {**gait.info, "source": "multibody", "robot": robot.label, "input_mass": gait.mass,
            "ik": ik, "v": v, "a": a, "angular_momentum": motion.angular_momentum}
    frames = np.empty((gait.time.size, len(order), 3, 3))
    frames[:, order] = robot.sole_rotations(ik.q)  # the model's sole frames, gait order
    return dataclasses.replace(gait, com=motion.com, com_acc=motion.com_acc,
                               angmom_rate=motion.angmom_rate, mass=motion.mass,
                               foot_rotation=frames, info=info)


class DemandGap(NamedTuple):
    """Difference between two demands of the same trajectory, norms over the 3 components.

    Force [N]; moment [N m] about the reference demand's CoM c_ref (so that the
    gap does not depend on where the world origin is): for each demand
    ``M_ref = M_O - c_ref x F``; ZMP [m] on the ground plane of the reference Problem.
    ``*_rms`` is the root mean square over samples of the norm, ``*_max`` its maximum,
    ``*_worst`` the sample of that maximum.
    """

    force_rms: float
    force_max: float
    force_worst: int
    moment_rms: float
    moment_max: float
    moment_worst: int
    zmp_rms: float
    zmp_max: float
    zmp_worst: int
    weight: float  # m g [N] of the reference, to express the gap in body weight


def demand_gap(reference: Problem, other: Problem) -> DemandGap:
    """How far ``other``'s demand (e.g. multibody) is from ``reference``'s (e.g. the point
    mass, Ldot_G = 0), sample by sample: see :class:`DemandGap`.

    Both Problems must describe the same samples and the same mass (compare like with
    like: rebuild the point-mass gait with ``dataclasses.replace(gait, mass=robot.mass)``),
    and ``reference`` must carry its CoM (a Problem built with ``from_arrays``).
    """
    if reference.n_samples != other.n_samples or not np.allclose(reference.time, other.time,
                                                                 rtol=0, atol=1e-12):
        raise ValueError(f"the two Problems must have the same time samples (got {reference.n_samples} "
                         f"and {other.n_samples} samples)")
    if reference.com is None:
        raise ValueError("reference.com is None: the reference demand needs its CoM (Problem.from_arrays)")
    if reference.mass is None or other.mass is None or not np.isclose(reference.mass, other.mass,
                                                                      rtol=1e-9, atol=0):
        raise ValueError(f"the two demands must be for the same mass, got {reference.mass} kg and "
                         f"{other.mass} kg")
    c_ref = reference.com
    force = other.force - reference.force
    moment = (other.moment - np.cross(c_ref, other.force)) - (reference.moment - np.cross(c_ref, reference.force))
    zmp = other.point_on_line_of_action(reference.ground_height) - reference.zmp

    def norms(x):
        n = np.linalg.norm(x, axis=1)
        return float(np.sqrt(np.mean(n**2))), float(n.max()), int(n.argmax())

    return DemandGap(*norms(force), *norms(moment), *norms(zmp), weight=float(reference.weight))
