"""The exact friction model of a rectangular sole: four Coulomb cones at its corners.

A sole of half-length X and half-width Y with Coulomb friction ``mu`` transmits exactly the
wrenches of four corner forces ``g_j`` (sole frame, ``||(g_x, g_y)_j|| <= mu g_n,j``) at the
corners ``r_j = (+-X, +-Y, 0)``: about the sole centre ``f = R sum_j g_j``,
``tau = R sum_j r_j x g_j`` (Caron, Pham & Nakamura 2015). That set bounds the CoP and the
yaw moment by itself; the 16 linear rows of :mod:`grfdist.wrench_cone` (with ``mu / sqrt 2``)
lie inside it.

:func:`least_friction` finds, per sample, the least ``mu`` for which the demand wrench is a
sum of such contact wrenches, by bisection on the feasibility of a second-order-cone
program, all samples of a chunk in one block-diagonal Clarabel problem (each block is
independent: its own ``mu``, its own slack), then picks the least-norm split at that ``mu``.
:func:`least_friction_compiled` answers the same question by the compiled solver of
:mod:`grfdist.kernels.corner_friction` and hands the samples it does not solve to
:func:`least_friction`.

Scaling (so tolerances are relative and the answer does not depend on where the world
frame is): forces are divided by the sample's ``F_z``, lengths by ``length`` (the largest
sole half-size of the problem), moments by ``F_z length``; the moment equation is written
about the mean centre of the sample's supporting soles.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CORNER_SIGNS", "LeastFriction", "corner_points", "corner_wrench_maps",
           "least_friction", "least_friction_compiled"]

#: corner signs (u, v) of a sole, counter-clockwise seen from the normal
CORNER_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])

#: a sample is feasible at ``mu`` when its least cone slack (scaled by F_z) is at most this
SLACK_TOLERANCE = 1e-9

#: distance [mu] below the bisection's end of the two points the least mu is extrapolated from
ROOT_STEP = 1e-6

#: weight (relative to the largest of the tie-break's) of ``||g||^2`` on the corner forces,
#: which makes the split's corner forces unique (the wrench norm alone leaves internal
#: forces between the corners of a sole free)
RIDGE = 1e-8

#: how :func:`least_friction_compiled` solved a sample (``extras["path"]`` of min_friction)
PATH_CLARABEL, PATH_NEWTON, PATH_INTERIOR = 0, 1, 2

#: Clarabel settings of every solve (scaled units)
SETTINGS = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10, "max_iter": 200}

#: tighter settings of the least-norm solve (its answer is the returned split)
LEAST_NORM_SETTINGS = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}


def corner_points(half_length, half_width) -> np.ndarray:
    """(N, 4, 3) corners ``(+-X, +-Y, 0)`` of each sole in its own frame [m]."""
    hl = np.asarray(half_length, dtype=float)[:, None]
    hw = np.asarray(half_width, dtype=float)[:, None]
    return np.stack([CORNER_SIGNS[None, :, 0] * hl, CORNER_SIGNS[None, :, 1] * hw,
                     np.zeros((hl.shape[0], 4))], axis=-1)


def _skew(v: np.ndarray) -> np.ndarray:
    """(..., 3, 3) matrices of ``v x``."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def corner_wrench_maps(corners: np.ndarray) -> np.ndarray:
    """(N, 6, 12) sole-frame maps from the four corner forces of a contact (3 each, in
    corner order) to its wrench ``(f, tau)`` about the sole centre, in the same units as
    ``corners``."""
    n = corners.shape[0]
    maps = np.zeros((n, 6, 12))
    for j in range(4):
        maps[:, 0:3, 3 * j:3 * j + 3] = np.eye(3)
        maps[:, 3:6, 3 * j:3 * j + 3] = _skew(corners[:, j])
    return maps


class LeastFriction:
    """Least-friction splits of one contact set on the corner-cone model.

    ``rotation`` (S, n, 3, 3), ``centres`` (S, n, 3) [m], ``force`` (S, 3) [N], ``moment``
    (S, 3) [N m about the world origin], ``corners`` (n, 4, 3) [m], ``length`` [m],
    ``min_normal`` [N] (per contact), ``weights`` (6,) of the least-norm tie-break on the
    contact wrenches about their own centres (force, moment units); ``scale`` (S,) [N]
    the force unit of each sample (default the demand's ``F_z``)."""

    def __init__(self, rotation, centres, force, moment, corners, length, min_normal, weights,
                 scale=None):
        import scipy.sparse as sp

        self.sp = sp
        S, n = centres.shape[:2]
        self.S, self.n = S, n
        self.scale = force[:, 2] if scale is None else np.asarray(scale, dtype=float)  # N
        self.length = float(length)
        reference = centres.mean(axis=1)  # (S, 3)
        demand_moment = moment - np.cross(reference, force)
        self.demand = np.concatenate([force / self.scale[:, None],
                                      demand_moment / (self.scale[:, None] * length)], axis=1)
        # corner positions about the reference, world frame, scaled: (S, n, 4, 3)
        arm = (centres[:, :, None, :] - reference[:, None, None, :]
               + np.einsum("snij,nkj->snki", rotation, corners)) / length
        force_rows = np.broadcast_to(rotation[:, :, None], (S, n, 4, 3, 3))
        moment_rows = _skew(arm) @ force_rows
        block = np.concatenate([force_rows, moment_rows], axis=-2)  # (S, n, 4, 6, 3)
        self.equilibrium = block.transpose(0, 3, 1, 2, 4).reshape(S, 6, 12 * n)
        self.local = corner_wrench_maps(corners / length)  # (n, 6, 12) sole frame, scaled
        self.rotation = rotation
        self.min_normal = np.broadcast_to(np.asarray(min_normal, dtype=float), (n,))
        w = np.asarray(weights, dtype=float).copy()
        w[3:] *= length ** 2  # moments are scaled by length
        # P of the tie-break: sum_k (M_k g_k)^T W (M_k g_k) (rotation-free: W is isotropic per block)
        p = np.einsum("nai,a,naj->nij", self.local, w, self.local)
        self.P = np.zeros((12 * n, 12 * n))
        for k in range(n):
            self.P[12 * k:12 * k + 12, 12 * k:12 * k + 12] = p[k]
        self.P += RIDGE * np.abs(self.P).max() * np.eye(12 * n)

    # ------------------------------------------------------------------ assembly
    def _assemble(self, mu: np.ndarray, slack: bool):
        """Block-diagonal Clarabel data of the samples with ``mu`` (S,)."""
        import clarabel

        S, n = mu.shape[0], self.n
        cols = 12 * n + (1 if slack else 0)
        n_nonneg = 5 * n + (1 if slack else 0)
        rows = 6 + n_nonneg + 12 * n
        A = np.zeros((S, rows, cols))
        b = np.zeros((S, rows))
        A[:, 0:6, :12 * n] = self.equilibrium[:S]
        b[:, 0:6] = self.demand[:S]
        r = 6
        for k in range(n):  # -sum_j g_n (- s) <= -min_normal
            A[:, r + k, 12 * k + 2:12 * k + 12:3] = -1.0
            b[:, r + k] = -self.min_normal[k] / self.scale[:S]
        for c in range(4 * n):  # g_n (+ s) >= 0 (the cone implies it only for mu > 0)
            A[:, r + n + c, 3 * c + 2] = -1.0
        if slack:  # every row relaxed by s: each block is feasible whatever the demand
            A[:, r:r + 5 * n, -1] = -1.0
        r += 5 * n
        if slack:
            A[:, r, -1] = -1.0  # s >= 0
            r += 1
        for c in range(4 * n):  # (mu g_n + s, g_x, g_y) in the second-order cone
            A[:, r, 3 * c + 2] = -mu
            if slack:
                A[:, r, -1] = -1.0
            A[:, r + 1, 3 * c] = -1.0
            A[:, r + 2, 3 * c + 1] = -1.0
            r += 3
        s_idx, i_idx, j_idx = np.nonzero(A)
        matrix = self.sp.csc_matrix((A[s_idx, i_idx, j_idx], (s_idx * rows + i_idx, s_idx * cols + j_idx)),
                                    shape=(S * rows, S * cols))
        cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(n_nonneg)] + \
            [clarabel.SecondOrderConeT(3)] * (4 * n)
        return matrix, b.reshape(-1), cones * S, cols

    def _solve(self, P, q, A, b, cones, settings=None):
        import clarabel

        settings = dict(SETTINGS, **(settings or {}))
        options = clarabel.DefaultSettings()
        options.verbose = False
        for key, value in settings.items():
            setattr(options, key, value)
        settings = options
        result = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
        status = str(result.status)
        return np.asarray(result.x), status in ("Solved", "AlmostSolved")

    def slack(self, mu: np.ndarray, index: np.ndarray):
        """Least cone slack (S',) [scaled] of samples ``index`` at ``mu`` (S',), and their
        corner forces (S', 12 n)."""
        sub = self._subset(index)
        A, b, cones, cols = sub._assemble(mu, slack=True)
        q = np.zeros(index.size * cols)
        q[cols - 1::cols] = 1.0
        x, ok = sub._solve(self.sp.csc_matrix((q.size, q.size)), q, A, b, cones)
        x = x.reshape(index.size, cols)
        s = x[:, -1] if ok else np.full(index.size, np.inf)
        return s, x[:, :-1]

    def least_norm(self, mu: np.ndarray, index: np.ndarray):
        """Corner forces (S', 12 n) of the least-norm split at ``mu`` (S',) and a mask of
        the samples solved. One solve per sample: the answer of a block-diagonal solve is
        only as accurate as its worst block, and this one is the returned split."""
        out = np.zeros((index.size, 12 * self.n))
        good = np.zeros(index.size, bool)
        P = self.sp.csc_matrix(np.triu(self.P))
        for i in range(index.size):
            sub = self._subset(index[i:i + 1])
            A, b, cones, cols = sub._assemble(mu[i:i + 1], slack=False)
            x, ok = sub._solve(P, np.zeros(cols), A, b, cones, LEAST_NORM_SETTINGS)
            if not ok:  # the tight tolerances not reached: the bisection's settings
                x, ok = sub._solve(P, np.zeros(cols), A, b, cones)
            out[i], good[i] = x, ok
        return out, good

    def blocks(self) -> np.ndarray:
        """(n, 12, 12) diagonal blocks of the tie-break ``P``, scaled to a largest entry of 1."""
        top = float(np.abs(self.P).max()) or 1.0
        return np.ascontiguousarray(np.stack([self.P[12 * k:12 * k + 12, 12 * k:12 * k + 12]
                                              for k in range(self.n)]) / top)

    def polish(self, g: np.ndarray, mu: np.ndarray, index: np.ndarray, good: np.ndarray) -> None:
        """Polish the least-norm splits ``g`` (S', 12 n) at ``mu`` (S',) of samples ``index``
        where ``good``, in place (:func:`grfdist.kernels.corner_polish.polish`)."""
        from .kernels.corner_polish import MOVE, polish

        blocks = self.blocks()
        for i in np.flatnonzero(good):
            s = index[i]
            row = np.ascontiguousarray(g[i])
            polish(self.n, np.ascontiguousarray(self.equilibrium[s]), np.ascontiguousarray(self.demand[s]),
                   blocks, np.ascontiguousarray(self.min_normal / self.scale[s], dtype=float),
                   float(mu[i]), row, False, MOVE, -1.0)
            g[i] = row

    def _subset(self, index):
        sub = object.__new__(LeastFriction)
        sub.__dict__.update(self.__dict__)
        sub.equilibrium, sub.demand, sub.scale = (self.equilibrium[index], self.demand[index],
                                                  self.scale[index])
        sub.rotation = self.rotation[index]
        sub.S = len(index)
        return sub

    # ------------------------------------------------------------------ answers
    def wrenches(self, g: np.ndarray) -> np.ndarray:
        """(S, n, 6) world-frame contact wrenches [N, N m] about each sole centre of the
        corner forces ``g`` (S, 12 n) (scaled), projected onto the equilibrium equations
        (a least-squares correction of rounding size)."""
        S, n = g.shape[0], self.n
        local = np.einsum("nai,sni->sna", self.local, g.reshape(S, n, 12))  # (S, n, 6) sole
        # correction so that E g = demand exactly: minimum-norm change of g
        E = self.equilibrium[:S]
        r = self.demand[:S] - np.einsum("sij,sj->si", E, g)
        dg = np.einsum("sji,sj->si", E, np.linalg.solve(E @ E.transpose(0, 2, 1), r[..., None])[..., 0])
        local = local + np.einsum("nai,sni->sna", self.local, dg.reshape(S, n, 12))
        R = self.rotation[:S]
        f = np.einsum("snij,snj->sni", R, local[..., :3]) * self.scale[:S, None, None]
        tau = np.einsum("snij,snj->sni", R, local[..., 3:]) * (self.scale[:S, None, None] * self.length)
        return np.concatenate([f, tau], axis=-1)


def _extrapolated_root(solver: LeastFriction, hi: np.ndarray, t: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``hi`` with, at the positions ``t``, the root of the slack extrapolated from two
    points ``ROOT_STEP`` and ``2 ROOT_STEP`` below ``hi``, where the slack is large against
    the solver's accuracy: a continuous function of the data, where the bisection's last
    decisions (on a slack of the size of the solver's rounding, near a set that shrinks
    to a point) are not."""
    estimate = hi.copy()
    if t.size:
        s1, _ = solver.slack(hi[t] - 2 * ROOT_STEP, idx[t])
        s2, _ = solver.slack(hi[t] - ROOT_STEP, idx[t])
        slope = (s1 - s2) / ROOT_STEP
        good = (s2 > 10 * SLACK_TOLERANCE) & (slope > 0)
        root = hi[t] - ROOT_STEP + s2 / np.where(good, slope, 1.0)
        estimate[t] = np.where(good, np.clip(root, hi[t] - ROOT_STEP, hi[t] + ROOT_STEP), hi[t])
    return estimate


def least_friction(solver: LeastFriction, lower: np.ndarray, *, cap: float, tol: float,
                   margin: float, chunk: int = 500, polish: bool = True):
    """Least ``mu`` (S,) of every sample of ``solver`` and a unique split there.

    ``lower`` (S,) is a valid lower bound (0, or the mediant bound ``|F_t| / F_z`` on
    horizontal soles); when the demand is feasible at it, it is the answer. Otherwise a
    bisection keeps ``[lo, hi]`` with ``hi`` feasible until ``hi - lo <= tol``; near its
    end the slack is of the size of the solver's accuracy, so the least mu is then
    extrapolated from the slack at ``hi - ROOT_STEP`` and ``hi - 2 ROOT_STEP`` (linear,
    the slack is far above rounding there), which is a continuous function of the data:
    the same alone, in any batch and in any world frame to ~1e-9.

    The split is the one of least weighted norm with every corner in the cone of
    ``mu + margin`` (``margin`` keeps that set from shrinking to a point, where the
    solver's answer is only accurate to the square root of its tolerance); should the
    solver still fail on it, the margin grows tenfold, up to three times. With
    ``polish`` each split is then polished on its active set
    (:meth:`LeastFriction.polish`; about 0.1 ms a sample).

    Returns ``(mu, wrenches, feasible, split_mu)``: ``mu`` inf, wrenches zero and
    ``feasible`` False where the sample is infeasible even at ``cap`` (or every
    least-norm solve failed); ``split_mu`` (S,) is the cone of the returned split."""
    S = solver.S
    mu = np.full(S, np.inf)
    split_mu = np.full(S, np.inf)
    wrenches = np.zeros((S, solver.n, 6))
    feasible = np.zeros(S, bool)
    for start in range(0, S, chunk):
        idx = np.arange(start, min(start + chunk, S))
        lo = np.asarray(lower[idx], dtype=float).copy()
        # the lower bound itself (mediant bound attained, or a demand met without friction)
        s_lo, _ = solver.slack(lo, idx)
        exact = s_lo <= SLACK_TOLERANCE
        hi = np.where(exact, lo, np.maximum(1.0, 2.0 * lo))
        found = exact.copy()
        while True:  # bracket: hi = 1 (or 2 lo) doubled until feasible, up to cap
            todo = ~found & (hi <= cap)
            if not todo.any():
                break
            s, _ = solver.slack(hi[todo], idx[todo])
            ok = s <= SLACK_TOLERANCE
            t = np.flatnonzero(todo)
            found[t[ok]] = True
            grow = t[~ok]
            lo[grow], s_lo[grow] = hi[grow], s[~ok]
            hi[grow] = np.where(hi[grow] < cap, np.minimum(2.0 * hi[grow], cap), 2.0 * cap)
        while True:
            todo = found & (hi - lo > tol)
            if not todo.any():
                break
            t = np.flatnonzero(todo)
            mid = 0.5 * (lo[t] + hi[t])
            s, _ = solver.slack(mid, idx[t])
            ok = s <= SLACK_TOLERANCE
            hi[t[ok]] = mid[ok]
            lo[t[~ok]], s_lo[t[~ok]] = mid[~ok], s[~ok]
        estimate = _extrapolated_root(solver, hi, np.flatnonzero(
            found & ~exact & (hi - 2 * ROOT_STEP >= np.asarray(lower[idx]))), idx)
        t = np.flatnonzero(found)
        cone = estimate[t] + margin
        todo = np.ones(t.size, bool)
        for _ in range(4):  # a set too thin for the solver: widen the margin tenfold
            if not todo.any():
                break
            g, good = solver.least_norm(cone[todo], idx[t[todo]])
            if polish:  # Newton on the split's active set, to rounding (compiled)
                solver.polish(g, cone[todo], idx[t[todo]], good)
            done = np.flatnonzero(todo)[good]
            mu[idx[t[done]]] = estimate[t[done]]
            split_mu[idx[t[done]]] = cone[done]
            wrenches[idx[t[done]]] = solver._subset(idx[t[done]]).wrenches(g[good])
            feasible[idx[t[done]]] = True
            todo[done] = False
            cone[todo] += 9.0 * (cone[todo] - estimate[t[todo]])
    return mu, wrenches, feasible, split_mu



def _least_norm_row(solver: LeastFriction, i: int, cone: float):
    """Clarabel's least-norm split of sample ``i`` at ``cone``: ``(g (12 n), solved)``."""
    g, good = solver.least_norm(np.array([cone]), np.array([i]))
    return g[0], bool(good[0])


def least_friction_compiled(solver: LeastFriction, lower: np.ndarray, guess: np.ndarray,
                            prev: np.ndarray, *, cap: float, tol: float, margin: float):
    """:func:`least_friction` by the compiled solver (:mod:`grfdist.kernels.corner_friction`:
    Newton on the slack's root, warm-started from sample ``prev`` (S,) (-1: none),
    ``guess`` (S,) the first guess elsewhere); the samples it does not solve (no
    feasible mu up to ``cap``, a solve short of its tolerance) are solved by
    :func:`least_friction`. Returns its four arrays and the (S,) path of each sample:
    :data:`PATH_NEWTON` (least mu and split by Newton's method on the previous sample's
    active set, KKT-checked), :data:`PATH_INTERIOR` (an interior-point solve, polished)
    or :data:`PATH_CLARABEL` (the Clarabel bisection)."""
    from .kernels.corner_friction import SOLVED, WARM, least_friction_batch

    S, n = solver.S, solver.n
    blocks = solver.blocks()
    mins = np.ascontiguousarray(np.broadcast_to(solver.min_normal, (S, n)) / solver.scale[:, None])
    g, g_root = np.zeros((S, 12 * n)), np.zeros((S, 12 * n))
    mu, split_mu = np.full(S, np.inf), np.full(S, np.inf)
    code, evals = np.zeros(S, np.int64), np.zeros(S, np.int64)
    path = np.zeros((S, 2), np.int64)
    least_friction_batch(np.ascontiguousarray(solver.equilibrium), np.ascontiguousarray(solver.demand),
                         mins, blocks, np.asarray(lower, dtype=float), np.asarray(guess, dtype=float),
                         np.asarray(prev, dtype=np.int64), float(cap), float(margin), g, g_root, mu,
                         split_mu, code, evals, path, lambda i, cone: _least_norm_row(solver, i, cone))
    done = np.flatnonzero(code == SOLVED)
    wrenches = np.zeros((S, n, 6))
    feasible = np.zeros(S, bool)
    if done.size:
        wrenches[done] = solver._subset(done).wrenches(g[done])
        feasible[done] = True
    left = np.flatnonzero(code != SOLVED)
    if left.size:
        m, w, ok, cone = least_friction(solver._subset(left), np.asarray(lower)[left], cap=cap,
                                        tol=tol, margin=margin)
        mu[left], wrenches[left], feasible[left], split_mu[left] = m, w, ok, cone
    way = np.where((path == WARM).all(axis=1), PATH_NEWTON, PATH_INTERIOR)
    way[left] = PATH_CLARABEL
    return mu, wrenches, feasible, split_mu, way
