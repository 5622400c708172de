"""One split per control tick: :class:`Distributor`, the online interface of a strategy.

A controller asks for one split per tick, 500-1000 times a second. A
:class:`Distributor` is built once per robot and strategy (mass, sole sizes, friction,
number of contacts, the strategy's parameters); its :meth:`Distributor.step` takes the
arrays of one sample and returns that sample's forces, CoPs, free moments and status,
the same numbers :meth:`grfdist.Strategy.solve` gives for a one-sample
:class:`~grfdist.Problem` built by :meth:`~grfdist.Problem.from_arrays` from the same
arrays (to 1e-9; the contract of :mod:`grfdist.strategy` included).

Two paths:

- strategies with a compiled per-sample kernel (:mod:`grfdist.kernels`) run it on
  buffers allocated when the Distributor is built; the kernel is compiled (numba, cached
  on disk) when the Distributor is built, never at ``import grfdist``;
- every other strategy, plug-ins included, takes the generic path: a one-sample Problem
  assembled from the Distributor's checked arrays and ``Strategy.solve``.

Input checks cost next to nothing on the compiled path: numba's dispatch checks the
types (float64 C-contiguous arrays, ``support`` boolean; writable or read-only) and the
kernel the shapes and the finiteness; anything else (lists, other dtypes, strided views)
is converted and checked in Python first, as on the generic path (one ``np.isfinite``
per argument), a few microseconds more. A bad argument is a :class:`DistributorError`
that names it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .errors import GrfdistError
from .problem import Problem
from .problem_arrays import check_body_side, sole_frames
from .registry import get_strategy
from .rotations import check_rotations
from .strategy import Strategy

__all__ = ["Distributor", "DistributorError", "Step"]

_ARGUMENTS = ("com", "com_acc", "contact_positions", "support", "angmom_rate", "contact_rotation")
_UNSURE = -101  # grfdist.kernels.UNSURE (not imported: it would import numba)


class DistributorError(GrfdistError, ValueError):
    """A Distributor cannot be built, or a step's input is invalid (the message names
    the argument)."""


class Step(NamedTuple):
    """One tick's split: ``forces``, ``cops``, ``moments`` (N, 3) [N, m, N m] and the
    :class:`~grfdist.Status` code ``status``. The arrays are the Distributor's own
    buffers, overwritten by its next step: copy them to keep them."""

    forces: np.ndarray
    cops: np.ndarray
    moments: np.ndarray
    status: int


_FLOAT, _BOOL, _VECTOR = np.dtype(float), np.dtype(bool), (3,)


def _array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a C-contiguous float array of ``shape``; a DistributorError naming
    ``name`` otherwise (finiteness is checked by the caller)."""
    if type(value) is not np.ndarray or value.dtype is not _FLOAT or not value.flags.c_contiguous:
        try:
            value = np.ascontiguousarray(value, dtype=float)
        except (TypeError, ValueError):
            raise DistributorError(f"{name} must be numbers with shape {shape}, got {value!r}") from None
    if value.shape != shape:
        raise DistributorError(f"{name} must have shape {shape}, got {value.shape}")
    return value


def _support(value, n: int) -> np.ndarray:
    if type(value) is not np.ndarray or value.dtype is not _BOOL or not value.flags.c_contiguous:
        try:
            raw = np.ascontiguousarray(value)
        except (TypeError, ValueError):
            raise DistributorError(f"support must be {n} booleans, got {value!r}") from None
        if raw.dtype != np.bool_:
            if raw.dtype.kind not in "iuf" or not np.isin(raw, (0, 1)).all():
                raise DistributorError(f"support must be booleans (or 0/1), got {value!r}")
            raw = raw.astype(bool)
        value = raw
    if value.shape != (n,):
        raise DistributorError(f"support must have shape {(n,)}, got {value.shape}")
    return value


def _check_body_side(com, positions, support, rotation) -> None:
    """A DistributorError naming the first supporting contact whose outward sole normal
    (third column of its rotation) points away from the body, ``(c - o_k) . n_k <= 0``
    (:func:`grfdist.problem_arrays.check_body_side`, one sample)."""
    side = ((com - positions) * rotation[:, :, 2]).sum(axis=1)
    if (support & ~(side > 0)).any():  # NaN fails too (the finiteness check names it)
        if not (np.isfinite(com).all() and np.isfinite(positions).all() and np.isfinite(rotation).all()):
            return
        check_body_side(rotation[None], positions[None], support[None], com[None], DistributorError)


class Distributor:
    """The split of one sample at a time by ``strategy`` (a registry name with its
    ``params``, or a built :class:`~grfdist.Strategy`) for a robot of ``mass`` [kg] with
    ``n_contacts`` rectangular soles (``half_length``, ``half_width`` [m] and
    ``friction``, scalars or one value per contact), ``gravity`` [m/s^2] and
    ``ankle_offset`` (N, 3) [m] in the sole frame as in :meth:`Problem.from_arrays`."""

    def __init__(self, strategy, *, mass: float, half_length, half_width, friction, n_contacts: int,
                 gravity: float = 9.81, ankle_offset=None, names=None, **params):
        if isinstance(strategy, Strategy):
            if params:
                raise DistributorError("give the parameters either to the strategy or to the "
                                       f"Distributor, not both (got {sorted(params)})")
            self.strategy = strategy
        else:
            self.strategy = get_strategy(strategy, **params)
        if not isinstance(n_contacts, (int, np.integer)) or isinstance(n_contacts, (bool, np.bool_)) \
                or n_contacts < 1:
            raise DistributorError(f"n_contacts must be a positive integer, got {n_contacts!r}")
        n = self.n_contacts = int(n_contacts)
        if not self.strategy.supports(n):
            raise DistributorError(f"strategy {self.strategy.name!r} handles at most "
                                   f"{self.strategy.max_contacts} contacts, not {n}")
        # a one-sample Problem checks the robot's constants once, with the usual messages
        template = Problem.from_arrays(  # the CoM a metre above the soles (their side)
            mass=mass, com=np.array([[0.0, 0.0, 1.0]]), com_acc=np.zeros((1, 3)),
            contact_positions=np.zeros((1, n, 3)), support=np.ones((1, n), bool),
            half_length=half_length, half_width=half_width, friction=friction,
            ankle_offset=ankle_offset, gravity=gravity, names=names)
        self._template = template
        self.mass, self.gravity = template.mass, template.gravity
        self._g_vec = np.array([0.0, 0.0, -self.gravity])
        self._identity = np.broadcast_to(np.eye(3), (1, n, 3, 3))
        self._zero_yaw = np.zeros((1, n))
        self._zero_yaw.setflags(write=False)
        self._time = np.zeros(1)
        self._time.setflags(write=False)
        self._out = np.zeros((3, n, 3))
        self.forces, self.cops, self.moments = self._out
        # one Step per status code: the same buffers whatever the tick
        self._steps = tuple(Step(self.forces, self.cops, self.moments, code) for code in range(8))
        self._zero = np.zeros(3)
        self._zero.setflags(write=False)
        self._eye = np.ascontiguousarray(self._identity[0])
        self._eye.setflags(write=False)
        self._points, self._mask = (n, 3), (n,)
        from .kernels import STATE_SIZE, sample_kernel  # compiled on first use (numba)
        self._kernel, self._const = sample_kernel(self.strategy, template) or (None, None)
        self._state = np.zeros(STATE_SIZE, np.int64)  # the QP kernels' warm start

    @property
    def compiled(self) -> bool:
        """Whether :meth:`step` runs a compiled per-sample kernel (else the generic path)."""
        return self._kernel is not None

    def step(self, com, com_acc, contact_positions, support, angmom_rate=None,
             contact_rotation=None) -> Step:
        """The split of one sample: ``com``, ``com_acc``, ``angmom_rate`` (3,) [m, m/s^2,
        N m] (``None``: Ldot_G = 0), ``contact_positions`` (N, 3) [m], ``support`` (N,)
        booleans and ``contact_rotation`` (N, 3, 3) world from sole (``None``: horizontal
        soles, yaw 0). Returns a :class:`Step`."""
        kernel = self._kernel
        if kernel is not None:
            try:  # float64 (support: bool) C-contiguous arrays; shapes checked inside
                status = kernel(com, com_acc, contact_positions, support,
                                self._zero if angmom_rate is None else angmom_rate,
                                self._eye if contact_rotation is None else contact_rotation,
                                self._const, self._out, self._state)
            except TypeError:  # anything else: converted and checked below
                status = -1
            if status >= 0:
                return self._steps[status]
        return self._checked_step(com, com_acc, contact_positions, support, angmom_rate, contact_rotation)

    def _checked_step(self, com, com_acc, positions, support, angmom_rate, contact_rotation) -> Step:
        """:meth:`step` with its arguments converted and checked in Python (the messages
        of a bad argument), then the kernel, or the generic path."""
        n = self.n_contacts
        com = _array("com", com, _VECTOR)
        com_acc = _array("com_acc", com_acc, _VECTOR)
        positions = _array("contact_positions", positions, (n, 3))
        support = _support(support, n)
        if angmom_rate is not None:
            angmom_rate = _array("angmom_rate", angmom_rate, _VECTOR)
        if contact_rotation is not None:
            contact_rotation = _array("contact_rotation", contact_rotation, (n, 3, 3))
            if np.isfinite(contact_rotation).all():  # a reflection is named as such, before its side
                check_rotations(contact_rotation[None], DistributorError)
        _check_body_side(com, positions, support, self._eye if contact_rotation is None else contact_rotation)
        if self._kernel is not None:
            status = self._kernel(com, com_acc, positions, support,
                                  self._zero if angmom_rate is None else angmom_rate,
                                  self._eye if contact_rotation is None else contact_rotation,
                                  self._const, self._out, self._state)
            if status >= 0:
                return self._steps[status]
            if status == _UNSURE:  # its answer, with the corner-cone test of Strategy.solve
                from .kernels import cone_status
                problem = self.problem(com, com_acc, positions, support, angmom_rate, contact_rotation)
                return self._steps[int(cone_status(problem, *(a[None] for a in self._out))[0])]
            if status < -len(_ARGUMENTS):  # the kernel declined the sample
                return self._generic(com, com_acc, positions, support, angmom_rate, contact_rotation)
            raise DistributorError(f"{_ARGUMENTS[-status - 1]} must be finite")
        for name, arr in (("com", com), ("com_acc", com_acc), ("contact_positions", positions),
                          ("angmom_rate", angmom_rate), ("contact_rotation", contact_rotation)):
            if arr is not None and not np.isfinite(arr).all():
                raise DistributorError(f"{name} must be finite")
        return self._generic(com, com_acc, positions, support, angmom_rate, contact_rotation)

    def problem(self, com, com_acc, contact_positions, support, angmom_rate=None,
                contact_rotation=None) -> Problem:
        """The one-sample :class:`~grfdist.Problem` of a step's arguments (checked
        arrays): what the generic path solves."""
        n = self.n_contacts
        if not support.any():
            raise DistributorError("support: no supporting contact; at least one contact "
                                   "must be on the ground")
        force = self.mass * (com_acc[None] - self._g_vec)
        if not force[0, 2] > 0:
            raise DistributorError(f"com_acc: the demand's normal component must be positive, got "
                                   f"F_z = {force[0, 2]:.6g} N; unilateral contacts cannot pull")
        angmom = np.zeros((1, 3)) if angmom_rate is None else np.array(angmom_rate[None])
        com2 = np.array(com[None])
        moment = np.cross(com2, force) + angmom
        if contact_rotation is None:
            rotation, yaw, horizontal = self._identity, self._zero_yaw, True
        else:
            rotation, yaw, horizontal = sole_frames(contact_rotation[None], None, 1, n, DistributorError)
            rotation.setflags(write=False)
        t = self._template
        support2 = np.array(support[None])
        support2.setflags(write=False)
        return Problem(time=self._time, force=force, moment=moment,
                       contact_positions=np.array(contact_positions[None]), support=support2,
                       half_length=t.half_length, half_width=t.half_width, contact_yaw=yaw,
                       friction=t.friction, ankle_offset=t.ankle_offset, names=t.names,
                       gravity=self.gravity, mass=self.mass, com=com2, com_acc=np.array(com_acc[None]),
                       angmom_rate=angmom, contact_rotation=rotation, horizontal_soles=horizontal)

    def _generic(self, com, com_acc, positions, support, angmom_rate, contact_rotation) -> Step:
        problem = self.problem(com, com_acc, positions, support, angmom_rate, contact_rotation)
        solution = self.strategy.solve(problem)
        self.forces[:] = solution.forces[0]
        self.cops[:] = solution.cops[0]
        self.moments[:] = solution.moments[0]
        return self._steps[int(solution.status[0])]

    def __repr__(self) -> str:
        path = "compiled" if self.compiled else "generic"
        return f"Distributor({self.strategy!r}, n_contacts={self.n_contacts}, {path})"
