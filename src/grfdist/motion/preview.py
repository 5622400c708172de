"""ZMP preview control of the cart-table model (Kajita et al., ICRA 2003).

Cart-table model of one horizontal axis, CoM at the constant height ``z_c`` [m] above
the ground, state ``x = (c, c', c'')`` [m, m/s, m/s^2], input the jerk ``u = c'''``
held constant over a sampling period ``dt`` [s]:

    x_(k+1) = A x_k + B u_k,   A = [[1, dt, dt^2/2], [0, 1, dt], [0, 0, 1]],
                               B = [dt^3/6, dt^2/2, dt],
    p_k = C x_k,               C = [1, 0, -z_c / g]          (the ZMP, m).

Controller (the servo form with integral action that Kajita et al. use, after
Katayama et al. 1985): with the tracking error ``e_k = p_k - p_ref,k``, the
increments ``dx_k = x_k - x_(k-1)``, ``du_k = u_k - u_(k-1)`` and the augmented state
``X_k = (e_k, dx_k)``,

    X_(k+1) = At X_k + Bt du_k - It dp_ref,(k+1),
    At = [[1, C A], [0, A]],  Bt = [C B, B],  It = (1, 0, 0, 0),

minimise  ``sum_k  Q_e e_k^2 + R du_k^2``  knowing the reference ``N_L`` samples ahead.
With P the stabilising solution of the discrete algebraic Riccati equation of
(At, Bt, diag(Q_e, 0, 0, 0), R) (``scipy.linalg.solve_discrete_are``),
``[G_i, G_x] = (R + Bt' P Bt)^-1 Bt' P At``, ``Ac = At - Bt [G_i, G_x]``, and

    G_d(1) = -G_i,   X_1 = -Ac' P It,
    G_d(j) = (R + Bt' P Bt)^-1 Bt' X_(j-1),   X_j = Ac' X_(j-1)   (j = 2 .. N_L),

the control summed back to the jerk is

    u_k = -G_i sum_(i<=k) e_i - G_x x_k - sum_(j=1..N_L) G_d(j) p_ref,(k+j).

The controller takes the reference as held at its last previewed value beyond the
window: the tail ``sum_(j > N_L) G_d(j) = (R + Bt' P Bt)^-1 Bt' (I - Ac')^-1 X_(N_L)``
is added to ``G_d(N_L)``. Then ``sum_j G_d(j) = -G_x[0]`` and a body standing on a
constant reference stays at rest wherever it stands (a truncated sum would push it by
a jerk proportional to its distance from the origin). Past the end of the reference
its last value is held. Both horizontal axes use the same
gains. The accelerations returned are the model's state, so ``p = c - z_c c'' / g``
holds exactly at every sample and ``c`` is the cubic spline of the piecewise-constant
jerk (no finite differences).

The closed loop is computed without stepping the samples. It is linear and time
invariant on the deviation state ``z_k = (c_k - p_ref,k, c'_k, c''_k, s_(k-1))`` with
``s_k = sum_(i<=k) e_i`` [m] (the summed tracking error): with ``K = G_i C + G_x``, the preview sum
relative to the current reference ``f~_k = sum_j G_d(j) (p_ref,(k+j) - p_ref,k)`` and
the rounding residue ``δ = G_x[0] + sum_j G_d(j)`` (zero in exact arithmetic),

    u_k     = -K x~_k - G_i s_(k-1) - f~_k - δ p_ref,k,
    z_(k+1) = M z_k - (1, 0, 0, 0) dp_ref,(k+1) - (B, 0) (f~_k + δ p_ref,k),
    M = [[A - B K, -G_i B], [C, 1]],

where ``x~_k = x_k - (p_ref,k, 0, 0)`` (``A`` keeps a constant offset of the position,
and ``C (1, 0, 0) = 1``). Only reference increments drive it, so its state stays of the
size of a step however far the walk goes. ``M`` is balanced (diagonal powers of two)
and brought to complex Schur form ``M = S Q T Q^H S^-1`` (``Q`` unitary, ``T`` upper
triangular); the modes ``y = Q^H S^-1 z`` then follow first-order recursions solved
from the last one up, each one call of :func:`scipy.signal.lfilter` over all samples.
A unitary basis is used rather than eigenvectors because the slow pole pair is nearly
double (for example 0.99650 +- 2.6e-7 i at dt = 1 ms, z_c = 0.8 m): its eigenvector
matrix has condition number 3e4 to 3e5 and the eigen-mode recursion loses about eight
digits, where the Schur recursion agrees with stepping the samples to about 1e-15 of
the position. The sample-by-sample loop remains for gains whose closed loop is not
stable (spectral radius of ``M`` at least 1).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["CartTableTrajectory", "PreviewGains", "cart_table_model", "closed_loop_matrix", "closed_loop_schur",
           "preview_gains", "track_zmp"]


class PreviewGains(NamedTuple):
    """Gains of the preview controller (see the module docstring) and its model."""

    A: np.ndarray  # (3, 3)
    B: np.ndarray  # (3,)
    C: np.ndarray  # (3,)
    integral: float  # G_i [1/(m s^3)] per sample
    state: np.ndarray  # G_x (3,)
    preview: np.ndarray  # G_d(1 .. N_L) (N_L,)
    riccati: np.ndarray  # P (4, 4), for checks
    dt: float
    com_height: float
    gravity: float


class CartTableTrajectory(NamedTuple):
    """CoM motion along the tracked axes (T, D): ``position`` [m], ``velocity`` [m/s],
    ``acceleration`` [m/s^2], ``jerk`` [m/s^3] (held over [t_k, t_(k+1))), and the
    cart-table ``zmp`` [m]."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    zmp: np.ndarray


def cart_table_model(dt: float, com_height: float, gravity: float = 9.81):
    """``(A, B, C)`` of the discrete cart-table model (see the module docstring)."""
    for name, value in (("dt", dt), ("com_height", com_height), ("gravity", gravity)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be positive and finite, got {value}")
    a = np.array([[1.0, dt, dt**2 / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6, dt**2 / 2, dt])
    c = np.array([1.0, 0.0, -com_height / gravity])
    return a, b, c


def preview_gains(dt: float, com_height: float, gravity: float = 9.81, *,
                  preview_time: float = 1.6, error_weight: float = 1.0,
                  input_weight: float = 1e-6) -> PreviewGains:
    """Gains of the ZMP preview controller.

    ``dt`` [s] sampling period; ``com_height`` z_c [m]; ``preview_time`` [s] how far
    ahead the reference is known (N_L = round(preview_time / dt) samples);
    ``error_weight`` Q_e [1/m^2] and ``input_weight`` R [s^6/m^2] of the cost. The
    defaults are Kajita et al.'s (1.6 s, Q_e = 1, R = 1e-6 at dt = 5 ms).
    """
    a, b, c = cart_table_model(dt, com_height, gravity)
    if not (np.isfinite(preview_time) and preview_time >= dt):
        raise ValueError(f"preview_time must be at least one sample ({dt} s), got {preview_time}")
    if not (error_weight > 0 and input_weight > 0):
        raise ValueError(f"error_weight and input_weight must be positive, got "
                         f"{error_weight} and {input_weight}")
    n_preview = int(round(preview_time / dt))
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = c @ a
    at[1:, 1:] = a
    bt = np.concatenate([[c @ b], b])[:, None]
    qt = np.zeros((4, 4))
    qt[0, 0] = error_weight
    r = np.array([[input_weight]])
    from scipy.linalg import solve_discrete_are
    p = solve_discrete_are(at, bt, qt, r)
    inv = 1.0 / (input_weight + (bt.T @ p @ bt).item())
    k = inv * (bt.T @ p @ at)[0]  # [G_i, G_x]
    ac = at - bt @ k[None, :]
    it = np.array([1.0, 0.0, 0.0, 0.0])
    gd = np.empty(n_preview)
    gd[0] = -k[0]
    x = -ac.T @ p @ it
    for j in range(1, n_preview):
        gd[j] = inv * (bt[:, 0] @ x)
        x = ac.T @ x
    # the reference is taken as held beyond the window: the tail sum_(j > N_L) G_d(j)
    # = (R + Bt' P Bt)^-1 Bt' (I - Ac')^-1 X_(N_L) goes to the last gain
    gd[-1] += inv * (bt[:, 0] @ np.linalg.solve(np.eye(4) - ac.T, x))
    return PreviewGains(a, b, c, float(k[0]), k[1:].copy(), gd, p, float(dt),
                        float(com_height), float(gravity))


def track_zmp(zmp_ref, gains: PreviewGains, initial_position=None) -> CartTableTrajectory:
    """CoM motion whose cart-table ZMP tracks ``zmp_ref`` (T, D) [m].

    The CoM starts at rest at ``initial_position`` (D,) [m] (default: the first
    reference point), with zero velocity and acceleration.
    """
    ref = np.asarray(zmp_ref, dtype=float)
    if ref.ndim != 2 or ref.shape[0] < 1:
        raise ValueError(f"zmp_ref must have shape (T, D) with T >= 1, got {ref.shape}")
    if not np.isfinite(ref).all():
        k = int(np.argmax(~np.isfinite(ref).all(axis=1)))
        raise ValueError(f"zmp_ref has a non-finite value at sample {k}")
    n, dim = ref.shape
    start = ref[0] if initial_position is None else np.asarray(initial_position, dtype=float)
    if start.shape != (dim,) or not np.isfinite(start).all():
        raise ValueError(f"initial_position must be {dim} finite numbers, got {initial_position!r}")
    state, jerk = _closed_loop(ref, start, gains)
    zmp = np.einsum("j,tjd->td", gains.C, state)
    return CartTableTrajectory(state[:, 0], state[:, 1], state[:, 2], jerk, zmp)



def closed_loop_matrix(gains: PreviewGains) -> np.ndarray:
    """``M`` (4, 4) of the closed loop ``z_(k+1) = M z_k + w_k`` on the deviation state
    ``z_k = (c_k - p_ref,k, c'_k, c''_k, s_(k-1))`` (see the module docstring)."""
    a, b, c = gains.A, gains.B, gains.C
    m = np.zeros((4, 4))
    m[:3, :3] = a - np.outer(b, gains.integral * c + gains.state)
    m[:3, 3] = -gains.integral * b
    m[3, :3] = c
    m[3, 3] = 1.0
    return m


def closed_loop_schur(gains: PreviewGains):
    """``(T, Q, S)``: ``M = S Q T Q^H S^-1`` with ``S`` the diagonal balancing of
    ``M`` (:func:`scipy.linalg.matrix_balance`, powers of two, so exact), ``Q`` unitary
    and ``T`` upper triangular (complex Schur form, :func:`scipy.linalg.schur`); the
    diagonal of ``T`` holds the closed-loop poles."""
    from scipy.linalg import matrix_balance, schur
    balanced, (scale, _) = matrix_balance(closed_loop_matrix(gains), permute=False, separate=True)
    triangular, unitary = schur(balanced, output="complex")
    return triangular, unitary, scale


def _preview_feed_forward(ref, gains: PreviewGains) -> np.ndarray:
    """``f~_k = sum_(j=1..N_L) G_d(j) (p_ref,(k+j) - p_ref,k) = sum_i H(i) dp_ref,(k+i)``
    (T, D), ``H(i) = sum_(j>=i) G_d(j)``, the reference held past its end (zero
    increments); one FFT correlation of the increments with ``H``."""
    n, dim = ref.shape
    n_preview = gains.preview.size
    tail_sums = np.cumsum(gains.preview[::-1])[::-1]  # H(1 .. N_L)
    increments = np.zeros((n - 1 + n_preview, dim))
    increments[: n - 1] = np.diff(ref, axis=0)  # dp_ref,(1 .. T-1), then zeros
    from scipy.signal import fftconvolve
    return fftconvolve(increments, tail_sums[::-1, None], mode="valid", axes=0)


def _closed_loop(ref, start, gains: PreviewGains):
    """States (T, 3, D) and jerks (T, D) of the closed loop: by the Schur recursion when
    the loop is stable, else (gains that do not stabilise) sample by sample."""
    feed_forward = _preview_feed_forward(ref, gains)
    # sum_j G_d(j) = -G_x[0] up to rounding; its residue acts on the reference itself
    imbalance = gains.state[0] + float(gains.preview.sum())
    triangular, unitary, scale = closed_loop_schur(gains)
    if np.abs(np.diag(triangular)).max() >= 1.0:
        return _closed_loop_by_samples(ref, feed_forward, imbalance, start, gains)
    return _closed_loop_by_schur(ref, feed_forward, imbalance, start, gains, triangular, unitary, scale)


def _closed_loop_by_schur(ref, feed_forward, imbalance, start, gains, triangular, unitary, scale):
    """The closed loop as four first-order recursive filters (:func:`scipy.signal.lfilter`)
    on ``y = Q^H S^-1 z``: ``y_i(k+1) = T_ii y_i(k) + sum_(j>i) T_ij y_j(k) + g_i(k)``,
    solved from the last mode up, with ``g = Q^H S^-1 w`` and
    ``w_k = -(1, 0, 0, 0) dp_ref,(k+1) - (B, 0) (f~_k + δ p_ref,k)``; the initial state
    is each filter's first input (``y(0) = Q^H S^-1 z_0``)."""
    from scipy.signal import lfilter
    n, dim = ref.shape
    push = (feed_forward + imbalance * ref).T  # f~_k + δ p_ref,k (D, T)
    inputs = np.zeros((2, dim, n))  # (dp_ref,(k+1), f~_k + δ p_ref,k) at k + 1
    inputs[0, :, 1:] = np.diff(ref, axis=0).T
    inputs[1, :, 1:] = push[:, :-1]
    to_modes = unitary.conj().T / scale[None, :]  # Q^H S^-1
    b4 = np.concatenate([gains.B, [0.0]])
    drive = np.column_stack([-to_modes[:, 0], -(to_modes @ b4)])  # (4, 2)
    forcing = (drive @ inputs.reshape(2, -1)).reshape(4, dim, n)
    forcing[:, :, 0] = np.outer(to_modes[:, 0], start - ref[0])  # y(0), z_0 = (c_0 - p_ref,0, 0, 0, 0)
    modes = np.empty((4, dim, n), dtype=complex)
    for i in range(3, -1, -1):
        for j in range(i + 1, 4):
            forcing[i, :, 1:] += triangular[i, j] * modes[j, :, :-1]
        modes[i] = lfilter([1.0], [1.0, -triangular[i, i]], forcing[i], axis=-1)
    back = scale[:, None] * unitary  # S Q
    z = (back.real @ modes.real.reshape(4, -1) - back.imag @ modes.imag.reshape(4, -1)).reshape(4, dim, n)
    z[:, :, 0] = 0.0
    z[0, :, 0] = start - ref[0]  # the known initial state, without the round trip
    gain = gains.integral * gains.C + gains.state
    jerk = -np.einsum("j,jdt->td", gain, z[:3]) - gains.integral * z[3].T - push.T
    z[0] += ref.T
    return np.moveaxis(z[:3], -1, 0), jerk


def _closed_loop_by_samples(ref, feed_forward, imbalance, start, gains):
    """The closed loop stepped sample by sample:
    ``u_k = -G_i s_k - G_x x_k - (f~_k + H(1) p_ref,k)``, ``x_(k+1) = A x_k + B u_k``."""
    n, dim = ref.shape
    a, b, c = gains.A, gains.B, gains.C
    gx, gi = gains.state, gains.integral
    full_feed_forward = feed_forward + (imbalance - gx[0]) * ref
    state = np.zeros((n, 3, dim))
    jerk = np.empty((n, dim))
    x = np.zeros((3, dim))
    x[0] = start
    b_column = b[:, None]
    error_sum = np.zeros(dim)
    for k in range(n):
        state[k] = x
        error_sum += c @ x - ref[k]
        u = -gi * error_sum - gx @ x - full_feed_forward[k]
        jerk[k] = u
        x = a @ x + b_column * u
    return state, jerk
