"""Per-sample QPs of the optimisation strategies: solver backends behind one adapter
(:mod:`.backends`), batched equality elimination (:mod:`.batch`) and the strategy
base class (:mod:`.contact_qp`)."""

from .backends import (DEFAULT_SOLVER, Backend, DenseSession, Session, SolverBackend,
                       UnknownSolverError, importable, installed_solvers, register_backend,
                       resolve_solver)
from .batch import BatchResult, eliminate, solve_batch
from .contact_qp import ContactQP, equilibrium_rows, support_groups, wrench_solution

__all__ = [
    "DEFAULT_SOLVER", "Backend", "BatchResult", "ContactQP", "DenseSession", "Session",
    "SolverBackend", "UnknownSolverError", "eliminate", "equilibrium_rows", "importable",
    "installed_solvers", "register_backend", "resolve_solver", "solve_batch",
    "support_groups", "wrench_solution",
]
