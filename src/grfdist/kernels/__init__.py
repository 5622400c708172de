"""Compiled (numba) per-sample kernels behind :class:`grfdist.Distributor`.

numba is imported here, and this package only when a Distributor is built (or
:func:`solve_batched` is called), so ``import grfdist`` does not pay for it.
:func:`sample_kernel` returns the step function of a strategy that has a kernel, else
None (the Distributor's generic path). Every kernel is the one-sample transcription of
its strategy and of the contract of :meth:`grfdist.Strategy.solve`; a sample it does not
handle (a frame to check or canonicalise, an input the Problem rejects) returns a
negative code and is solved by the generic path, which raises the usual errors.

numba's on-disk cache (``__pycache__`` beside each module) is invalidated by a change of
the file that defines a compiled function, not of the files it calls: after editing
a module of this package, delete ``src/grfdist/kernels/__pycache__/*.nbi`` and
``*.nbc`` (an installed release replaces every file, and so every cache).
"""

from __future__ import annotations

import numpy as np

__all__ = ["compiled_strategies", "sample_kernel", "solve_batched"]


def compiled_strategies() -> tuple[str, ...]:
    """Names of the strategies with a compiled per-sample kernel."""
    return ("pseudo_inverse", "kajita_ratio", "zielinska_trojnacki", "min_norm", "cop_in_foot",
            "smooth_transition", "rocker_lever", "rocker_anchored")


def _kernel(strategy, problem, size: float, batch: bool = False):
    """``(kernel, constants)`` of ``strategy`` on the robot of ``problem`` (the
    per-sample kernel, or the batched one), or None when the strategy has no kernel (its
    class must be the built-in one: a subclass may change the rule)."""
    from ..qp import DEFAULT_SOLVER
    from ..strategies.cop_in_foot import CopInFoot
    from ..strategies.kajita_ratio import KajitaRatio
    from ..strategies.min_norm import MinNorm
    from ..strategies.pseudo_inverse import PseudoInverse
    from ..strategies.zielinska_trojnacki import ZielinskaTrojnacki
    sole = [problem.half_length, problem.half_width, problem.friction]
    if type(strategy) is PseudoInverse:
        from . import least_norm
        head = [problem.mass, problem.gravity, strategy.force_weight, strategy.moment_weight, size]
        kernel = least_norm.pseudo_inverse_batch if batch else least_norm.pseudo_inverse_sample
    elif type(strategy) is MinNorm and strategy.solver == DEFAULT_SOLVER:
        from . import active_set
        head = [problem.mass, problem.gravity, strategy.force_weight, strategy.moment_weight, size,
                strategy.min_normal_force]
        kernel = active_set.min_norm_active_batch if batch else active_set.min_norm_active_sample
    elif (type(strategy) is CopInFoot and strategy.solver == DEFAULT_SOLVER and problem.n_contacts == 2
          and strategy.net_wrench_weight is None):
        from . import cop_in_foot
        head = [problem.mass, problem.gravity, strategy.ankle_torque_weight, strategy.pressure_ratio_weight,
                strategy.wrench_weight, size, strategy.min_normal_force, strategy.cop_margin]
        sole.append(problem.ankle_offset.ravel())
        kernel = cop_in_foot.cop_in_foot_batch if batch else cop_in_foot.cop_in_foot_sample
    elif type(strategy) is KajitaRatio and problem.n_contacts == 2:
        from . import kajita
        head = [problem.mass, problem.gravity, strategy.min_separation, size]
        sole.append(problem.ankle_offset.ravel())
        kernel = kajita.kajita_batch if batch else kajita.kajita_sample
    elif type(strategy) is ZielinskaTrojnacki and problem.n_contacts == 2:
        from . import zielinska
        head = [problem.mass, problem.gravity, float(strategy.yaw_moment), strategy.lateral_threshold(problem),
                strategy.min_share, size]
        sole.append(problem.ankle_offset.ravel())
        kernel = zielinska.zielinska_batch if batch else zielinska.zielinska_sample
    else:
        found = _time_rule_kernel(strategy, problem, size, batch)
        if found is None:
            return None
        kernel, head, tail = found
        sole.extend(tail)
    return kernel, np.concatenate([np.asarray(head, dtype=float), *sole])


def _time_rule_kernel(strategy, problem, size: float, batch: bool):
    """``(kernel, head, tail)`` of the closed forms whose rules read time within double
    support (per sample: what a one-sample Problem gives; ``head`` the constants before
    the soles', ``tail`` those after), or None."""
    from ..strategies.rocker_anchored import RockerAnchored
    from ..strategies.rocker_lever import RockerLever
    from ..strategies.smooth_transition import SmoothTransition
    if problem.n_contacts != 2:
        return None
    if type(strategy) is SmoothTransition:
        from . import smooth
        return (smooth.smooth_batch if batch else smooth.smooth_sample,
                [problem.mass, problem.gravity, strategy.min_normal_share, size,
                 float(strategy.reference == "instantaneous"), float(strategy.anterior == "ren")],
                [problem.ankle_offset.ravel()])
    if type(strategy) in (RockerLever, RockerAnchored):
        from . import rocker
        return (rocker.rocker_batch if batch else rocker.rocker_sample,
                [problem.mass, problem.gravity, strategy.trailing_cop, strategy.leading_cop_start,
                 strategy.leading_cop_gain, strategy.pivot_height, strategy.min_separation,
                 strategy.phase_weight, size],
                [[strategy.shear_exchange, strategy.exchange_ap_weight, strategy.cop_contraction]])
    return None


#: length of a kernel's state (int64): the QP kernels' active set, their warm start
STATE_SIZE = 64
#: a kernel's code for an ``ok`` sample whose corner-cone test is left to :func:`cone_status`
UNSURE = -101


def cone_status(problem, forces, cops, moments) -> np.ndarray:
    """The statuses :meth:`grfdist.Strategy.solve` gives the ``ok`` samples of
    ``problem`` whose kernels returned UNSURE: ``ok`` where every contact passes
    :func:`grfdist.sole.admissibility` with its moments (the corner-cone solve), else
    ``inadmissible``."""
    from ..sole import admissibility
    from ..solution import Status
    return np.where(admissibility(problem, forces, cops, moments=moments).all, Status.OK, Status.INADMISSIBLE)


def sample_kernel(strategy, template):
    """``(kernel, constants)`` of ``strategy`` for the robot of the one-sample Problem
    ``template``, compiled (or loaded from numba's cache) now: ``kernel(com, com_acc,
    positions, support, angmom_rate, contact_rotation, constants, out (3, N, 3), state)
    -> code``, ``state`` (:data:`STATE_SIZE`,) int64 kept from call to call (the warm
    start of the QP kernels; zeros at first); None when the strategy has no kernel.

    The kernel takes float64 arrays (``support`` boolean), writable or read-only,
    contiguous or strided, and compiles nothing more: any other argument is a TypeError
    (the Distributor then converts the arguments); the shapes and the finiteness are
    checked inside it (:func:`.contract.check_inputs`)."""
    found = _kernel(strategy, template, 0.0)
    if found is None:
        return None
    return _step_kernel(found[0]), found[1]


_STEP_KERNELS: dict = {}


def _step_kernel(kernel):
    """``kernel`` compiled once for the argument types of :func:`sample_kernel`."""
    step = _STEP_KERNELS.get(kernel)
    if step is None:
        from numba import njit, types
        signatures = []  # contiguous arrays (an exact match, or read-only ones), and any others
        for layout, readonly in (("C", False), ("C", True), ("A", True)):
            given = lambda dtype, ndim: types.Array(dtype, ndim, layout, readonly=readonly)
            vector = given(types.float64, 1)
            signatures.append(types.int64(vector, vector, given(types.float64, 2), given(types.boolean, 1),
                                          vector, given(types.float64, 3), types.float64[::1],
                                          types.float64[:, :, ::1], types.int64[::1]))
        step = _STEP_KERNELS[kernel] = njit(signatures, cache=True)(kernel.py_func)
    return step


def solve_batched(strategy, problem, threads: int = 1):
    """``(forces, cops, moments, status)`` of every sample of ``problem`` (built by
    :meth:`~grfdist.Problem.from_arrays`) by the compiled kernel of ``strategy`` in one
    compiled loop (each QP sample warm-started from the previous one's active set), or
    with ``threads`` > 1 in as many runs of consecutive samples on as many threads (the
    loops release the GIL; each run starts cold); samples the kernel declines are solved
    by ``Strategy.solve`` on their own (a rule of the whole trajectory's clock: on the
    whole trajectory). None when the strategy has no kernel or the problem no CoM
    motion."""
    from ..equilibrium import trajectory_size
    found = None if problem.com is None else _kernel(strategy, problem, trajectory_size(problem), batch=True)
    if found is None:
        return None
    kernel, const = found
    clock = _clock(strategy, problem)
    out = np.empty((problem.n_samples, 3) + problem.contact_positions.shape[1:])
    codes = np.empty(problem.n_samples, np.int64)
    arrays = (problem.com, problem.com_acc, problem.contact_positions, problem.support, problem.angmom_rate,
              problem.contact_rotation)

    def run(rows: slice) -> None:
        kernel(*(a[rows] for a in arrays), const, out[rows], codes[rows], np.zeros(STATE_SIZE, np.int64),
               *(tuple(a[rows] for a in extra) for extra in clock))

    bounds = np.linspace(0, problem.n_samples, max(1, min(int(threads), problem.n_samples)) + 1).astype(int)
    runs = [slice(lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:])]
    if len(runs) == 1:
        run(runs[0])
    else:
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(len(runs)) as pool:
            list(pool.map(run, runs))
    forces, cops, moments = out[:, 0], out[:, 1], out[:, 2]
    unsure = np.flatnonzero(codes == UNSURE)
    if unsure.size:
        codes[unsure] = cone_status(problem.select(unsure), forces[unsure], cops[unsure], moments[unsure])
    left = np.flatnonzero(codes < 0)
    if left.size:  # a rule of the whole trajectory's clock solves the whole trajectory
        rest = strategy.solve(problem if clock else problem.select(left))
        take = left if clock else slice(None)
        forces[left], cops[left], moments[left] = rest.forces[take], rest.cops[take], rest.moments[take]
        codes[left] = rest.status[take]
    return forces, cops, moments, codes.astype(np.int8)


def _clock(strategy, problem) -> tuple:
    """The extra argument of a batched kernel whose rule reads the whole trajectory: the
    transition clock ``((reason, x, trailing, reference),)`` for ``smooth_transition``;
    ``((ramp, leading, priors),)`` for ``rocker_lever`` (the phase prior) and
    ``rocker_anchored`` (the anchored CoP priors); ``()`` for the others."""
    if strategy.name not in ("smooth_transition", "rocker_lever", "rocker_anchored"):
        return ()
    if strategy.name != "smooth_transition" and not strategy.phase_weight > 0:
        no_phase = (np.full(problem.n_samples, np.nan), np.full(problem.n_samples, -1))
        return ((*no_phase, _priors(strategy, problem)),)
    from ..strategies.transition_clock import transition_clock
    _, clock = transition_clock(problem, strategy.name)
    if strategy.name == "smooth_transition":
        reference = np.zeros((problem.n_samples, 7))  # the heel strike's force, ankle moment, heading
        ds = np.flatnonzero(clock.reason == 0)
        if ds.size and strategy.reference == "heel_strike":
            ref, trail = clock.reference[ds], clock.trailing[ds]
            reference[ds, :3] = problem.force[ref]
            reference[ds, 3:6] = problem.moment[ref] - np.cross(problem.ankle_points[ref, trail], problem.force[ref])
            reference[ds, 6] = problem.heading_yaw[ref]
        return ((clock.reason, clock.x, clock.trailing, reference),)
    ramp = np.clip((clock.x / 2.0 - strategy.phase_start) / (strategy.phase_end - strategy.phase_start), 0, 1)
    return ((ramp, clock.leading, _priors(strategy, problem)),)


def _priors(strategy, problem) -> np.ndarray:
    """(T, 6) rocker_anchored's CoP priors ``(p_T, p_L(0), gain)`` of the samples of its
    anchored double supports (:meth:`~grfdist.strategies.rocker_lever.RockerLever.priors`);
    NaN elsewhere, where they are rocker_lever's sole-fraction priors, which the kernel
    computes itself (and for rocker_lever)."""
    priors = np.full((problem.n_samples, 6), np.nan)
    if strategy.name == "rocker_anchored":
        from ..strategies.rocker_anchored import _anchored_runs
        runs = _anchored_runs(problem)
        if runs:
            anchored = np.concatenate([np.arange(start, stop) for start, stop, _, _ in runs])
            priors[anchored] = np.concatenate(strategy.priors(problem, anchored)[0], axis=1)
    return priors
