"""Validation of the arrays a :class:`~grfdist.problem.Problem` is built from.

Each check returns a float (or bool) copy of its input in the expected shape and
raises ``error`` (the caller's exception class, :class:`~grfdist.problem.ProblemError`
for a Problem) with a message naming the field and, where it applies, the sample or
index. Units are those of the Problem's fields (SI: s, m, N, N m, rad).
"""

from __future__ import annotations

import reprlib

import numpy as np

from .rotations import contact_frames, yaw_rotations

__all__ = ["check_body_side", "contact_names", "float_array", "gravity_magnitude", "per_contact",
           "positive_mass", "positive_sizes", "real_number", "sample_times", "selected_samples",
           "shaped_array", "sole_frames"]


def float_array(name: str, value, shape_text: str, error) -> np.ndarray:
    """``value`` as a float array (any shape); non-numeric or ragged input names the
    field and the expected shape ``shape_text``."""
    if value is None:
        raise error(f"{name} is missing: expected numbers with shape {shape_text}")
    if isinstance(value, (str, bytes, dict, set)):
        raise error(f"{name} must be numbers with shape {shape_text}, got {type(value).__name__}")
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "USVcb":
            kind = {"c": "complex", "b": "booleans"}.get(raw.dtype.kind, "text")
            raise error(f"{name} must be real numbers with shape {shape_text}, got {kind}")
        return np.array(raw, dtype=float)
    except error:
        raise
    except (TypeError, ValueError, OverflowError) as exc:
        reason = "ragged (rows of different lengths)" if "inhomogeneous" in str(exc) or \
            "sequence" in str(exc) else "not numeric"
        raise error(f"{name} must be numbers with shape {shape_text}: the input is {reason}") from None


def shaped_array(name: str, value, shape: tuple[int, ...], shape_text: str, error) -> np.ndarray:
    """A read-only float array of exactly ``shape``, every entry finite; a non-finite
    entry is named by its sample (fields with a leading time axis, ``shape_text``
    starting ``(T``) or its index."""
    array = float_array(name, value, shape_text, error)
    if array.shape != shape:
        raise error(f"{name} must have shape {shape_text} = {shape}, got {array.shape}")
    bad = ~np.isfinite(array)
    if bad.any():
        first = np.argwhere(bad)[0]
        where = f"sample {first[0]}" if array.ndim >= 1 and shape_text.startswith("(T") else \
            f"index {tuple(int(i) for i in first)}"
        raise error(f"{name} has a non-finite value at {where}")
    array.setflags(write=False)
    return array


def per_contact(name: str, value, n: int, error) -> np.ndarray:
    """A scalar or an (N,) array, broadcast to a read-only (N,) array (``n`` = N)."""
    array = float_array(name, value, "(N,) or a scalar", error)
    if array.ndim == 0:
        array = np.full(n, float(array))
    return shaped_array(name, array, (n,), "(N,)", error)


def positive_sizes(named: tuple[tuple[str, np.ndarray], ...], error) -> None:
    """Every entry of each ``(name, (N,) array)`` pair must be > 0 (sole half sizes
    [m], friction coefficients); the first offender names its contact."""
    for name, arr in named:
        if (arr <= 0).any():
            k = int(np.argmax(arr <= 0))
            raise error(f"{name} must be positive, got {arr[k]} for contact {k}")


def real_number(name: str, value, unit: str, error) -> float:
    """``value`` as a float; a bool, a string or anything ``float()`` refuses raises
    ``error`` naming ``name`` and its ``unit`` (``True`` is not 1 kg, ``"60"`` is text)."""
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise error(f"{name} must be a number in {unit}, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be a number in {unit}, got {value!r}") from None


def positive_mass(mass, accepted: str, error) -> float:
    """``mass`` as a positive finite float [kg]; ``accepted`` (e.g. ``"kg or None"``) is
    what the message says the argument takes."""
    mass = real_number("mass", mass, accepted, error)
    if not np.isfinite(mass) or mass <= 0:
        raise error(f"mass must be positive and finite, got {mass} kg")
    return mass


def gravity_magnitude(gravity, error) -> float:
    """``gravity`` as a positive finite magnitude ``|g|`` [m/s^2]."""
    gravity = real_number("gravity", gravity, "m/s^2", error)
    if not np.isfinite(gravity) or gravity <= 0:
        raise error(f"gravity must be a positive magnitude in m/s^2, got {gravity}")
    return gravity


def sole_frames(contact_rotation, contact_yaw, t: int, n: int, error):
    """``(rotation (T, N, 3, 3), contact_yaw (T, N) [rad], horizontal)`` of the soles:
    from ``contact_yaw`` alone ``R = Rz(yaw)`` (neither given: yaw 0), else from
    ``contact_rotation`` (world from sole, checked by
    :func:`grfdist.rotations.contact_frames` against ``contact_yaw`` when both are
    given). The rotation is left writable; the yaw is read-only."""
    if contact_rotation is None:
        if contact_yaw is None:
            contact_yaw = np.zeros((t, n))
        contact_yaw = shaped_array("contact_yaw", contact_yaw, (t, n), "(T, N)", error)
        return yaw_rotations(np.cos(contact_yaw), np.sin(contact_yaw)), contact_yaw, True
    if contact_yaw is not None:
        contact_yaw = shaped_array("contact_yaw", contact_yaw, (t, n), "(T, N)", error)
    rotation = float_array("contact_rotation", contact_rotation, "(T, N, 3, 3) or (N, 3, 3)", error)
    rotation, contact_yaw, horizontal = contact_frames(rotation, contact_yaw, t, n, error)
    contact_yaw.setflags(write=False)
    return rotation, contact_yaw, horizontal


def contact_names(names, n: int, error) -> tuple[str, ...]:
    """``n`` distinct contact names as strings; None gives ``("L", "R")`` for two
    contacts, else ``c0, c1, ...``."""
    if names is None:
        names = ("L", "R") if n == 2 else tuple(f"c{k}" for k in range(n))
    if isinstance(names, (str, bytes)) or not hasattr(names, "__iter__"):
        raise error(f"names must be a sequence of {n} distinct strings, got {names!r}")
    names = tuple(names)
    bad = [x for x in names if not isinstance(x, str) or not x.strip()]
    if bad:
        raise error(f"names must be {n} distinct non-empty strings, got {bad[0]!r} in {names}")
    names = tuple(str(x) for x in names)
    if len(names) != n or len(set(names)) != n:
        raise error(f"names must be {n} distinct strings, got {names}")
    return names


def sample_times(time, t: int, error) -> np.ndarray:
    """Read-only (T,) sample times [s], strictly increasing; None numbers the samples
    0, 1, 2, ..."""
    if time is None:
        time = np.arange(t, dtype=float)
    time = shaped_array("time", time, (t,), "(T,)", error)
    if t > 1 and (np.diff(time) <= 0).any():
        k = int(np.argmax(np.diff(time) <= 0)) + 1
        raise error(f"time must increase strictly; it does not at sample {k}")
    return time


def _first_behind(points: np.ndarray, rotation: np.ndarray, support: np.ndarray,
                  com: np.ndarray):
    """``(t, k, side)`` of the first supporting (sample, contact) whose point ``points[t,
    k]`` is not behind the CoM along its sole normal, ``side = (c - point) . n <= 0``
    [m]; None when there is none."""
    side = np.einsum("tnj,tnj->tn", com[:, None, :] - points, rotation[..., 2])
    bad = support & (side <= 0)
    if not bad.any():
        return None
    t, k = np.argwhere(bad)[0]
    return t, k, side[t, k]


def check_body_side(rotation: np.ndarray, positions: np.ndarray, support: np.ndarray,
                    com: np.ndarray, error: type[Exception]) -> None:
    """``error`` naming the first supporting (sample, contact) whose outward normal
    points away from the body: the CoM behind the contact surface, ``(c - o) . n <= 0``
    (DESIGN section 7: the normal points toward the body). ``diag(1, -1, -1)`` is a proper
    rotation, but under a standing body its normal points into the ground."""
    found = _first_behind(positions, rotation, support, com)
    if found is not None:
        t, k, side = found
        n = rotation[t, k, :, 2]
        raise error(
            f"contact_rotation at sample {t}, contact {k}: the sole normal "
            f"({n[0]:.3g}, {n[1]:.3g}, {n[2]:.3g}) points away from the body (the CoM is "
            f"{-side:.3g} m behind the contact surface); the third column of R is the "
            "outward normal, toward the body")


def check_ankle_heights(ankle_offset: np.ndarray, error: type[Exception]) -> None:
    """``error`` naming the first contact whose ankle lies below its sole surface:
    ``ankle_offset[k, 2]`` is the ankle's height ``h_0`` along the sole normal [m], >= 0."""
    below = np.flatnonzero(ankle_offset[:, 2] < 0)
    if below.size:
        k = int(below[0])
        raise error(f"ankle_offset of contact {k}: height {ankle_offset[k, 2]:.6g} m is below the "
                    "sole surface; the third component is the ankle's height along the sole normal, >= 0")


def check_ankles_below_com(rotation: np.ndarray, positions: np.ndarray, ankle_offset: np.ndarray,
                           support: np.ndarray, com: np.ndarray, error: type[Exception]) -> None:
    """``error`` naming the first supporting (sample, contact) whose ankle point
    ``a = o + R ankle_offset`` is not between the sole and the CoM along the normal:
    ``(c - a) . n <= 0`` (an ankle height above the CoM, in wrong units or on the wrong axis)."""
    ankles = positions + np.einsum("tnij,nj->tni", rotation, ankle_offset)
    found = _first_behind(ankles, rotation, support, com)
    if found is not None:
        t, k, side = found
        raise error(f"ankle_offset of contact {k} at sample {t}: the ankle ({ankle_offset[k, 2]:.6g} m "
                    f"above the sole) is {-side:.3g} m beyond the CoM along the sole normal; "
                    "the ankle must lie between the sole and the CoM")


def selected_samples(rotation: np.ndarray, index, error: type[Exception]) -> np.ndarray:
    """``rotation[index]`` (T, N, 3, 3) of a ``Problem.select`` index, or ``error`` where
    ``index`` is not a slice, integers in [-T, T) or a mask of T booleans."""
    n = rotation.shape[0]
    usage = f"a slice, integers in [-T, T) or a mask of T booleans, T = {n}"
    try:
        picked = rotation[index]
    except (IndexError, TypeError, ValueError) as exc:
        raise error(f"select: {_shown(index)} does not index the {n} samples ({usage}): {exc}") from None
    if picked.ndim != 4:  # a lone boolean, a 2-D index: not a choice of samples
        raise error(f"select: {_shown(index)} does not pick samples along the time axis ({usage})")
    return picked


def _shown(index) -> str:
    """A short one-line repr of a bad ``select`` index (formed only for the error: the
    repr of a long mask costs more than the selection itself)."""
    return reprlib.repr(index).replace("\n", " ")
