"""Conversion of laboratory coordinates to grfdist's frame (z up), in one place.

A frame specification names, for grfdist's x, y and z in turn, the laboratory axis
that becomes it, with an optional sign: OpenSim's ground frame (X forward, Y up,
Z right) is ``("x", "-z", "y")``, i.e. ``x' = X, y' = -Z, z' = Y``. Only signed axis
permutations are accepted; the result must be right-handed (a proper rotation), so
that moments convert like forces.
"""

from __future__ import annotations

import numpy as np

from ...errors import GrfdistError

__all__ = ["FrameError", "frame_matrix", "to_z_up"]

_AXES = {"x": 0, "y": 1, "z": 2}


class FrameError(GrfdistError, ValueError):
    """Invalid frame specification."""


def frame_matrix(spec) -> np.ndarray:
    """(3, 3) rotation R with ``v_grfdist = R v_lab`` for a spec like ``("x", "-z", "y")``."""
    spec = tuple(spec)
    if len(spec) != 3:
        raise FrameError(f"frame must name three axes, got {spec!r}")
    matrix = np.zeros((3, 3))
    for row, axis in enumerate(spec):
        text = str(axis).strip().lower()
        sign = -1.0 if text.startswith("-") else 1.0
        name = text.lstrip("+-")
        if name not in _AXES:
            raise FrameError(f"frame axis {axis!r} is not one of x, y, z with an optional sign")
        matrix[row, _AXES[name]] = sign
    if not np.allclose(np.abs(matrix).sum(axis=0), 1.0):
        raise FrameError(f"frame {spec!r} must use each laboratory axis exactly once")
    if np.linalg.det(matrix) < 0:
        raise FrameError(f"frame {spec!r} is left-handed; it would mirror moments")
    return matrix


def to_z_up(vectors: np.ndarray, spec, scale: float = 1.0) -> np.ndarray:
    """Vectors (..., 3) of the laboratory frame expressed in grfdist's frame, times
    ``scale`` (a unit conversion, e.g. 1e-3 for millimetres to metres)."""
    vectors = np.asarray(vectors, dtype=float)
    if vectors.shape[-1] != 3:
        raise FrameError(f"vectors must have a last axis of length 3, got shape {vectors.shape}")
    return scale * vectors @ frame_matrix(spec).T
