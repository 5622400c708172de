"""Weighted minimum-norm contact wrenches inside the contact wrench cone.

Per sample, over the centre wrenches ``w_k = (f_k, tau_k)`` of the supporting contacts
(world frame, N and N m):

    minimise   sum_k  force_weight ||f_k||^2 + moment_weight ||tau_k||^2
    subject to equilibrium  sum_k f_k = F,  sum_k (o_k x f_k + tau_k) = M_O,
               the 16-row contact wrench cone of each sole (inner friction pyramid
               mu / sqrt(2), :mod:`grfdist.wrench_cone`),
               f_z,k >= min_normal_force [N].

Weights: ``force_weight`` [1/N^2], ``moment_weight`` [1/(N m)^2] (the defaults match
``pseudo_inverse``, which is this QP without inequalities). ``solver`` picks the backend
(:mod:`grfdist.qp.backends`). Statuses and fallbacks: :mod:`grfdist.qp.contact_qp`.
The weights are the same for the three components of a force and of a moment, so with
the ``batched`` backend the QP is solved over sole-frame wrenches, where the cone rows
do not change from sample to sample (:mod:`grfdist.qp.sole_frame`); the samples it
cannot accept take the generic batched path. The kernel takes the six equilibrium rows
out by their closed-form null space with two feet down (as many free variables as
equations), and by ``P^-1`` with three or more (a 6 x 6 system per sample instead of one
of 6 n - 6).
"""

from __future__ import annotations

import numpy as np

from ..qp import DEFAULT_SOLVER, ContactQP
from ..qp.contact_qp import equilibrium_rows
from ..qp.sole_frame import (sole_equilibrium_null_space, sole_equilibrium_rows, solve_sole_frame_chunk,
                             to_sole_columns)
from ..registry import register
from ..strategy import StrategyError, check_weights
from ..wrench_cone import contact_inequalities, sole_inequalities


def weighted_norm_rows(samples: np.ndarray, n_contacts: int, force_weight: float,
                       moment_weight: float):
    """``C`` (S, 6 n, 6 n) and ``d = 0`` of ``1/2 ||C x||^2 = 1/2 sum_k (w_f ||f_k||^2 +
    w_tau ||tau_k||^2)``."""
    diag = np.tile(np.sqrt(np.r_[[force_weight] * 3, [moment_weight] * 3]), n_contacts)
    C = np.broadcast_to(np.diag(diag), (samples.size, diag.size, diag.size))
    return C, np.zeros((samples.size, diag.size))


@register
class MinNorm(ContactQP):
    name = "min_norm"
    summary = "Weighted minimum-norm wrenches under equilibrium and the contact wrench cone (QP)"

    def __init__(self, *, force_weight: float = 1.0, moment_weight: float = 100.0,
                 min_normal_force: float = 0.0, solver: str = DEFAULT_SOLVER):
        check_weights("min_norm", {"force_weight": force_weight, "moment_weight": moment_weight})
        if not min_normal_force >= 0:
            raise StrategyError(f"min_normal_force must be >= 0 N, got {min_normal_force}")
        self.force_weight = float(force_weight)
        self.moment_weight = float(moment_weight)
        self.min_normal_force = float(min_normal_force)
        self._set_solver(solver)

    def _objective(self, problem, samples, contacts):
        return weighted_norm_rows(samples, contacts.size, self.force_weight, self.moment_weight)

    def _inequalities(self, problem, samples, contacts):
        return contact_inequalities(problem, samples, contacts,
                                    min_normal_force=self.min_normal_force)

    def _sole_frame_free(self, problem, n_contacts):
        """The ``batched`` backend solves by the sole-frame kernel: the wrenches of
        contacts 2..n are free."""
        return 6 * (n_contacts - 1) if self._backend.kind == "batched" else None

    def _solve_chunk(self, problem, contacts, samples=None):
        if self._sole_frame_free(problem, contacts.size) is None:
            return super()._solve_chunk(problem, contacts, samples)
        samples = np.arange(problem.n_samples) if samples is None else samples
        G, h = sole_inequalities(problem, contacts, min_normal_force=self.min_normal_force)
        weights = np.tile([self.force_weight] * 3 + [self.moment_weight] * 3, contacts.size)
        rotation = problem.contact_rotation[np.ix_(samples, contacts)]
        if contacts.size > 2:  # fewer equilibrium rows than free variables
            A, b = equilibrium_rows(problem, samples, contacts)
            equalities, route = (to_sole_columns(A, rotation), b), {"P_inv": 1.0 / weights}
        else:
            equalities = sole_equilibrium_rows(problem, samples, contacts)
            route = {"reduction": sole_equilibrium_null_space(problem, samples, contacts)}
        return solve_sole_frame_chunk(
            weights, equalities, G, h, rotation, problem.force[samples, 2],
            lambda left: super(MinNorm, self)._solve_chunk(problem, contacts, samples[left]),
            **route)
