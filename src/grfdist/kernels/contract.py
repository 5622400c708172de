"""Compiled per-sample pieces shared by the kernels: input checks, contact frames, the
CoP of a centre wrench, the scratch of a sample and the contract of
:meth:`grfdist.Strategy.solve` (its admissibility tests in :mod:`.admissibility`).

Each function is the one-sample transcription of the batched numpy function it names
(same formulas in the same order, so the answers agree to rounding). Arrays: ``pos``
(N, 3) sole centres, ``sup`` (N,) support, ``R`` (N, 3, 3) world from sole, ``nrm``
(N, 3) sole normals; ``flat`` says every sole is horizontal (the yaw-only formulas).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .admissibility import INADMISSIBLE, OK, admissible, final_verdict
from .inlining import in_batch

#: return codes of a kernel below zero: -1 .. -6 a non-finite argument (in the order of
#: Distributor.step), SHAPE .. SHAPE - 5 an argument of the wrong shape, DECLINE a
#: sample the kernel leaves to the generic path, :data:`.admissibility.UNSURE` an ``ok``
#: sample whose answer is written but whose corner-cone test needs the second-order-cone
#: solve of :func:`grfdist.sole.corner_cone_membership` (the caller runs it: ok or
#: inadmissible)
SHAPE = -11
DECLINE = -100
SINGULAR, FALLBACK, UNBALANCED = 2, 4, 6  # grfdist.Status codes (OK and INADMISSIBLE: .admissibility)
ROTATION_TOLERANCE = 1e-6
HORIZONTAL_TOLERANCE = 1e-9


@njit(cache=True, inline=in_batch)
def finite(a) -> bool:
    """Whether every entry of ``a`` is finite: ``sum(x * 0)`` is 0 unless some ``x`` is
    NaN or infinite (one pass without a branch per entry: an early exit from ``a.flat``
    costs more than the 18-element arrays it scans)."""
    total = 0.0
    for x in a.flat:
        total += x * 0.0
    return total == 0.0


@njit(cache=True, inline=in_batch)
def check_inputs(com, acc, pos, sup, L, R, out) -> int:
    """0, or ``SHAPE - i`` for the first argument i of Distributor.step whose shape is
    not that of the robot of ``out`` (3, N, 3), else ``-(i + 1)`` for the first
    non-finite one."""
    n = out.shape[1]
    if com.shape[0] != 3:
        return SHAPE
    if acc.shape[0] != 3:
        return SHAPE - 1
    if pos.shape[0] != n or pos.shape[1] != 3:
        return SHAPE - 2
    if sup.shape[0] != n:
        return SHAPE - 3
    if L.shape[0] != 3:
        return SHAPE - 4
    if R.shape[0] != n or R.shape[1] != 3 or R.shape[2] != 3:
        return SHAPE - 5
    if not finite(com):
        return -1
    if not finite(acc):
        return -2
    if not finite(pos):
        return -3
    if not finite(L):
        return -5
    if not finite(R):
        return -6
    return 0


@njit(cache=True, inline=in_batch)
def solve3(a, x) -> None:
    """``x <- A^-1 x`` of a 3 x 3 system ``a`` by LU with partial pivoting (as LAPACK's
    dgesv), in place: ``a`` is overwritten by its factors."""
    for j in range(3):
        piv = j
        for i in range(j + 1, 3):
            if abs(a[i, j]) > abs(a[piv, j]):
                piv = i
        if piv != j:
            for col in range(3):
                a[j, col], a[piv, col] = a[piv, col], a[j, col]
            x[j], x[piv] = x[piv], x[j]
        for i in range(j + 1, 3):
            factor = a[i, j] / a[j, j]
            a[i, j] = factor
            for col in range(j + 1, 3):
                a[i, col] -= factor * a[j, col]
            x[i] -= factor * x[j]
    for j in range(2, -1, -1):
        for col in range(j + 1, 3):
            x[j] -= a[j, col] * x[col]
        x[j] /= a[j, j]


@njit(cache=True, inline=in_batch)
def _is_rotation(R, k) -> bool:
    """Whether ``R[k]`` is a rotation within ROTATION_TOLERANCE: ``|R^T R - I|`` entry by
    entry and ``|det R - 1|``."""
    for i in range(3):
        for j in range(3):
            g = R[k, 0, i] * R[k, 0, j] + R[k, 1, i] * R[k, 1, j] + R[k, 2, i] * R[k, 2, j]
            if abs(g - (1.0 if i == j else 0.0)) > ROTATION_TOLERANCE:
                return False
    det = (R[k, 0, 0] * (R[k, 1, 1] * R[k, 2, 2] - R[k, 1, 2] * R[k, 2, 1])
           - R[k, 0, 1] * (R[k, 1, 0] * R[k, 2, 2] - R[k, 1, 2] * R[k, 2, 0])
           + R[k, 0, 2] * (R[k, 1, 0] * R[k, 2, 1] - R[k, 1, 1] * R[k, 2, 0]))
    return abs(det - 1.0) <= ROTATION_TOLERANCE


@njit(cache=True, inline=in_batch)
def frames(R, nrm, checked=False) -> int:
    """Normals of ``R`` into ``nrm``; 1 when every sole is exactly horizontal (the
    canonical ``Rz(yaw)``), 0 when some sole is tilted, DECLINE for a matrix that is not
    a rotation (not tested when ``checked``: the frames of a built Problem, which
    :func:`grfdist.rotations.check_rotations` passed) or one horizontal only within the
    tolerance (the generic path checks and canonicalises those)."""
    n = R.shape[0]
    flat = 1
    for k in range(n):
        if not checked and not _is_rotation(R, k):
            return DECLINE
        for i in range(3):
            nrm[k, i] = R[k, i, 2]
        tilt = max(abs(R[k, 0, 2]), abs(R[k, 1, 2]))
        if tilt > HORIZONTAL_TOLERANCE:
            flat = 0
        elif not (R[k, 2, 2] == 1.0 and R[k, 2, 0] == 0.0 and R[k, 2, 1] == 0.0
                  and R[k, 0, 2] == 0.0 and R[k, 1, 2] == 0.0):
            return DECLINE
    return flat


@njit(cache=True, inline=in_batch)
def demand(mass, g, com, acc, L, F, M) -> None:
    """``F = m (c'' - g)`` and ``M_O = c x F + Ldot_G`` into ``F``, ``M``."""
    F[0] = mass * (acc[0] - 0.0)
    F[1] = mass * (acc[1] - 0.0)
    F[2] = mass * (acc[2] - (-g))
    M[0] = com[1] * F[2] - com[2] * F[1] + L[0]
    M[1] = com[2] * F[0] - com[0] * F[2] + L[1]
    M[2] = com[0] * F[1] - com[1] * F[0] + L[2]


@njit(cache=True, inline=in_batch)
def sample_demand(mass, g, com, acc, L, R, sup, nrm, F, M, checked=False) -> int:
    """The sole normals into ``nrm`` and the demand ``F``, ``M`` (:func:`demand`) of one
    sample; returns :func:`frames`' code (1 every sole horizontal, 0 some tilted; its
    ``checked`` as there), or DECLINE when the frames need the generic path, the demand
    does not press (``F_z <= 0``) or no contact supports."""
    flat = frames(R, nrm, checked)
    demand(mass, g, com, acc, L, F, M)
    if flat < 0 or not F[2] > 0 or not sup.any():
        return DECLINE
    return flat


@njit(cache=True, inline=in_batch)
def cop_from_centre(pos, f, tau, min_normal, nrm, flat, cops, free) -> None:
    """:func:`grfdist.sole.cop_from_centre_wrench` of every contact."""
    for k in range(pos.shape[0]):
        fn = f[k, 2] if flat else f[k, 0] * nrm[k, 0] + f[k, 1] * nrm[k, 1] + f[k, 2] * nrm[k, 2]
        for i in range(3):
            cops[k, i] = pos[k, i]
            free[k, i] = tau[k, i]
        if not fn > min_normal:
            continue
        if flat:
            rx, ry = -tau[k, 1] / fn, tau[k, 0] / fn
            cops[k, 0] += rx
            cops[k, 1] += ry
            free[k, 0] = 0.0
            free[k, 1] = 0.0
            free[k, 2] = tau[k, 2] - (rx * f[k, 1] - ry * f[k, 0])
        else:
            n0, n1, n2 = nrm[k, 0], nrm[k, 1], nrm[k, 2]
            cops[k, 0] += (n1 * tau[k, 2] - n2 * tau[k, 1]) / fn
            cops[k, 1] += (n2 * tau[k, 0] - n0 * tau[k, 2]) / fn
            cops[k, 2] += (n0 * tau[k, 1] - n1 * tau[k, 0]) / fn
            twist = (tau[k, 0] * f[k, 0] + tau[k, 1] * f[k, 1] + tau[k, 2] * f[k, 2]) / fn
            for i in range(3):
                free[k, i] = twist * nrm[k, i]


@njit(cache=True, inline=in_batch)
def _size(pos, com) -> float:
    """:func:`grfdist.equilibrium.trajectory_size` of one sample."""
    total = 0.0
    for i in range(3):
        low, high = pos[0, i], pos[0, i]
        for k in range(pos.shape[0]):
            low, high = min(low, pos[k, i]), max(high, pos[k, i])
        low, high = min(low, com[i]), max(high, com[i])
        total += (high - low) * (high - low)
    return max(1.0, math.sqrt(total))


@njit(cache=True, inline=in_batch)
def _equivalent_cop(f, p, m, pos, nrm, flat, k) -> None:
    """:func:`grfdist.sole.equivalent_cop` of pressing contact k, in place."""
    if flat:
        if m[k, 0] != 0 or m[k, 1] != 0:
            dx, dy = -m[k, 1] / f[k, 2], m[k, 0] / f[k, 2]
            p[k, 0] += dx
            p[k, 1] += dy
            m[k, 2] = m[k, 2] - (dx * f[k, 1] - dy * f[k, 0])
            m[k, 0] = 0.0
            m[k, 1] = 0.0
        return
    n0, n1, n2 = nrm[k, 0], nrm[k, 1], nrm[k, 2]
    fn = f[k, 0] * n0 + f[k, 1] * n1 + f[k, 2] * n2
    lift = (pos[k, 0] - p[k, 0]) * n0 + (pos[k, 1] - p[k, 1]) * n1 + (pos[k, 2] - p[k, 2]) * n2
    s0 = ((n1 * m[k, 2] - n2 * m[k, 1]) + lift * f[k, 0]) / fn
    s1 = ((n2 * m[k, 0] - n0 * m[k, 2]) + lift * f[k, 1]) / fn
    s2 = ((n0 * m[k, 1] - n1 * m[k, 0]) + lift * f[k, 2]) / fn
    twist = (m[k, 0] * f[k, 0] + m[k, 1] * f[k, 1] + m[k, 2] * f[k, 2]) / fn
    p[k, 0] += s0
    p[k, 1] += s1
    p[k, 2] += s2
    for i in range(3):
        m[k, i] = twist * nrm[k, i]


@njit(cache=True, inline=in_batch)
def hold_to_contract(status, weight, size, F, M, com, pos, sup, nrm, flat, f, p, m) -> int:
    """The equivalent CoPs and the equilibrium verdict of :mod:`grfdist.strategy` for a
    sample with a known mass (tolerances 1e-6 W and 1e-6 W L about the CoM, L = ``size``
    [m], the trajectory's; the sample's own when ``size`` <= 0); returns the new status."""
    tol_f = 1e-6 * weight
    tol_m = 1e-6 * weight * (size if size > 0 else _size(pos, com))
    for k in range(pos.shape[0]):
        if not sup[k]:
            continue
        fn = f[k, 2] if flat else f[k, 0] * nrm[k, 0] + f[k, 1] * nrm[k, 1] + f[k, 2] * nrm[k, 2]
        if fn > tol_f:
            _equivalent_cop(f, p, m, pos, nrm, flat, k)
            continue
        if flat:
            in_plane = math.hypot(m[k, 0], m[k, 1])
        else:
            tn = m[k, 0] * nrm[k, 0] + m[k, 1] * nrm[k, 1] + m[k, 2] * nrm[k, 2]
            a0, a1, a2 = m[k, 0] - tn * nrm[k, 0], m[k, 1] - tn * nrm[k, 1], m[k, 2] - tn * nrm[k, 2]
            in_plane = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
        if in_plane > tol_m and status == OK:
            status = INADMISSIBLE
    sx = sy = sz = mx = my = mz = 0.0
    for k in range(pos.shape[0]):
        lx, ly, lz = p[k, 0] - com[0], p[k, 1] - com[1], p[k, 2] - com[2]
        sx, sy, sz = sx + f[k, 0], sy + f[k, 1], sz + f[k, 2]
        mx = mx + (ly * f[k, 2] - lz * f[k, 1] + m[k, 0])
        my = my + (lz * f[k, 0] - lx * f[k, 2] + m[k, 1])
        mz = mz + (lx * f[k, 1] - ly * f[k, 0] + m[k, 2])
    r0, r1, r2 = sx - F[0], sy - F[1], sz - F[2]
    r3 = mx - (M[0] - (com[1] * F[2] - com[2] * F[1]))
    r4 = my - (M[1] - (com[2] * F[0] - com[0] * F[2]))
    r5 = mz - (M[2] - (com[0] * F[1] - com[1] * F[0]))
    if math.sqrt(r0 * r0 + r1 * r1 + r2 * r2) > tol_f or math.sqrt(r3 * r3 + r4 * r4 + r5 * r5) > tol_m:
        status = UNBALANCED
    return status


#: length of :func:`scratch` per contact and fixed: the normals, the demand and the
#: temporaries of the closed forms (:func:`carve`)
SCRATCH_PER_CONTACT, SCRATCH_FIXED = 12, 48


@njit(cache=True)
def scratch(n):
    """The float64 scratch of one sample of ``n`` contacts, allocated once per batch
    (or per step) and reused by every sample (the kernels allocate nothing else)."""
    return np.empty(SCRATCH_PER_CONTACT * n + SCRATCH_FIXED)


@njit(cache=True, inline=in_batch)
def carve(work, n):
    """``(nrm (n, 3), F (3,), M (3,), rest)``: views of :func:`scratch` ``work``, the sole
    normals, the demand and the rest (``9 n + 42`` floats, each kernel's temporaries)."""
    nrm = work[:3 * n].reshape((n, 3))
    return nrm, work[3 * n:3 * n + 3], work[3 * n + 3:3 * n + 6], work[3 * n + 6:]


@njit(cache=True, inline=in_batch)
def sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M, checked=False) -> int:
    """:func:`check_inputs` and :func:`sample_demand` of a closed-form kernel's sample:
    their negative code, else 1 when every sole is horizontal, 0 when one is tilted.
    ``checked``: the sample of a built Problem, whose shapes, finiteness, rotations and
    body side its constructor checked (the batched kernels): only the demand and the
    frames' kind are left to find."""
    if not checked:
        code = check_inputs(com, acc, pos, sup, L, R, out)
        if code < 0:
            return code
    flat = sample_demand(mass, g, com, acc, L, R, sup, nrm, F, M, checked)
    return DECLINE if flat < 0 or not (checked or body_side(com, pos, sup, nrm)) else flat


@njit(cache=True, inline=in_batch)
def body_side(com, pos, sup, nrm) -> bool:
    """Whether every supporting sole's normal points toward the body,
    ``(c - o_k) . n_k > 0`` (else the checked path of Distributor.step names it)."""
    for k in range(pos.shape[0]):
        side = ((com[0] - pos[k, 0]) * nrm[k, 0] + (com[1] - pos[k, 1]) * nrm[k, 1]
                + (com[2] - pos[k, 2]) * nrm[k, 2])
        if sup[k] and not side > 0.0:
            return False
    return True


@njit(cache=True, inline=in_batch)
def finish(status, weight, size, F, M, com, pos, sup, R, nrm, flat, hl, hw, mu, out) -> int:
    """A closed form's split in ``out`` held to the contract of
    :meth:`grfdist.Strategy.solve`: ``mark_inadmissible`` on an ``ok`` sample,
    :func:`hold_to_contract` and :func:`final_verdict`; DECLINE for a non-finite answer.
    On horizontal soles whose supporting contacts carry no in-plane moment the contract
    moves no CoP, so the admissibility found before it stands for the final verdict."""
    f, p, m = out[0], out[1], out[2]
    if status == OK and not admissible(pos, sup, R, nrm, flat, hl, hw, mu, f, p):
        status = INADMISSIBLE
    if not finite(out):
        return DECLINE
    unmoved = flat
    for k in range(pos.shape[0]):
        if sup[k] and (m[k, 0] != 0.0 or m[k, 1] != 0.0):
            unmoved = False
    status = hold_to_contract(status, weight, size, F, M, com, pos, sup, nrm, flat, f, p, m)
    return final_verdict(status, pos, sup, R, nrm, flat, hl, hw, mu, f, p, m, unmoved)


@njit(cache=True, inline=in_batch)
def at_centres(pos, out) -> None:
    """Zero forces and free moments, the CoPs at the sole centres, into ``out``."""
    for k in range(pos.shape[0]):
        for i in range(3):
            out[0, k, i], out[1, k, i], out[2, k, i] = 0.0, pos[k, i], 0.0
