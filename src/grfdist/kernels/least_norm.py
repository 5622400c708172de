"""Compiled per-sample ``pseudo_inverse``: the weighted minimum-norm split of
:func:`grfdist.least_norm.least_norm_wrenches`, its CoPs, ``mark_inadmissible`` and the
contract of :meth:`grfdist.Strategy.solve`, on one sample's arrays; and ``min_norm`` on
the samples where that split lies inside the contact wrench cone (no inequality active:
the QP's optimum), the others being left to its active-set path."""

from __future__ import annotations

import math

from numba import njit

from .admissibility import cone_rows
from .contract import (DECLINE, FALLBACK, HORIZONTAL_TOLERANCE, OK, carve, cop_from_centre, finish, finite,
                       hold_to_contract, sample_start, scratch, solve3)
from .inlining import in_batch


@njit(cache=True, inline=in_batch)
def least_norm(F, M, pos, sup, wf, wm, f, tau, rest) -> None:
    """Minimum-norm centre wrenches ``f``, ``tau`` (N, 3) of the sample (zero on swing);
    ``rest`` scratch of at least 3 N + 15 floats (the lever arms, the 3 x 3 system)."""
    n_contacts = pos.shape[0]
    r = rest[:3 * n_contacts].reshape((n_contacts, 3))
    K = rest[3 * n_contacts:3 * n_contacts + 9].reshape((3, 3))
    o, lam = rest[3 * n_contacts + 9:3 * n_contacts + 12], rest[3 * n_contacts + 12:3 * n_contacts + 15]
    n = 0.0
    o[:] = 0.0
    for k in range(n_contacts):
        if sup[k]:
            n += 1.0
            for i in range(3):
                o[i] += pos[k, i]
    for i in range(3):
        o[i] /= n
    r2 = 0.0
    for k in range(n_contacts):
        for i in range(3):
            r[k, i] = pos[k, i] - o[i] if sup[k] else 0.0
        r2 += r[k, 0] * r[k, 0] + r[k, 1] * r[k, 1] + r[k, 2] * r[k, 2]
    for i in range(3):
        for j in range(3):
            rr = 0.0
            for k in range(n_contacts):
                rr += r[k, i] * r[k, j]
            K[i, j] = ((n / wm) if i == j else 0.0) + (((r2 if i == j else 0.0) - rr) / wf)
    lam[0] = M[0] - (o[1] * F[2] - o[2] * F[1])
    lam[1] = M[1] - (o[2] * F[0] - o[0] * F[2])
    lam[2] = M[2] - (o[0] * F[1] - o[1] * F[0])
    solve3(K, lam)
    for k in range(n_contacts):
        if not sup[k]:
            for i in range(3):
                f[k, i] = 0.0
                tau[k, i] = 0.0
            continue
        f[k, 0] = F[0] / n + (lam[1] * r[k, 2] - lam[2] * r[k, 1]) / wf
        f[k, 1] = F[1] / n + (lam[2] * r[k, 0] - lam[0] * r[k, 2]) / wf
        f[k, 2] = F[2] / n + (lam[0] * r[k, 1] - lam[1] * r[k, 0]) / wf
        for i in range(3):
            tau[k, i] = lam[i] / wm


@njit(cache=True, inline=in_batch)
def tilted_double_support(F, M, pos, sup, R, nrm, f, p, m, rest) -> bool:
    """The substitute :meth:`grfdist.Strategy.solve` gives a rule of flat coplanar ground
    on a sample of two or more supporting contacts of which one is tilted: the least-norm
    split of default weights written as CoPs and normal free moments into ``f``, ``p``,
    ``m``; True when the sample is such a one (status ``fallback``), else False.
    ``rest``: scratch of at least 6 N + 15 floats."""
    count, tilted = 0, False
    for k in range(pos.shape[0]):
        if sup[k]:
            count += 1
            if max(abs(R[k, 0, 2]), abs(R[k, 1, 2])) > HORIZONTAL_TOLERANCE:
                tilted = True
    if count < 2 or not tilted:
        return False
    n = pos.shape[0]
    tau = rest[:3 * n].reshape((n, 3))
    least_norm(F, M, pos, sup, 1.0, 100.0, f, tau, rest[3 * n:])
    cop_from_centre(pos, f, tau, 1e-9, nrm, False, p, m)
    return True


@njit(cache=True, inline=in_batch)
def rule_start(com, acc, pos, sup, L, R, out, mass, g, work, checked):
    """The start of a rule of flat coplanar ground on one sample: ``(flat, status, nrm,
    F, M, rest)`` with ``flat`` the code of :func:`.contract.sample_start` (negative:
    return it), the sole normals, the demand and the rest of the scratch ``work``
    (:func:`.contract.carve`), and status ``fallback`` where the sample is outside the
    rule (:func:`tilted_double_support`, its split in ``out``), else ``ok``; ``checked``
    as in :func:`.contract.sample_start`."""
    nrm, F, M, rest = carve(work, pos.shape[0])
    flat = sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M, checked)
    if flat >= 0 and tilted_double_support(F, M, pos, sup, R, nrm, out[0], out[1], out[2], rest):
        return flat, FALLBACK, nrm, F, M, rest
    return flat, OK, nrm, F, M, rest


@njit(cache=True, inline=in_batch)
def pseudo_inverse_split(com, acc, pos, sup, L, R, c, out, work, checked) -> int:
    """Status of the sample, or a negative code (:mod:`.contract`). ``c``: the constants
    ``(mass, gravity, force_weight, moment_weight, size, half_length (N), half_width (N),
    friction (N))`` (``size`` as in :func:`.contract.hold_to_contract`); ``out`` (3, N, 3)
    receives the forces, CoPs and free moments; ``work`` the scratch
    (:func:`.contract.scratch`); ``checked`` as in :func:`.contract.sample_start`."""
    n_contacts = pos.shape[0]
    mass, g, wf, wm, size = c[0], c[1], c[2], c[3], c[4]
    hl, hw, mu = c[5:5 + n_contacts], c[5 + n_contacts:5 + 2 * n_contacts], c[5 + 2 * n_contacts:]
    f, p, m = out[0], out[1], out[2]
    nrm, F, M, rest = carve(work, n_contacts)
    flat = sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M, checked)
    if flat < 0:
        return flat
    tau = rest[:3 * n_contacts].reshape((n_contacts, 3))
    least_norm(F, M, pos, sup, wf, wm, f, tau, rest[3 * n_contacts:])
    cop_from_centre(pos, f, tau, 1e-9, nrm, flat == 1, p, m)
    return finish(OK, mass * g, size, F, M, com, pos, sup, R, nrm, flat == 1, hl, hw, mu, out)


@njit(cache=True, inline=in_batch)
def pseudo_inverse_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`pseudo_inverse_split` of one sample (its own scratch)."""
    return pseudo_inverse_split(com, acc, pos, sup, L, R, c, out, scratch(pos.shape[0]), False)


@njit(cache=True, nogil=True)
def pseudo_inverse_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`pseudo_inverse_split` of every sample t of (T, ...) arrays (``out`` (T, 3,
    N, 3)) of a built Problem, one scratch for all; ``status`` (T,) gets each sample's code (negative: left
    to the numpy path)."""
    work = scratch(pos.shape[1])
    for t in range(com.shape[0]):
        status[t] = pseudo_inverse_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], work, True)


@njit(cache=True, inline=in_batch)
def _inside_cone(f, tau, R, sup, mu, hl, hw, min_normal, margin) -> bool:
    """Whether every supporting contact's sole-frame centre wrench meets the 16 rows of
    :func:`grfdist.wrench_cone.sole_wrench_cone` (inner pyramid ``mu / sqrt(2)``) and
    ``f_z >= min_normal`` with ``margin`` [N] to spare."""
    for k in range(f.shape[0]):
        if not sup[k]:
            continue
        w0 = R[k, 0, 0] * f[k, 0] + R[k, 1, 0] * f[k, 1] + R[k, 2, 0] * f[k, 2]
        w1 = R[k, 0, 1] * f[k, 0] + R[k, 1, 1] * f[k, 1] + R[k, 2, 1] * f[k, 2]
        w2 = R[k, 0, 2] * f[k, 0] + R[k, 1, 2] * f[k, 1] + R[k, 2, 2] * f[k, 2]
        w3 = R[k, 0, 0] * tau[k, 0] + R[k, 1, 0] * tau[k, 1] + R[k, 2, 0] * tau[k, 2]
        w4 = R[k, 0, 1] * tau[k, 0] + R[k, 1, 1] * tau[k, 1] + R[k, 2, 1] * tau[k, 2]
        w5 = R[k, 0, 2] * tau[k, 0] + R[k, 1, 2] * tau[k, 1] + R[k, 2, 2] * tau[k, 2]
        worst = max(cone_rows(w0, w1, w2, w3, w4, w5, mu[k] / math.sqrt(2.0), hl[k], hw[k]), min_normal - w2)
        if worst > -margin:
            return False
    return True


@njit(cache=True, inline=in_batch)
def min_norm_closed(F, M, nrm, flat, com, pos, sup, R, c, out, state, rest) -> int:
    """``min_norm`` of a sample whose demand ``F``, ``M`` and normals ``nrm`` are known
    (``flat`` as :func:`.contract.frames`) where no inequality is active: the least-norm
    split when it lies inside every contact's wrench cone with a margin (then it is the
    QP's unique optimum, status ``ok``); DECLINE otherwise (the active-set path). ``c``:
    ``(mass, gravity, force_weight, moment_weight, size, min_normal_force, half_length
    (N), half_width (N), friction (N))``; ``rest`` scratch of 6 N + 15 floats."""
    n_contacts = pos.shape[0]
    mass, g, wf, wm, size, min_normal = c[0], c[1], c[2], c[3], c[4], c[5]
    hl, hw, mu = c[6:6 + n_contacts], c[6 + n_contacts:6 + 2 * n_contacts], c[6 + 2 * n_contacts:]
    f, p, m = out[0], out[1], out[2]
    tau = rest[:3 * n_contacts].reshape((n_contacts, 3))
    least_norm(F, M, pos, sup, wf, wm, f, tau, rest[3 * n_contacts:])
    if not _inside_cone(f, tau, R, sup, mu, hl, hw, min_normal, 1e-9 * F[2]):
        return DECLINE
    state[0] = 0  # no active row
    cop_from_centre(pos, f, tau, 1e-9, nrm, flat == 1, p, m)
    if not finite(out):
        return DECLINE
    return hold_to_contract(OK, mass * g, size, F, M, com, pos, sup, nrm, flat == 1, f, p, m)
