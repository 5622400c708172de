"""Minimum ankle torques under the full contact wrench cone (mc_rtc LIPM stabilizer style).

Per sample, over the centre wrenches ``w_k = (f_k, tau_k)`` of the supporting feet
(world frame), with ``a_k`` the ankle point and ``tau_a,k = tau_k + (o_k - a_k) x f_k``
the moment about the ankle:

    minimise   ankle_torque_weight  sum_k ||(tau_a,k)_xy||^2
             + pressure_ratio_weight ((1 - s) f_z,1 - s f_z,2)^2       (two feet only)
             + wrench_weight sum_k (||f_k||^2 + ||tau_k||^2)
    subject to equilibrium (sum of the wrenches = the demand, exactly; see below),
               the 16-row contact wrench cone of each sole shrunk by ``cop_margin`` [m]
               (inner friction pyramid mu / sqrt(2), :mod:`grfdist.wrench_cone`),
               f_z,k >= min_normal_force [N].

``s`` is the desired share of the first foot: the projection of the ZMP on the segment
from the second ankle to the first, clamped to [0, 1] (the pressure ratio of mc_rtc's
stabilizer). Weights are in 1/(N m)^2 and 1/N^2; the defaults keep mc_rtc's ratio
ankle torques : pressure ratio = 100 : 1. mc_rtc's third term, the net-wrench error
``net_wrench_weight ||sum_k w_k - demand||^2`` (weight 1e4 there; here the moments
are taken about the mean supporting sole centre), is by default
(``net_wrench_weight=None``) a hard equality, the limit of an infinite weight, so that
every solution meets equilibrium to rounding and a demand outside the cones is
reported ``infeasible``. With a number, the equality becomes that soft term as in
mc_rtc: the QP is then always feasible, and the equilibrium residual is *not* zero
(it is the price the weights put on the other terms, and the whole unmet demand where
the demand lies outside the cones; weights beyond about 1e8 make the QP ill-conditioned,
use the hard equality instead). The residual is judged independently of the QP
(:func:`grfdist.equilibrium.centroidal_residual`), about a point that moves with the
body, the CoM ``c`` (the mean supporting sole centre when the problem has no CoM), so
the decision does not depend on where the world origin is. A sample is ``inadmissible`` when ``|dF| > net_force_tolerance`` [N] or
``|dM_c| > net_moment_tolerance`` [N m]; by default (None) these are ``1e-6 F_z`` N and
``F_z x 1e-6 m`` N m (the moment error of a one-micrometre CoP shift). These can
only tighten the contract every strategy is held to (:meth:`grfdist.Strategy.solve`:
beyond 1e-6 m g N or 1e-6 m g L N m a sample is ``unbalanced`` whatever they say).
``extras["net_force_error"]`` [N] and ``extras["net_moment_error"]`` [N m] hold the two
norms. ``wrench_weight`` is a small
tie-break that makes the QP strictly convex (the solution unique). mc_rtc also asks
f_z >= 15 N per foot; grfdist's default ``min_normal_force`` is 0 N.

Contact frames: the ankle torques of the objective are the in-plane components
``R^T tau_a`` and the pressure ratio uses ``f . n``; the ZMP of ``s`` stays on the
plane at the mean sole height. Handles one or two supporting feet. ``solver`` picks the backend
(:mod:`grfdist.qp.backends`); statuses and fallbacks: :mod:`grfdist.qp.contact_qp`.
With the ``batched`` backend and horizontal soles the QP is solved over sole-frame
wrenches (:mod:`grfdist.qp.sole_frame`): there the cone rows are the same for every
sample and so is the ankle lever (``-ankle_offset``), so the objective's Hessian only
changes in its pressure-ratio entries (hard equilibrium, taken out by its closed-form
null space); the soft mode has no equalities, and adds ``w A_s'A_s`` to that Hessian
and ``-w A_s'b`` as the linear term (``A_s`` the equilibrium rows turned into the sole
frames). The samples that kernel cannot accept, and tilted soles, take the generic
batched path.
"""

from __future__ import annotations

import numpy as np

from .closed_form import segment_share
from ..problem import line_of_action_point
from ..qp import DEFAULT_SOLVER, ContactQP
from ..equilibrium import centroidal_residual
from ..qp.active_set import rmatvec
from ..qp.contact_qp import equilibrium_rows, skew
from ..qp.sole_frame import (sole_equilibrium_matrix, sole_equilibrium_null_space, sole_equilibrium_rows,
                             solve_sole_frame_chunk)
from ..registry import register
from ..solution import Solution, Status
from ..strategy import StrategyError, check_weights
from ..wrench_cone import contact_inequalities, sole_inequalities


@register
class CopInFoot(ContactQP):
    name = "cop_in_foot"
    summary = "Minimum ankle torques and pressure-ratio tracking under the contact wrench cone (QP)"
    max_contacts = 2

    def __init__(self, *, ankle_torque_weight: float = 100.0, pressure_ratio_weight: float = 1.0,
                 wrench_weight: float = 1e-3, cop_margin: float = 0.0,
                 min_normal_force: float = 0.0, net_wrench_weight: float | None = None,
                 net_force_tolerance: float | None = None, net_moment_tolerance: float | None = None,
                 solver: str = DEFAULT_SOLVER):
        weights = {"ankle_torque_weight": ankle_torque_weight,
                   "pressure_ratio_weight": pressure_ratio_weight, "wrench_weight": wrench_weight}
        check_weights("cop_in_foot", weights, zero=True)
        if not wrench_weight > 0:
            raise StrategyError("cop_in_foot wrench_weight must be > 0 (it makes the solution unique)")
        if net_wrench_weight is not None and not net_wrench_weight > 0:
            raise StrategyError(f"net_wrench_weight must be > 0 or None (hard equality), "
                                f"got {net_wrench_weight}")
        if net_wrench_weight is not None:
            check_weights("cop_in_foot", {"net_wrench_weight": net_wrench_weight})
        for key, value in (("net_force_tolerance", net_force_tolerance),
                           ("net_moment_tolerance", net_moment_tolerance)):
            if value is not None and not value > 0:
                raise StrategyError(f"cop_in_foot {key} must be > 0 or None (relative to F_z), "
                                    f"got {value}")
        if not cop_margin >= 0:
            raise StrategyError(f"cop_margin must be >= 0 m, got {cop_margin}")
        if not min_normal_force >= 0:
            raise StrategyError(f"min_normal_force must be >= 0 N, got {min_normal_force}")
        self.ankle_torque_weight = float(ankle_torque_weight)
        self.pressure_ratio_weight = float(pressure_ratio_weight)
        self.wrench_weight = float(wrench_weight)
        self.cop_margin = float(cop_margin)
        self.min_normal_force = float(min_normal_force)
        self.net_wrench_weight = None if net_wrench_weight is None else float(net_wrench_weight)
        self.net_force_tolerance = None if net_force_tolerance is None else float(net_force_tolerance)
        self.net_moment_tolerance = None if net_moment_tolerance is None else float(net_moment_tolerance)
        self._set_solver(solver)

    def _pressure_share(self, problem, samples, contacts):
        """(S,) desired share ``s`` of the first of two feet (see the module docstring)."""
        ankles = problem.ankle_points[np.ix_(samples, contacts)]
        zmp = line_of_action_point(problem.force[samples], problem.moment[samples],
                                   problem.contact_positions[samples][:, contacts, 2].mean(axis=1))
        return segment_share(ankles[:, 0, :2], ankles[:, 1, :2], zmp[:, :2])

    def _cost_rows(self, problem, samples, contacts):
        """Rows ``U`` (S, 2 n [+1], 6 n) of the ankle-torque and pressure-ratio terms:
        the objective is ``1/2 (||U x||^2 + wrench_weight ||x||^2)`` (hard equilibrium)."""
        n, s_count = contacts.size, samples.size
        m = 6 * n
        ankles = problem.ankle_points[np.ix_(samples, contacts)]
        lever = problem.contact_positions[np.ix_(samples, contacts)] - ankles  # o_k - a_k
        rows = []
        # ankle torques: (tau_k + [o_k - a_k]x f_k)_xy
        ankle = np.zeros((s_count, 2 * n, m))
        for j in range(n):
            ankle[:, 2 * j:2 * j + 2, 6 * j:6 * j + 3] = skew(lever[:, j])[:, :2, :]
            ankle[:, 2 * j:2 * j + 2, 6 * j + 3:6 * j + 5] = np.eye(2)
            if not problem.horizontal_soles:  # in-plane components in the sole frame
                tangent = np.swapaxes(problem.contact_rotation[samples, contacts[j]][..., :2], 1, 2)
                ankle[:, 2 * j:2 * j + 2, 6 * j:6 * j + 3] = tangent @ skew(lever[:, j])
                ankle[:, 2 * j:2 * j + 2, 6 * j + 3:6 * j + 6] = tangent
        rows.append(np.sqrt(self.ankle_torque_weight) * ankle)
        if n == 2:
            share = self._pressure_share(problem, samples, contacts)
            ratio = np.zeros((s_count, 1, m))
            ratio[:, 0, 2] = 1.0 - share
            ratio[:, 0, 8] = -share
            if not problem.horizontal_soles:  # normal forces f . n
                normals = problem.contact_normals[np.ix_(samples, contacts)]
                ratio[:, 0, 0:3] = (1.0 - share)[:, None] * normals[:, 0]
                ratio[:, 0, 6:9] = -share[:, None] * normals[:, 1]
            rows.append(np.sqrt(self.pressure_ratio_weight) * ratio)
        return np.concatenate(rows, axis=1)

    def _sole_hessian(self, problem, samples, contacts, base=None):
        """``P`` (S, 6 n, 6 n) of the objective over *sole-frame* wrenches (hard
        equilibrium), added in place to ``base`` (S, 6 n, 6 n) when given. In contact k's
        sole frame the lever is ``R_k^T (o_k - a_k) = -ankle_offset_k``, the same for
        every sample, so the ankle-torque part ``ankle_torque_weight sum_k J_k'J_k`` and
        ``wrench_weight I`` are shared; only the pressure-ratio term (f_z entries) changes
        with the sample's share ``s``."""
        n = contacts.size
        m = 6 * n
        J = np.zeros((2 * n, m))
        for j, k in enumerate(contacts):
            J[2 * j:2 * j + 2, 6 * j:6 * j + 3] = skew(-problem.ankle_offset[k])[:2, :]
            J[2 * j:2 * j + 2, 6 * j + 3:6 * j + 5] = np.eye(2)
        shared = self.ankle_torque_weight * (J.T @ J) + self.wrench_weight * np.eye(m)
        if base is None:
            P = np.repeat(shared[None], samples.size, axis=0)
        else:
            P = base
            P += shared
        if n == 2:
            share = self._pressure_share(problem, samples, contacts)
            w = self.pressure_ratio_weight
            P[:, 2, 2] += w * (1.0 - share) ** 2
            P[:, 8, 8] += w * share ** 2
            P[:, 2, 8] -= w * share * (1.0 - share)
            P[:, 8, 2] -= w * share * (1.0 - share)
        return P

    def _objective(self, problem, samples, contacts):
        m = 6 * contacts.size
        U = self._cost_rows(problem, samples, contacts)
        C = np.concatenate([U, np.broadcast_to(np.sqrt(self.wrench_weight) * np.eye(m),
                                               (samples.size, m, m))], axis=1)
        d = np.zeros(C.shape[:2])
        if self.net_wrench_weight is not None:
            A, b = equilibrium_rows(problem, samples, contacts)
            root = np.sqrt(self.net_wrench_weight)
            C = np.concatenate([C, root * A], axis=1)
            d = np.concatenate([d, root * b], axis=1)
        return C, d

    def _sole_frame_free(self, problem, n_contacts):
        """The sole-frame kernel on the ``batched`` backend with horizontal soles: the
        wrenches of contacts 2..n free (hard equilibrium) or all of them (soft mode)."""
        if self._backend.kind != "batched" or not problem.horizontal_soles:
            return None
        return 6 * (n_contacts - 1) if self.net_wrench_weight is None else 6 * n_contacts

    def _sole_net_wrench_term(self, problem, samples, contacts):
        """The soft term ``w ||A_s x - b||^2 / 2`` over sole-frame wrenches, as its
        Hessian ``w A_s'A_s`` (S, 6 n, 6 n) and linear term ``-w A_s'b`` (S, 6 n) [N, N m]
        (the constant ``w ||b||^2 / 2`` dropped); ``A_s`` the equilibrium rows acting on
        sole-frame wrenches (:func:`grfdist.qp.sole_frame.sole_equilibrium_matrix`)."""
        A_s, b = sole_equilibrium_matrix(problem, samples, contacts)
        root = np.sqrt(self.net_wrench_weight)
        A_s *= root
        return np.swapaxes(A_s, 1, 2) @ A_s, -root * rmatvec(A_s, b)

    def _solve_chunk(self, problem, contacts, samples=None):
        """On the ``batched`` backend with horizontal soles: the sole-frame kernel
        (:mod:`grfdist.qp.sole_frame`; the cone rows are shared in the sole frame) with
        the sole-frame Hessian of :meth:`_sole_hessian`, and either the equilibrium taken
        out by its closed-form null space (hard) or the soft term of
        :meth:`_sole_net_wrench_term` added to the objective; otherwise, and for the
        samples it leaves, the generic path."""
        if self._sole_frame_free(problem, contacts.size) is None:
            return super()._solve_chunk(problem, contacts, samples)
        samples = np.arange(problem.n_samples) if samples is None else samples
        G, h = sole_inequalities(problem, contacts, cop_margin=self.cop_margin,
                                 min_normal_force=self.min_normal_force)
        rotation = problem.contact_rotation[np.ix_(samples, contacts)]
        if self.net_wrench_weight is None:
            P = self._sole_hessian(problem, samples, contacts)
            equalities, q = sole_equilibrium_rows(problem, samples, contacts), None
            reduction = sole_equilibrium_null_space(problem, samples, contacts)
        else:
            soft_P, q = self._sole_net_wrench_term(problem, samples, contacts)
            P = self._sole_hessian(problem, samples, contacts, base=soft_P)
            equalities, reduction = None, None
        return solve_sole_frame_chunk(
            P, equalities, G, h, rotation, problem.force[samples, 2],
            lambda left: super(CopInFoot, self)._solve_chunk(problem, contacts, samples[left]),
            q=q, reduction=reduction)

    def _equalities(self, problem, samples, contacts):
        if self.net_wrench_weight is None:
            return equilibrium_rows(problem, samples, contacts)
        m = 6 * contacts.size
        return np.zeros((samples.size, 0, m)), np.zeros((samples.size, 0))

    def _solve(self, problem):
        used = problem.support.any(axis=0)
        narrow = used & (np.minimum(problem.half_length, problem.half_width) <= self.cop_margin)
        if narrow.any():
            k = int(np.argmax(narrow))
            raise StrategyError(f"cop_margin {self.cop_margin:g} m leaves no sole of contact "
                                f"{problem.names[k]!r} (half sizes {problem.half_length[k]:g} x "
                                f"{problem.half_width[k]:g} m); it must be below the smaller half size")
        out = super()._solve(problem)
        if self.net_wrench_weight is not None:
            force_error, moment_error = self._net_wrench_errors(problem, out)
            load = np.abs(problem.force[:, 2])
            force_tol = 1e-6 * load if self.net_force_tolerance is None else self.net_force_tolerance
            moment_tol = 1e-6 * load if self.net_moment_tolerance is None else self.net_moment_tolerance
            unmet = (force_error > force_tol) | (moment_error > moment_tol)
            out.status[unmet & (out.status == Status.OK)] = Status.INADMISSIBLE
            out.extras["net_force_error"] = force_error
            out.extras["net_moment_error"] = moment_error
        return out

    def _net_wrench_errors(self, problem, out):
        """(T,) norms of the equilibrium residual's force [N] and of its moment about the
        CoM (or the mean supporting sole centre) [N m], from the independent residual
        (:func:`grfdist.equilibrium.centroidal_residual`)."""
        residual = centroidal_residual(problem, Solution(
            self.name, out.forces, out.cops, out.moments, out.status))
        return np.linalg.norm(residual[:, :3], axis=1), np.linalg.norm(residual[:, 3:], axis=1)

    def _inequalities(self, problem, samples, contacts):
        return contact_inequalities(problem, samples, contacts, cop_margin=self.cop_margin,
                                    min_normal_force=self.min_normal_force)
