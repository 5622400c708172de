"""Contact constraints of rectangular soles: the contact wrench cone (CWC).

The wrench ``w = (f, tau)`` of a sole is taken at the sole centre. In the sole frame
(x along the sole, half-length X, half-width Y [m], z the sole normal) Caron, Pham &
Nakamura (ICRA 2015) give the cone spanned by four corner contacts, each with the
friction pyramid ``|f_x| <= mu f_z``, ``|f_y| <= mu f_z``, as 16 linear rows
``U w <= 0``:

- friction (4):  ``|f_x| <= mu f_z``, ``|f_y| <= mu f_z``
- CoP (4):       ``|tau_x| <= Y f_z``, ``|tau_y| <= X f_z``
- yaw (8):       ``tau_min <= tau_z <= tau_max`` with
  ``tau_min = -mu (X + Y) f_z + |Y f_x - mu tau_x| + |X f_y - mu tau_y|``,
  ``tau_max = +mu (X + Y) f_z - |Y f_x + mu tau_x| - |X f_y + mu tau_y|``.

Friction scaling used by grfdist (the QP path): ``mu_pyramid = mu / sqrt(2)``, the
pyramid *inscribed* in the circular cone ``||f_t|| <= mu f_z``. The 16 rows with
``mu_pyramid`` are therefore exactly the cone spanned by the four corner inner pyramids,
an inner approximation of the cone spanned by the four corner circular cones: every
wrench they admit is physically realisable, at the price of up to 1 - 1/sqrt(2) (29 %)
of friction in the diagonal directions. The conic path (``min_friction``) uses the
exact circular cone ``||(f_x, f_y)|| <= mu f_z`` instead.

The rows are rotated to the world with the sole's frame ``R`` (world from sole,
:mod:`grfdist.rotations`): ``U_world = U_sole blockdiag(R^T, R^T)``, since the sole-frame
wrench is ``(R^T f, R^T tau)``; horizontal soles have ``R = Rz(yaw)``. A CoP margin
``m`` [m] shrinks the sole to ``X - m, Y - m`` in every row (the cone of the smaller
sole, which is conservative).
"""

from __future__ import annotations

import numpy as np

from .rotations import yaw_rotations
from .problem import Problem

__all__ = [
    "PYRAMID_SCALING",
    "ROWS",
    "contact_inequalities",
    "pyramid_coefficient",
    "sole_inequalities",
    "sole_wrench_cone",
    "world_wrench_cone",
]

#: mu_pyramid = PYRAMID_SCALING * mu (inner pyramid of the circular friction cone)
PYRAMID_SCALING = 1.0 / np.sqrt(2.0)

#: row blocks of the 16-row cone
ROWS = {"friction": slice(0, 4), "cop": slice(4, 8), "yaw": slice(8, 16)}


def pyramid_coefficient(mu) -> np.ndarray:
    """Coefficient of the inner friction pyramid, ``mu / sqrt(2)``."""
    return np.asarray(mu, dtype=float) * PYRAMID_SCALING


def sole_wrench_cone(mu, half_length, half_width) -> np.ndarray:
    """(..., 16, 6) rows ``U`` with ``U w <= 0`` in the sole frame, ``w = (f, tau)`` at
    the sole centre [N, N m]. ``mu`` is the coefficient used in the rows as given (pass
    :func:`pyramid_coefficient` of the physical coefficient for grfdist's inner
    approximation); ``half_length`` X and ``half_width`` Y in m. Arguments broadcast."""
    mu, x, y = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (mu, half_length, half_width)))
    u = np.zeros(mu.shape + (16, 6))
    one = np.ones_like(mu)
    # friction: +-f_x - mu f_z <= 0, +-f_y - mu f_z <= 0
    for row, (axis, sign) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
        u[..., row, axis] = sign * one
        u[..., row, 2] = -mu
    # CoP: +-tau_x - Y f_z <= 0, +-tau_y - X f_z <= 0
    for row, (axis, sign, size) in enumerate(((3, 1, y), (3, -1, y), (4, 1, x), (4, -1, x))):
        u[..., 4 + row, axis] = sign * one
        u[..., 4 + row, 2] = -size
    # yaw: tau_min <= tau_z and tau_z <= tau_max, the absolute values spelled out
    row = 8
    for side in (-1.0, 1.0):  # -1: tau_min row, +1: tau_max row
        for s1 in (1.0, -1.0):
            for s2 in (1.0, -1.0):
                u[..., row, 0] = s1 * y
                u[..., row, 1] = s2 * x
                u[..., row, 3] = s1 * side * mu
                u[..., row, 4] = s2 * side * mu
                u[..., row, 2] = -mu * (x + y)
                u[..., row, 5] = side * one
                row += 1
    return u


def _rotated_rows(u: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Rows ``u`` (..., r, 6) of a sole with frame ``rotation`` (..., 3, 3) expressed in
    the world: a row acts on ``w_sole = blockdiag(R^T, R^T) w_world``, so its world
    form is ``blockdiag(R, R) u`` (each 3-block of the row turned by R)."""
    R = rotation[..., None, :, :]  # (..., 1, 3, 3)
    shape = np.broadcast_shapes(u.shape[:-2], rotation.shape[:-2]) + u.shape[-2:]
    out = np.empty(shape)
    for block in (0, 3):
        part = u[..., block:block + 3]
        for i in range(3):
            out[..., block + i] = (R[..., i, 0] * part[..., 0] + R[..., i, 1] * part[..., 1]
                                   + R[..., i, 2] * part[..., 2])
    return out


def world_wrench_cone(mu, half_length, half_width, yaw=None, *, rotation=None) -> np.ndarray:
    """(..., 16, 6) cone rows acting on the centre wrench expressed in the world frame,
    for a sole with frame ``rotation`` (..., 3, 3) (world from sole) or, on horizontal
    ground, turned by ``yaw`` [rad] about z (give one; arguments broadcast)."""
    if (yaw is None) == (rotation is None):
        raise ValueError("world_wrench_cone needs exactly one of yaw and rotation")
    if rotation is None:
        yaw = np.asarray(yaw, dtype=float)
        rotation = yaw_rotations(np.cos(yaw), np.sin(yaw))
    return _rotated_rows(sole_wrench_cone(mu, half_length, half_width), np.asarray(rotation, dtype=float))


def sole_inequalities(problem: Problem, contacts: np.ndarray, *,
                      blocks=("friction", "cop", "yaw"), min_normal_force: float = 0.0,
                      cop_margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The rows of :func:`contact_inequalities` acting on *sole-frame* centre wrenches:
    they do not depend on the sample. Returns ``G`` (r, 6 n) block-diagonal and ``h``
    (r,), rows per contact as in :func:`contact_inequalities`."""
    contacts = np.asarray(contacts)
    half_length = problem.half_length[contacts] - cop_margin
    half_width = problem.half_width[contacts] - cop_margin
    if (half_length <= 0).any() or (half_width <= 0).any():
        raise ValueError(f"cop_margin {cop_margin} m leaves no sole: half sizes are "
                         f"{problem.half_length[contacts]} x {problem.half_width[contacts]} m")
    rows = np.concatenate([np.arange(16)[ROWS[b]] for b in blocks])
    cones = sole_wrench_cone(pyramid_coefficient(problem.friction[contacts]), half_length,
                             half_width)[:, rows, :]  # (n, r_k, 6)
    n, r_k = cones.shape[:2]
    per = r_k + 1
    g = np.zeros((n * per, 6 * n))
    h = np.zeros(n * per)
    for j in range(n):
        g[j * per:j * per + r_k, 6 * j:6 * j + 6] = cones[j]
        g[j * per + r_k, 6 * j + 2] = -1.0
        h[j * per + r_k] = -min_normal_force
    return g, h


def contact_inequalities(problem: Problem, samples: np.ndarray, contacts: np.ndarray, *,
                         blocks=("friction", "cop", "yaw"), min_normal_force: float = 0.0,
                         cop_margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Inequalities ``G x <= h`` of the supporting ``contacts`` at ``samples``.

    ``x`` stacks the world-frame centre wrenches ``(f_k, tau_k)`` of ``contacts`` (6 per
    contact, in that order); swing contacts have no variables, so they carry exactly
    zero. Rows per contact: the chosen ``blocks`` of the 16-row cone (inner pyramid
    ``mu / sqrt(2)``, sole shrunk by ``cop_margin`` [m]) and ``-f_z <= -min_normal_force``
    [N]. Returns ``G`` (S, r, 6 n) and ``h`` (S, r).
    """
    contacts = np.asarray(contacts)
    samples = np.asarray(samples)
    g_sole, h_sole = sole_inequalities(problem, contacts, blocks=blocks,
                                       min_normal_force=min_normal_force, cop_margin=cop_margin)
    n = contacts.size
    per = g_sole.shape[0] // n
    g = np.zeros((samples.size,) + g_sole.shape)
    for j in range(n):
        block = (slice(j * per, (j + 1) * per), slice(6 * j, 6 * j + 6))
        frames = problem.contact_rotation[samples, contacts[j]].reshape(samples.size, 9)
        # a sole keeps its frame through a stance: rotate once per run of equal frames
        starts = np.r_[True, (frames[1:] != frames[:-1]).any(axis=1)]
        rotated = _rotated_rows(g_sole[block], frames[starts].reshape(-1, 3, 3))
        g[:, block[0], block[1]] = rotated[np.cumsum(starts) - 1]
    return g, np.broadcast_to(h_sole, (samples.size, h_sole.size)).copy()
