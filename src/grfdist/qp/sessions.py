"""Per-sample solver sessions behind :class:`~grfdist.qp.backends.SolverBackend` rows: the
:class:`Session` interface of the QP strategies (``solve`` of ``min 1/2 z'Pz + q'z,
Cz = d, Gz <= h`` and its least-violation fallback), :class:`DenseSession` (a solver of
``min 1/2 z'Pz + q'z, Gz <= h`` only: equalities as two inequalities, the
least-violation QP with slacks ``s >= |Gz - h|_+`` weighted by :data:`SLACK_WEIGHT`),
qpsolvers' and DAQP's own sessions, and the cvxpy reference session. A session is built
from its backend row (``row.name``, ``row.settings``) and the reduced QP's sizes."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..errors import GrfdistError

__all__ = ["SLACK_WEIGHT", "DenseSession", "Session", "SolverFailure"]

#: slack weight rho of the least-violation problem (scaled units)
SLACK_WEIGHT = 1e4


class SolverFailure(GrfdistError, RuntimeError):
    """The solver gave no usable answer for one sample."""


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

    def __init__(self, row, n_vars: int = 0, n_objective: int = 0, n_ineq: int = 0):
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
    def __init__(self, row, *sizes: int):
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

    def __init__(self, row, *sizes: int):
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
def _cvxpy_session(row, n_vars: int, n_objective: int, n_ineq: int) -> "_CvxpySession":
    return _CvxpySession(row, n_vars, n_objective, n_ineq)


class _CvxpySession(Session):
    """Two parametrised cvxpy problems (plain and least-violation), built once."""

    def __init__(self, row, n_vars: int, n_objective: int, n_ineq: int):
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
