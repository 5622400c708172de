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

Backends, named by the ``solver=`` parameter of every QP strategy:

- ``"daqp"``, ``"quadprog"``, ``"osqp"``, ``"proxqp"``, ``"clarabel"``,
  ``"piqp"``, ``"highs"``, ``"scs"``: the dense fast path through ``qpsolvers``, where
  installed;
- ``"daqp-raw"``: DAQP called directly, without qpsolvers' conversions (same
  tolerances as ``"daqp"``);
- ``"batched"`` (default): the trajectory fast path (:mod:`grfdist.qp.active_set`): samples that
  share an active set solved together as one batched KKT system, each answer accepted
  only where its KKT conditions hold, the others sent to DAQP one by one (``min_norm``
  solves in sole-frame variables, :mod:`grfdist.qp.sole_frame`);
  ``"batched:<k>"`` shares the trajectory's chunks between ``k`` processes;
- ``"cvxpy:clarabel"``, ``"cvxpy:osqp"``, ``"cvxpy:scs"``: the readable reference path,
  one parametrised cvxpy problem per problem size (``cvxpy.Parameter`` for C, d, G, h),
  built once and re-solved for every sample.

Tolerances are set explicitly for every solver (:data:`QPSOLVERS_SETTINGS`,
:data:`CVXPY_SETTINGS`); the data are scaled to O(1) (wrenches divided by the demand's
normal force), so absolute tolerances are relative to the body weight.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from ..strategy import StrategyError

__all__ = [
    "Backend",
    "CVXPY_SETTINGS",
    "DEFAULT_SOLVER",
    "QPSOLVERS_SETTINGS",
    "SLACK_WEIGHT",
    "SolverFailure",
    "UnknownSolverError",
    "installed_solvers",
    "resolve_solver",
]

DEFAULT_SOLVER = "batched"

#: slack weight rho of the least-violation problem (scaled units)
SLACK_WEIGHT = 1e4

#: dense-path solvers in order of preference, with explicit tolerances (keywords of
#: each solver's own settings, forwarded by qpsolvers)
QPSOLVERS_SETTINGS: dict[str, dict] = {
    "daqp": {"primal_tol": 1e-10, "dual_tol": 1e-10},
    "quadprog": {},  # dual active set, exact up to rounding: no tolerance to set
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "eps_prim_inf": 1e-12, "eps_dual_inf": 1e-12,
             "polishing": False, "max_iter": 200000, "raise_error": False},
    "proxqp": {"eps_abs": 1e-10, "eps_rel": 0.0},
    "clarabel": {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
    "piqp": {"eps_abs": 1e-10, "eps_rel": 1e-10},
    "highs": {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10,
              "output_flag": False},
    "scs": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000},
}

#: reference-path solvers of cvxpy with explicit tolerances
CVXPY_SETTINGS: dict[str, dict] = {
    "clarabel": {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-10},
    "osqp": {"eps_abs": 1e-10, "eps_rel": 1e-10, "polishing": True, "max_iter": 200000},
    "scs": {"eps_abs": 1e-10, "eps_rel": 1e-10, "max_iters": 200000},
}

#: solvers that want sparse matrices from qpsolvers
_SPARSE = {"osqp", "clarabel", "highs", "scs", "piqp", "proxqp"}
#: solvers given the previous sample's answer as a primal warm start (DAQP accepts
#: one too but measured slower with it on these problems)
_WARM_START = {"osqp", "proxqp"}


class UnknownSolverError(StrategyError):
    """The ``solver=`` name is not an installed backend (the message lists them)."""


class SolverFailure(RuntimeError):
    """The solver gave no usable answer for one sample."""


@lru_cache(maxsize=1)
def _qpsolvers_installed() -> tuple[str, ...]:
    try:
        import qpsolvers
    except ImportError:  # pragma: no cover - qpsolvers is a dependency
        return ()
    return tuple(s for s in QPSOLVERS_SETTINGS if s in qpsolvers.available_solvers)


@lru_cache(maxsize=1)
def _cvxpy_installed() -> tuple[str, ...]:
    try:
        import cvxpy
    except ImportError:  # pragma: no cover - cvxpy is a dependency
        return ()
    have = {s.lower() for s in cvxpy.installed_solvers()}
    return tuple(s for s in CVXPY_SETTINGS if s in have)


def installed_solvers() -> list[str]:
    """Names accepted by ``solver=``: dense qpsolvers backends, the batched fast path
    (when DAQP is installed), then ``cvxpy:<name>``."""
    batched = ["daqp-raw", "batched"] if "daqp" in _qpsolvers_installed() else []
    return list(_qpsolvers_installed()) + batched + [f"cvxpy:{s}" for s in _cvxpy_installed()]


@dataclass(frozen=True)
class Backend:
    """A resolved ``solver=`` name: ``kind`` is ``"qpsolvers"``, ``"batched"`` (per-sample
    fallback through the qpsolvers backend ``name``) or ``"cvxpy"``; ``workers`` is
    the number of processes of the batched path."""

    kind: str
    name: str
    workers: int = 1

    @property
    def label(self) -> str:
        if self.kind == "batched":
            return "batched" if self.workers == 1 else f"batched:{self.workers}"
        if self.kind == "raw":
            return "daqp-raw"
        return self.name if self.kind == "qpsolvers" else f"cvxpy:{self.name}"

    def session(self, n_vars: int, n_objective: int, n_ineq: int) -> "_Session":
        """A solver for reduced QPs of these sizes (reused across samples)."""
        if self.kind == "raw":
            return _RawDaqpSession()
        if self.kind in ("qpsolvers", "batched"):
            return _QpsolversSession(self.name)
        return _cvxpy_session(self.name, n_vars, n_objective, n_ineq)


def resolve_solver(spec: str) -> Backend:
    """The backend of ``spec``; an unknown or uninstalled name lists the installed ones."""
    text = str(spec).strip().lower()
    if text.startswith("cvxpy:"):
        name = text.split(":", 1)[1]
        if name in _cvxpy_installed():
            return Backend("cvxpy", name)
    elif text == "daqp-raw" and "daqp" in _qpsolvers_installed():
        return Backend("raw", "daqp")
    elif text.split(":", 1)[0] == "batched" and "daqp" in _qpsolvers_installed():
        workers = text.split(":", 1)[1] if ":" in text else "1"
        if workers.isdigit() and int(workers) >= 1:
            return Backend("batched", "daqp", int(workers))
    elif text in _qpsolvers_installed():
        return Backend("qpsolvers", text)
    raise UnknownSolverError(f"unknown or uninstalled solver {spec!r}; installed solvers: "
                             f"{', '.join(installed_solvers())}")


class _Session:
    """Solves one reduced QP at a time; see the module docstring for the forms."""

    def solve(self, P, q, C, d, G, h, initvals=None) -> np.ndarray | None:
        """``z`` of the QP, or None when the solver finds it infeasible or fails."""
        raise NotImplementedError

    def solve_least_violation(self, P, q, C, d, G, h) -> tuple[np.ndarray, np.ndarray]:
        """``(z, s)`` of the least-violation QP; raises :class:`SolverFailure`."""
        raise NotImplementedError


class _QpsolversSession(_Session):
    def __init__(self, name: str):
        import qpsolvers

        self._solve_qp = qpsolvers.solve_qp
        self.name = name
        self.settings = QPSOLVERS_SETTINGS[name]
        self.sparse = name in _SPARSE
        self.warm_start = name in _WARM_START

    def _call(self, P, q, G, h, initvals):
        if self.sparse:
            P, G = sp.csc_matrix(P), sp.csc_matrix(G)
        if not self.warm_start:
            initvals = None
        return self._solve_qp(P=P, q=q, G=G, h=h, solver=self.name, initvals=initvals,
                              verbose=False, **self.settings)

    def solve(self, P, q, C, d, G, h, initvals=None):
        return self._call(P, q, G, h, initvals)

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
        x = self._call(big_p, big_q, big_g, big_h, None)
        if x is None:
            raise SolverFailure(f"{self.name} found no least-violation solution")
        return x[:n], x[n:]


class _RawDaqpSession(_QpsolversSession):
    """DAQP's own ``solve`` on the dense arrays (no qpsolvers layer)."""

    def __init__(self):
        import daqp

        self._daqp = daqp
        self.name = "daqp"
        self.settings = QPSOLVERS_SETTINGS["daqp"]

    def _call(self, P, q, G, h, initvals):
        r = G.shape[0]
        x, _, exitflag, _ = self._daqp.solve(np.ascontiguousarray(P), np.ascontiguousarray(q),
                                             np.ascontiguousarray(G), np.ascontiguousarray(h),
                                             np.full(r, -1e30), np.zeros(r, dtype=np.intc),
                                             **self.settings)
        return np.asarray(x, dtype=float) if exitflag == 1 else None


@lru_cache(maxsize=32)
def _cvxpy_session(name: str, n_vars: int, n_objective: int, n_ineq: int) -> "_CvxpySession":
    return _CvxpySession(name, n_vars, n_objective, n_ineq)


class _CvxpySession(_Session):
    """Two parametrised cvxpy problems (plain and least-violation), built once."""

    def __init__(self, name: str, n_vars: int, n_objective: int, n_ineq: int):
        import cvxpy as cp

        self.cp = cp
        self.solver = name.upper()
        self.settings = CVXPY_SETTINGS[name]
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
