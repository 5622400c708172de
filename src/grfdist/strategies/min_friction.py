"""Minimum friction demand: minimise the largest friction coefficient any foot needs.

Per sample, over the centre wrenches ``w_k = (f_k, tau_k)`` of the supporting contacts:

    minimise   max_k mu_k,   mu_k = ||(f_x,k, f_y,k)|| / f_z,k        (eq. 16)
    subject to equilibrium, CoP inside each sole (|tau_x| <= Y f_z, |tau_y| <= X f_z in
               the sole frame), f_z,k >= min_normal_force [N]; tau_z is free.

Exact solution in two steps:

1. Lower bound. Since ``sum_k f_k = F`` and ``sum_k f_z,k = F_z``, any split has
   ``||F_t|| <= sum_k ||f_t,k|| <= max_k mu_k F_z`` (mediant inequality), so
   ``max_k mu_k >= mu_F = ||F_t|| / F_z``, with equality only if every ``f_k`` is
   parallel to ``F``. Step 1 therefore solves the QP over parallel splits (``f_k``
   along ``F``: 2 equality rows per contact, plus the component of the force
   equation along F and the three moment equations) with the CoP rows; when it is
   feasible its answer is optimal with ``max_k mu_k = mu_F``. On coplanar horizontal
   feet with the ZMP in the support area this is the seed paper's rule
   (``zielinska_trojnacki``), hence the same max mu.
2. Otherwise (two or more feet): bisection on ``mu`` in ``[mu_F, mu_hi]`` with the
   second-order-cone feasibility problem ``||f_t,k|| <= mu f_z,k`` (exact circular
   cones) plus the CoP rows and equilibrium, to ``bisection_tol`` (absolute, on mu;
   the answer is the least-norm split at the feasible end, or, should that last solve
   fail, the split the bisection found feasible there, so the answer always meets the
   constraints and its max mu is never below the optimum); ``mu_hi`` is the
   friction demand of the CoP-only problem's answer (at most :data:`MU_CAP`; a sample
   needing more gets status ``fallback``). If even that problem is
   infeasible (ZMP outside the support area) the sample is ``infeasible`` and keeps
   step 1's least-violation parallel split.

Many splits reach the optimum; the answer is the one of least weighted norm
``force_weight ||f||^2 + moment_weight ||tau||^2`` (a tie-break that makes it unique).

Unloaded contacts: an optimum often leaves a foot without load, which a solver returns
as ``f_z`` of rounding size (~1e-9 N) with a tangential force of rounding size, whose
ratio (16) is noise or inf. Before (16) and admissibility are evaluated, every
supporting contact with ``f_z <= unloaded_share F_z`` (default 1e-9; with two or more
feet down) hands its centre wrench to the sample's most loaded contact j,
``f_j += f_k``, ``tau_j += tau_k + (o_k - o_j) x f_k``, and carries exactly zero. The
sums of forces and moments are unchanged, so equilibrium still holds; the receiving
foot changes by ~1e-9 of the load. This is done on the split itself, not only in the
mu computation, so that eq. (16) of the returned forces (as any metric computes it)
equals the reported mu. ``extras["unloaded"]`` (T, N) marks those contacts.

The achieved ``max_k mu_k`` is ``extras["mu"]`` (T,): eq. (16) of the returned split
where it meets the constraints; ``inf`` on ``infeasible`` samples (no split keeps the
CoPs in the soles, whatever mu) and NaN on ``fallback`` samples (the split kept does
not meet the constraints, so its ratio would understate the optimum).
``extras["mu_bound"]`` is ``mu_F``. A single supporting foot takes the demand itself
(no solver). Status ``inadmissible`` where the optimum exceeds a foot's friction
coefficient (the strategy minimises friction, it does not bound it).

Contact frames: the cones and eq. (16) are taken in each sole's frame (the conic step
works on sole-frame wrenches, ``x_s = blockdiag(R^T) x``, where the cone is
``||(f_x, f_y)_s|| <= mu f_z,s``, on samples with a tilted sole; on horizontal soles
the world-frame cones are the same). The mediant bound of step 1 holds only when every
supporting sole is horizontal; a sample with a tilted supporting sole goes to step 2
with ``mu_F`` replaced by 0 as the lower end (``extras["mu_bound"]`` is then 0).

``solver`` picks the QP backend of step 1 (:mod:`grfdist.qp.backends`); on the
``batched`` backend step 1 is solved in sole-frame variables (:mod:`grfdist.qp.sole_frame`),
and the samples that kernel leaves take the generic batched path. The conic
step always runs through a parametrised cvxpy problem (built once per contact
count), with the conic solver named by ``solver="cvxpy:clarabel"`` /
``"cvxpy:scs"`` and Clarabel otherwise; its answer is projected back onto the
equilibrium equations so they hold to rounding.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..rotations import tilted
from ..qp.sole_frame import to_sole_columns, to_world_wrenches
from ..sole import admissibility, friction_demand, normal_force, sole_normals
from ..qp import DEFAULT_SOLVER, ContactQP, wrench_solution
from ..qp.contact_qp import equilibrium_rows
from ..registry import register
from ..solution import Status
from ..strategy import SolvedArrays, StrategyError
from ..qp.sole_frame import solve_sole_frame_chunk, to_sole_columns
from ..wrench_cone import contact_inequalities, sole_inequalities
from .min_norm import weighted_norm_rows

#: largest friction coefficient the bisection of step 2 searches up to
MU_CAP = 100.0

#: conic solvers of step 2 and their tolerances (scaled units; second-order cones do
#: not reach the QP path's 1e-12)
CONIC_SETTINGS = {
    "clarabel": {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9},
    "scs": {"eps_abs": 1e-9, "eps_rel": 1e-9, "max_iters": 200000},
}


def _orthonormal_complement(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors (S, 3) completing the unit vectors ``u`` (S, 3) to a basis."""
    helper = np.where((np.abs(u[:, 2]) < 0.9)[:, None], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    e1 = np.cross(u, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(u, e1)


def parallel_split_rows(problem, samples, contacts):
    """Equalities (S, 4 + 2 n, 6 n) of splits with every ``f_k`` parallel to ``F``: the
    force equation along ``F``, the three moment equations and ``e_i . f_k = 0`` for two
    unit vectors ``e_i`` orthogonal to ``F``."""
    A_eq, b_eq = equilibrium_rows(problem, samples, contacts)
    force = problem.force[samples]
    unit = force / np.linalg.norm(force, axis=1, keepdims=True)
    e1, e2 = _orthonormal_complement(unit)
    n = contacts.size
    A = np.zeros((samples.size, 4 + 2 * n, 6 * n))
    b = np.zeros((samples.size, 4 + 2 * n))
    A[:, 0] = np.einsum("si,sim->sm", unit, A_eq[:, 0:3])
    b[:, 0] = np.einsum("si,si->s", unit, b_eq[:, 0:3])
    A[:, 1:4], b[:, 1:4] = A_eq[:, 3:6], b_eq[:, 3:6]
    for j in range(n):
        A[:, 4 + 2 * j, 6 * j:6 * j + 3] = e1
        A[:, 5 + 2 * j, 6 * j:6 * j + 3] = e2
    return A, b


def parallel_split_null_space(problem, samples, contacts):
    """The parallel splits of :func:`parallel_split_rows` over *sole-frame* wrenches as
    ``x = x0 + Z z``: ``f_k = alpha_k u`` (``u = F / |F|``), ``z`` holds ``alpha_k`` and
    the sole-frame moment ``tau_k'`` of contacts 2..n, and contact 1 takes the rest,
    ``alpha_1 = |F| - sum_k alpha_k``, ``tau_1 = M_O - o_1 x F - sum_k ((o_k - o_1) x
    alpha_k u + R_k tau_k')``. In contact 1's sole frame (``R_1k = R_1^T R_k``):

        x0 = (R_1^T F, R_1^T (M_O - o_1 x F), 0, ...),
        column alpha_k: f_1' = -R_1^T u, tau_1' = -R_1^T ((o_k - o_1) x u), f_k' = R_k^T u,
        columns tau_k': tau_1' = -R_1k tau_k', tau_k' = tau_k'.

    Returns ``x0`` (S, 6 n) [N, N m] and ``Z`` (S, 6 n, 4 (n - 1))."""
    o = problem.contact_positions[np.ix_(samples, contacts)]
    yaw = problem.contact_yaw[np.ix_(samples, contacts)]
    force, moment = problem.force[samples], problem.moment[samples]
    unit = force / np.linalg.norm(force, axis=1, keepdims=True)
    n = contacts.size
    turn = lambda angle, v: np.stack([np.cos(angle) * v[:, 0] + np.sin(angle) * v[:, 1],
                                      -np.sin(angle) * v[:, 0] + np.cos(angle) * v[:, 1],
                                      v[:, 2]], axis=1)  # Rz(angle)^T v
    x0 = np.zeros((samples.size, 6 * n))
    x0[:, 0:3] = turn(yaw[:, 0], force)
    x0[:, 3:6] = turn(yaw[:, 0], moment - np.cross(o[:, 0], force))
    Z = np.zeros((samples.size, 6 * n, 4 * (n - 1)))
    for j in range(1, n):
        col = 4 * (j - 1)
        Z[:, 0:3, col] = -turn(yaw[:, 0], unit)
        Z[:, 3:6, col] = -turn(yaw[:, 0], np.cross(o[:, j] - o[:, 0], unit))
        Z[:, 6 * j:6 * j + 3, col] = turn(yaw[:, j], unit)
        c, s = np.cos(yaw[:, j] - yaw[:, 0]), np.sin(yaw[:, j] - yaw[:, 0])
        Z[:, 3, col + 1], Z[:, 3, col + 2] = -c, s  # -R_1k
        Z[:, 4, col + 1], Z[:, 4, col + 2] = -s, -c
        Z[:, 5, col + 3] = -1.0
        Z[:, 6 * j + 3:6 * j + 6, col + 1:col + 4] = np.eye(3)
    return x0, Z


def unload_light_contacts(problem, wrenches: np.ndarray, share: float) -> np.ndarray:
    """Move the centre wrench of every supporting contact with ``f_z <= share F_z`` onto
    the sample's most loaded contact ``j`` (in place): ``f_j += f_k``,
    ``tau_j += tau_k + (o_k - o_j) x f_k``, then ``w_k = 0``. The sums of forces and of
    moments about any point are unchanged. Returns the (T, N) mask of unloaded contacts."""
    fz = normal_force(wrenches[..., :3], sole_normals(problem))
    light = problem.support & (fz <= share * problem.force[:, 2:3])
    light &= problem.n_support[:, None] >= 2
    heavy = np.argmax(np.where(problem.support, fz, -np.inf), axis=1)  # (T,)
    light[np.arange(fz.shape[0]), heavy] = False
    rows = np.arange(fz.shape[0])
    for k in range(wrenches.shape[1]):
        t = rows[light[:, k]]
        if t.size == 0:
            continue
        j = heavy[t]
        moved = wrenches[t, k]
        lever = problem.contact_positions[t, k] - problem.contact_positions[t, j]
        wrenches[t, j, :3] += moved[:, :3]
        wrenches[t, j, 3:] += moved[:, 3:] + np.cross(lever, moved[:, :3])
        wrenches[t, k] = 0.0
    return light


@register
class MinFriction(ContactQP):
    name = "min_friction"
    summary = "Least max friction demand (eq. 16) under equilibrium and CoP in the soles (exact)"

    def __init__(self, *, force_weight: float = 1.0, moment_weight: float = 100.0,
                 min_normal_force: float = 0.0, bisection_tol: float = 1e-7,
                 unloaded_share: float = 1e-9, solver: str = DEFAULT_SOLVER):
        if not (force_weight > 0 and moment_weight > 0):
            raise StrategyError(f"min_friction weights must be positive, got force_weight="
                                f"{force_weight}, moment_weight={moment_weight}")
        if not min_normal_force >= 0:
            raise StrategyError(f"min_normal_force must be >= 0 N, got {min_normal_force}")
        if not bisection_tol > 0:
            raise StrategyError(f"bisection_tol must be positive, got {bisection_tol}")
        if not 0 <= unloaded_share < 1:
            raise StrategyError(f"min_friction unloaded_share must be in [0, 1), got {unloaded_share}")
        self.force_weight = float(force_weight)
        self.moment_weight = float(moment_weight)
        self.min_normal_force = float(min_normal_force)
        self.bisection_tol = float(bisection_tol)
        self.unloaded_share = float(unloaded_share)
        self._set_solver(solver)
        self._conic: dict[int, _ConicFriction] = {}

    # step 1: the QP over parallel splits
    def _objective(self, problem, samples, contacts):
        return weighted_norm_rows(samples, contacts.size, self.force_weight, self.moment_weight)

    def _equalities(self, problem, samples, contacts):
        return parallel_split_rows(problem, samples, contacts)

    def _inequalities(self, problem, samples, contacts):
        return contact_inequalities(problem, samples, contacts, blocks=("cop",),
                                    min_normal_force=self.min_normal_force)

    def _sole_frame_free(self, problem, n_contacts):
        """Step 1 by the sole-frame kernel on the ``batched`` backend and horizontal soles:
        the load ``alpha_k`` and the moment of contacts 2..n are free."""
        on_kernel = self._backend.kind == "batched" and problem.horizontal_soles
        return 4 * (n_contacts - 1) if on_kernel else None

    def _solve_chunk(self, problem, contacts, samples=None):
        """Step 1 on the ``batched`` backend: the sole-frame kernel (the weights are the
        same for the components of a force and of a moment, the CoP rows are shared in
        the sole frame; :mod:`grfdist.qp.sole_frame`) with the parallel splits in closed
        form (:func:`parallel_split_null_space`); the samples it leaves, and problems with
        tilted soles, take the generic path."""
        if self._sole_frame_free(problem, contacts.size) is None:
            return super()._solve_chunk(problem, contacts, samples)
        samples = np.arange(problem.n_samples) if samples is None else samples
        frames = problem.contact_rotation[np.ix_(samples, contacts)]
        G, h = sole_inequalities(problem, contacts, blocks=("cop",),
                                 min_normal_force=self.min_normal_force)
        weights = np.tile([self.force_weight] * 3 + [self.moment_weight] * 3, contacts.size)

        def rows(i):  # the parallel-split rows of sample i on sole-frame wrenches
            A, b = parallel_split_rows(problem, samples[i:i + 1], contacts)
            return to_sole_columns(A, frames[i:i + 1])[0], b[0]

        return solve_sole_frame_chunk(
            weights, rows, G, h, frames, problem.force[samples, 2],
            lambda left: super(MinFriction, self)._solve_chunk(problem, contacts, samples[left]),
            reduction=parallel_split_null_space(problem, samples, contacts))

    def _solve(self, problem) -> SolvedArrays:
        wrenches, status, violation, per_sample = self._solve_wrenches(problem)
        on_tilt = self._tilted_samples(problem)
        retry = np.flatnonzero(((status != Status.OK) | on_tilt) & (problem.n_support >= 2))
        for t in retry:
            answer, cop_feasible = self._conic_step(problem, t)
            if answer is not None:
                wrenches[t], status[t], violation[t] = answer, Status.OK, 0.0
            elif cop_feasible or status[t] != Status.INFEASIBLE:
                status[t] = Status.FALLBACK  # conic solver failure: step 1's answer kept
        unloaded = unload_light_contacts(problem, wrenches, self.unloaded_share)
        out = wrench_solution(problem, wrenches, status, {"violation": violation})
        mu = np.where(problem.support, friction_demand(out.forces, sole_normals(problem)),
                      0.0).max(axis=1)
        mu[status == Status.INFEASIBLE] = np.inf  # no split keeps the CoPs in the soles
        mu[status == Status.FALLBACK] = np.nan  # the split kept does not meet the constraints
        force = problem.force
        bound = np.where(on_tilt, 0.0, np.hypot(force[:, 0], force[:, 1]) / force[:, 2])
        too_slippery = ~admissibility(problem, out.forces, out.cops).friction.all(axis=1)
        out.status[too_slippery & (out.status == Status.OK)] = Status.INADMISSIBLE
        return out._replace(extras={"mu": mu, "mu_bound": bound, "violation": violation,
                                    "per_sample": per_sample, "unloaded": unloaded})

    @staticmethod
    def _tilted_samples(problem) -> np.ndarray:
        """(T,) True where a supporting sole is tilted (the mediant bound does not hold)."""
        if problem.horizontal_soles:
            return np.zeros(problem.n_samples, dtype=bool)
        return (tilted(problem.contact_rotation) & problem.support).any(axis=1)

    # step 2: bisection with the exact friction cones
    def _conic_step(self, problem, t: int):
        """``(wrenches, cop_feasible)``: centre wrenches (N, 6) of sample ``t`` at the least
        max mu (the least-norm split at the bisection's feasible end ``hi``; if that last
        solve fails, the feasible split the bisection found at ``hi``), or None when the CoP
        constraints alone are infeasible (``cop_feasible`` False) or the conic solver fails."""
        samples = np.array([t])
        contacts = np.flatnonzero(problem.support[t])
        scale = problem.force[t, 2]
        A, b = equilibrium_rows(problem, samples, contacts)
        G, h = self._inequalities(problem, samples, contacts)
        on_tilt = not problem.horizontal_soles and tilted(problem.contact_rotation[t, contacts]).any()
        if on_tilt:  # sole-frame variables (on horizontal soles the cones are those of the world)
            frames = problem.contact_rotation[np.ix_(samples, contacts)]  # (1, n, 3, 3)
            A, G = to_sole_columns(A, frames), to_sole_columns(G, frames)
        conic = self._conic.get(contacts.size)
        if conic is None:
            conic = self._conic[contacts.size] = _ConicFriction(
                contacts.size, A.shape[1], G.shape[1], self._conic_solver(),
                weighted_norm_rows(samples, contacts.size, self.force_weight,
                                   self.moment_weight)[0][0])
        conic.set_data(A[0], b[0] / scale, G[0], h[0] / scale)
        x = conic.least_norm(mu=None)
        if x is None:
            return None, not conic.infeasible
        lo = 0.0 if on_tilt else float(np.hypot(*problem.force[t, :2]) / scale)
        hi = float(friction_demand(x.reshape(-1, 6)[:, :3]).max())
        if not hi <= MU_CAP:  # a nearly unloaded foot with a tangential force (or inf)
            hi = MU_CAP
            x = conic.feasible(hi)
            if x is None:
                return None, True
        feasible_x = x  # a split meeting every constraint with max mu <= hi
        while hi - lo > self.bisection_tol:
            mid = 0.5 * (lo + hi)
            x = conic.feasible(mid)
            if x is not None:
                hi, feasible_x = mid, x
            else:
                lo = mid
        x = conic.least_norm(mu=hi)
        if x is None:  # keep the bisection's feasible split rather than step 1's answer
            x = feasible_x
        out = np.zeros((problem.n_contacts, 6))
        x = conic.project(x)
        if on_tilt:
            x = to_world_wrenches(x[None, :], frames)[0]
        out[contacts] = x.reshape(-1, 6) * scale
        return out, True

    def _conic_solver(self) -> str:
        name = self._backend.name
        return name if self._backend.kind == "cvxpy" and name in CONIC_SETTINGS else "clarabel"


class _ConicFriction:
    """Parametrised cvxpy problems of one contact count (scaled units): friction-cone
    feasibility at a given ``mu``, and least weighted norm with or without the cones."""

    def __init__(self, n: int, n_eq: int, n_ineq: int, solver: str, weights: np.ndarray):
        import cvxpy as cp

        self.cp = cp
        self.solver = solver.upper()
        self.settings = CONIC_SETTINGS[solver]
        self.A = cp.Parameter((n_eq, 6 * n))
        self.b = cp.Parameter(n_eq)
        self.G = cp.Parameter((n_ineq, 6 * n))
        self.h = cp.Parameter(n_ineq)
        self.mu = cp.Parameter(nonneg=True)
        self.x = x = cp.Variable(6 * n)
        base = [self.A @ x == self.b, self.G @ x <= self.h]
        cones = [cp.norm(x[6 * j:6 * j + 2]) <= self.mu * x[6 * j + 2] for j in range(n)]
        norm = cp.Minimize(cp.sum_squares(weights @ x))
        self._feasibility = cp.Problem(cp.Minimize(0), base + cones)
        self._least = cp.Problem(norm, base + cones)
        self._least_free = cp.Problem(norm, base)

    def set_data(self, A, b, G, h):
        self.A.value, self.b.value, self.G.value, self.h.value = A, b, G, h
        self._a, self._b = A, b

    def _run(self, problem) -> bool:
        """Solve; True only for status ``optimal`` (an inaccurate answer counts as not
        feasible, which keeps the bisection's upper end feasible)."""
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # the status says it all
                problem.solve(solver=self.solver, **self.settings)
        except self.cp.error.SolverError:
            self.infeasible = False
            return False
        self.infeasible = problem.status == self.cp.INFEASIBLE
        return problem.status == self.cp.OPTIMAL

    def feasible(self, mu: float):
        """A split (scaled) meeting every constraint with the cones of ``mu``, or None."""
        self.mu.value = mu
        return self.x.value.copy() if self._run(self._feasibility) else None

    def least_norm(self, mu: float | None):
        if mu is None:
            return self.x.value.copy() if self._run(self._least_free) else None
        self.mu.value = mu
        return self.x.value.copy() if self._run(self._least) else None

    def project(self, x: np.ndarray) -> np.ndarray:
        """``x`` moved onto ``A x = b`` by the least-squares correction."""
        a = self._a
        return x - a.T @ np.linalg.solve(a @ a.T, a @ x - self._b)
