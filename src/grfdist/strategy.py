"""Base class of every force-distribution strategy.

A strategy is a class with a registry ``name``, a one-line ``summary``, keyword-only
parameters in its ``__init__`` (stored as attributes of the same names) and a
``_solve(problem) -> SolvedArrays``. The base class holds every strategy, built-in or
plug-in, to one contract:

- when it is built, each parameter given is checked against the rule of its annotation
  or default (:mod:`grfdist.parameters`: type, finiteness);
- :meth:`Strategy.solve` checks the contact-count capability, the shapes, the statuses
  (codes of :class:`~grfdist.solution.Status` only); for a rule of flat coplanar ground
  (``assumes_flat_coplanar``) it replaces every double-support sample with a tilted
  supporting sole by the least-norm split, status ``fallback``, the reason in
  ``extras["outside_assumption"]``
  (:func:`grfdist.least_norm.substitute_tilted_double_support`); then it checks swing
  contacts (exactly zero), non-finite values (only on ``failed`` samples), then
- moves the in-plane moment of every pressing contact into its CoP (the equivalent
  CoP, :func:`grfdist.sole.equivalent_cop`, with n the sole normal; on a tilted sole
  the CoP also slides along the force onto the sole plane); a supporting contact that
  does not press (``f . n`` at most the force tolerance) but carries an in-plane moment
  beyond the moment tolerance cannot be written so: an ``ok`` sample becomes
  ``inadmissible``;
- recomputes the equilibrium residual about the CoM independently
  (:func:`grfdist.equilibrium.centroidal_residual`); a sample whose force residual norm
  exceeds 1e-6 m g [N] or whose moment residual norm exceeds 1e-6 m g L [N m] (L the
  trajectory size, :func:`grfdist.equilibrium.trajectory_size`, at least 1 m) becomes
  ``unbalanced`` whatever the strategy reported (``failed`` samples stay failed); the
  arrays are kept as returned so the residual can be studied.
"""

from __future__ import annotations

import functools
import inspect
import reprlib
import time
from abc import ABC, abstractmethod
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .equilibrium import equilibrium_tolerance, reference_points, residual_about
from .errors import GrfdistError
from .least_norm import substitute_tilted_double_support
from .parameters import ParameterError, check_arguments
from .problem import Problem, ProblemError
from .sole import admissibility, equivalent_cop, normal_force, sole_normals
from .solution import Solution, Status

__all__ = ["MAX_WEIGHT", "SolvedArrays", "Strategy", "StrategyError", "check_weights"]

#: the status codes a strategy may return
STATUS_CODES = np.array([s.value for s in Status])


class StrategyError(GrfdistError, ValueError):
    """A strategy cannot be built or cannot run on a problem (the message says why)."""


#: the largest objective weight a strategy accepts: beyond it the matrices of its QP or
#: closed form lose the digits that tell its terms apart (solvers then report feasible
#: samples infeasible, or fail)
MAX_WEIGHT = 1e9


def check_weights(strategy: str, weights: dict, *, zero: bool = False) -> None:
    """A :class:`StrategyError` naming the first of ``weights`` (parameter -> value) that
    is not positive (``zero``: not >= 0) or is above :data:`MAX_WEIGHT`."""
    for key, value in weights.items():
        if not (value >= 0 if zero else value > 0) or value > MAX_WEIGHT:
            raise StrategyError(f"{strategy} {key} must be {'>= 0' if zero else '> 0'} and at most "
                                f"{MAX_WEIGHT:g}, got {value}")


class SolvedArrays(NamedTuple):
    """What a strategy's ``_solve`` returns; shapes as in :class:`Solution`."""

    forces: np.ndarray
    cops: np.ndarray
    moments: np.ndarray
    status: np.ndarray
    extras: dict = {}


class Strategy(ABC):
    """Base class: subclass, set ``name``/``summary``, implement ``_solve``, register."""

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    #: largest number of contacts the strategy handles (None: any N)
    max_contacts: ClassVar[int | None] = None
    #: former registry names that still resolve to this class (with a warning)
    aliases: ClassVar[tuple[str, ...]] = ()
    #: True for rules derived for horizontal coplanar soles: :meth:`solve` gives their
    #: double-support samples on a tilted sole the least-norm split (status ``fallback``);
    #: such a strategy says in its docstring what else it does with other contact frames
    #: (``grfdist strategies`` shows it)
    assumes_flat_coplanar: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs):
        """Wrap the subclass's own ``__init__`` so that its arguments are checked
        (:func:`grfdist.parameters.check_arguments`) before it runs."""
        super().__init_subclass__(**kwargs)
        init = cls.__dict__.get("__init__")
        if init is None or getattr(init, "_checks_parameters", False):
            return

        @functools.wraps(init)
        def checked_init(self, *args, **kw):
            try:
                args, kw = check_arguments(init, args, kw)
            except ParameterError as exc:
                raise StrategyError(f"strategy {type(self).name or type(self).__name__!r}: "
                                    f"{exc}") from None
            init(self, *args, **kw)

        checked_init._checks_parameters = True
        cls.__init__ = checked_init

    @classmethod
    def parameters(cls) -> dict[str, Any]:
        """Parameter names and their defaults, read from ``__init__``."""
        sig = inspect.signature(cls.__init__)
        return {p.name: p.default for p in list(sig.parameters.values())[1:]
                if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}

    @property
    def params(self) -> dict[str, Any]:
        """Current parameter values."""
        return {name: getattr(self, name) for name in self.parameters()}

    @classmethod
    def supports(cls, n_contacts: int) -> bool:
        """Whether the strategy handles problems with ``n_contacts`` contacts."""
        return cls.max_contacts is None or n_contacts <= cls.max_contacts

    def solve(self, problem: Problem) -> Solution:
        """Solve every sample of ``problem`` and return a :class:`Solution` held to the
        contract of the module docstring. ``solve_seconds`` covers the strategy and the
        contract checks."""
        if not isinstance(problem, Problem):
            raise ProblemError(f"{type(self).__name__}.solve() needs a grfdist Problem "
                               f"(Problem.from_arrays or Problem.from_wrench), got "
                               f"{type(problem).__name__} {reprlib.repr(problem)}")
        if not self.supports(problem.n_contacts):
            raise StrategyError(
                f"strategy {self.name!r} handles at most {self.max_contacts} contacts, "
                f"the problem has {problem.n_contacts}")
        start = time.perf_counter()
        out = self._solve(problem)
        forces, cops, moments = (np.asarray(a, dtype=float) for a in out[:3])
        shape = problem.contact_positions.shape
        for label, arr in (("forces", forces), ("cops", cops), ("moments", moments)):
            if arr.shape != shape:
                raise StrategyError(f"strategy {self.name!r} returned {label} of shape "
                                    f"{arr.shape}, expected {shape}")
        status = self._checked_status(out.status, problem.n_samples)
        extras = dict(out.extras)
        if self.assumes_flat_coplanar:
            extras["outside_assumption"] = substitute_tilted_double_support(
                problem, forces, cops, moments, status)
        swing = ~problem.support
        loaded = (np.abs(forces[swing]).max(axis=-1, initial=0.0) != 0) | (
            np.abs(moments[swing]).max(axis=-1, initial=0.0) != 0)
        if loaded.any():
            t = int(np.argwhere(swing)[np.argmax(loaded)][0])
            raise StrategyError(f"strategy {self.name!r} put a load on a swing contact at sample {t}")
        failed = status == Status.FAILED
        finite = np.isfinite(forces).all(axis=(1, 2)) & np.isfinite(cops).all(axis=(1, 2)) & \
            np.isfinite(moments).all(axis=(1, 2))
        if (~finite & ~failed).any():
            t = int(np.argmax(~finite & ~failed))
            raise StrategyError(f"strategy {self.name!r} returned non-finite values at sample {t} "
                                "without marking it failed")
        cops, moments = _hold_to_contract(problem, forces, cops, moments, status)
        # ok only where every contact is unilateral, in its cone (yaw included) and has its
        # CoP in the sole (the equilibrium verdict is _hold_to_contract's)
        ok = np.flatnonzero(status == Status.OK)
        if ok.size:
            flags = admissibility(problem.select(ok), forces[ok], cops[ok], moments=moments[ok]) \
                if ok.size < problem.n_samples else admissibility(problem, forces, cops, moments=moments)
            status[ok[~flags.all]] = Status.INADMISSIBLE
        elapsed = time.perf_counter() - start
        return Solution(strategy=self.name, forces=forces, cops=cops, moments=moments,
                        status=status, params=self.params, solve_seconds=elapsed,
                        extras=extras)

    def _checked_status(self, status, n_samples: int) -> np.ndarray:
        """(T,) int8 copy of the returned statuses; a shape other than (T,) or a code
        outside :class:`Status` is a StrategyError naming the strategy and the sample."""
        raw = np.asarray(status)
        if raw.shape != (n_samples,):
            raise StrategyError(f"strategy {self.name!r} returned status of shape {raw.shape}, "
                                f"expected {(n_samples,)}")
        if raw.dtype.kind not in "iuf":
            raise StrategyError(f"strategy {self.name!r} returned statuses of dtype {raw.dtype}; "
                                "they must be grfdist.Status codes (integers)")
        unknown = ~np.isin(raw, STATUS_CODES)
        if unknown.any():
            t = int(np.argmax(unknown))
            known = ", ".join(f"{s.name.lower()}={s.value}" for s in Status)
            raise StrategyError(f"strategy {self.name!r} returned status {raw[t].item()!r} at sample {t}, "
                                f"not a grfdist.Status code ({known})")
        return raw.astype(np.int8)

    @abstractmethod
    def _solve(self, problem: Problem) -> SolvedArrays:
        """Compute forces, CoPs, free moments and statuses of every sample."""

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"


def _hold_to_contract(problem: Problem, forces: np.ndarray, cops: np.ndarray,
                      moments: np.ndarray, status: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Equivalent CoPs and the equilibrium verdict of the module docstring. Returns the
    new ``(cops, moments)``; ``status`` (T,) is updated in place."""
    tol = equilibrium_tolerance(problem)
    normals = sole_normals(problem)
    pressing = problem.support & (normal_force(forces, normals) > tol.force)
    cops, moments = equivalent_cop(forces, cops, moments, pressing, normals,
                                   None if normals is None else problem.contact_positions)
    t, k = np.nonzero(problem.support & ~pressing)  # supporting contacts that do not press
    if normals is None:
        in_plane = np.hypot(moments[t, k, 0], moments[t, k, 1])
    else:
        n_tk = normals[t, k]
        tau = moments[t, k]
        in_plane = np.linalg.norm(tau - (tau * n_tk).sum(axis=-1, keepdims=True) * n_tk, axis=-1)
    stuck = t[in_plane > tol.moment]
    status[stuck[status[stuck] == Status.OK]] = Status.INADMISSIBLE
    r = residual_about(problem, forces, cops, moments, reference_points(problem))
    force_norm = np.sqrt(r[:, 0] ** 2 + r[:, 1] ** 2 + r[:, 2] ** 2)
    moment_norm = np.sqrt(r[:, 3] ** 2 + r[:, 4] ** 2 + r[:, 5] ** 2)
    unbalanced = ((force_norm > tol.force) | (moment_norm > tol.moment)) & (status != Status.FAILED)
    status[unbalanced] = Status.UNBALANCED
    return cops, moments
