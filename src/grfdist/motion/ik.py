"""Inverse kinematics that tracks a gait's CoM and feet with a floating-base robot.

Per sample t the configuration q_t solves, to ``tolerance``, the task equations

    c(q) = c_t                                  CoM [m]                      (3 rows)
    p_k(q) = p_k,t,  R_k(q) = Rz(yaw_k,t)        every sole-centre frame      (6 rows each)
    R_trunk(q) = Rz(heading_t)                   trunk upright, facing the heading (3 rows)

(flat soles, swing feet included; the heading is the circular mean of the feet's yaw).
The solver is pinocchio's own kinematics in a damped least-squares (Levenberg-Marquardt)
loop, chosen over pink because it needs nothing beyond pinocchio and the task set is
small and fixed. Each iteration stacks the task Jacobians J (CoM Jacobian; frame
Jacobians in the LOCAL_WORLD_ALIGNED frame) and the errors e (position differences;
orientation errors log3(R_target R^T) as world rotation vectors) and steps

    dq = J^T (J J^T + lambda^2 I)^-1 e + V y,     lambda^2 = |e|^2 + damping^2,
    q <- integrate(q, dq),

where V is an orthonormal basis of the null space of J (from its SVD) and y the
least-squares step that brings the actuated joints towards q_reference: the posture
task, strictly below the tracking tasks, which matters only for redundant robots such
as Talos (the 12-DoF biped has as many task rows as velocity coordinates, V is empty).
V y is computed without forming V, from the KKT system of the same least-squares problem
(:meth:`_Tracker.step`); the SVD form remains the fallback for a rank-deficient J.
The damping fades with the error
(Sugihara's rule), so the converged solution is not biased.

That step alone converges quadratically in the task errors but only linearly in the
posture (each iteration shrinks the step by a factor of 0.1 to 0.25 on Talos, about
7 iterations per sample to 1e-10): its posture part is a Gauss-Newton step of
``min |W (q (-) q_reference)|^2`` under the tasks, whose Hessian W lacks the tasks'
curvature weighted by their multipliers, which do not vanish because the reference
posture is not reachable. The iterations therefore solve ``F(q) = 0`` for the step map
``F(q) = dq`` above by a secant (Broyden) method, ``q <- q (+) (-G F(q))`` with G an
estimate of the inverse Jacobian of F, updated after each iteration from the step
``s`` taken and the change ``y`` of F (``G <- G + (s - G y) s^T G / (s^T G y)``) and
carried from sample to sample (the Jacobian varies slowly along a walk); G starts as
``-I`` (the plain step) and returns to it whenever an iteration does not shrink
``|F|``. The fixed point, and so the solution, is the plain step's; on Talos the mean
is about 3 iterations per sample. A robot without a posture task (as many task rows as
velocity coordinates or more) keeps the plain step, Gauss-Newton already. A sample has converged when every task error and
every component of the step taken are below ``tolerance`` (m or rad); the errors
reported are evaluated after that last step.
Sample t starts from q_{t-1} extrapolated to second order from the previous three
samples, q_{t-1} (+) (2 d_{t-1} - d_{t-2}) with d_{t-1} = q_{t-1} (-) q_{t-2}.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _dgesv

from .robot import RobotModel
from ..errors import GrfdistError

__all__ = ["IKError", "IKResult", "track"]


class IKError(GrfdistError, RuntimeError):
    """The inverse kinematics did not reach its tolerance; the message names the sample."""


class IKResult(NamedTuple):
    """Joint trajectory and tracking errors of :func:`track` (T samples, N feet)."""

    q: np.ndarray  # (T, nq) configurations
    com_error: np.ndarray  # (T,) m, |c(q) - c_target|
    foot_position_error: np.ndarray  # (T, N) m
    foot_orientation_error: np.ndarray  # (T, N) rad, angle of R_target R^T
    trunk_orientation_error: np.ndarray  # (T,) rad
    iterations: np.ndarray  # (T,) iterations used
    converged: np.ndarray  # (T,) bool
    within_limits: np.ndarray  # (T,) bool, every joint inside the model's position limits

    @property
    def max_position_error(self) -> float:
        """Largest CoM or foot position error over the trajectory [m]."""
        return float(max(self.com_error.max(), self.foot_position_error.max()))

    @property
    def max_orientation_error(self) -> float:
        """Largest foot or trunk orientation error over the trajectory [rad]."""
        return float(max(self.foot_orientation_error.max(), self.trunk_orientation_error.max()))


_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _check_targets(com, feet, foot_yaw, n_feet: int):
    com = np.asarray(com, dtype=float)
    feet = np.asarray(feet, dtype=float)
    foot_yaw = np.asarray(foot_yaw, dtype=float)
    if com.ndim != 2 or com.shape[1] != 3 or com.shape[0] < 1:
        raise ValueError(f"com must have shape (T, 3), got {com.shape}")
    t = com.shape[0]
    if feet.shape != (t, n_feet, 3):
        raise ValueError(f"feet must have shape (T, N, 3) = {(t, n_feet, 3)}, got {feet.shape}")
    if foot_yaw.shape != (t, n_feet):
        raise ValueError(f"foot_yaw must have shape (T, N) = {(t, n_feet)}, got {foot_yaw.shape}")
    for name, array in (("com", com), ("feet", feet), ("foot_yaw", foot_yaw)):
        bad = ~np.isfinite(array)
        if bad.any():
            raise ValueError(f"{name} has a non-finite value at sample {np.argwhere(bad)[0][0]}")
    return com, feet, foot_yaw


class _Tracker:
    """Task Jacobians and errors of one robot; keeps a pinocchio Data between calls."""

    def __init__(self, robot: RobotModel):
        self.model = robot.model
        self.data = robot.model.createData()
        self.feet = robot.foot_frame_ids
        self.trunk = robot.trunk_frame_id
        self.q_reference = np.array(robot.q_reference)
        self.posture_mask = np.ones(robot.model.nv)
        self.posture_mask[:6] = 0.0  # the free-flyer is not part of the posture
        n_rows = 3 + 6 * len(self.feet) + 3
        nv = robot.model.nv
        self.jacobian = np.zeros((n_rows, nv))
        self.error = np.zeros(n_rows)
        self.kkt = np.zeros((nv + n_rows, nv + n_rows))  # [[W, J^T], [J, 0]] of the posture step
        self.kkt.flat[:nv * (nv + n_rows + 1):nv + n_rows + 1] = self.posture_mask
        self.kkt_rhs = np.zeros(nv + n_rows)

    def evaluate(self, q, com, feet, rotations, trunk_rotation) -> float:
        """Fill the stacked Jacobian and error at ``q``; return the largest error component."""
        model, data, jacobian, error = self.model, self.data, self.jacobian, self.error
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        jacobian[0:3] = pin.jacobianCenterOfMass(model, data, True)
        error[0:3] = com - data.com[0]
        row = 3
        for k, frame in enumerate(self.feet):
            placement = data.oMf[frame]
            jacobian[row:row + 6] = pin.getFrameJacobian(model, data, frame, _WORLD_ALIGNED)
            error[row:row + 3] = feet[k] - placement.translation
            error[row + 3:row + 6] = pin.log3(rotations[k] @ placement.rotation.T)
            row += 6
        jacobian[row:row + 3] = pin.getFrameJacobian(model, data, self.trunk, _WORLD_ALIGNED)[3:6]
        error[row:row + 3] = pin.log3(trunk_rotation @ data.oMf[self.trunk].rotation.T)
        return float(np.abs(error).max())

    def task_errors(self):
        """``(com, foot positions (N,), foot orientations (N,), trunk)`` norms of the last
        :meth:`evaluate` [m, rad]."""
        norms = np.sqrt(np.square(self.error.reshape(-1, 3)).sum(axis=1))
        return norms[0], norms[1:-1:2], norms[2:-1:2], norms[-1]

    def step(self, q, damping: float) -> np.ndarray:
        """Damped least-squares task step plus the posture step in the task null space.

        Task step ``J^T (J J^T + lambda^2 I)^-1 e``; posture step ``d`` from the KKT system
        ``[[W, J^T], [J, 0]] [d; mu] = [W p; 0]`` with W the posture mask (0 on the
        free-flyer) and ``p = (q_reference (-) q) - task step``: the step towards the
        reference that leaves every task row unchanged (the least-squares step in an
        orthonormal null-space basis, without forming the basis). A singular system
        (a rank-deficient Jacobian) falls back to the SVD form."""
        j, e = self.jacobian, self.error
        rows, nv = j.shape
        lam2 = float(e @ e) + damping**2
        gram = j @ j.T
        gram.flat[::rows + 1] += lam2
        _, _, solution, info = _dgesv(gram, e)
        task_step = j.T @ solution if info == 0 else self._svd_step(q, lam2)[0]
        if nv <= rows:
            return task_step
        posture = (pin.difference(self.model, q, self.q_reference) - task_step) * self.posture_mask
        self.kkt[nv:, :nv] = j
        self.kkt[:nv, nv:] = j.T
        self.kkt_rhs[:nv] = posture
        _, _, solution, info = _dgesv(self.kkt, self.kkt_rhs)
        if info != 0 or not np.isfinite(solution).all():
            return self._svd_step(q, lam2)[1]
        return task_step + solution[:nv]

    def _svd_step(self, q, lam2: float):
        """``(task step, task step + posture step)`` through the SVD of J (any rank)."""
        j, e = self.jacobian, self.error
        u, sigma, vt = np.linalg.svd(j, full_matrices=True)
        task_step = vt[:sigma.size].T @ (sigma / (sigma**2 + lam2) * (u.T @ e))
        rank = int((sigma > 1e-10 * sigma[0]).sum())
        null_basis = vt[rank:].T  # (nv, nv - rank), orthonormal
        if null_basis.shape[1] == 0:
            return task_step, task_step
        posture = pin.difference(self.model, q, self.q_reference) - task_step
        weights = self.posture_mask[:, None]
        y = np.linalg.lstsq(weights * null_basis, self.posture_mask * posture, rcond=None)[0]
        return task_step, task_step + null_basis @ y


class _SecantSteps:
    """Broyden's method on the step map F (module docstring): ``G`` (nv, nv) estimates
    the inverse Jacobian of F; the step taken is ``-G F(q)``."""

    def __init__(self, nv: int):
        self.identity = -np.eye(nv)
        self.inverse = self.identity.copy()
        self.last = None  # (F, step) of the previous iteration of this sample
        self.resets = 0

    def new_sample(self) -> None:
        """Forget the last pair: the next F belongs to other targets."""
        self.last = None

    def step(self, f: np.ndarray) -> np.ndarray:
        """The step for the plain step ``f`` at the current q."""
        if self.last is not None:
            f_last, s_last = self.last
            if np.abs(f).max() > np.abs(f_last).max():  # no progress: back to the plain step
                self.inverse[:] = self.identity
                self.resets += 1
            else:
                gy = self.inverse @ (f - f_last)
                denominator = float(s_last @ gy)
                if denominator != 0.0:
                    update = np.outer(s_last - gy, s_last @ self.inverse) / denominator
                    if np.isfinite(update).all():
                        self.inverse += update
        step = -(self.inverse @ f)
        self.last = (f, step)
        return step


def _warm_start(model, solved: np.ndarray, t: int) -> np.ndarray:
    """Starting configuration (nq,) of sample ``t >= 1`` from the samples solved before
    it (``solved[:t]``, (t, nq)), extrapolated on the configuration manifold: ``q_0``
    at t = 1; ``q_1 (+) (q_1 (-) q_0)`` at t = 2; from t = 3 on second order,
    ``q_{t-1} (+) (2 d_{t-1} - d_{t-2})`` with ``d_k = q_k (-) q_{k-1}`` (``(+)`` /
    ``(-)``: :func:`pinocchio.integrate` / :func:`pinocchio.difference`)."""
    if t >= 3:
        d1 = pin.difference(model, solved[t - 2], solved[t - 1])
        d2 = pin.difference(model, solved[t - 3], solved[t - 2])
        return pin.integrate(model, solved[t - 1], 2.0 * d1 - d2)
    if t == 2:
        return pin.integrate(model, solved[t - 1], pin.difference(model, solved[t - 2], solved[t - 1]))
    return np.array(solved[0])


def track(robot: RobotModel, com, feet, foot_yaw, *, tolerance: float = 1e-10,
          max_iterations: int = 30, first_iterations: int = 300, damping: float = 1e-6,
          q_start=None, on_failure: str = "raise") -> IKResult:
    """Configurations (T, nq) of ``robot`` that track ``com`` (T, 3) [m], the sole
    centres ``feet`` (T, N, 3) [m] (in the order of ``robot.foot_frames``) and their
    yaw ``foot_yaw`` (T, N) [rad]; see the module docstring for the tasks and the solver.

    ``q_start`` (nq,) starts the first sample (default: the reference configuration
    moved over the first feet and turned to their heading), which gets
    ``first_iterations``; later samples get ``max_iterations``. ``on_failure="raise"``
    raises :class:`IKError` at the first sample that does not converge;
    ``"keep"`` keeps going and reports it in ``IKResult.converged``.
    """
    if on_failure not in ("raise", "keep"):
        raise ValueError(f"on_failure must be 'raise' or 'keep', got {on_failure!r}")
    if not (tolerance > 0 and damping >= 0 and max_iterations >= 1 and first_iterations >= 1):
        raise ValueError(f"track needs tolerance > 0, damping >= 0 and at least one iteration, got "
                         f"tolerance={tolerance}, damping={damping}, max_iterations={max_iterations}, "
                         f"first_iterations={first_iterations}")
    model = robot.model
    n_feet = len(robot.foot_frames)
    com, feet, foot_yaw = _check_targets(com, feet, foot_yaw, n_feet)
    n_samples = com.shape[0]
    heading = np.arctan2(np.sin(foot_yaw).sum(axis=1), np.cos(foot_yaw).sum(axis=1))

    if q_start is None:
        q = np.array(robot.q_reference)
        q[0:2] += feet[0, :, 0:2].mean(axis=0)
        q[3:7] = pin.Quaternion(_rot_z(heading[0])).coeffs()
    else:
        q = np.asarray(q_start, dtype=float)
        if q.shape != (model.nq,):
            raise ValueError(f"q_start must have {model.nq} entries, got {q.shape}")

    tracker = _Tracker(robot)
    # non-redundant robots (no posture task): the plain step is Gauss-Newton, quadratic already
    secant = _SecantSteps(model.nv) if model.nv > tracker.jacobian.shape[0] else None
    out_q = np.empty((n_samples, model.nq))
    com_err = np.empty(n_samples)
    foot_pos_err = np.empty((n_samples, n_feet))
    foot_rot_err = np.empty((n_samples, n_feet))
    trunk_err = np.empty(n_samples)
    iterations = np.zeros(n_samples, dtype=int)
    converged = np.zeros(n_samples, dtype=bool)
    for t in range(n_samples):
        if t >= 1:
            q = _warm_start(model, out_q, t)
        rotations = [_rot_z(yaw) for yaw in foot_yaw[t]]
        trunk_rotation = _rot_z(heading[t])
        budget = first_iterations if t == 0 else max_iterations
        if secant is not None:
            secant.new_sample()
        for it in range(budget + 1):
            largest = tracker.evaluate(q, com[t], feet[t], rotations, trunk_rotation)
            if it == budget:
                break
            dq = tracker.step(q, damping)
            if secant is not None:
                dq = secant.step(dq)
            q = pin.integrate(model, q, dq)
            iterations[t] = it + 1
            if largest <= tolerance and np.abs(dq).max() <= tolerance:
                largest = tracker.evaluate(q, com[t], feet[t], rotations, trunk_rotation)
                break
        com_err[t], foot_pos_err[t], foot_rot_err[t], trunk_err[t] = tracker.task_errors()
        converged[t] = largest <= tolerance
        out_q[t] = q
        if not converged[t] and on_failure == "raise":
            raise IKError(f"inverse kinematics of {robot.label} did not converge at sample {t} "
                          f"after {budget} iterations: CoM error {com_err[t]:.3g} m, feet "
                          f"{foot_pos_err[t].max():.3g} m / {foot_rot_err[t].max():.3g} rad, trunk "
                          f"{trunk_err[t]:.3g} rad (is the CoM height reachable by the legs?)")
    low, high = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    within = ((out_q[:, 7:] >= low - 1e-9) & (out_q[:, 7:] <= high + 1e-9)).all(axis=1)
    return IKResult(out_q, com_err, foot_pos_err, foot_rot_err, trunk_err, iterations, converged, within)
