"""The contract every strategy meets, as one function for the tests of a strategy's author.

    from .testing import check_strategy
    check_strategy(MyStrategy())          # raises ContractViolation on the first broken rule

:func:`check_strategy` solves seeded random trajectories (:func:`random_problem`: a walk
with double and single support and swing contacts for two contacts; random support
patterns over four contacts when the strategy handles them; with and without an
angular-momentum rate, and with tilted soles) and checks, in this order:

1. parameters: every default meets its own rule, and a wrong value of each checked
   parameter (a string for a number, ``inf``, a string for a flag, a number for a
   string) is a ``StrategyError`` naming the parameter (:mod:`grfdist.parameters`);
2. the solve runs and returns statuses of :class:`~grfdist.solution.Status` only;
3. swing contacts carry exactly zero force and moment;
4. equivalent CoP: a pressing contact (``f . n`` above the force tolerance, n the sole
   normal) has no moment in its sole plane (at most 1e-9 m g x 1 m) and its CoP lies
   on its sole plane (within 1e-9 m);
5. equilibrium, from the definition about the world origin: without an
   angular-momentum rate every sample that did not fail is balanced (force residual
   norm within 1e-6 m g, moment within 1e-6 m g L plus the lever of the CoM times the
   force residual); with one, every sample that is not ``unbalanced`` (nor ``failed``)
   is, and every ``unbalanced`` sample is not;
6. ok only when admissible (:func:`grfdist.metrics.admissible_samples`, DESIGN section
   7): on every ``ok`` sample each supporting contact is unilateral, its wrench lies in
   the four corner cones of its friction coefficient (the yaw moment included) and its
   CoP in the sole, and the equilibrium residual about the CoM is within tolerance;
7. translation invariance, on the flat and on the tilted trajectories: the trajectory
   shifted by a vector d gives the same statuses, the same forces (within the force
   tolerance) and the same moments about the sole centres (within the moment tolerance).

The tolerances are those of :func:`grfdist.equilibrium.equilibrium_tolerance`.
"""

from __future__ import annotations

import inspect

import numpy as np

from .equilibrium import equilibrium_residual, equilibrium_tolerance
from .errors import GrfdistError
from .parameters import ParameterError, check_defaults, parameter_rules
from .problem import Problem
from .solution import Solution, Status
from .strategy import Strategy, StrategyError

__all__ = ["ContractViolation", "check_strategy", "random_problem", "random_tilts", "shifted_problem"]

#: horizontal moment [N m per N of weight and m] and height [m] a pressing CoP may keep
ROUNDING_MOMENT = 1e-9
ROUNDING_HEIGHT = 1e-9
#: largest tilt [rad] of the soles of check_strategy's tilted trajectory
TILT = 0.3


class ContractViolation(GrfdistError, AssertionError):
    """A strategy breaks a rule of the contract (the message names the strategy, the
    rule, the trajectory and the first sample concerned)."""


# ---------------------------------------------------------------- random trajectories
def _walk_support(rng: np.random.Generator) -> np.ndarray:
    """(T, 2) support of a walk: double support cut by the start, then single (right
    foot swinging), double, single (left swinging), double, single, double cut by the end."""
    phases = [(True, True), (True, False), (True, True), (False, True), (True, True),
              (True, False), (True, True)]
    rows = [np.tile(p, (int(rng.integers(5, 9)), 1)) for p in phases]
    return np.concatenate(rows).astype(bool)


def _walk_feet(rng: np.random.Generator, support: np.ndarray, height: float):
    """Sole centres (T, 2, 3) and yaw (T, 2) of a walk on the plane z = ``height``:
    each swing carries its foot one step ahead of the other one (linear in time)."""
    t = support.shape[0]
    width, step = rng.uniform(0.15, 0.25), rng.uniform(0.2, 0.4)
    x = np.array([step / 2, 0.0])  # the left foot starts ahead
    yaw = rng.uniform(-0.3, 0.3, size=2)
    positions, yaws = np.empty((t, 2, 3)), np.empty((t, 2))
    i = 0
    while i < t:
        j = i
        while j < t and (support[j] == support[i]).all():
            j += 1
        swing = np.flatnonzero(~support[i])
        start = x.copy()
        if swing.size:
            k = int(swing[0])
            x[k] = x[1 - k] + step
            yaw[k] = rng.uniform(-0.3, 0.3)
        for s in range(i, j):
            w = (s - i + 1) / (j - i)
            positions[s, :, 0] = (1 - w) * start + w * x
        yaws[i:j] = yaw
        i = j
    positions[..., 1] = [width / 2, -width / 2]
    positions[..., 2] = height
    return positions, yaws


def _quadruped_support(rng: np.random.Generator, t: int) -> np.ndarray:
    """(T, 4) random support patterns, held for 3 to 6 samples, at least one contact down."""
    rows = []
    while len(rows) < t:
        pattern = rng.random(4) < 0.6
        if not pattern.any():
            pattern[rng.integers(4)] = True
        rows += [pattern] * int(rng.integers(3, 7))
    return np.array(rows[:t], dtype=bool)


def random_tilts(rng: np.random.Generator, yaw: np.ndarray, tilt: float) -> np.ndarray:
    """(T, N, 3, 3) frames ``Rz(yaw) Rx(a) Ry(b)`` with ``a``, ``b`` uniform in
    [-tilt, tilt] rad, one draw per contact and run of constant yaw."""
    t, n = yaw.shape
    starts = np.r_[True, (yaw[1:] != yaw[:-1]).any(axis=1)]
    run = np.cumsum(starts) - 1
    a, b = (rng.uniform(-tilt, tilt, (int(starts.sum()), n))[run] for _ in range(2))
    ca, sa, cb, sb, cy, sy = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(yaw), np.sin(yaw)
    zero, one = np.zeros_like(a), np.ones_like(a)
    rz = np.stack([cy, -sy, zero, sy, cy, zero, zero, zero, one], -1).reshape(t, n, 3, 3)
    rx = np.stack([one, zero, zero, zero, ca, -sa, zero, sa, ca], -1).reshape(t, n, 3, 3)
    ry = np.stack([cb, zero, sb, zero, one, zero, -sb, zero, cb], -1).reshape(t, n, 3, 3)
    return rz @ rx @ ry


def random_problem(rng: np.random.Generator, n_contacts: int = 2,
                   angular_momentum: bool = False, tilt: float = 0.0) -> Problem:
    """A random trajectory on flat ground (a horizontal plane at a random height), or,
    with ``tilt`` > 0 [rad], on soles tilted by up to ``tilt`` about their x and y axes
    (:func:`random_tilts`; centres still on that plane).

    Two contacts: a walk (:func:`_walk_support`); one contact: standing on it; more:
    a rectangle of soles with random support patterns. At each sample the ZMP is a
    random convex combination of points inside the supporting soles (70 % of their
    size) and the CoM sits on the line of action through it,
    ``c_xy = zmp + h c''_xy / (c''_z + g)`` corrected for Ldot_G, so most samples are
    admissible (on tilted soles the points are taken in each sole's plane and the CoM
    sits on the line of action through their combination). Mass 40 to 80 kg, soles 0.22 m x 0.10 m, friction 0.8, ankles 0.06 m
    above the sole centres, 0.01 s samples; ``angular_momentum`` draws Ldot_G in
    [-5, 5] N m per axis, else Ldot_G = 0.
    """
    height = rng.uniform(-0.1, 0.1)
    if n_contacts == 2:
        support = _walk_support(rng)
        positions, yaw = _walk_feet(rng, support, height)
    else:
        t = 40
        support = np.ones((t, 1), bool) if n_contacts == 1 else _quadruped_support(rng, t)
        corners = np.array([[0.25, 0.15], [0.25, -0.15], [-0.25, 0.15], [-0.25, -0.15]])
        base = np.zeros((n_contacts, 3))
        base[:, :2] = np.resize(corners, (n_contacts, 2)) * (1 + np.arange(n_contacts) // 4)[:, None]
        base[:, 2] = height
        positions = np.broadcast_to(base + [rng.uniform(-0.1, 0.1), 0.0, 0.0], (t, n_contacts, 3))
        yaw = np.broadcast_to(rng.uniform(-0.3, 0.3, n_contacts), (t, n_contacts))
    t, n = support.shape
    mass, g, half_length, half_width = rng.uniform(40, 80), 9.81, 0.11, 0.05
    u = rng.uniform(-0.7, 0.7, (t, n)) * half_length
    v = rng.uniform(-0.7, 0.7, (t, n)) * half_width
    frames = dict(contact_yaw=yaw)
    if tilt > 0:
        rotation = random_tilts(rng, np.asarray(yaw), tilt)
        frames = dict(contact_rotation=rotation)
        inner = positions + rotation[..., 0] * u[..., None] + rotation[..., 1] * v[..., None]
    else:
        inner = positions[..., :2] + np.stack([np.cos(yaw) * u - np.sin(yaw) * v,
                                               np.sin(yaw) * u + np.cos(yaw) * v], axis=-1)
    weights = rng.random((t, n)) * support
    weights /= weights.sum(axis=1, keepdims=True)
    zmp = (weights[..., None] * inner).sum(axis=1)
    base = zmp[:, 2] if tilt > 0 else height
    acc = np.column_stack([rng.uniform(-2, 2, t), rng.uniform(-1.5, 1.5, t), rng.uniform(-3, 3, t)])
    ldot = rng.uniform(-5, 5, (t, 3)) * [1, 1, 0.4] if angular_momentum else np.zeros((t, 3))
    h = rng.uniform(0.6, 1.0, t)
    denominator = mass * (acc[:, 2] + g)
    com = np.column_stack([zmp[:, 0] + h * acc[:, 0] / (acc[:, 2] + g) + ldot[:, 1] / denominator,
                           zmp[:, 1] + h * acc[:, 1] / (acc[:, 2] + g) - ldot[:, 0] / denominator,
                           base + h])
    return Problem.from_arrays(
        mass=mass, com=com, com_acc=acc, angmom_rate=ldot, contact_positions=positions,
        support=support, **frames, half_length=half_length, half_width=half_width,
        friction=0.8, ankle_offset=[[0.0, 0.0, 0.06]] * n, gravity=g, time=0.01 * np.arange(t))


def shifted_problem(problem: Problem, shift) -> Problem:
    """The same trajectory with the world moved by ``shift`` (3,) [m]: contact
    positions and CoM + shift, demand moment about the origin ``M_O + shift x F``."""
    d = np.asarray(shift, dtype=float)
    common = dict(contact_positions=problem.contact_positions + d, support=problem.support,
                  half_length=problem.half_length, half_width=problem.half_width,
                  friction=problem.friction, contact_rotation=problem.contact_rotation,
                  ankle_offset=problem.ankle_offset, gravity=problem.gravity,
                  names=problem.names, time=problem.time)
    if problem.com is not None and problem.com_acc is not None and problem.mass is not None:
        return Problem.from_arrays(mass=problem.mass, com=problem.com + d, com_acc=problem.com_acc,
                                   angmom_rate=problem.angmom_rate, **common)
    return Problem.from_wrench(force=problem.force, moment=problem.moment + np.cross(d, problem.force),
                               mass=problem.mass, **common)


# ---------------------------------------------------------------- the checks
def _fail(name: str, rule: str, where: str, detail: str):
    raise ContractViolation(f"strategy {name!r} breaks the contract ({rule}) on {where}: {detail}")


def _wrong_values(rule) -> list:
    """Values that ``rule`` must refuse."""
    values = []
    if rule.kinds & {"real", "integer"}:
        values += ["abc", float("inf"), float("nan")] if "real" in rule.kinds else ["abc", 1.5]
    if "bool" in rule.kinds:
        values.append("yes")
    if "str" in rule.kinds or rule.choices:
        values.append(object())
    return values


def _check_parameters(strategy: Strategy, name: str) -> None:
    cls = type(strategy)
    init = inspect.unwrap(cls.__init__)
    try:
        check_defaults(init)
    except ParameterError as exc:
        _fail(name, "parameter defaults", "its __init__", str(exc))
    try:
        params = strategy.params
    except AttributeError as exc:
        _fail(name, "parameters stored as attributes of the same names", "its instance", str(exc))
    for pname, rule in parameter_rules(init).items():
        if rule is None:
            continue
        for bad in _wrong_values(rule):
            try:
                cls(**{**params, pname: bad})
            except StrategyError as exc:
                if pname not in str(exc):
                    _fail(name, "parameter errors name the parameter", f"parameter {pname!r}",
                          f"{bad!r} gave the error {exc!s}")
                continue
            except Exception as exc:
                _fail(name, "parameter checks", f"parameter {pname!r}",
                      f"{bad!r} raised {type(exc).__name__}: {exc} instead of a StrategyError")
            _fail(name, "parameter checks", f"parameter {pname!r}", f"{bad!r} was accepted")


def _solve(strategy: Strategy, problem: Problem, name: str, label: str) -> Solution:
    try:
        return strategy.solve(problem)
    except StrategyError as exc:
        _fail(name, "solve", label, f"StrategyError: {exc}")
    except Exception as exc:
        _fail(name, "solve", label, f"{type(exc).__name__}: {exc}")


def _check_solution(problem: Problem, solution: Solution, name: str, label: str,
                    balanced_everywhere: bool) -> None:
    status = solution.status
    unknown = ~np.isin(status, [s.value for s in Status])
    if unknown.any():
        t = int(np.argmax(unknown))
        _fail(name, "statuses within grfdist.Status", label, f"status {status[t]} at sample {t}")
    failed = status == Status.FAILED
    if failed.all():
        _fail(name, "solves something", label, "every sample failed")

    swing = ~problem.support
    loaded = (solution.forces[swing] != 0).any(axis=-1) | (solution.moments[swing] != 0).any(axis=-1)
    if loaded.any():
        t = int(np.argwhere(swing)[np.argmax(loaded)][0])
        _fail(name, "swing contacts carry nothing", label, f"a load on a swing contact at sample {t}")

    tol = equilibrium_tolerance(problem)
    weight = problem.mass * problem.gravity
    normals = problem.contact_normals  # checked from the frames themselves, in the world
    along = lambda v: (v * normals).sum(axis=-1)
    pressing = problem.support & (along(solution.forces) > tol.force) & ~failed[:, None]
    in_plane = np.linalg.norm(solution.moments - along(solution.moments)[..., None] * normals, axis=-1)
    bad = pressing & (in_plane > ROUNDING_MOMENT * weight)
    if bad.any():
        t, k = np.argwhere(bad)[0]
        _fail(name, "equivalent CoP", label, f"contact {problem.names[k]!r} presses at sample {t} "
              f"but keeps a moment of {in_plane[t, k]:.3g} N m in its sole plane")
    height = along(solution.cops - problem.contact_positions)
    off = pressing & (np.abs(height) > ROUNDING_HEIGHT)
    if off.any():
        t, k = np.argwhere(off)[0]
        _fail(name, "equivalent CoP", label, f"the CoP of contact {problem.names[k]!r} at sample "
              f"{t} is off its sole plane by {height[t, k]:.3g} m")

    residual = equilibrium_residual(problem, solution)  # about the world origin
    force_norm = np.linalg.norm(residual[:, :3], axis=1)
    moment_norm = np.linalg.norm(residual[:, 3:], axis=1)
    lever = np.linalg.norm(problem.com, axis=1)
    within = (force_norm <= tol.force) & (moment_norm <= tol.moment + lever * force_norm)
    unbalanced = status == Status.UNBALANCED
    if balanced_everywhere:
        miss = ~failed & ~within
        rule = "equilibrium (no angular-momentum rate: every sample balanced)"
    else:
        miss = ~failed & ~unbalanced & ~within
        rule = "equilibrium (samples not marked unbalanced are balanced)"
    if miss.any():
        t = int(np.argmax(miss))
        _fail(name, rule, label, f"sample {t} ({Status(status[t]).name.lower()}) has residual "
              f"{force_norm[t]:.3g} N, {moment_norm[t]:.3g} N m (tolerance {tol.force:.3g} N, "
              f"{tol.moment:.3g} N m)")
    from .metrics import admissible_samples

    ok = status == Status.OK
    inadmissible = ok & ~admissible_samples(problem, solution)
    if inadmissible.any():
        t = int(np.argmax(inadmissible))
        _fail(name, "ok only when admissible (unilateral, corner cone with the yaw moment, CoP "
              "in the sole, equilibrium)", label, f"sample {t} is ok but not admissible")
    strict = (force_norm <= 0.5 * tol.force) & (moment_norm <= 0.5 * tol.moment)
    wrong = unbalanced & strict
    if wrong.any():
        t = int(np.argmax(wrong))
        _fail(name, "unbalanced only beyond tolerance", label, f"sample {t} is marked unbalanced "
              f"with residual {force_norm[t]:.3g} N, {moment_norm[t]:.3g} N m")


def _centre_moments(problem: Problem, solution: Solution) -> np.ndarray:
    """(T, N, 3) moment of each contact wrench about its sole centre [N m]."""
    return np.cross(solution.cops - problem.contact_positions, solution.forces) + solution.moments


def _check_translation(strategy: Strategy, problem: Problem, solution: Solution, shift,
                       name: str, label: str) -> None:
    moved = shifted_problem(problem, shift)
    where = f"{label} shifted by {np.round(shift, 3).tolist()} m"
    other = _solve(strategy, moved, name, where)
    if (other.status != solution.status).any():
        t = int(np.argmax(other.status != solution.status))
        _fail(name, "translation invariance", where, f"sample {t} is "
              f"{Status(other.status[t]).name.lower()}, {Status(solution.status[t]).name.lower()} unshifted")
    tol = equilibrium_tolerance(problem)
    keep = solution.status != Status.FAILED
    df = np.linalg.norm(other.forces - solution.forces, axis=-1)[keep]
    dm = np.linalg.norm(_centre_moments(moved, other) - _centre_moments(problem, solution), axis=-1)[keep]
    if df.size and df.max() > tol.force:
        _fail(name, "translation invariance", where, f"forces change by {df.max():.3g} N")
    if dm.size and dm.max() > tol.moment:
        _fail(name, "translation invariance", where, f"moments about the sole centres change by "
              f"{dm.max():.3g} N m")


def check_strategy(strategy, *, seed: int = 0) -> None:
    """Check ``strategy`` (an instance, a Strategy subclass built with its defaults, or a
    registered name) against the contract of this module; raises
    :class:`ContractViolation` on the first broken rule, returns None otherwise."""
    if isinstance(strategy, str):
        from .registry import get_strategy
        strategy = get_strategy(strategy)
    elif inspect.isclass(strategy) and issubclass(strategy, Strategy):
        strategy = strategy()
    if not isinstance(strategy, Strategy):
        raise TypeError(f"check_strategy needs a Strategy, got {strategy!r}")
    name = strategy.name or type(strategy).__name__
    _check_parameters(strategy, name)
    rng = np.random.default_rng(seed)
    counts = [n for n in (2, 4) if strategy.supports(n)] or [1]
    for n in counts:
        for angular_momentum, tilt in ((False, 0.0), (True, 0.0), (False, TILT)):
            problem = random_problem(rng, n, angular_momentum, tilt)
            label = (f"a random {'walk' if n == 2 else f'{n}-contact trajectory'} (seed {seed}, "
                     f"{'with' if angular_momentum else 'without'} angular-momentum rate"
                     f"{f', soles tilted up to {tilt} rad' if tilt else ''})")
            solution = _solve(strategy, problem, name, label)
            _check_solution(problem, solution, name, label, balanced_everywhere=not angular_momentum)
            shift = rng.uniform(-5, 5, 3) * [1, 1, 0.1]
            _check_translation(strategy, problem, solution, shift, name, label)
