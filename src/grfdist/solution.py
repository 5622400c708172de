"""The result of a strategy on a whole trajectory."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

__all__ = ["Solution", "Status"]


class Status(IntEnum):
    """Per-sample outcome of a strategy (stored as small integers in ``Solution.status``).

    - ``OK``: solved; the strategy's own constraints hold and equilibrium is met.
    - ``INADMISSIBLE``: the equations are solved but the split violates a physical
      limit the strategy does not enforce (pulling foot, CoP off the sole, friction, a
      horizontal moment on a sole that does not press).
    - ``SINGULAR``: the strategy's formula is singular here (feet in line, a vanishing
      normal force); a documented substitute split was used.
    - ``INFEASIBLE``: no split satisfies the constraints; a least-violation solution
      that keeps equilibrium is returned.
    - ``FALLBACK``: the solver failed on this sample; a fallback solution is returned.
    - ``FAILED``: no solution at all; the sample's arrays are NaN.
    - ``UNBALANCED``: the returned wrenches do not meet the equilibrium equations
      (residual about the CoM beyond :func:`grfdist.equilibrium.equilibrium_tolerance`);
      set by :meth:`grfdist.Strategy.solve` whatever the strategy reported, the arrays are
      kept so the residual can be studied.
    """

    OK = 0
    INADMISSIBLE = 1
    SINGULAR = 2
    INFEASIBLE = 3
    FALLBACK = 4
    FAILED = 5
    UNBALANCED = 6


@dataclass(eq=False)
class Solution:
    """Contact wrenches of every sample: contact k carries force ``forces[t, k]`` [N]
    applied at ``cops[t, k]`` [m] plus the free moment ``moments[t, k]`` [N m].

    Swing contacts carry exactly zero force and moment; their ``cops`` are the sole
    centres. ``solve_seconds`` is the wall time of the whole solve; ``extras`` holds
    strategy-specific per-sample outputs (for example an achieved friction level).
    """

    strategy: str
    forces: np.ndarray  # (T, N, 3)
    cops: np.ndarray  # (T, N, 3)
    moments: np.ndarray  # (T, N, 3)
    status: np.ndarray  # (T,) int8, Status codes
    params: dict = field(default_factory=dict)
    solve_seconds: float = 0.0
    extras: dict = field(default_factory=dict)

    @property
    def n_samples(self) -> int:
        return self.forces.shape[0]

    @property
    def us_per_sample(self) -> float:
        """Mean solve time per sample [microseconds]."""
        return 1e6 * self.solve_seconds / max(self.n_samples, 1)

    def status_counts(self) -> dict[str, int]:
        """How many samples have each status, by name."""
        return {s.name.lower(): int((self.status == s).sum()) for s in Status}
