"""The force-distribution problem of a whole trajectory.

A :class:`Problem` holds, for T time samples and N contacts, the total contact
wrench the ground must supply (the *demand*) and the contacts that may supply it.

Conventions (world frame, z up, SI units):

- demand force ``F = m (c'' - g)`` [N], with ``g = (0, 0, -gravity)``;
- demand moment about the world origin ``M_O = c x F + Ldot_G`` [N m];
- contact k is a rectangular sole centred at ``contact_positions[:, k]`` [m],
  half-length ``half_length[k]`` along the sole's x axis and half-width
  ``half_width[k]`` [m], with the frame ``contact_rotation[:, k]`` (world from sole:
  columns sole x, sole y, outward normal; :mod:`grfdist.rotations`). ``contact_yaw``
  [rad] is the shorthand of horizontal soles, ``R = Rz(yaw)``;
- forces are exerted *by the ground on the robot*.

Every strategy reads only the demand wrench and the contacts, so a Problem built
from a CoM motion (:meth:`Problem.from_arrays`) and one built from a measured total
wrench (:meth:`Problem.from_wrench`) are solved the same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Sequence

import numpy as np

from .errors import GrfdistError
from .problem_arrays import (check_ankle_heights, check_ankles_below_com, check_body_side,
                             contact_names, float_array, gravity_magnitude, per_contact,
                             positive_mass, positive_sizes, sample_times, selected_samples,
                             shaped_array, sole_frames)
from .rotations import is_horizontal

__all__ = ["Problem", "ProblemError", "line_of_action_point", "support_mask"]


class ProblemError(GrfdistError, ValueError):
    """Invalid problem data; the message names the field and, where it applies, the sample."""


# the checks of :mod:`.problem_arrays`, raising ProblemError
_float_array = partial(float_array, error=ProblemError)
_as_float_array = partial(shaped_array, error=ProblemError)
_per_contact = partial(per_contact, error=ProblemError)
_check_gravity = partial(gravity_magnitude, error=ProblemError)


@dataclass(frozen=True, eq=False)
class Problem:
    """Demand wrench and contacts of a trajectory (arrays with a leading time axis).

    Build it with :meth:`from_arrays` (CoM motion) or :meth:`from_wrench` (total
    wrench); the constructor itself takes already validated arrays.
    """

    time: np.ndarray  # (T,) s
    force: np.ndarray  # (T, 3) N, total contact force F
    moment: np.ndarray  # (T, 3) N m, total contact moment about the world origin M_O
    contact_positions: np.ndarray  # (T, N, 3) m, sole centres
    support: np.ndarray  # (T, N) bool
    half_length: np.ndarray  # (N,) m
    half_width: np.ndarray  # (N,) m
    contact_yaw: np.ndarray  # (T, N) rad, heading of each sole's x axis, atan2(R_yx, R_xx)
    friction: np.ndarray  # (N,)
    ankle_offset: np.ndarray  # (N, 3) m, in the sole frame; z is the ankle height h_0
    names: tuple[str, ...]
    gravity: float = 9.81  # m/s^2
    mass: float | None = None  # kg; None when built from a wrench without a known mass
    com: np.ndarray | None = None  # (T, 3) m
    com_acc: np.ndarray | None = None  # (T, 3) m/s^2
    angmom_rate: np.ndarray | None = None  # (T, 3) N m, Ldot_G
    contact_rotation: np.ndarray | None = None  # (T, N, 3, 3), world from sole (set by _build)
    horizontal_soles: bool = True  # every sole's normal is world z (see grfdist.rotations)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------ builders
    @classmethod
    def from_arrays(
        cls,
        *,
        mass: float,
        com,
        com_acc,
        contact_positions,
        support,
        half_length,
        half_width,
        friction,
        angmom_rate=None,
        contact_yaw=None,
        contact_rotation=None,
        ankle_offset=None,
        gravity: float = 9.81,
        names: Sequence[str] | None = None,
        time=None,
    ) -> "Problem":
        """Problem from a CoM motion: ``F = m (c'' - g)``, ``M_O = c x F + Ldot_G``.

        Contact frames: ``contact_rotation`` (world from sole, :mod:`grfdist.rotations`;
        each matrix must be a rotation within ``rotations.ROTATION_TOLERANCE``), or
        ``contact_yaw`` for horizontal soles (``R = Rz(yaw)``), or neither (yaw 0). Both
        together are accepted only when they describe the same horizontal soles.

        Parameters
        ----------
        mass : float
            Body mass m [kg].
        com, com_acc : array_like
            (T, 3) centre of mass c [m] and its acceleration c'' [m/s^2].
        contact_positions, support : array_like
            (T, N, 3) sole centres [m]; (T, N) bool, the supporting contacts.
        half_length, half_width, friction : float or array_like
            (N,) or scalars: the sole's half sizes [m] and friction coefficients.
        angmom_rate : array_like, optional
            (T, 3) Ldot_G [N m]; None means 0 (point mass / non-rotating trunk).
        contact_yaw, contact_rotation : array_like, optional
            (T, N) yaw of horizontal soles [rad]; (T, N, 3, 3) or (N, 3, 3) rotations.
        ankle_offset : array_like, optional
            (N, 3) ankle point in the sole frame [m]; its height (z) is >= 0 and puts
            the ankle between the sole and the CoM along the sole's normal.
        gravity, names, time : optional
            g [m/s^2] along -z; contact names; (T,) sample times [s] (None: 0, 1, ...).

        Returns
        -------
        Problem

        Raises
        ------
        ProblemError
            A shape, a non-finite value, a non-positive size or mass, or a matrix that
            is not a rotation; the message names the argument (and sample, contact).
        """
        mass = positive_mass(mass, "kg", ProblemError)
        gravity = _check_gravity(gravity)
        com_arr = _float_array("com", com, "(T, 3)")
        if com_arr.ndim != 2:
            raise ProblemError(f"com must have shape (T, 3), got {com_arr.shape}")
        t = com_arr.shape[0]
        com = _as_float_array("com", com_arr, (t, 3), "(T, 3)")
        com_acc = _as_float_array("com_acc", com_acc, (t, 3), "(T, 3)")
        if angmom_rate is None:
            angmom_rate = np.zeros((t, 3))
        angmom_rate = _as_float_array("angmom_rate", angmom_rate, (t, 3), "(T, 3)")
        g_vec = np.array([0.0, 0.0, -gravity])
        force = mass * (com_acc - g_vec)
        moment = np.cross(com, force) + angmom_rate
        return cls._build(
            force=force, moment=moment, contact_positions=contact_positions, support=support,
            half_length=half_length, half_width=half_width, friction=friction,
            contact_yaw=contact_yaw, contact_rotation=contact_rotation, ankle_offset=ankle_offset,
            gravity=gravity, names=names, time=time, mass=mass, com=com, com_acc=com_acc,
            angmom_rate=angmom_rate)

    @classmethod
    def from_wrench(
        cls,
        *,
        force,
        moment,
        contact_positions,
        support,
        half_length,
        half_width,
        friction,
        contact_yaw=None,
        contact_rotation=None,
        ankle_offset=None,
        gravity: float = 9.81,
        names: Sequence[str] | None = None,
        time=None,
        mass: float | None = None,
        com=None,
    ) -> "Problem":
        """Problem from a total contact wrench (for example the sum of force plates).

        Parameters
        ----------
        force : array_like
            (T, 3) total contact force F [N].
        moment : array_like
            (T, 3) its moment M_O about the world origin [N m].
        contact_positions, support, half_length, half_width, friction, contact_yaw, contact_rotation, ankle_offset, gravity, names, time
            As in :meth:`from_arrays`.
        mass : float, optional
            Body mass [kg], used only to express results in body weight.
        com : array_like, optional
            (T, 3) centre of mass [m], only to refuse a supporting sole whose normal points
            away from it, or an ankle beyond it along the sole normal, as
            :meth:`from_arrays` does (not stored; without it, unchecked).

        Returns
        -------
        Problem

        Raises
        ------
        ProblemError
            As in :meth:`from_arrays`.
        """
        if mass is not None:
            mass = positive_mass(mass, "kg or None", ProblemError)
        problem = cls._build(
            force=force, moment=moment, contact_positions=contact_positions, support=support,
            half_length=half_length, half_width=half_width, friction=friction,
            contact_yaw=contact_yaw, contact_rotation=contact_rotation, ankle_offset=ankle_offset,
            gravity=_check_gravity(gravity), names=names, time=time, mass=mass)
        if com is not None:
            com = _as_float_array("com", _float_array("com", com, "(T, 3)"), (problem.n_samples, 3), "(T, 3)")
            check_body_side(problem.contact_rotation, problem.contact_positions, problem.support, com, ProblemError)
            check_ankles_below_com(problem.contact_rotation, problem.contact_positions, problem.ankle_offset,
                                   problem.support, com, ProblemError)
        return problem

    @classmethod
    def _build(cls, *, force, moment, contact_positions, support, half_length, half_width,
               friction, contact_yaw, ankle_offset, gravity, names, time, mass,
               com=None, com_acc=None, angmom_rate=None, contact_rotation=None,
               checked_frames=None) -> "Problem":
        force_arr = _float_array("force", force, "(T, 3)")
        if force_arr.ndim != 2 or force_arr.shape[0] == 0:
            raise ProblemError(f"force must have shape (T, 3) with T >= 1, got {force_arr.shape}")
        t = force_arr.shape[0]
        force = _as_float_array("force", force_arr, (t, 3), "(T, 3)")
        moment = _as_float_array("moment", moment, (t, 3), "(T, 3)")
        positions = _float_array("contact_positions", contact_positions, "(T, N, 3)")
        if positions.ndim != 3 or positions.shape[0] != t or positions.shape[2] != 3:
            raise ProblemError(
                f"contact_positions must have shape (T, N, 3) with T = {t}, got {positions.shape}")
        n = positions.shape[1]
        if n < 1:
            raise ProblemError("contact_positions must describe at least one contact (N >= 1)")
        positions = _as_float_array("contact_positions", positions, (t, n, 3), "(T, N, 3)")

        try:
            support_arr = np.asarray(support)
        except (TypeError, ValueError):
            raise ProblemError(f"support must be booleans with shape (T, N) = {(t, n)}: "
                               "the input is ragged") from None
        if support_arr.shape != (t, n):
            raise ProblemError(f"support must have shape (T, N) = {(t, n)}, got {support_arr.shape}")
        support_arr = support_mask(support_arr, ProblemError)
        no_support = ~support_arr.any(axis=1)
        if no_support.any():
            first = int(np.argmax(no_support))
            raise ProblemError(f"support: no supporting contact at sample {first}; "
                               "every sample needs at least one contact on the ground")

        half_length = _per_contact("half_length", half_length, n)
        half_width = _per_contact("half_width", half_width, n)
        friction = _per_contact("friction", friction, n)
        positive_sizes((("half_length", half_length), ("half_width", half_width), ("friction", friction)),
                       ProblemError)

        if checked_frames is not None:  # frames of a Problem already built (select)
            rotation, contact_yaw, horizontal = checked_frames
        else:
            rotation, contact_yaw, horizontal = sole_frames(contact_rotation, contact_yaw, t, n, ProblemError)
        rotation.setflags(write=False)
        if ankle_offset is None:
            ankle_offset = np.zeros((n, 3))
        ankle_offset = _as_float_array("ankle_offset", ankle_offset, (n, 3), "(N, 3)")
        check_ankle_heights(ankle_offset, ProblemError)

        names = contact_names(names, n, ProblemError)
        time = sample_times(time, t, ProblemError)

        if com is not None:
            check_body_side(rotation, positions, support_arr, com, ProblemError)
            check_ankles_below_com(rotation, positions, ankle_offset, support_arr, com, ProblemError)

        not_pushing = force[:, 2] <= 0
        if not_pushing.any():
            k = int(np.argmax(not_pushing))
            raise ProblemError(
                f"force: the demand's normal component must be positive at every sample, got "
                f"F_z = {force[k, 2]:.6g} N at sample {k}; unilateral contacts cannot pull")

        return cls(time=time, force=force, moment=moment, contact_positions=positions,
                   support=support_arr, half_length=half_length, half_width=half_width,
                   contact_yaw=contact_yaw, friction=friction, ankle_offset=ankle_offset,
                   names=names, gravity=gravity, mass=mass, com=com, com_acc=com_acc,
                   angmom_rate=angmom_rate, contact_rotation=rotation, horizontal_soles=horizontal)

    # ------------------------------------------------------------------ sizes
    @property
    def n_samples(self) -> int:
        return self.force.shape[0]

    @property
    def n_contacts(self) -> int:
        return self.contact_positions.shape[1]

    @property
    def n_support(self) -> np.ndarray:
        """(T,) number of supporting contacts per sample."""
        return self.support.sum(axis=1)

    @property
    def weight(self) -> float | None:
        """Body weight m g [N], or None when the mass is unknown."""
        return None if self.mass is None else self.mass * self.gravity

    # ------------------------------------------------------------------ derived
    @property
    def ground_height(self) -> np.ndarray:
        """(T,) height z_g [m] of the ground plane: mean height of the supporting soles."""
        return self._cached("ground_height", lambda: (
            (self.contact_positions[:, :, 2] * self.support).sum(axis=1) / self.n_support))

    @property
    def zmp(self) -> np.ndarray:
        """(T, 3) ZMP [m]: where the demand's line of action meets the plane z = z_g.

        ``x = (z_g F_x - M_y) / F_z``, ``y = (M_x + z_g F_y) / F_z``, ``z = z_g``.
        """
        return self._cached("zmp", lambda: self.point_on_line_of_action(self.ground_height))

    def point_on_line_of_action(self, height) -> np.ndarray:
        """(T, 3) point of the plane z = ``height`` about which the demand's horizontal
        moment vanishes (the ZMP of that plane), [m]."""
        return line_of_action_point(self.force, self.moment, height)

    @property
    def contact_normals(self) -> np.ndarray:
        """(T, N, 3) outward sole normals n (the third columns of ``contact_rotation``)."""
        return self.contact_rotation[..., 2]

    @property
    def ankle_points(self) -> np.ndarray:
        """(T, N, 3) ankle points [m]: sole centre + R ankle_offset."""
        def compute():
            R = self.contact_rotation
            ox, oy, oz = self.ankle_offset.T
            if self.horizontal_soles:
                c, s = R[..., 0, 0], R[..., 1, 0]
                return self.contact_positions + np.stack(
                    [c * ox - s * oy, s * ox + c * oy, np.broadcast_to(oz, c.shape)], axis=-1)
            return self.contact_positions + np.einsum("tnij,nj->tni", R, self.ankle_offset)
        return self._cached("ankle_points", compute)

    @property
    def heading_yaw(self) -> np.ndarray:
        """(T,) heading [rad]: circular mean of the supporting soles' x-axis headings
        (their yaw angles on horizontal ground)."""
        R = self.contact_rotation
        return self._cached("heading_yaw", lambda: np.arctan2(
            (R[..., 1, 0] * self.support).sum(axis=1), (R[..., 0, 0] * self.support).sum(axis=1)))

    def select(self, index) -> "Problem":
        """A Problem made of the samples ``index`` (a slice, an int array or a mask)."""
        if isinstance(index, (int, np.integer)) and not isinstance(index, (bool, np.bool_)):
            index = [int(index)]
        rotation = selected_samples(self.contact_rotation, index, ProblemError)
        pick = lambda a: None if a is None else a[index]
        horizontal = self.horizontal_soles or is_horizontal(rotation)
        return Problem._build(
            force=self.force[index], moment=self.moment[index],
            contact_positions=self.contact_positions[index], support=self.support[index],
            half_length=self.half_length, half_width=self.half_width, friction=self.friction,
            contact_yaw=None, checked_frames=(rotation, self.contact_yaw[index], horizontal),
            ankle_offset=self.ankle_offset,
            gravity=self.gravity, names=self.names, time=self.time[index], mass=self.mass,
            com=pick(self.com), com_acc=pick(self.com_acc), angmom_rate=pick(self.angmom_rate))

    def _cached(self, key, compute):
        if key not in self._cache:
            value = np.asarray(compute())
            value.setflags(write=False)
            self._cache[key] = value
        return self._cache[key]


def line_of_action_point(force: np.ndarray, moment: np.ndarray, height) -> np.ndarray:
    """(S, 3) point on the plane z = ``height`` about which the wrench (``force`` (S, 3)
    N, ``moment`` (S, 3) N m about the origin) has no horizontal moment:
    ``x = (z F_x - M_y) / F_z``, ``y = (M_x + z F_y) / F_z`` [m]."""
    z = np.broadcast_to(np.asarray(height, dtype=float), force.shape[:1])
    x = (z * force[:, 0] - moment[:, 1]) / force[:, 2]
    y = (moment[:, 0] + z * force[:, 1]) / force[:, 2]
    return np.stack([x, y, z], axis=1)


def support_mask(support, error=ProblemError) -> np.ndarray:
    """A read-only boolean copy of the (T, N) support mask ``support`` (bools or 0/1);
    anything else raises ``error`` naming the field."""
    arr = np.asarray(support)
    if arr.dtype != bool:
        if arr.dtype.kind not in "iuf" or not np.isin(arr, (0, 1)).all():
            raise error("support must be boolean (or 0/1) per sample and contact")
        arr = arr.astype(bool)
    arr = arr.copy()
    arr.setflags(write=False)
    return arr
