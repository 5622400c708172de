"""Minimum friction demand: the least friction coefficient a sample needs, on the exact
model of a rectangular sole.

A sole's wrench is the sum of four corner forces, each in its Coulomb cone
``||g_t|| <= mu g_n`` (:mod:`grfdist.corner_cones`, DESIGN section 7). That set bounds the
CoP (inside the sole) and the yaw moment by itself. Per sample:

    mu* = least mu such that the demand (F, M) is a sum of the supporting contacts'
          corner-cone wrenches, with sum_j g_n,kj >= min_normal_force per contact.

Algorithm. Samples whose supporting soles are all horizontal: the Clarabel path, a
bisection on mu with block-diagonal Clarabel problems (each block its own mu, so a
sample's answer does not depend on the others) from the mediant bound ``|F_t| / F_z``
(the answer where the demand is feasible there), the upper end starting at
``max(1, 2 |F_t| / F_z)`` and doubling until feasible (up to :data:`MU_CAP`), stopping
when ``hi - lo <= bisection_tol``. Samples with a tilted supporting sole (lower bound
0): the compiled path (:mod:`grfdist.kernels.corner_friction`), in trajectory order per
support pattern. First Newton's method on the active set of the previous sample's answer
(which corners are unloaded, which lie on their cone's boundary;
:mod:`grfdist.kernels.corner_polish`), accepted only where its KKT test passes; else a
compiled interior-point solver of the corner-cone program inside a safeguarded Newton
root-finder on its signed slack ``sigma(mu)`` (the least common relaxation of every
row; ``sigma <= 0`` exactly where the demand fits the cones of ``mu``,
``sigma' = -sum_c z_c0 g_n,c`` from the cone multipliers). Samples neither solves take
the Clarabel path. ``extras["path"]`` (T,) int8: 0 Clarabel
(:data:`grfdist.corner_cones.PATH_CLARABEL`; also ``extras["clarabel"]``), 1 Newton for
both the least mu and the split, 2 an interior-point solve for either.

Unique answer: a Newton-path answer, and the interior-point root-finder's once its step
is below 1e-8, is the solution of the active set's square system where that passes the
KKT test (else the root-finder's last Newton point, ~1e-9); the Clarabel bisection runs
to ``bisection_tol``; near its end the slack is of the
size of the solver's accuracy, so ``extras["mu"]`` is the root of the slack extrapolated
from two points 1e-6 and 2e-6 below the bisection's feasible end (the slack is linear
and far above rounding there): a continuous function of the sample's data, the same
alone, in any batch and in any world frame (to ~1e-9). The split is the one of least
weighted norm ``force_weight ||f_k||^2 + moment_weight ||tau_k||^2`` of the contact
wrenches about their own sole centres, plus ``RIDGE`` (1e-8, relative to the largest
weight) times ``||g||^2`` of the corner forces [N^2, scaled], with every corner in the
cone of ``mu + MU_MARGIN`` (2e-5; ``extras["split_mu"]``): at ``mu`` itself the set is
often a single point, which an interior-point solver finds only to the square root of
its tolerance, so a split chosen there would move with rounding. The compiled split is
kept only where its interior-point solve reached its tolerance (else Clarabel's
least-norm solve at the same cone); only where no solver solves that cone does the
margin widen tenfold, up to three times (``split_mu - mu`` then 2e-4, 2e-3 or 2e-2).
The wrenches about the
sole centres and the scaling by ``F_z`` and the largest sole size make the choice
independent of the world frame.

Single support runs the same test: the wrench is fixed, and mu* is the least mu for
which it fits one sole's four corner cones (the friction of the force and of the yaw
moment together), which is at least eq. (16) of the force.

Loaded contacts: ``extras["mu"]`` is the bisection's value, never a ratio of forces; a
contact the optimum leaves with ``f_n <= unloaded_share F_z`` (with two or more
contacts down) hands its wrench to the most loaded contact and carries exactly zero
(``extras["unloaded"]`` (T, N)); the sums of forces and moments are unchanged.
``extras["mu_bound"]`` is the lower end the bisection started from; where the demand is
feasible there, it is the answer (the mediant bound attained, or a demand met by normal
forces alone).

Statuses: ``infeasible`` where no split exists even at ``MU_CAP`` (ZMP outside the
support area; ``mu`` inf, the split is the least-violation parallel split of the QP
over parallel splits with the CoP rows, :func:`parallel_split_rows`), ``inadmissible``
where mu* (or the split's cone) exceeds a supporting contact's friction coefficient (the strategy minimises
friction, it does not bound it), ``ok`` otherwise.

``solver`` names the QP backend of the infeasible samples' least-violation split; the
conic problems always use Clarabel's own interface.
"""

from __future__ import annotations

import numpy as np

from ..rotations import tilted
from ..sole import normal_force, sole_normals
from ..qp import DEFAULT_SOLVER, ContactQP, support_groups, wrench_solution
from ..qp.contact_qp import equilibrium_rows
from ..registry import register
from ..solution import Status
from ..strategy import SolvedArrays, StrategyError, check_weights
from ..qp.sole_frame import solve_sole_frame_chunk, to_sole_columns
from ..wrench_cone import contact_inequalities, sole_inequalities
from .min_norm import weighted_norm_rows

#: largest friction coefficient the bisection searches up to
MU_CAP = 100.0

#: added to the least mu for the cones of the returned split (its tie-break set)
MU_MARGIN = 2e-5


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
    summary = "Least friction coefficient on the exact sole model: four Coulomb cones at each sole's corners"

    def __init__(self, *, force_weight: float = 1.0, moment_weight: float = 100.0,
                 min_normal_force: float = 0.0, bisection_tol: float = 1e-7,
                 unloaded_share: float = 1e-9, solver: str = DEFAULT_SOLVER):
        check_weights("min_friction", {"force_weight": force_weight, "moment_weight": moment_weight})
        if not min_normal_force >= 0:
            raise StrategyError(f"min_normal_force must be >= 0 N, got {min_normal_force}")
        if not 0 < bisection_tol <= 0.01:
            raise StrategyError(f"min_friction bisection_tol is a tolerance on the friction "
                                f"coefficient in (0, 0.01], got {bisection_tol}")
        if not 0 <= unloaded_share < 1:
            raise StrategyError(f"min_friction unloaded_share must be in [0, 1), got {unloaded_share}")
        self.force_weight = float(force_weight)
        self.moment_weight = float(moment_weight)
        self.min_normal_force = float(min_normal_force)
        self.bisection_tol = float(bisection_tol)
        self.unloaded_share = float(unloaded_share)
        self._set_solver(solver)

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
        from ..corner_cones import (PATH_CLARABEL, LeastFriction, corner_points, least_friction,
                                    least_friction_compiled)

        T, N = problem.n_samples, problem.n_contacts
        wrenches = np.zeros((T, N, 6))
        status = np.full(T, Status.OK, dtype=np.int8)
        mu = np.full(T, np.inf)
        split_mu = np.full(T, np.inf)
        path = np.zeros(T, np.int8)  # PATH_CLARABEL unless the compiled solver found it
        force = problem.force
        on_tilt = self._tilted_samples(problem)
        bound = np.where(on_tilt, 0.0, np.hypot(force[:, 0], force[:, 1]) / force[:, 2])
        corners = corner_points(problem.half_length, problem.half_width)
        length = float(max(problem.half_length.max(), problem.half_width.max()))
        weights = [self.force_weight] * 3 + [self.moment_weight] * 3
        for group, contacts in support_groups(problem):
            for samples in (group[on_tilt[group]], group[~on_tilt[group]]):
                if samples.size == 0:
                    continue
                solver = LeastFriction(problem.contact_rotation[np.ix_(samples, contacts)],
                                       problem.contact_positions[np.ix_(samples, contacts)],
                                       force[samples], problem.moment[samples], corners[contacts],
                                       length, self.min_normal_force, weights)
                if on_tilt[samples[0]]:  # the compiled solver, warm-started along the trajectory
                    follows = np.r_[False, np.diff(samples) == 1]
                    prev = np.where(follows, np.arange(samples.size) - 1, -1)
                    guess = np.hypot(force[samples, 0], force[samples, 1]) / force[samples, 2]
                    m, w, ok, cone, way = least_friction_compiled(
                        solver, bound[samples], guess, prev, cap=MU_CAP, tol=self.bisection_tol,
                        margin=MU_MARGIN)
                    path[samples] = way
                else:  # horizontal soles: Clarabel, as before (its split needs no polish there)
                    m, w, ok, cone = least_friction(solver, bound[samples], cap=MU_CAP,
                                                    tol=self.bisection_tol, margin=MU_MARGIN,
                                                    polish=False)
                mu[samples], split_mu[samples] = m, cone
                wrenches[np.ix_(samples, contacts)] = w
                status[samples[~ok]] = Status.INFEASIBLE
        infeasible = np.flatnonzero(status == Status.INFEASIBLE)
        violation = np.zeros(T)
        if infeasible.size:  # the least-violation parallel split of step 1
            w, _, v, _ = self._solve_wrenches(problem.select(infeasible))
            wrenches[infeasible], violation[infeasible] = w, v
        unloaded = unload_light_contacts(problem, wrenches, self.unloaded_share)
        out = wrench_solution(problem, wrenches, status, {})
        too_slippery = (split_mu[:, None] > problem.friction[None, :]) & problem.support
        out.status[too_slippery.any(axis=1) & (out.status == Status.OK)] = Status.INADMISSIBLE
        return out._replace(extras={"mu": mu, "split_mu": split_mu, "mu_bound": bound,
                                    "violation": violation, "unloaded": unloaded,
                                    "clarabel": path == PATH_CLARABEL, "path": path})

    @staticmethod
    def _tilted_samples(problem) -> np.ndarray:
        """(T,) True where a supporting sole is tilted (the mediant bound does not hold)."""
        if problem.horizontal_soles:
            return np.zeros(problem.n_samples, dtype=bool)
        return (tilted(problem.contact_rotation) & problem.support).any(axis=1)
