"""Compiled (numba) per-sample kernels behind :class:`grfdist.Distributor`.

numba is imported here, and this package only when a Distributor is built, so
``import grfdist`` does not pay for it. :func:`sample_kernel` returns the step function
of a strategy that has a kernel, else None (the Distributor's generic path). Every kernel
is the one-sample transcription of its strategy and of the contract of
:meth:`grfdist.Strategy.solve`; a sample it does not handle (a frame to check or
canonicalise, an input the Problem rejects) returns a negative code and is solved by the
generic path, which raises the usual errors.
"""

from __future__ import annotations

import numpy as np

__all__ = ["compiled_strategies", "sample_kernel"]


def compiled_strategies() -> tuple[str, ...]:
    """Names of the strategies with a compiled per-sample kernel."""
    return ("pseudo_inverse",)


def sample_kernel(strategy, template):
    """The step function ``(com, com_acc, positions, support, angmom_rate | None,
    contact_rotation | None, forces, cops, moments) -> code`` of ``strategy`` for the
    robot of the one-sample Problem ``template``, compiled now; None when the strategy
    has no kernel (its class must be the built-in one: a subclass may change the rule)."""
    from ..strategies.pseudo_inverse import PseudoInverse
    if type(strategy) is not PseudoInverse:
        return None
    from .least_norm import pseudo_inverse_sample
    n = template.n_contacts
    zero, identity = np.zeros(3), np.ascontiguousarray(np.broadcast_to(np.eye(3), (n, 3, 3)))
    const = (float(template.mass), float(template.gravity), np.ascontiguousarray(template.half_length),
             np.ascontiguousarray(template.half_width), np.ascontiguousarray(template.friction),
             strategy.force_weight, strategy.moment_weight)

    def step(com, acc, pos, sup, L, R, f, p, m):
        return pseudo_inverse_sample(com, acc, pos, sup, zero if L is None else L,
                                     identity if R is None else R, *const, f, p, m)

    step(np.zeros(3), np.zeros(3), np.zeros((n, 3)), np.ones(n, bool), None, None,
         np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)))  # compile (or load the cache)
    return step
