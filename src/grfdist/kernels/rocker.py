"""Compiled per-sample ``rocker_lever`` and ``rocker_anchored``
(:mod:`grfdist.strategies.rocker_lever`, :mod:`grfdist.strategies.rocker_anchored`) on
one sample's arrays: what :meth:`grfdist.Strategy.solve` gives a one-sample Problem.

A lone sample has no observed heel strike or toe off and no single support around its
double support, so rocker_lever's phase prior never applies and rocker_anchored's priors
are rocker_lever's sole-fraction ones (``extras["anchored"]`` 0). Both need what follows
a control tick (the toe off that ends the double support; the single support after it
and the ground's velocity over the whole trial), so no state a controller could carry
from tick to tick turns them on: the rule solved on every tick's past, a trajectory
that ends in the current sample, gives the same answer as the lone sample for
rocker_lever (``tests/test_distributor.py`` checks it); for rocker_anchored it would
anchor the trailing prior on the single support before, which this kernel does not do
(see ``docs/control-loops.md``)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contract import DECLINE, OK, SINGULAR, at_centres, finish, scratch
from .inlining import in_batch
from .kajita import segment_share
from .least_norm import rule_start
from .zielinska import single_cop

_OWN_PRIORS = np.full(6, np.nan)


@njit(cache=True, inline=in_batch)
def _quadratic_share(a, b, c) -> float:
    """``rocker_lever._quadratic_share`` of one sample (``b > 0``)."""
    disc = b * b - 4.0 * a * c
    if disc >= 0:
        return -2.0 * c / (b + math.sqrt(disc))
    return -b / (2.0 * a)  # disc < 0 needs a c > 0


@njit(cache=True, inline=in_batch)
def _clamp(p, pos, R, hl, hw, k):
    """``(along, across, outside, cx, cy)``: CoP k of ``p`` in its sole's frame, whether it
    is outside the rectangle and the clamped point."""
    u0, u1 = R[k, 0, 0], R[k, 1, 0]
    r0, r1 = p[k, 0] - pos[k, 0], p[k, 1] - pos[k, 1]
    along, across = r0 * u0 + r1 * u1, r0 * -u1 + r1 * u0
    a, b = min(max(along, -hl[k]), hl[k]), min(max(across, -hw[k]), hw[k])
    outside = abs(along) > hl[k] or abs(across) > hw[k]
    return outside, a * u0 + b * -u1 + pos[k, 0], a * u1 + b * u0 + pos[k, 1]


@njit(cache=True, inline=in_batch)
def _keep_in_soles(p, s, pos, R, hl, hw) -> None:
    """``rocker_lever._keep_in_soles`` of one sample on the planar CoPs ``p[:, :2]`` in
    place (``s`` the shares, the soles' long axes the first columns of ``R``)."""
    out0, x0, y0 = _clamp(p, pos, R, hl, hw, 0)
    out1, x1, y1 = _clamp(p, pos, R, hl, hw, 1)
    t0, t1 = s[0] * p[0, 0] + s[1] * p[1, 0], s[0] * p[0, 1] + s[1] * p[1, 1]
    for k in range(2):
        j = 1 - k
        if not ((out0 if k == 0 else out1) and not (out1 if k == 0 else out0) and s[j] > 1e-6):
            continue
        cx, cy = (x0, y0) if k == 0 else (x1, y1)
        o0, o1 = (t0 - s[k] * cx) / s[j], (t1 - s[k] * cy) / s[j]
        r0, r1 = o0 - pos[j, 0], o1 - pos[j, 1]
        u0, u1 = R[j, 0, 0], R[j, 1, 0]
        if abs(r0 * u0 + r1 * u1) <= hl[j] and abs(r0 * -u1 + r1 * u0) <= hw[j]:
            p[k, 0], p[k, 1], p[j, 0], p[j, 1] = cx, cy, o0, o1


@njit(cache=True, inline=in_batch)
def _double(F, M, pos, R, rule, shear, hl, hw, ramp, landed, prior, f, p, m) -> bool:
    """``RockerLever._double_support`` of one horizontal sample (``rule``: trailing_cop,
    leading_cop_start, leading_cop_gain, pivot_height, min_separation, phase_weight;
    ``shear``: shear_exchange, exchange_ap_weight, cop_contraction;
    ``ramp`` the phase prior's share of the foot ``landed``, NaN outside a transition;
    ``prior`` (6,) ``(p_T, p_L(0), gain)`` when given, NaN: the sole-fraction priors);
    True where the share is clamped (status ``singular``)."""
    psi = math.atan2(R[0, 1, 0] + R[1, 1, 0], R[0, 0, 0] + R[1, 0, 0])
    h0, h1 = math.cos(psi), math.sin(psi)
    lead = 1 if pos[1, 0] * h0 + pos[1, 1] * h1 > pos[0, 0] * h0 + pos[0, 1] * h1 else 0
    trail = 1 - lead
    z = (pos[0, 2] + pos[1, 2]) / 2.0
    zx, zy = (z * F[0] - M[1]) / F[2], (M[0] + z * F[1]) / F[2]
    if math.isnan(prior[0]):  # the sole-fraction priors from the rear edges
        lt, ll, gl = rule[0] * (2.0 * hl[trail]), rule[1] * (2.0 * hl[lead]), rule[2] * (2.0 * hl[lead])
        ut0, ut1, ul0, ul1 = R[trail, 0, 0], R[trail, 1, 0], R[lead, 0, 0], R[lead, 1, 0]
        pt0 = (pos[trail, 0] - hl[trail] * ut0) + lt * ut0
        pt1 = (pos[trail, 1] - hl[trail] * ut1) + lt * ut1
        pl0, pl1 = (pos[lead, 0] - hl[lead] * ul0) + ll * ul0, (pos[lead, 1] - hl[lead] * ul1) + ll * ul1
        g0, g1 = gl * ul0, gl * ul1
    else:  # given (rocker_anchored's)
        pt0, pt1, pl0, pl1, g0, g1 = prior[0], prior[1], prior[2], prior[3], prior[4], prior[5]
    b = (pl0 - pt0) * h0 + (pl1 - pt1) * h1
    separated = b > rule[4]
    share = _quadratic_share(g0 * h0 + g1 * h1, b if separated else 1.0, -((zx - pt0) * h0 + (zy - pt1) * h1))
    clamped = share < 0.0 or share > 1.0 or not separated
    if separated:
        share = min(max(share, 0.0), 1.0)
    else:
        share = segment_share(pos[lead, 0], pos[lead, 1], pos[trail, 0], pos[trail, 1], zx, zy)
    if math.isfinite(ramp):  # the phase prior
        share = (1.0 - rule[5]) * share + rule[5] * (ramp if landed == lead else 1.0 - ramp)
    s = (1.0 - share, share) if lead == 1 else (share, 1.0 - share)
    p[lead, 0], p[lead, 1], p[trail, 0], p[trail, 1] = pl0 + share * g0, pl1 + share * g1, pt0, pt1
    qz = s[0] * pos[0, 2] + s[1] * pos[1, 2]
    qx, qy = (qz * F[0] - M[1]) / F[2], (M[0] + qz * F[1]) / F[2]
    e0 = qx - (s[0] * p[0, 0] + s[1] * p[1, 0])
    e1 = qy - (s[0] * p[0, 1] + s[1] * p[1, 1])
    closer = shear[2] * (hl[0] + hl[1])  # cop_contraction times the mean sole length
    for k in range(2):
        toward = s[1 - k] * closer if k == trail else -s[1 - k] * closer
        p[k, 0] += e0 + toward * h0
        p[k, 1] += e1 + toward * h1
    _keep_in_soles(p, s, pos, R, hl, hw)
    exchange = s[0] * s[1] * (shear[0] * F[2] + shear[1] * s[trail] * (F[0] * h0 + F[1] * h1))
    _pivot_forces(F, M, pos, s, qx, qy, qz, h0, h1, rule[3], exchange, trail, f, p, m)
    return clamped


@njit(cache=True, inline=in_batch)
def _pivot_forces(F, M, pos, s, qx, qy, qz, h0, h1, pivot, exchange, trail, f, p, m) -> None:
    """Forces through the virtual pivot plus the ``exchange`` of antero-posterior force
    to the ``trail`` foot, the common CoP shift closing the horizontal moment and the
    vertical one shared as free moments, into ``f``, ``p``, ``m`` (``p[:, :2]`` holds the
    planar CoPs)."""
    r0 = r1 = 0.0
    for k in range(2):
        p[k, 2] = pos[k, 2]
        along = (qx - p[k, 0]) * h0 + (qy - p[k, 1]) * h1
        sag0, sag1, sag2 = along * h0, along * h1, qz - p[k, 2]
        sign = 1.0 if k == trail else -1.0
        f[k, 0] = s[k] * (F[0] + F[2] * sag0 / pivot) + sign * exchange * h0
        f[k, 1] = s[k] * (F[1] + F[2] * sag1 / pivot) + sign * exchange * h1
        f[k, 2] = s[k] * (F[2] + F[2] * sag2 / pivot)
        r0 += p[k, 1] * f[k, 2] - p[k, 2] * f[k, 1]
        r1 += p[k, 2] * f[k, 0] - p[k, 0] * f[k, 2]
    dx, dy = -(M[1] - r1) / F[2], (M[0] - r0) / F[2]
    yaw = 0.0
    for k in range(2):
        p[k, 0] += dx
        p[k, 1] += dy
        yaw += p[k, 0] * f[k, 1] - p[k, 1] * f[k, 0]
    for k in range(2):
        m[k, 0], m[k, 1], m[k, 2] = 0.0, 0.0, s[k] * (M[2] - yaw)


@njit(cache=True, inline=in_batch)
def _single(F, M, pos, nrm, flat, k, f, p, m) -> None:
    """The whole demand on contact k at the ZMP of its sole's plane with the free moment
    along its normal that closes the moment equations (``demand_at_zmp``)."""
    single_cop(F, M, pos, nrm, flat, k, f, p)
    if flat:
        m[k, 2] = M[2] - (p[k, 0] * F[1] - p[k, 1] * F[0])
        return
    twist = (M[0] * F[0] + M[1] * F[1] + M[2] * F[2]) / (nrm[k, 0] * F[0] + nrm[k, 1] * F[1] + nrm[k, 2] * F[2])
    for i in range(3):
        m[k, i] = twist * nrm[k, i]


@njit(cache=True, inline=in_batch)
def rocker_split(com, acc, pos, sup, L, R, c, out, ramp, landed, prior, work, checked) -> int:
    """Status of a two-contact sample with the phase prior's ``ramp`` and ``landed``
    foot and the CoP ``prior`` (see :func:`_double`), or a negative code
    (:mod:`.contract`). ``c``: the
    constants ``(mass, gravity, trailing_cop, leading_cop_start, leading_cop_gain,
    pivot_height, min_separation, phase_weight, size, half_length (2), half_width (2),
    friction (2), shear_exchange, exchange_ap_weight, cop_contraction)``; ``out`` (3, 2, 3):
    forces, CoPs, free moments; ``work`` the scratch (:func:`.contract.scratch`); ``checked``
    as in :func:`.contract.sample_start`."""
    mass, g, rule, size = c[0], c[1], c[2:8], c[8]
    hl, hw, mu, shear = c[9:11], c[11:13], c[13:15], c[15:18]
    f, p, m = out[0], out[1], out[2]
    flat, status, nrm, F, M, _ = rule_start(com, acc, pos, sup, L, R, out, mass, g, work, checked)
    if flat < 0:
        return flat
    k = 0 if sup[0] else 1  # the supporting contact of single support
    if status == OK and not (sup[0] and sup[1]):  # (else the rule's or the least-norm substitute)
        if not flat and nrm[k, 0] * F[0] + nrm[k, 1] * F[1] + nrm[k, 2] * F[2] == 0.0:
            return DECLINE  # no ZMP on that plane: the generic path reports it
        at_centres(pos, out)
        _single(F, M, pos, nrm, flat == 1, k, f, p, m)
    elif status == OK and _double(F, M, pos, R, rule, shear, hl, hw, ramp, landed, prior, f, p, m):
        status = SINGULAR
    return finish(status, mass * g, size, F, M, com, pos, sup, R, nrm, flat == 1, hl, hw, mu, out)


@njit(cache=True, inline=in_batch)
def rocker_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`rocker_split` of a lone sample: no transition, so no phase prior."""
    return rocker_split(com, acc, pos, sup, L, R, c, out, math.nan, -1, _OWN_PRIORS, scratch(pos.shape[0]), False)


@njit(cache=True, nogil=True)
def rocker_batch(com, acc, pos, sup, L, R, c, out, status, state, clock) -> None:
    """:func:`rocker_split` of every sample t of (T, ...) arrays of a built Problem,
    ``clock`` = (ramp, landed foot, priors (T, 6)) per sample (the phase prior, NaN and
    -1 outside transitions; the CoP priors, NaN: the sole-fraction ones); one scratch for
    all."""
    ramp, landed, priors = clock
    work = scratch(pos.shape[1])
    for t in range(com.shape[0]):
        status[t] = rocker_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], ramp[t], landed[t],
                                 priors[t], work, True)
