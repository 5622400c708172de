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
Another package publishes its backends under the entry-point group ``grfdist.solvers``
(:data:`ENTRY_POINT_GROUP`): each entry point names a :class:`SolverBackend`, or a
module that registers its rows on import; they are loaded on the first
:func:`installed_solvers` or :func:`resolve_solver` (a plug-in that fails to load is
skipped with a warning). The table is kept by a :class:`grfdist.plugins.Registry`,
:data:`SOLVERS`.

Tolerances are set explicitly in every row's ``settings`` (the solver's own keywords);
the data are scaled to O(1) (wrenches divided by the demand's normal force), so
absolute tolerances are relative to the body weight.
"""

from __future__ import annotations

import importlib.util
import types
from dataclasses import dataclass, field
from functools import lru_cache, partial
from typing import Callable

from ..plugins import Registry
from ..strategy import StrategyError
from .sessions import SLACK_WEIGHT, DenseSession, Session, SolverFailure, _cvxpy_session, \
    _QpsolversSession, _RawDaqpSession

__all__ = [
    "BACKENDS",
    "Backend",
    "DEFAULT_SOLVER",
    "DenseSession",
    "ENTRY_POINT_GROUP",
    "KINDS",
    "SLACK_WEIGHT",
    "SOLVERS",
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

#: kinds of backends: the strategies' code paths that depend on it (``batched``: the
#: whole-trajectory active-set solve first; ``cvxpy``: min_friction's conic step uses
#: the same solver)
KINDS = ("qpsolvers", "raw", "batched", "cvxpy")


class UnknownSolverError(StrategyError):
    """The ``solver=`` name is not an installed backend (the message lists them)."""


@dataclass(frozen=True, eq=False)
class SolverBackend:
    """One row of the backend table.

    ``name``: the ``solver=`` value; ``kind``: one of :data:`KINDS`; ``installed()``:
    whether it can run here; ``session(row, n_vars, n_objective, n_ineq)``: a
    :class:`Session` for reduced QPs of these sizes (a Session subclass itself fits);
    ``solver``: the underlying solver's own name (default: ``name``); ``settings``: its
    keywords (tolerances); ``sparse`` / ``warm_start``: for qpsolvers, pass scipy.sparse
    matrices / the previous sample's answer; ``parallel``: ``name:<k>`` runs the
    trajectory's chunks on ``k`` processes.

    A dataclass checked by hand rather than a pydantic model: every QP strategy imports
    this module, and pydantic (imported by nothing else on that path) would about double
    its import time."""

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
        if not isinstance(self.name, str) or not self.name:
            raise StrategyError(f"a backend's name must be a non-empty string, got {self.name!r}")
        if self.kind not in KINDS:
            raise StrategyError(f"backend {self.name!r}: kind must be one of {KINDS}, got {self.kind!r}")
        for label in ("installed", "session"):
            if not callable(getattr(self, label)):
                raise StrategyError(f"backend {self.name!r}: {label} must be callable, "
                                    f"got {getattr(self, label)!r}")
        if not isinstance(self.settings, dict):
            raise StrategyError(f"backend {self.name!r}: settings must be a dict of the solver's "
                                f"keywords, got {type(self.settings).__name__}")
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
#: :func:`installed_solvers`); the built-in rows, without the plug-ins until the first
#: :func:`installed_solvers` or :func:`resolve_solver`
BACKENDS: dict[str, SolverBackend] = {}

ENTRY_POINT_GROUP = "grfdist.solvers"


def _register_loaded(obj) -> None:
    if isinstance(obj, SolverBackend):
        register_backend(obj)
    elif not isinstance(obj, types.ModuleType):  # a module registered its rows on import
        raise TypeError(f"an entry point of {ENTRY_POINT_GROUP} must name a SolverBackend or a "
                        f"module, got {obj!r}")


#: the registry of :data:`BACKENDS` (read through the module, so a replaced table is seen)
SOLVERS: Registry[SolverBackend] = Registry(
    "solver", group=ENTRY_POINT_GROUP, on_load=_register_loaded, error=UnknownSolverError,
    duplicate_error=StrategyError, usable=lambda row: row.installed(),
    missing="unknown or uninstalled", listed="installed", entries=lambda: BACKENDS)


def register_backend(row: SolverBackend) -> SolverBackend:
    """Add ``row`` to :data:`BACKENDS` (a name already taken by another row is an error)."""
    if not isinstance(row, SolverBackend):
        raise TypeError(f"only SolverBackend rows can be registered, got {row!r}")
    return SOLVERS.register(row.name, row)


def installed_solvers() -> list[str]:
    """Names accepted by ``solver=`` here: the installed rows of :data:`BACKENDS`."""
    return SOLVERS.names(usable_only=True)


def resolve_solver(spec: str) -> Backend:
    """The backend of ``spec``; an unknown or uninstalled name lists the installed ones
    (and the closest of them, for a name no row has)."""
    text = str(spec).strip().lower()
    name, _, workers = text.partition(":")
    if text in SOLVERS:
        name, workers = text, ""
    row = SOLVERS.get(name)
    if row is not None and row.installed():
        if not workers:
            return Backend(row)
        if row.parallel and workers.isdigit() and int(workers) >= 1:
            return Backend(row, int(workers))
    raise SOLVERS.unknown(spec, hint=row is None)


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
