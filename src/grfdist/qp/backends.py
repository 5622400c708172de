"""QP solver backends behind one interface.

A *reduced* QP (equalities already eliminated, see :mod:`grfdist.qp.batch`) of one
sample reads

    minimise  1/2 ||C z - d||^2        (P = C^T C, q = -C^T d)
    subject to  G z <= h

and its least-violation variant, used when no ``z`` meets ``G z <= h``,

    minimise  1/2 ||C z - d||^2 + rho (1^T s + 1/2 ||s||^2)
    subject to  G z - s <= h,  s >= 0

with the slack weight ``rho`` (:data:`SLACK_WEIGHT`): an exact penalty (the linear
term) made strictly convex (the quadratic term), so ``s`` is the least violation in
the sense of that penalty.

Every backend is one :class:`SolverBackend` row of :data:`BACKENDS`, named by the
``solver=`` parameter of every QP strategy:

- ``"daqp"``, ``"quadprog"``, ``"osqp"``, ``"proxqp"``, ``"clarabel"``,
  ``"piqp"``, ``"highs"``, ``"scs"``: the dense fast path through ``qpsolvers``, where
  installed (kind ``"qpsolvers"``);
- ``"daqp-raw"``: DAQP called directly, without qpsolvers' conversions (same
  tolerances as ``"daqp"``; kind ``"raw"``);
- ``"batched"`` (default): the trajectory fast path (:mod:`grfdist.qp.active_set`): samples with
  as many active rows solved together as one batched KKT system, each answer accepted
  only where its KKT conditions hold, the others sent to DAQP one by one (``min_norm``,
  ``cop_in_foot`` with hard equilibrium and ``min_friction``'s first step solve in
  sole-frame variables, :mod:`grfdist.qp.sole_frame`);
  ``"batched:<k>"`` shares the trajectory's chunks between ``k`` processes;
- ``"cvxpy:clarabel"``, ``"cvxpy:osqp"``, ``"cvxpy:scs"``: the readable reference path,
  one parametrised cvxpy problem per problem size (``cvxpy.Parameter`` for C, d, G, h),
  built once and re-solved for every sample (kind ``"cvxpy"``).

A new backend is one more row (:func:`register_backend`); one that solves a dense QP
``min 1/2 z^T P z + q^T z, G z <= h`` only needs a :class:`DenseSession` subclass with
its :meth:`~DenseSession.solve_qp`, the least-violation problem is built from it.

Tolerances are set explicitly in every row's ``settings`` (the solver's own keywords);
the data are scaled to O(1) (wrenches divided by the demand's normal force), so
absolute tolerances are relative to the body weight.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass, field
from functools import lru_cache, partial
from typing import Callable

import numpy as np

from ..strategy import StrategyError

__all__ = [
    "BACKENDS",
    "Backend",
    "DEFAULT_SOLVER",
    "DenseSession",
    "KINDS",
    "SLACK_WEIGHT",
    "Session",
    "SolverBackend",
    "SolverFailure",
    "UnknownSolverError",
    "importable",
    "installed_solvers",
    "register_backend",
    "resolve_solver",
]

DEFAULT_SOLVER = "batched"

#: slack weight rho of the least-violation problem (scaled units)
SLACK_WEIGHT = 1e4

#: kinds of backends: the strategies' code paths that depend on it (``batched``: the
#: whole-trajectory active-set solve first; ``cvxpy``: min_friction's conic step uses
#: the same solver)
KINDS = ("qpsolvers", "raw", "batched", "cvxpy")


class UnknownSolverError(StrategyError):
    """The ``solver=`` name is not an installed backend (the message lists them)."""


class SolverFailure(RuntimeError):
    """The solver gave no usable answer for one sample."""


@dataclass(frozen=True, eq=False)
class SolverBackend:
    """One row of the backend table.

    ``name``: the ``solver=`` value; ``kind``: one of :data:`KINDS`; ``installed()``:
    whether it can run here; ``session(row, n_vars, n_objective, n_ineq)``: a
    :class:`Session` for reduced QPs of these sizes (a Session subclass itself fits);
    ``solver``: the underlying solver's own name (default: ``name``); ``settings``: its
    keywords (tolerances); ``sparse`` / ``warm_start``: for qpsolvers, pass scipy.sparse
    matrices / the previous sample's answer; ``parallel``: ``name:<k>`` runs the
    trajectory's chunks on ``k`` processes."""

    name: str
    kind: str
    installed: Callable[[], bool]
    session: Callable[..., "Session"]
    solver: str = ""
    settings: dict = field(default_factory=dict)
    sparse: bool = False
    warm_start: bool = False
    parallel: bool = False

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"backend {self.name!r}: kind must be one of {KINDS}, got {self.kind!r}")
        if not self.solver:
            object.__setattr__(self, "solver", self.name)


@dataclass(frozen=True)
class Backend:
    """A resolved ``solver=`` name: its table row and, for a ``parallel`` row, the
    number of processes ``workers``. ``kind`` and ``name`` (the underlying solver, e.g.
    ``"daqp"`` for ``batched``, ``"clarabel"`` for ``cvxpy:clarabel``) are the row's."""

    row: SolverBackend
    workers: int = 1

    @property
    def kind(self) -> str:
        return self.row.kind

    @property
    def name(self) -> str:
        return self.row.solver

    @property
    def label(self) -> str:
        return self.row.name if self.workers == 1 else f"{self.row.name}:{self.workers}"

    def session(self, n_vars: int, n_objective: int, n_ineq: int) -> "Session":
        """A solver for reduced QPs of these sizes (reused across samples)."""
        return self.row.session(self.row, n_vars, n_objective, n_ineq)


#: every backend by ``solver=`` name, in order of preference (the order of
#: :func:`installed_solvers`)
BACKENDS: dict[str, SolverBackend] = {}


def register_backend(row: SolverBackend) -> SolverBackend:
    """Add ``row`` to :data:`BACKENDS` (a name already taken by another row is an error)."""
    known = BACKENDS.get(row.name)
    if known is not None and known is not row:
        raise StrategyError(f"solver name {row.name!r} is already taken")
    BACKENDS[row.name] = row
    return row


def installed_solvers() -> list[str]:
    """Names accepted by ``solver=`` here: the installed rows of :data:`BACKENDS`."""
    return [name for name, row in BACKENDS.items() if row.installed()]


def resolve_solver(spec: str) -> Backend:
    """The backend of ``spec``; an unknown or uninstalled name lists the installed ones."""
    text = str(spec).strip().lower()
    name, _, workers = text.partition(":")
    if text in BACKENDS:
        name, workers = text, ""
    row = BACKENDS.get(name)
    if row is not None and row.installed():
        if not workers:
            return Backend(row)
        if row.parallel and workers.isdigit() and int(workers) >= 1:
            return Backend(row, int(workers))
    raise UnknownSolverError(f"unknown or uninstalled solver {spec!r}; installed solvers: "
                             f"{', '.join(installed_solvers())}")


def importable(module: str) -> Callable[[], bool]:
    """An ``installed`` check: whether ``module`` can be imported."""
    return partial(_importable, module)


@lru_cache(maxsize=None)
def _importable(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


@lru_cache(maxsize=1)
def _qpsolvers_available() -> frozenset[str]:
    try:
        import qpsolvers
    except ImportError:  # pragma: no cover - qpsolvers is a dependency
        return frozenset()
    return frozenset(qpsolvers.available_solvers)


def _in_qpsolvers(name: str) -> bool:
    return name in _qpsolvers_available()


@lru_cache(maxsize=1)
def _cvxpy_available() -> frozenset[str]:
    try:
        import cvxpy
    except ImportError:  # pragma: no cover - cvxpy is a dependency
        return frozenset()
    return frozenset(s.lower() for s in cvxpy.installed_solvers())


def _in_cvxpy(name: str) -> bool:
    return name in _cvxpy_available()


class Session:
    """Solves one reduced QP at a time; see the module docstring for the forms."""

    def solve(self, P, q, C, d, G, h, initvals=None) -> np.ndarray | None:
        """``z`` of the QP, or None when the solver finds it infeasible or fails."""
        raise NotImplementedError

    def solve_least_violation(self, P, q, C, d, G, h) -> tuple[np.ndarray, np.ndarray]:
        """``(z, s)`` of the least-violation QP; raises :class:`SolverFailure`."""
        raise NotImplementedError


class DenseSession(Session):
    """A session on the dense form ``min 1/2 z^T P z + q^T z, G z <= h``: subclasses
    implement :meth:`solve_qp`; the least-violation QP is the same form in ``(z, s)``."""

    def __init__(self, row: SolverBackend, n_vars: int = 0, n_objective: int = 0, n_ineq: int = 0):
        self.name = row.solver
        self.settings = row.settings

    def solve_qp(self, P, q, G, h, initvals=None) -> np.ndarray | None:
        """The minimiser, or None when the solver finds none (infeasible, failed)."""
        raise NotImplementedError

    def solve(self, P, q, C, d, G, h, initvals=None):
        return self.solve_qp(P, q, G, h, initvals)

    def solve_least_violation(self, P, q, C, d, G, h):
        n, r = P.shape[0], G.shape[0]
        big_p = np.zeros((n + r, n + r))
        big_p[:n, :n] = P
        big_p[n:, n:] = SLACK_WEIGHT * np.eye(r)
        big_q = np.concatenate([q, np.full(r, SLACK_WEIGHT)])
        big_g = np.zeros((2 * r, n + r))
        big_g[:r, :n] = G
        big_g[:r, n:] = -np.eye(r)
        big_g[r:, n:] = -np.eye(r)
        big_h = np.concatenate([h, np.zeros(r)])
        x = self.solve_qp(big_p, big_q, big_g, big_h, None)
        if x is None:
            raise SolverFailure(f"{self.name} found no least-violation solution")
        return x[:n], x[n:]


class _QpsolversSession(DenseSession):
    def __init__(self, row: SolverBackend, *sizes: int):
        import qpsolvers

        super().__init__(row)
        self._qpsolvers_solve = qpsolvers.solve_qp
        self.sparse = row.sparse
        self.warm_start = row.warm_start

    def solve_qp(self, P, q, G, h, initvals=None):
        if self.sparse:
            import scipy.sparse as sp
            P, G = sp.csc_matrix(P), sp.csc_matrix(G)
        if not self.warm_start:
            initvals = None
        return self._qpsolvers_solve(P=P, q=q, G=G, h=h, solver=self.name, initvals=initvals,
                                     verbose=False, **self.settings)


class _RawDaqpSession(DenseSession):
    """DAQP's own ``solve`` on the dense arrays (no qpsolvers layer)."""

    def __init__(self, row: SolverBackend, *sizes: int):
        import daqp

        super().__init__(row)
        self._daqp = daqp

    def solve_qp(self, P, q, G, h, initvals=None):
        r = G.shape[0]
        x, _, exitflag, _ = self._daqp.solve(np.ascontiguousarray(P), np.ascontiguousarray(q),
                                             np.ascontiguousarray(G), np.ascontiguousarray(h),
                                             np.full(r, -1e30), np.zeros(r, dtype=np.intc),
                                             **self.settings)
        return np.asarray(x, dtype=float) if exitflag == 1 else None


@lru_cache(maxsize=32)
def _cvxpy_session(row: SolverBackend, n_vars: int, n_objective: int, n_ineq: int) -> "_CvxpySession":
    return _CvxpySession(row, n_vars, n_objective, n_ineq)


class _CvxpySession(Session):
    """Two parametrised cvxpy problems (plain and least-violation), built once."""

    def __init__(self, row: SolverBackend, n_vars: int, n_objective: int, n_ineq: int):
        import cvxpy as cp

        self.cp = cp
        self.solver = row.solver.upper()
        self.settings = row.settings
        self.C = cp.Parameter((n_objective, n_vars))
        self.d = cp.Parameter(n_objective)
        self.G = cp.Parameter((n_ineq, n_vars))
        self.h = cp.Parameter(n_ineq)
        self.z = cp.Variable(n_vars)
        self.s = cp.Variable(n_ineq)
        fit = 0.5 * cp.sum_squares(self.C @ self.z - self.d)
        self.plain = cp.Problem(cp.Minimize(fit), [self.G @ self.z <= self.h])
        penalty = SLACK_WEIGHT * (cp.sum(self.s) + 0.5 * cp.sum_squares(self.s))
        self.relaxed = cp.Problem(cp.Minimize(fit + penalty),
                                  [self.G @ self.z - self.s <= self.h, self.s >= 0])

    def _run(self, problem, C, d, G, h) -> str:
        self.C.value, self.d.value, self.G.value, self.h.value = C, d, G, h
        try:
            problem.solve(solver=self.solver, warm_start=True, **self.settings)
        except self.cp.error.SolverError as exc:
            raise SolverFailure(f"cvxpy:{self.solver.lower()} failed: {exc}") from None
        return problem.status

    def solve(self, P, q, C, d, G, h, initvals=None):
        status = self._run(self.plain, C, d, G, h)
        return self.z.value.copy() if status == self.cp.OPTIMAL else None

    def solve_least_violation(self, P, q, C, d, G, h):
        status = self._run(self.relaxed, C, d, G, h)
        if status != self.cp.OPTIMAL:
            raise SolverFailure(f"cvxpy:{self.solver.lower()} ended with status {status!r} "
                                "on the least-violation problem")
        return self.z.value.copy(), self.s.value.copy()


def _dense(name: str, settings: dict, *, sparse: bool = False, warm_start: bool = False) -> SolverBackend:
    """A qpsolvers row."""
    return SolverBackend(name, "qpsolvers", partial(_in_qpsolvers, name), _QpsolversSession,
                         settings=settings, sparse=sparse, warm_start=warm_start)


def _reference(name: str, settings: dict) -> SolverBackend:
    """A cvxpy row, ``cvxpy:<name>``."""
    return SolverBackend(f"cvxpy:{name}", "cvxpy", partial(_in_cvxpy, name), _cvxpy_session,
                         solver=name, settings=settings)


_DAQP = {"primal_tol": 1e-10, "dual_tol": 1e-10}
_CLARABEL = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10}

# osqp and proxqp get the previous sample's answer as a primal warm start (DAQP accepts
# one too but measured slower with it on these problems)
for _row in (
    _dense("daqp", _DAQP),
    _dense("quadprog", {}),  # dual active set, exact up to rounding: no tolerance to set
    _dense("osqp", {"eps_abs": 1e-10, "eps_rel": 1e-10, "eps_prim_inf": 1e-12, "eps_dual_inf": 1e-12,
                    "polishing": False, "max_iter": 200000, "raise_error": False},
           sparse=True, warm_start=True),
    _dense("proxqp", {"eps_abs": 1e-10, "eps_rel": 0.0}, sparse=True, warm_start=True),
    _dense("clarabel", _CLARABEL, sparse=True),
    _dense("piqp", {"eps_abs": 1e-10, "eps_rel": 1e-10}, sparse=True),
    _dense("highs", {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10,
                     "output_flag": False}, sparse=True),
    _dense("scs", {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000}, sparse=True),
    SolverBackend("daqp-raw", "raw", partial(_in_qpsolvers, "daqp"), _RawDaqpSession,
                  solver="daqp", settings=_DAQP),
    SolverBackend("batched", "batched", partial(_in_qpsolvers, "daqp"), _QpsolversSession,
                  solver="daqp", settings=_DAQP, parallel=True),
    _reference("clarabel", _CLARABEL),
    _reference("osqp", {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 200000}),
    _reference("scs", {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000}),
):
    register_backend(_row)
del _row
