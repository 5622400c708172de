"""Base class of every force-distribution strategy.

A strategy is a class with a registry ``name``, a one-line ``summary``, keyword-only
parameters in its ``__init__`` (stored as attributes of the same names) and a
``_solve(problem) -> SolvedArrays``. :meth:`Strategy.solve` adds what every strategy
shares: the contact-count capability check, timing, and the swing-contact contract.
"""

from __future__ import annotations

import inspect
import time
from abc import ABC, abstractmethod
from typing import Any, ClassVar, NamedTuple

import numpy as np

from .problem import Problem
from .solution import Solution, Status

__all__ = ["SolvedArrays", "Strategy", "StrategyError"]


class StrategyError(ValueError):
    """A strategy cannot be built or cannot run on a problem (the message says why)."""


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
        """Solve every sample of ``problem`` and return a :class:`Solution`."""
        if not self.supports(problem.n_contacts):
            raise StrategyError(
                f"strategy {self.name!r} handles at most {self.max_contacts} contacts, "
                f"the problem has {problem.n_contacts}")
        start = time.perf_counter()
        out = self._solve(problem)
        elapsed = time.perf_counter() - start
        forces, cops, moments = (np.asarray(a, dtype=float) for a in out[:3])
        shape = problem.contact_positions.shape
        for label, arr in (("forces", forces), ("cops", cops), ("moments", moments)):
            if arr.shape != shape:
                raise StrategyError(f"strategy {self.name!r} returned {label} of shape "
                                    f"{arr.shape}, expected {shape}")
        status = np.asarray(out.status, dtype=np.int8)
        if status.shape != (problem.n_samples,):
            raise StrategyError(f"strategy {self.name!r} returned status of shape {status.shape}")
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
        return Solution(strategy=self.name, forces=forces, cops=cops, moments=moments,
                        status=status, params=self.params, solve_seconds=elapsed,
                        extras=dict(out.extras))

    @abstractmethod
    def _solve(self, problem: Problem) -> SolvedArrays:
        """Compute forces, CoPs, free moments and statuses of every sample."""

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"
