"""Compiled per-sample pieces shared by the kernels: input checks, contact frames, the
CoP of a centre wrench, admissibility and the contract of :meth:`grfdist.Strategy.solve`.

Each function is the one-sample transcription of the batched numpy function it names
(same formulas in the same order, so the answers agree to rounding). Arrays: ``pos``
(N, 3) sole centres, ``sup`` (N,) support, ``R`` (N, 3, 3) world from sole, ``nrm``
(N, 3) sole normals; ``flat`` says every sole is horizontal (the yaw-only formulas).
"""

from __future__ import annotations

import math

from numba import njit

from .corner_split import corner_split_verdict

#: return codes of a kernel below zero: -1 .. -6 a non-finite argument (in the order of
#: Distributor.step), SHAPE .. SHAPE - 5 an argument of the wrong shape, DECLINE a
#: sample the kernel leaves to the generic path, UNSURE an ``ok`` sample whose answer is
#: written but whose corner-cone test needs the second-order-cone solve of
#: :func:`grfdist.sole.corner_cone_membership` (the caller runs it: ok or inadmissible)
SHAPE = -11
DECLINE = -100
UNSURE = -101
OK, INADMISSIBLE, SINGULAR, FALLBACK, UNBALANCED = 0, 1, 2, 4, 6  # grfdist.Status codes
ROTATION_TOLERANCE = 1e-6
HORIZONTAL_TOLERANCE = 1e-9


@njit(cache=True)
def finite(a) -> bool:
    for x in a.flat:
        if not math.isfinite(x):
            return False
    return True


@njit(cache=True)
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


@njit(cache=True)
def solve3(A, b):
    """``A^-1 b`` of a 3 x 3 system by LU with partial pivoting (as LAPACK's dgesv)."""
    a = A.copy()
    x = b.copy()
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
    return x


@njit(cache=True)
def frames(R, nrm) -> int:
    """Normals of ``R`` into ``nrm``; 1 when every sole is exactly horizontal (the
    canonical ``Rz(yaw)``), 0 when some sole is tilted, DECLINE for a matrix that is not
    a rotation or one horizontal only within the tolerance (the generic path checks and
    canonicalises those)."""
    n = R.shape[0]
    flat = 1
    for k in range(n):
        for i in range(3):
            for j in range(3):
                g = R[k, 0, i] * R[k, 0, j] + R[k, 1, i] * R[k, 1, j] + R[k, 2, i] * R[k, 2, j]
                if abs(g - (1.0 if i == j else 0.0)) > ROTATION_TOLERANCE:
                    return DECLINE
        det = (R[k, 0, 0] * (R[k, 1, 1] * R[k, 2, 2] - R[k, 1, 2] * R[k, 2, 1])
               - R[k, 0, 1] * (R[k, 1, 0] * R[k, 2, 2] - R[k, 1, 2] * R[k, 2, 0])
               + R[k, 0, 2] * (R[k, 1, 0] * R[k, 2, 1] - R[k, 1, 1] * R[k, 2, 0]))
        if abs(det - 1.0) > ROTATION_TOLERANCE:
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


@njit(cache=True)
def demand(mass, g, com, acc, L, F, M) -> None:
    """``F = m (c'' - g)`` and ``M_O = c x F + Ldot_G`` into ``F``, ``M``."""
    F[0] = mass * (acc[0] - 0.0)
    F[1] = mass * (acc[1] - 0.0)
    F[2] = mass * (acc[2] - (-g))
    M[0] = com[1] * F[2] - com[2] * F[1] + L[0]
    M[1] = com[2] * F[0] - com[0] * F[2] + L[1]
    M[2] = com[0] * F[1] - com[1] * F[0] + L[2]


@njit(cache=True)
def sample_demand(mass, g, com, acc, L, R, sup, nrm, F, M) -> int:
    """The sole normals into ``nrm`` and the demand ``F``, ``M`` (:func:`demand`) of one
    sample; returns :func:`frames`' code (1 every sole horizontal, 0 some tilted), or
    DECLINE when the frames need the generic path, the demand does not press
    (``F_z <= 0``) or no contact supports."""
    flat = frames(R, nrm)
    demand(mass, g, com, acc, L, F, M)
    if flat < 0 or not F[2] > 0 or not sup.any():
        return DECLINE
    return flat


@njit(cache=True)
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


@njit(cache=True)
def _normal_tangential(f, nrm, flat, k):
    if flat:
        return f[k, 2], math.hypot(f[k, 0], f[k, 1])
    fn = f[k, 0] * nrm[k, 0] + f[k, 1] * nrm[k, 1] + f[k, 2] * nrm[k, 2]
    t0, t1, t2 = f[k, 0] - fn * nrm[k, 0], f[k, 1] - fn * nrm[k, 1], f[k, 2] - fn * nrm[k, 2]
    return fn, math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)


@njit(cache=True)
def _margin(pos, R, flat, hl, hw, p, k) -> float:
    """:func:`grfdist.sole.cop_margin` of contact k's CoP ``p[k]``."""
    if flat:
        dx, dy = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1]
        c, s = R[k, 0, 0], R[k, 1, 0]
        u, v = c * dx + s * dy, -s * dx + c * dy
    else:
        d0, d1, d2 = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1], p[k, 2] - pos[k, 2]
        u = R[k, 0, 0] * d0 + R[k, 1, 0] * d1 + R[k, 2, 0] * d2
        v = R[k, 0, 1] * d0 + R[k, 1, 1] * d1 + R[k, 2, 1] * d2
    du, dv = abs(u) - hl[k], abs(v) - hw[k]
    if du <= 0 and dv <= 0:
        return min(-du, -dv)
    return -math.hypot(max(du, 0.0), max(dv, 0.0))


@njit(cache=True)
def admissible(pos, sup, R, nrm, flat, hl, hw, mu, f, p) -> bool:
    """:func:`grfdist.sole.admissibility` of the sample (default tolerances)."""
    for k in range(pos.shape[0]):
        if not sup[k]:
            continue
        fn, ft = _normal_tangential(f, nrm, flat, k)
        if not fn >= -1e-6:
            return False
        margin = _margin(pos, R, flat, hl, hw, p, k)
        if not (margin >= -1e-6 or -margin * abs(fn) <= 1e-6):
            return False
        if not ft <= mu[k] * (1.0 + 1e-6) * abs(fn) + 1e-6:
            return False
    return True


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
def _cone_rows(w0, w1, w2, w3, w4, w5, mu, x, y) -> float:
    """Largest row of :func:`grfdist.wrench_cone.sole_wrench_cone` (coefficient ``mu``,
    half sizes ``x``, ``y``) at the sole-frame centre wrench ``w``."""
    worst = max(w0 - mu * w2, -w0 - mu * w2, w1 - mu * w2, -w1 - mu * w2,
                w3 - y * w2, -w3 - y * w2, w4 - x * w2, -w4 - x * w2)
    for side in (-1.0, 1.0):
        for s1 in (1.0, -1.0):
            for s2 in (1.0, -1.0):
                row = (s1 * y * w0 + s2 * x * w1 + s1 * side * mu * w3 + s2 * side * mu * w4
                       - mu * (x + y) * w2 + side * w5)
                worst = max(worst, row)
    return worst


@njit(cache=True)
def final_verdict(status, pos, sup, R, nrm, flat, hl, hw, mu, f, p, m) -> int:
    """The last test of :meth:`grfdist.Strategy.solve` on an ``ok`` sample: the limits of
    :func:`admissible` at the final CoPs and the corner-cone test of the whole wrench, yaw
    moment included (:func:`grfdist.sole.corner_cone_membership`, default tolerances);
    returns the status, or UNSURE where only its second-order-cone solve can tell."""
    if status != OK:
        return status
    if not admissible(pos, sup, R, nrm, flat, hl, hw, mu, f, p):
        return INADMISSIBLE
    unsure = False
    for k in range(pos.shape[0]):
        if not sup[k]:
            continue
        lx, ly, lz = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1], p[k, 2] - pos[k, 2]
        c0 = m[k, 0] + (ly * f[k, 2] - lz * f[k, 1])
        c1 = m[k, 1] + (lz * f[k, 0] - lx * f[k, 2])
        c2 = m[k, 2] + (lx * f[k, 1] - ly * f[k, 0])
        if (math.sqrt(f[k, 0] * f[k, 0] + f[k, 1] * f[k, 1] + f[k, 2] * f[k, 2]) <= 1e-6
                and math.sqrt(c0 * c0 + c1 * c1 + c2 * c2) <= 1e-6):
            continue  # a rounding-size wrench passes
        w0 = R[k, 0, 0] * f[k, 0] + R[k, 1, 0] * f[k, 1] + R[k, 2, 0] * f[k, 2]
        w1 = R[k, 0, 1] * f[k, 0] + R[k, 1, 1] * f[k, 1] + R[k, 2, 1] * f[k, 2]
        w2 = R[k, 0, 2] * f[k, 0] + R[k, 1, 2] * f[k, 1] + R[k, 2, 2] * f[k, 2]
        w3 = R[k, 0, 0] * c0 + R[k, 1, 0] * c1 + R[k, 2, 0] * c2
        w4 = R[k, 0, 1] * c0 + R[k, 1, 1] * c1 + R[k, 2, 1] * c2
        w5 = R[k, 0, 2] * c0 + R[k, 1, 2] * c1 + R[k, 2, 2] * c2
        coefficient = mu[k] * (1.0 + 1e-6)
        if _cone_rows(w0, w1, w2, w3, w4, w5, coefficient / math.sqrt(2.0), hl[k], hw[k]) <= 1e-6:
            continue  # inside the inner pyramid, so inside the outer one
        if _cone_rows(w0, w1, w2, w3, w4, w5, coefficient, hl[k], hw[k]) > 1e-6:
            return INADMISSIBLE
        verdict = corner_split_verdict(w0, w1, w2, w3, w4, w5, coefficient, hl[k], hw[k])
        if verdict < 0:
            return INADMISSIBLE
        if verdict == 0:
            unsure = True
    return UNSURE if unsure else OK


@njit(cache=True)
def sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M) -> int:
    """:func:`check_inputs` and :func:`sample_demand` of a closed-form kernel's sample:
    their negative code, else 1 when every sole is horizontal, 0 when one is tilted."""
    code = check_inputs(com, acc, pos, sup, L, R, out)
    if code < 0:
        return code
    flat = sample_demand(mass, g, com, acc, L, R, sup, nrm, F, M)
    return DECLINE if flat < 0 or not body_side(com, pos, sup, nrm) else flat


@njit(cache=True)
def body_side(com, pos, sup, nrm) -> bool:
    """Whether every supporting sole's normal points toward the body,
    ``(c - o_k) . n_k > 0`` (else the checked path of Distributor.step names it)."""
    for k in range(pos.shape[0]):
        side = ((com[0] - pos[k, 0]) * nrm[k, 0] + (com[1] - pos[k, 1]) * nrm[k, 1]
                + (com[2] - pos[k, 2]) * nrm[k, 2])
        if sup[k] and not side > 0.0:
            return False
    return True


@njit(cache=True)
def finish(status, weight, size, F, M, com, pos, sup, R, nrm, flat, hl, hw, mu, out) -> int:
    """A closed form's split in ``out`` held to the contract of
    :meth:`grfdist.Strategy.solve`: ``mark_inadmissible`` on an ``ok`` sample,
    :func:`hold_to_contract` and :func:`final_verdict`; DECLINE for a non-finite answer."""
    f, p, m = out[0], out[1], out[2]
    if status == OK and not admissible(pos, sup, R, nrm, flat, hl, hw, mu, f, p):
        status = INADMISSIBLE
    if not finite(out):
        return DECLINE
    status = hold_to_contract(status, weight, size, F, M, com, pos, sup, nrm, flat, f, p, m)
    return final_verdict(status, pos, sup, R, nrm, flat, hl, hw, mu, f, p, m)


@njit(cache=True)
def at_centres(pos, out) -> None:
    """Zero forces and free moments, the CoPs at the sole centres, into ``out``."""
    for k in range(pos.shape[0]):
        for i in range(3):
            out[0, k, i], out[1, k, i], out[2, k, i] = 0.0, pos[k, i], 0.0
