"""Small built-in problems for demos, tests and documentation."""

from __future__ import annotations

import numpy as np

from .problem import Problem

__all__ = ["double_support_transfer", "perturbed_transfers", "random_double_support", "repeated_trot"]


def double_support_transfer(n_samples: int = 201, duration: float = 0.2, mass: float = 60.0,
                            com_height: float = 0.8, step_length: float = 0.3,
                            step_width: float = 0.2, gravity: float = 9.81) -> Problem:
    """One double-support phase of a biped walking forward, load passing from the right
    (trailing) foot to the left (leading) foot.

    The ZMP moves at constant speed from the right sole's toe region
    ``(0.08, -w/2)`` to the left sole's heel region ``(L - 0.08, w/2)`` [m]; the CoM is
    the linear inverted pendulum's motion over it,
    ``c_xy(t) = zmp(t) + a sinh(omega (t - D/2)) + b cosh(omega (t - D/2))`` with
    ``omega = sqrt(g / h)``, at the constant height h (so c''_z = 0). Soles
    0.22 m x 0.10 m, friction 0.7, ankles 0.05 m above the sole centres.
    """
    t = np.linspace(0.0, duration, n_samples)
    omega = np.sqrt(gravity / com_height)
    start = np.array([0.08, -step_width / 2])
    end = np.array([step_length - 0.08, step_width / 2])
    zmp = start + np.outer(t / duration, end - start)
    tau = omega * (t - duration / 2)
    a = np.array([0.02, 0.0])  # m, CoM lead along the walking direction
    b = np.array([0.0, -0.01])  # m, CoM lateral sway
    sinh, cosh = np.sinh(tau)[:, None], np.cosh(tau)[:, None]
    com_xy = zmp + a * sinh + b * cosh
    acc_xy = omega**2 * (a * sinh + b * cosh)
    com = np.column_stack([com_xy, np.full(n_samples, com_height)])
    com_acc = np.column_stack([acc_xy, np.zeros(n_samples)])
    feet = np.array([[step_length, step_width / 2, 0.0], [0.0, -step_width / 2, 0.0]])
    return Problem.from_arrays(
        mass=mass, com=com, com_acc=com_acc,
        contact_positions=np.broadcast_to(feet, (n_samples, 2, 3)),
        support=np.ones((n_samples, 2), dtype=bool),
        half_length=0.11, half_width=0.05, friction=0.7,
        ankle_offset=[[0.0, 0.0, 0.05]] * 2, gravity=gravity, names=("L", "R"), time=t)


def perturbed_transfers(n_samples: int, seed: int = 0) -> Problem:
    """``n_samples`` double-support samples: :func:`double_support_transfer` phases (201
    samples each) with their own random duration (0.15-0.3 s), CoM height (0.75-0.9 m),
    step length (0.2-0.4 m) and width (0.15-0.25 m), the soles turned by a random yaw
    (+-0.2 rad), laid end to end in time (a benchmark walk)."""
    rng = np.random.default_rng(seed)
    phase = 201
    parts, t0 = [], 0.0
    mass = 60.0
    while sum(p.n_samples for p, _ in parts) < n_samples:
        duration = rng.uniform(0.15, 0.3)
        p = double_support_transfer(n_samples=phase, duration=duration, mass=mass,
                                    com_height=rng.uniform(0.75, 0.9),
                                    step_length=rng.uniform(0.2, 0.4),
                                    step_width=rng.uniform(0.15, 0.25))
        parts.append((p, t0))
        t0 += duration + 1e-3
    cat = lambda get: np.concatenate([get(p) for p, _ in parts])[:n_samples]
    yaw = np.concatenate([np.broadcast_to(rng.uniform(-0.2, 0.2, size=2), (p.n_samples, 2))
                          for p, _ in parts])[:n_samples]
    return Problem.from_arrays(
        mass=mass, com=cat(lambda p: p.com), com_acc=cat(lambda p: p.com_acc),
        contact_positions=cat(lambda p: p.contact_positions), support=cat(lambda p: p.support),
        half_length=0.11, half_width=0.05, friction=0.7, contact_yaw=yaw,
        ankle_offset=[[0.0, 0.0, 0.05]] * 2, names=("L", "R"),
        time=np.concatenate([p.time + t for p, t in parts])[:n_samples])


def random_double_support(n_samples: int, seed: int = 0) -> Problem:
    """Independent random double-support samples: left foot at x in [-0.3, 0.3], y in
    [0.06, 0.25] m, right foot mirrored, yaws in [-0.4, 0.4] rad; the ZMP a random
    convex combination of a point inside each sole (within 70 % of its size); CoM
    height in [0.4, 1.0] m, CoM acceleration in [-2, 2] x [-1.5, 1.5] x [-3, 3] m/s^2
    and the CoM placed on the line of action through the ZMP."""
    rng = np.random.default_rng(seed)
    u = lambda lo, hi, *shape: rng.uniform(lo, hi, size=(n_samples,) + shape)
    feet = np.zeros((n_samples, 2, 3))
    feet[:, 0, :2] = np.column_stack([u(-0.3, 0.3), u(0.06, 0.25)])
    feet[:, 1, :2] = np.column_stack([u(-0.3, 0.3), u(-0.25, -0.06)])
    yaw = u(-0.4, 0.4, 2)
    half_length, half_width = 0.11, 0.05
    local = np.stack([u(-0.7, 0.7, 2) * half_length, u(-0.7, 0.7, 2) * half_width], axis=-1)
    c, s = np.cos(yaw), np.sin(yaw)
    inner = feet[..., :2] + np.stack([c * local[..., 0] - s * local[..., 1],
                                      s * local[..., 0] + c * local[..., 1]], axis=-1)
    share = u(0.1, 0.9)[:, None]
    zmp = share * inner[:, 0] + (1.0 - share) * inner[:, 1]
    height = u(0.4, 1.0)
    acc = np.column_stack([u(-2.0, 2.0), u(-1.5, 1.5), u(-3.0, 3.0)])
    com_xy = zmp + height[:, None] * acc[:, :2] / (acc[:, 2:] + 9.81)
    return Problem.from_arrays(
        mass=60.0, com=np.column_stack([com_xy, height]), com_acc=acc, contact_positions=feet,
        contact_yaw=yaw, support=np.ones((n_samples, 2), dtype=bool), half_length=half_length,
        half_width=half_width, friction=0.8, ankle_offset=[[0.0, 0.0, 0.05]] * 2,
        names=("L", "R"), time=0.01 * np.arange(n_samples))


def repeated_trot(n_samples: int) -> Problem:
    """A trot (N = 4: diagonal pairs, four-foot transfers) repeated to ``n_samples``."""
    from .motion import trot
    gait = trot()
    base = gait.to_problem(**gait.info["contact"])
    idx = np.resize(np.arange(base.n_samples), n_samples)
    return Problem.from_wrench(
        force=base.force[idx], moment=base.moment[idx], contact_positions=base.contact_positions[idx],
        contact_yaw=base.contact_yaw[idx], support=base.support[idx], half_length=base.half_length,
        half_width=base.half_width, friction=base.friction, ankle_offset=base.ankle_offset,
        names=base.names, mass=base.mass, time=0.01 * np.arange(n_samples))
