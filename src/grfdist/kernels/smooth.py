"""Compiled per-sample ``smooth_transition`` (:mod:`grfdist.strategies.smooth_transition`)
on one sample's arrays: what :meth:`grfdist.Strategy.solve` gives a one-sample Problem.

A lone sample has no observed heel strike or toe off, so a double-support sample is
never inside a transition: it gets the rule's substitute, the ZMP lever between the
sole centres (status ``fallback``), and a single-support sample the whole demand through
its ankle. The curves of time need the toe off that ends the double support, which lies
in the future of a control tick: no state a controller could carry from tick to tick
turns them on (the rule solved on every tick's past, a trajectory that ends in the
current sample, gives the same answer; ``tests/test_distributor.py`` checks it). The
batched :func:`smooth_batch` takes the transition clock of the whole trajectory."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contract import FALLBACK, OK, SINGULAR, finish, scratch
from .inlining import in_batch
from .kajita import ankle_points, ankle_split, ankle_wrenches, segment_share
from .least_norm import rule_start

K1 = math.exp(4.0 / 9.0)
K2 = K1 / 2.0 * math.exp(-16.0 / 9.0)
_NO_REFERENCE = np.zeros(7)


@njit(cache=True, inline=in_batch)
def _lever_shares(F, M, pos, shares) -> None:
    """The ZMP lever between the two sole centres (``zmp_lever_shares``)."""
    z = (pos[0, 2] + pos[1, 2]) / 2.0
    zx, zy = (z * F[0] - M[1]) / F[2], (M[0] + z * F[1]) / F[2]
    shares[0] = segment_share(pos[0, 0], pos[0, 1], pos[1, 0], pos[1, 1], zx, zy)
    shares[1] = 1.0 - shares[0]


@njit(cache=True, inline=in_batch)
def _heading(R, sup) -> float:
    """:attr:`grfdist.Problem.heading_yaw` of one sample."""
    s = c = 0.0
    for k in range(R.shape[0]):
        if sup[k]:
            s += R[k, 1, 0]
            c += R[k, 0, 0]
    return math.atan2(s, c)


@njit(cache=True, inline=in_batch)
def _transition(F, M, R, sup, ankle, x, trail, ref, instantaneous, ren, f, tau) -> None:
    """Forces ``f`` and ankle moments ``tau`` (2, 3) of a transition sample at ``x`` with
    the ``trail`` foot trailing; ``ref`` (7,): the reference force, the trailing ankle
    moment there and its heading when the reference is the heel strike's."""
    lead = 1 - trail
    c_v = math.exp(-x ** 3)
    c_ap = K1 * math.exp(-(x - 2.0 / 3.0) ** 2) - K2 * x if ren else c_v
    yaw = _heading(R, sup)
    w0, w1, w2, yaw_ref = (F[0], F[1], F[2], yaw) if instantaneous else (ref[0], ref[1], ref[2], ref[6])
    f_ap = w0 * math.cos(yaw_ref) + w1 * math.sin(yaw_ref)
    f_ml = w0 * -math.sin(yaw_ref) + w1 * math.cos(yaw_ref)
    f[trail, 0] = c_ap * f_ap * math.cos(yaw) + c_v * f_ml * -math.sin(yaw)
    f[trail, 1] = c_ap * f_ap * math.sin(yaw) + c_v * f_ml * math.cos(yaw)
    f[trail, 2] = c_v * w2
    for i in range(3):
        f[lead, i] = F[i] - f[trail, i]
    s0 = s1 = s2 = 0.0
    for k in range(2):
        s0 += ankle[k, 1] * f[k, 2] - ankle[k, 2] * f[k, 1]
        s1 += ankle[k, 2] * f[k, 0] - ankle[k, 0] * f[k, 2]
        s2 += ankle[k, 0] * f[k, 1] - ankle[k, 1] * f[k, 0]
    t0 = (M[0] - s0, M[1] - s1, M[2] - s2)
    for i in range(3):
        tau[trail, i] = c_v * (t0[i] if instantaneous else ref[3 + i])
        tau[lead, i] = t0[i] - tau[trail, i]


@njit(cache=True, inline=in_batch)
def smooth_split(com, acc, pos, sup, L, R, c, out, reason, x, trail, ref, work, checked) -> int:
    """Status of a two-contact sample with the clock ``reason`` (an index of
    :data:`grfdist.strategies.transition_clock.REASONS`, -1 outside double support),
    ``x`` and ``trail`` (a transition's; ``ref`` as in :func:`_transition`), or a
    negative code (:mod:`.contract`). ``c``: ``(mass, gravity, min_normal_share, size,
    instantaneous, ren, half_length (2), half_width (2), friction (2), ankle_offset (2 x
    3))``; ``out`` (3, 2, 3): forces, CoPs, free moments; ``work`` the scratch
    (:func:`.contract.scratch`); ``checked`` as in :func:`.contract.sample_start`."""
    mass, g, min_share, size, instantaneous, ren = c[0], c[1], c[2], c[3], c[4] > 0, c[5] > 0
    hl, hw, mu, offset = c[6:8], c[8:10], c[10:12], c[12:18].reshape((2, 3))
    f, p, m = out[0], out[1], out[2]
    flat, status, nrm, F, M, rest = rule_start(com, acc, pos, sup, L, R, out, mass, g, work, checked)
    if flat < 0:
        return flat
    ankle, shares = rest[:6].reshape((2, 3)), rest[6:8]
    if status == OK and reason == 0:  # a transition
        ankle_points(pos, R, flat == 1, offset, ankle)
        _transition(F, M, R, sup, ankle, x, trail, ref, instantaneous, ren, f, m)
        if ankle_wrenches(pos, nrm, flat == 1, sup, ankle, min_share * F[2], f, p, m):
            status = SINGULAR
    elif status == OK:  # single support, or the ZMP lever outside a transition
        for k in range(2):
            shares[k] = 1.0 if sup[k] else 0.0
        if reason > 0:
            _lever_shares(F, M, pos, shares)
            status = FALLBACK
        if ankle_split(F, M, pos, R, nrm, flat == 1, sup, shares, offset, min_share, f, p, m, ankle):
            status = SINGULAR
    return finish(status, mass * g, size, F, M, com, pos, sup, R, nrm, flat == 1, hl, hw, mu, out)


@njit(cache=True, inline=in_batch)
def smooth_sample(com, acc, pos, sup, L, R, c, out, state) -> int:
    """:func:`smooth_split` of a lone sample: no transition (``no_events`` in double
    support)."""
    reason = 3 if sup[0] and sup[1] else -1
    return smooth_split(com, acc, pos, sup, L, R, c, out, reason, 0.0, 0, _NO_REFERENCE, scratch(pos.shape[0]),
                        False)


@njit(cache=True, nogil=True)
def smooth_batch(com, acc, pos, sup, L, R, c, out, status, state, clock) -> None:
    """:func:`smooth_split` of every sample t of (T, ...) arrays of a built Problem with
    the transition clock of the whole trajectory, ``clock`` = (reason, x, trailing,
    reference (T, 7): the ``ref`` of :func:`_transition` per sample); one scratch for
    all."""
    reason, xs, trailing, reference = clock
    work = scratch(pos.shape[1])
    for t in range(com.shape[0]):
        status[t] = smooth_split(com[t], acc[t], pos[t], sup[t], L[t], R[t], c, out[t], reason[t], xs[t],
                                 max(trailing[t], 0), reference[t], work, True)
