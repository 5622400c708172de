"""Vector helpers of the body-segment model: unit vectors, perpendicular parts, segment
frames from two axes and median lengths of marker trajectories (all (F, 3) arrays of
frames, in metres where they are positions)."""

from __future__ import annotations

import numpy as np

__all__ = ["frame_from_yz", "median_length", "perpendicular", "unit"]


def unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` along the last axis."""
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def perpendicular(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The part ``v - (v . a) a`` of ``v`` perpendicular to the unit vectors ``axis``
    (both (F, 3))."""
    return v - (v * axis).sum(axis=1, keepdims=True) * axis


def frame_from_yz(y: np.ndarray, z_hint: np.ndarray) -> np.ndarray:
    """(F, 3, 3) rotations with columns x, y, z: y along ``y``, z the part of
    ``z_hint`` perpendicular to it, x = y x z."""
    y = unit(y)
    z = unit(perpendicular(z_hint, y))
    return np.stack([np.cross(y, z), y, z], axis=-1)


def median_length(a: np.ndarray, b: np.ndarray) -> float:
    """The median over the frames of ``|a - b|`` [m]."""
    return float(np.median(np.linalg.norm(a - b, axis=1)))
