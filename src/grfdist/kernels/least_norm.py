"""Compiled per-sample ``pseudo_inverse``: the weighted minimum-norm split of
:func:`grfdist.least_norm.least_norm_wrenches`, its CoPs, ``mark_inadmissible`` and the
contract of :meth:`grfdist.Strategy.solve`, on one sample's arrays; and ``min_norm`` on
the samples where that split lies inside the contact wrench cone (no inequality active:
the QP's optimum), the others being left to its active-set path."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contract import (DECLINE, FALLBACK, HORIZONTAL_TOLERANCE, OK, cop_from_centre, finish, finite,
                       hold_to_contract, sample_start, solve3)


@njit(cache=True)
def least_norm(F, M, pos, sup, wf, wm, f, tau) -> None:
    """Minimum-norm centre wrenches ``f``, ``tau`` (N, 3) of the sample (zero on swing)."""
    n_contacts = pos.shape[0]
    n = 0.0
    o = np.zeros(3)
    for k in range(n_contacts):
        if sup[k]:
            n += 1.0
            for i in range(3):
                o[i] += pos[k, i]
    for i in range(3):
        o[i] /= n
    r = np.zeros((n_contacts, 3))
    K = np.zeros((3, 3))
    r2 = 0.0
    for k in range(n_contacts):
        if sup[k]:
            for i in range(3):
                r[k, i] = pos[k, i] - o[i]
            r2 += r[k, 0] * r[k, 0] + r[k, 1] * r[k, 1] + r[k, 2] * r[k, 2]
    for i in range(3):
        for j in range(3):
            rr = 0.0
            for k in range(n_contacts):
                rr += r[k, i] * r[k, j]
            K[i, j] = ((n / wm) if i == j else 0.0) + (((r2 if i == j else 0.0) - rr) / wf)
    rhs = np.empty(3)
    rhs[0] = M[0] - (o[1] * F[2] - o[2] * F[1])
    rhs[1] = M[1] - (o[2] * F[0] - o[0] * F[2])
    rhs[2] = M[2] - (o[0] * F[1] - o[1] * F[0])
    lam = solve3(K, rhs)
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


@njit(cache=True)
def tilted_double_support(F, M, pos, sup, R, nrm, f, p, m) -> bool:
    """The substitute :meth:`grfdist.Strategy.solve` gives a rule of flat coplanar ground
    on a sample of two or more supporting contacts of which one is tilted: the least-norm
    split of default weights written as CoPs and normal free moments into ``f``, ``p``,
    ``m``; True when the sample is such a one (status ``fallback``), else False."""
    count, tilted = 0, False
    for k in range(pos.shape[0]):
        if sup[k]:
            count += 1
            if max(abs(R[k, 0, 2]), abs(R[k, 1, 2])) > HORIZONTAL_TOLERANCE:
                tilted = True
    if count < 2 or not tilted:
        return False
    tau = np.empty(pos.shape)
    least_norm(F, M, pos, sup, 1.0, 100.0, f, tau)
    cop_from_centre(pos, f, tau, 1e-9, nrm, False, p, m)
    return True


@njit(cache=True)
def rule_start(com, acc, pos, sup, L, R, out, mass, g):
    """The start of a rule of flat coplanar ground on one sample: ``(flat, status, nrm,
    F, M)`` with ``flat`` the code of :func:`.contract.sample_start` (negative: return
    it), the sole normals and the demand, and status ``fallback`` where the sample is
    outside the rule (:func:`tilted_double_support`, its split in ``out``), else ``ok``."""
    n = pos.shape[0]
    nrm, F, M = np.empty((n, 3)), np.empty(3), np.empty(3)
    flat = sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M)
    if flat >= 0 and tilted_double_support(F, M, pos, sup, R, nrm, out[0], out[1], out[2]):
        return flat, FALLBACK, nrm, F, M
    return flat, OK, nrm, F, M


@njit(cache=True)
def pseudo_inverse_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """Status of the sample, or a negative code (:mod:`.contract`). ``c``: the constants
    ``(mass, gravity, force_weight, moment_weight, size, half_length (N), half_width (N),
    friction (N))`` (``size`` as in :func:`.contract.hold_to_contract`); ``out`` (3, N, 3)
    receives the forces, CoPs and free moments."""
    n_contacts = pos.shape[0]
    mass, g, wf, wm, size = c[0], c[1], c[2], c[3], c[4]
    hl, hw, mu = c[5:5 + n_contacts], c[5 + n_contacts:5 + 2 * n_contacts], c[5 + 2 * n_contacts:]
    f, p, m = out[0], out[1], out[2]
    nrm, F, M = np.empty((n_contacts, 3)), np.empty(3), np.empty(3)
    flat = sample_start(com, acc, pos, sup, L, R, out, mass, g, nrm, F, M)
    if flat < 0:
        return flat
    tau = np.empty((n_contacts, 3))
    least_norm(F, M, pos, sup, wf, wm, f, tau)
    cop_from_centre(pos, f, tau, 1e-9, nrm, flat == 1, p, m)
    return finish(OK, mass * g, size, F, M, com, pos, sup, R, nrm, flat == 1, hl, hw, mu, out)


@njit(cache=True, nogil=True)
def pseudo_inverse_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`pseudo_inverse_sample` of every sample t of (T, ...) arrays (``out`` (T, 3,
    N, 3)); ``status`` (T,) gets each sample's code (negative: left to the numpy path)."""
    for t in range(com.shape[0]):
        status[t] = pseudo_inverse_sample(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], state)


@njit(cache=True)
def _inside_cone(f, tau, R, sup, mu, hl, hw, min_normal, margin) -> bool:
    """Whether every supporting contact's sole-frame centre wrench meets the 16 rows of
    :func:`grfdist.wrench_cone.sole_wrench_cone` (inner pyramid ``mu / sqrt(2)``) and
    ``f_z >= min_normal`` with ``margin`` [N] to spare."""
    for k in range(f.shape[0]):
        if not sup[k]:
            continue
        w = np.empty(6)
        for i in range(3):
            w[i] = R[k, 0, i] * f[k, 0] + R[k, 1, i] * f[k, 1] + R[k, 2, i] * f[k, 2]
            w[3 + i] = R[k, 0, i] * tau[k, 0] + R[k, 1, i] * tau[k, 1] + R[k, 2, i] * tau[k, 2]
        m, x, y = mu[k] / math.sqrt(2.0), hl[k], hw[k]
        worst = max(abs(w[0]) - m * w[2], abs(w[1]) - m * w[2], abs(w[3]) - y * w[2], abs(w[4]) - x * w[2],
                    min_normal - w[2])
        for side in (-1.0, 1.0):
            for s1 in (1.0, -1.0):
                for s2 in (1.0, -1.0):
                    row = (s1 * y * w[0] + s2 * x * w[1] + s1 * side * m * w[3] + s2 * side * m * w[4]
                           - m * (x + y) * w[2] + side * w[5])
                    worst = max(worst, row)
        if worst > -margin:
            return False
    return True


@njit(cache=True)
def min_norm_closed(F, M, nrm, flat, com, pos, sup, R, c, out, state) -> int:
    """``min_norm`` of a sample whose demand ``F``, ``M`` and normals ``nrm`` are known
    (``flat`` as :func:`.contract.frames`) where no inequality is active: the least-norm
    split when it lies inside every contact's wrench cone with a margin (then it is the
    QP's unique optimum, status ``ok``); DECLINE otherwise (the active-set path). ``c``:
    ``(mass, gravity, force_weight, moment_weight, size, min_normal_force, half_length
    (N), half_width (N), friction (N))``."""
    n_contacts = pos.shape[0]
    mass, g, wf, wm, size, min_normal = c[0], c[1], c[2], c[3], c[4], c[5]
    hl, hw, mu = c[6:6 + n_contacts], c[6 + n_contacts:6 + 2 * n_contacts], c[6 + 2 * n_contacts:]
    f, p, m = out[0], out[1], out[2]
    tau = np.empty((n_contacts, 3))
    least_norm(F, M, pos, sup, wf, wm, f, tau)
    if not _inside_cone(f, tau, R, sup, mu, hl, hw, min_normal, 1e-9 * F[2]):
        return DECLINE
    state[0] = 0  # no active row
    cop_from_centre(pos, f, tau, 1e-9, nrm, flat == 1, p, m)
    if not finite(out):
        return DECLINE
    return hold_to_contract(OK, mass * g, size, F, M, com, pos, sup, nrm, flat == 1, f, p, m)


@njit(cache=True)
def min_norm_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`min_norm_closed` of one sample's arrays, or a negative code
    (:mod:`.contract`)."""
    n_contacts = pos.shape[0]
    nrm, F, M = np.empty((n_contacts, 3)), np.empty(3), np.empty(3)
    flat = sample_start(com, acc, pos, sup, L, R, out, c[0], c[1], nrm, F, M)
    if flat < 0:
        return flat
    return min_norm_closed(F, M, nrm, flat, com, pos, sup, R, c, out, state)


@njit(cache=True, nogil=True)
def min_norm_batch(com, acc, pos, sup, L, R, c, out, status, state) -> None:
    """:func:`min_norm_sample` of every sample t of (T, ...) arrays."""
    for t in range(com.shape[0]):
        status[t] = min_norm_sample(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], state)
