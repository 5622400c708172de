"""Contact frames: the rotation of each sole, world from sole.

A contact's rotation ``R`` (3, 3) has the columns sole x (along the sole), sole y
(across it) and the outward sole normal n, all in world coordinates, so a vector
``v_s`` in the sole frame is ``v = R v_s`` in the world and ``v_s = R^T v``. A sole
on horizontal ground turned by ``yaw`` about z is ``R = Rz(yaw)``.

A matrix is accepted as a rotation when ``max |R^T R - I| <= ROTATION_TOLERANCE``
and ``|det R - 1| <= ROTATION_TOLERANCE`` (entry-wise, dimensionless). A sole counts
as horizontal when its normal is world z within ``HORIZONTAL_TOLERANCE`` (largest of
``|n_x|``, ``|n_y|``; 1e-9, a tilt of a nanoradian, so that soles placed by inverse
kinematics to its tolerance count as flat); such a sole is stored exactly as ``Rz(yaw)`` with ``cos yaw``,
``sin yaw`` taken from its first column, so problems on flat ground follow the
yaw-only code paths whichever way their frames were given.
"""

from __future__ import annotations

import numpy as np

__all__ = ["HORIZONTAL_TOLERANCE", "ROTATION_TOLERANCE", "check_rotations", "contact_frames", "is_horizontal", "tilted",
           "yaw_rotations"]

#: largest entry of |R^T R - I| and |det R - 1| of an accepted rotation
ROTATION_TOLERANCE = 1e-6
#: largest |n_x|, |n_y| of a sole normal taken as world z (horizontal sole)
HORIZONTAL_TOLERANCE = 1e-9


def yaw_rotations(cos: np.ndarray, sin: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations about z with the given cosines and sines (same shape)."""
    out = np.zeros(np.shape(cos) + (3, 3))
    out[..., 0, 0], out[..., 0, 1] = cos, -sin
    out[..., 1, 0], out[..., 1, 1] = sin, cos
    out[..., 2, 2] = 1.0
    return out


def _tilt(rotation: np.ndarray) -> np.ndarray:
    """(...) largest horizontal component ``max(|n_x|, |n_y|)`` of the sole normals; 1 for
    a normal pointing down (``n_z < 0``: a ceiling, never a horizontal floor)."""
    tilt = np.maximum(np.abs(rotation[..., 0, 2]), np.abs(rotation[..., 1, 2]))
    return np.where(rotation[..., 2, 2] < 0, 1.0, tilt)


def tilted(rotation: np.ndarray) -> np.ndarray:
    """(...) True where the frame's normal is more than :data:`HORIZONTAL_TOLERANCE`
    from world z (the sole is not horizontal)."""
    return _tilt(rotation) > HORIZONTAL_TOLERANCE


def is_horizontal(rotation: np.ndarray) -> bool:
    """Whether every frame of ``rotation`` (..., 3, 3) has its normal within
    :data:`HORIZONTAL_TOLERANCE` of world z."""
    return bool((_tilt(rotation) <= HORIZONTAL_TOLERANCE).all())


def check_rotations(rotation: np.ndarray, error) -> None:
    """``error`` naming the first (sample, contact) whose matrix is not a rotation."""
    gram = np.einsum("tnki,tnkj->tnij", rotation, rotation) - np.eye(3)
    deviation = np.abs(gram).max(axis=(2, 3))
    det = np.linalg.det(rotation)
    bad = (deviation > ROTATION_TOLERANCE) | (np.abs(det - 1.0) > ROTATION_TOLERANCE)
    if bad.any():
        t, k = np.argwhere(bad)[0]
        why = (f"its columns are not orthonormal (max |R^T R - I| = {deviation[t, k]:.3g})"
               if deviation[t, k] > ROTATION_TOLERANCE else
               f"its determinant is {det[t, k]:.6g}, not +1 (a reflection)")
        raise error(f"contact_rotation at sample {t}, contact {k} is not a rotation: {why}; "
                    f"tolerance {ROTATION_TOLERANCE:g}")


def contact_frames(contact_rotation, contact_yaw, t: int, n: int, error):
    """Canonical frames of T samples and N contacts from ``contact_rotation``
    (T, N, 3, 3) or (N, 3, 3) (world from sole), checked, and the optional
    ``contact_yaw`` (T, N) [rad] given with it.

    With both, they are accepted only when every rotation is horizontal and turned by
    the given yaw (within ``ROTATION_TOLERANCE`` on cos and sin); otherwise ``error``
    names the sample and contact. Returns ``(rotation, yaw, horizontal)``: (T, N, 3, 3),
    (T, N) the heading of each sole's x axis ``atan2(R_yx, R_xx)``, and a bool, True
    when every sole is horizontal."""
    rotation = np.asarray(contact_rotation, dtype=float)
    if rotation.shape == (n, 3, 3):
        rotation = np.broadcast_to(rotation, (t, n, 3, 3))
    if rotation.shape != (t, n, 3, 3):
        raise error(f"contact_rotation must have shape (T, N, 3, 3) = {(t, n, 3, 3)} or "
                    f"(N, 3, 3), got {rotation.shape}")
    finite = np.isfinite(rotation).all(axis=(2, 3))
    if not finite.all():
        tt, k = np.argwhere(~finite)[0]
        raise error(f"contact_rotation has a non-finite value at sample {tt}, contact {k}")
    check_rotations(rotation, error)
    tilt = _tilt(rotation)
    horizontal = bool((tilt <= HORIZONTAL_TOLERANCE).all())
    yaw = np.arctan2(rotation[..., 1, 0], rotation[..., 0, 0])
    if contact_yaw is not None:
        given = np.asarray(contact_yaw, dtype=float)
        if given.shape != (t, n):
            raise error(f"contact_yaw must have shape (T, N) = {(t, n)}, got {given.shape}")
        mismatch = (tilt > HORIZONTAL_TOLERANCE) | (
            np.abs(np.cos(given) - rotation[..., 0, 0]) > ROTATION_TOLERANCE) | (
            np.abs(np.sin(given) - rotation[..., 1, 0]) > ROTATION_TOLERANCE)
        if mismatch.any():
            tt, k = np.argwhere(mismatch)[0]
            raise error(f"contact_yaw and contact_rotation disagree at sample {tt}, contact {k}: "
                        "give one of them (contact_yaw is the shorthand of horizontal soles, "
                        "R = Rz(yaw))")
    if horizontal:
        exact = (rotation[..., 2, 2] == 1.0).all() and not rotation[..., 2, :2].any() \
            and not rotation[..., :2, 2].any()
        if not exact:  # horizontal within tolerance: store Rz of the x axis' heading
            c, s = rotation[..., 0, 0], rotation[..., 1, 0]
            norm = np.hypot(c, s)
            rotation = yaw_rotations(c / norm, s / norm)
    return np.array(rotation), yaw, horizontal
