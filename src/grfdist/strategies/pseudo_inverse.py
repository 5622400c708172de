"""Minimum-norm split of the equilibrium equations, no inequality constraints: the
weighted minimum-norm wrenches at the sole centres,

    minimise sum_k w_f ||f_k||^2 + w_tau ||tau_k||^2  subject to equilibrium,

in closed form (the KKT derivation is in :mod:`grfdist.least_norm`). Any number of
contacts. Weights: ``force_weight`` [1/N^2], ``moment_weight`` [1/(N m)^2]; the default
ratio 100 makes 1 N cost as much as 0.1 N m (a sole-sized lever). The split does not
depend on the contact frames (the weights are rotation invariant); the centre wrench is
then expressed as a CoP on the sole plus a free moment along the sole normal. Status
``inadmissible`` where the split pulls, leaves a sole, or exceeds friction.
"""

from __future__ import annotations

import numpy as np

from ..sole import cop_from_centre_wrench, sole_normals
from .closed_form import mark_inadmissible
from ..problem import Problem
from ..least_norm import least_norm_wrenches
from ..registry import register
from ..solution import Status
from ..strategy import SolvedArrays, Strategy, check_weights


@register
class PseudoInverse(Strategy):
    name = "pseudo_inverse"
    summary = "Weighted minimum-norm wrenches meeting equilibrium, no inequalities (closed form)"

    def __init__(self, *, force_weight: float = 1.0, moment_weight: float = 100.0):
        check_weights("pseudo_inverse", {"force_weight": force_weight, "moment_weight": moment_weight})
        self.force_weight = float(force_weight)
        self.moment_weight = float(moment_weight)

    def _solve(self, problem: Problem) -> SolvedArrays:
        forces, centre_moments = least_norm_wrenches(problem, self.force_weight, self.moment_weight)
        centres = problem.contact_positions
        cops, moments = cop_from_centre_wrench(np.array(centres), forces, centre_moments,
                                               normals=sole_normals(problem))

        status = mark_inadmissible(problem, forces, cops, np.full(problem.n_samples, Status.OK, np.int8))
        return SolvedArrays(forces, cops, moments, status)
