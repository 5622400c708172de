"""One set of metrics that judges every strategy.

Per (sample, contact): force, CoP, free moment, friction demand (eq. 16), normal-force
share ``f_z,k / sum_j f_z,j``, CoP margin to the sole edge (negative outside), ankle
torque ``tau_a = (p - a) x f + tau`` about the ankle point ``a``, admissibility flags,
and the sample's equilibrium residual norms. Per strategy: the summary row.

Contact frames (:mod:`grfdist.rotations`): "normal force" ``f_z`` is ``f . n`` with n the
sole normal, friction demand, CoP margin and admissibility are judged in each sole's
frame, and the ankle torque components ``ankle_tau_x, _y, _z`` are those of
``R^T tau_a`` (along the sole, across it, along its normal). Forces, CoPs, free
moments and the residuals stay in the world frame.

Loaded contacts: a supporting contact k is *loaded* at a sample when
``f_z,k >= load_share * sum_j f_z,j`` (sum over the sample's supporting contacts) and
``f_z,k > NEAR_ZERO * max_t |F_z(t)|`` (the run's peak demand normal force), so forces of
rounding-noise size are never loaded. Supporting contacts that are not loaded are *light*.
Friction demand and CoP margins in the summary are judged over loaded contacts only:
as a foot's share goes to zero, ``mu = |f_t| / f_z`` and the CoP ``-tau / f_z`` of most
splits are ratios of two vanishing numbers, and their extremes grow without bound as the
sampling interval shrinks. The light contact-samples are counted instead. Admissibility
still judges every supporting contact.

Threshold crossings: where a contact turns from loaded to light (or back) between two
samples at which it supports, its wrench is interpolated linearly to the instant where
``f_z,k = load_share * sum_j f_z,j`` and judged there as well (peak friction demand, least
CoP margin). For a smooth wrench the value at the crossing is then accurate to second order
in the sampling interval, instead of depending on where the samples fall around it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .sole import AdmissibilityTolerance, admissibility, cop_from_centre_wrench, cop_margin, \
    friction_demand, normal_force, sole_normals
from .equilibrium import check_pair, equilibrium_residual
from .problem import Problem
from .solution import Solution, Status

if TYPE_CHECKING:  # imported where a table is made: it is slow to import
    import pandas as pd

__all__ = ["DEFAULT_LOAD_SHARE", "NEAR_ZERO", "SUMMARY_COLUMNS", "combine_summaries", "contact_metrics",
           "crossing_wrenches", "loaded_contacts", "peak_demand_normal_force", "summary", "summary_table"]

#: default share of the sample's total normal force from which a contact counts as loaded
DEFAULT_LOAD_SHARE = 0.05
#: normal forces up to this fraction of the run's peak demand normal force are never loaded
NEAR_ZERO = 1e-9

#: status code -> lower-case name
STATUS_NAMES = np.array([s.name.lower() for s in Status], dtype=object)

#: summary columns and their units
SUMMARY_COLUMNS = {
    "strategy": "",
    "samples": "count",
    "double_support_samples": "count (>= 2 supporting contacts)",
    "admissible_fraction": "fraction of samples with every supporting contact admissible (unilateral, corner cone with the yaw moment, CoP in the sole), light ones included, and equilibrium within tolerance",
    "fallback_fraction": "fraction of the double-support samples whose split is a substitute (status fallback or singular, or outside the rule's assumption)",
    "non_ok_fraction": "fraction of samples whose status is not ok",
    "infeasible_samples": "count (status infeasible)",
    "singular_samples": "count (status singular)",
    "unbalanced_samples": "count (status unbalanced: residual beyond the contract's tolerance)",
    "peak_mu": "max friction demand, eq. (16), over loaded contacts and load threshold crossings",
    "mu_p99": "99th percentile of mu over loaded contact-samples",
    "mean_mu_double_support": "mean over double support of the sample's max mu over loaded contacts",
    "peak_normal_force": "N",
    "max_force_residual": "N",
    "max_moment_residual": "N m",
    "min_cop_margin": "m, least over loaded contacts and load threshold crossings (negative: CoP outside its sole)",
    "light_contact_samples": "count of (sample, contact) supporting but not loaded (loaded: f_z >= metrics.load_share x the sample's sum of f_z)",
    "peak_ankle_torque": "N m (norm)",
    "us_per_sample": "microseconds",
}


def peak_demand_normal_force(problem: Problem) -> float:
    """``max_t |F_z(t)|`` [N], the run's peak demand normal force."""
    return float(np.max(np.abs(problem.force[:, 2]), initial=0.0))


def loaded_contacts(problem: Problem, forces: np.ndarray,
                    load_share: float = DEFAULT_LOAD_SHARE, peak_fz: float | None = None) -> np.ndarray:
    """(T, N) True where a supporting contact is loaded: ``f_z,k >= load_share * sum_j f_z,j``
    over the sample's supporting contacts and ``f_z,k > NEAR_ZERO * max_t |F_z(t)|`` [N].
    ``peak_fz``: ``max_t |F_z(t)|`` of the whole run when ``problem`` holds only some of
    its samples (default: :func:`peak_demand_normal_force` of ``problem``)."""
    if not 0.0 <= load_share < 1.0:
        raise ValueError(f"load_share must be in [0, 1), got {load_share}")
    fz = np.where(problem.support, normal_force(forces, sole_normals(problem)), 0.0)
    total = fz.sum(axis=1, keepdims=True)
    floor = NEAR_ZERO * (peak_demand_normal_force(problem) if peak_fz is None else float(peak_fz))
    return problem.support & (fz > floor) & (fz >= load_share * total)


def crossing_wrenches(problem: Problem, solution: Solution, load_share: float = DEFAULT_LOAD_SHARE,
                      loaded: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Contact wrenches at the load threshold crossings between consecutive samples.

    For samples t, t+1 at which contact k supports and is loaded at exactly one of them,
    the excess ``g = f_z,k - load_share * sum_j f_z,j`` changes sign; at ``a = g_t / (g_t -
    g_t+1)`` the force and the moment about the sole centre are interpolated linearly,
    ``w(a) = w_t + a (w_t+1 - w_t)``, and the CoP is recomputed from them
    (:func:`grfdist.sole.cop_from_centre_wrench`), placed on sample t's sole frame.
    Returns ``(forces, cops)``, each (T, N, 3), row t for the crossing between t and t+1,
    NaN where there is none (always in the last row). ``loaded``: the (T, N)
    :func:`loaded_contacts` of the solution when the caller has them already."""
    f = solution.forces
    support = problem.support
    normals = sole_normals(problem)
    fz = np.where(support, normal_force(f, normals), 0.0)
    excess = fz - load_share * fz.sum(axis=1, keepdims=True)
    if loaded is None:
        loaded = loaded_contacts(problem, f, load_share)
    g0, g1 = excess[:-1], excess[1:]
    cross = (support[:-1] & support[1:] & (loaded[:-1] != loaded[1:]) & np.isfinite(g0)
             & np.isfinite(g1) & (np.sign(g0) != np.sign(g1)))
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(cross, g0 / (g0 - g1), np.nan)[..., None]
    centre = problem.contact_positions
    moment = np.cross(solution.cops - centre, f) + solution.moments
    forces = np.full_like(f, np.nan)
    moments = np.full_like(f, np.nan)
    forces[:-1] = f[:-1] + a * (f[1:] - f[:-1])
    moments[:-1] = moment[:-1] + a * (moment[1:] - moment[:-1])
    cops, _ = cop_from_centre_wrench(centre, forces, moments, normals=normals)
    cops[~np.isfinite(forces[..., 2])] = np.nan
    return forces, cops


def _ankle_torque(problem: Problem, solution: Solution) -> np.ndarray:
    """(T, N, 3) moment of each contact wrench about its ankle point [N m], in the
    sole frame: ``R^T ((p - a) x f + tau)``."""
    lever = solution.cops - problem.ankle_points
    world = np.cross(lever, solution.forces) + solution.moments
    R = problem.contact_rotation
    if problem.horizontal_soles:
        c, s = R[..., 0, 0], R[..., 1, 0]
        return np.stack([c * world[..., 0] + s * world[..., 1],
                         -s * world[..., 0] + c * world[..., 1], world[..., 2]], axis=-1)
    return np.einsum("tnji,tnj->tni", R, world)


def contact_metrics(problem: Problem, solution: Solution,
                    tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                    load_share: float = DEFAULT_LOAD_SHARE, peak_fz: float | None = None) -> pd.DataFrame:
    """Long table, one row per (sample, contact); ``loaded`` marks the contacts the
    summary's friction and CoP figures are taken over (:func:`loaded_contacts`; ``peak_fz``
    as there, for a problem made of some samples of a run)."""
    check_pair(problem, solution, "contact_metrics")
    t, n = problem.support.shape
    f, p, tau = solution.forces, solution.cops, solution.moments
    residual = equilibrium_residual(problem, solution)
    normals = sole_normals(problem)
    fn = normal_force(f, normals)
    total_fz = np.where(problem.support, fn, 0.0).sum(axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(problem.support, fn / total_fz, 0.0)
    margin = np.where(problem.support, cop_margin(problem, p), np.nan)
    ankle = _ankle_torque(problem, solution)
    flags = admissibility(problem, f, p, tol)
    columns = {
        "sample": np.repeat(np.arange(t), n),
        "time": np.repeat(problem.time, n),
        "contact": np.tile(np.array(problem.names, dtype=object), t),
        "support": problem.support.ravel(),
        "fx": f[..., 0].ravel(), "fy": f[..., 1].ravel(), "fz": f[..., 2].ravel(),
        "px": p[..., 0].ravel(), "py": p[..., 1].ravel(), "pz": p[..., 2].ravel(),
        "tau_x": tau[..., 0].ravel(), "tau_y": tau[..., 1].ravel(), "tau_z": tau[..., 2].ravel(),
        "mu": friction_demand(f, normals).ravel(),
        "normal_share": share.ravel(),
        "loaded": loaded_contacts(problem, f, load_share, peak_fz).ravel(),
        "cop_margin": margin.ravel(),
        "ankle_tau_x": ankle[..., 0].ravel(), "ankle_tau_y": ankle[..., 1].ravel(),
        "ankle_tau_z": ankle[..., 2].ravel(),
        "ankle_torque": np.linalg.norm(ankle, axis=-1).ravel(),
        "unilateral_ok": flags.unilateral.ravel(),
        "cop_ok": flags.cop_in_sole.ravel(),
        "friction_ok": flags.friction.ravel(),
        "status": np.repeat(STATUS_NAMES[solution.status], n),
        "force_residual": np.repeat(np.linalg.norm(residual[:, :3], axis=1), n),
        "moment_residual": np.repeat(np.linalg.norm(residual[:, 3:], axis=1), n),
    }
    import pandas as pd
    return pd.DataFrame(columns)


def admissible_samples(problem: Problem, solution: Solution,
                       tol: AdmissibilityTolerance = AdmissibilityTolerance()) -> np.ndarray:
    """(T,) True where the split is admissible (DESIGN section 7): every supporting contact
    unilateral, in its corner cone (yaw included) and with its CoP in the sole, and the
    equilibrium residual about the CoM within :func:`grfdist.equilibrium_tolerance`: the
    set :meth:`grfdist.Strategy.solve` calls ``ok``."""
    from .equilibrium import centroidal_residual, equilibrium_tolerance

    flags = admissibility(problem, solution.forces, solution.cops, tol, moments=solution.moments)
    residual = centroidal_residual(problem, solution)
    bound = equilibrium_tolerance(problem)
    balanced = (np.linalg.norm(residual[:, :3], axis=1) <= bound.force) & \
        (np.linalg.norm(residual[:, 3:], axis=1) <= bound.moment)
    return flags.all & balanced


def substituted_samples(solution: Solution) -> np.ndarray:
    """(T,) True where the split is a substitute, not the strategy's own rule: status
    ``fallback`` or ``singular``, or a sample outside the rule's assumption
    (``extras["outside_assumption"]``)."""
    out = np.isin(solution.status, (Status.FALLBACK, Status.SINGULAR))
    outside = solution.extras.get("outside_assumption") if solution.extras else None
    if outside is not None:
        out = out | (np.asarray(outside) != 0)
    return out


def summary(problem: Problem, solution: Solution,
            tol: AdmissibilityTolerance = AdmissibilityTolerance(),
            load_share: float = DEFAULT_LOAD_SHARE) -> dict:
    """The summary row of one strategy on one problem (columns: :data:`SUMMARY_COLUMNS`).

    ``peak_mu``, ``mu_p99``, ``mean_mu_double_support`` and ``min_cop_margin`` are taken
    over loaded contacts (:func:`loaded_contacts`); ``light_contact_samples`` counts the
    supporting contact-samples left out. ``admissible_fraction`` judges every supporting
    contact. The peak and the least margin include the threshold crossings
    (:func:`crossing_wrenches`). Statistics over an empty set are NaN."""
    check_pair(problem, solution, "summary")
    support = problem.support
    f = solution.forces
    residual = equilibrium_residual(problem, solution)
    loaded = loaded_contacts(problem, f, load_share)
    normals = sole_normals(problem)
    mu = friction_demand(f, normals)
    loaded_mu = mu[loaded]
    sample_mu = np.where(loaded, mu, -np.inf).max(axis=1)  # -inf: no loaded contact
    double = (problem.n_support >= 2) & np.isfinite(sample_mu)
    crossing_forces, crossing_cops = crossing_wrenches(problem, solution, load_share, loaded)
    peak_mu = np.concatenate([loaded_mu, friction_demand(crossing_forces, normals).ravel()])
    margin = np.concatenate([cop_margin(problem, solution.cops)[loaded],
                             cop_margin(problem, crossing_cops).ravel()])
    ankle = np.where(support, np.linalg.norm(_ankle_torque(problem, solution), axis=-1), 0.0)
    return {
        "strategy": solution.strategy,
        "samples": problem.n_samples,
        "double_support_samples": int((problem.n_support >= 2).sum()),
        "admissible_fraction": float(admissible_samples(problem, solution, tol).mean()),
        "fallback_fraction": _statistic(np.mean, substituted_samples(solution)[problem.n_support >= 2]),
        "non_ok_fraction": float((solution.status != Status.OK).mean()),
        "infeasible_samples": int((solution.status == Status.INFEASIBLE).sum()),
        "singular_samples": int((solution.status == Status.SINGULAR).sum()),
        "unbalanced_samples": int((solution.status == Status.UNBALANCED).sum()),
        "peak_mu": _statistic(np.nanmax, peak_mu),
        "mu_p99": _statistic(lambda x: np.nanpercentile(x, 99.0), loaded_mu),
        "mean_mu_double_support": _statistic(np.nanmean, sample_mu[double]),
        "peak_normal_force": float(np.nanmax(np.where(support, normal_force(f, normals), -np.inf))),
        "max_force_residual": float(np.nanmax(np.abs(residual[:, :3]))),
        "max_moment_residual": float(np.nanmax(np.abs(residual[:, 3:]))),
        "min_cop_margin": _statistic(np.nanmin, margin),
        "light_contact_samples": int((support & ~loaded).sum()),
        "peak_ankle_torque": float(np.nanmax(ankle)),
        "us_per_sample": solution.us_per_sample,
    }


def _statistic(reduce, values: np.ndarray) -> float:
    """``reduce(values)`` as a float; NaN for no (or only NaN) values."""
    values = values[~np.isnan(values)]
    return float(reduce(values)) if values.size else float("nan")


def summary_table(problem: Problem, solutions: list[Solution],
                  tol: AdmissibilityTolerance = AdmissibilityTolerance(),
                  load_share: float = DEFAULT_LOAD_SHARE) -> pd.DataFrame:
    """One summary row per solution."""
    import pandas as pd
    return pd.DataFrame([summary(problem, s, tol, load_share) for s in solutions],
                        columns=list(SUMMARY_COLUMNS))


#: how :func:`combine_summaries` pools a summary column over several problems: ``sum`` of
#: counts, ``max`` / ``min`` of extremes, means weighted by the samples they are taken over
COMBINE_RULES = {
    "samples": "sum", "double_support_samples": "sum", "infeasible_samples": "sum",
    "singular_samples": "sum", "unbalanced_samples": "sum", "light_contact_samples": "sum",
    "admissible_fraction": "samples", "us_per_sample": "samples", "non_ok_fraction": "samples",
    "fallback_fraction": "double_support_samples",
    "mean_mu_double_support": "double_support_samples",
    "peak_mu": "max", "mu_p99": "max", "peak_normal_force": "max", "max_force_residual": "max",
    "max_moment_residual": "max", "peak_ankle_torque": "max", "min_cop_margin": "min",
}


def combine_summaries(table: pd.DataFrame) -> pd.DataFrame:
    """One summary row per strategy from the summary rows of several problems (e.g. the
    scored windows of recorded trials), pooled by :data:`COMBINE_RULES`: counts add up,
    peaks are the largest (``mu_p99``: the largest of the problems' 99th percentiles),
    ``min_cop_margin`` the least, ``admissible_fraction`` and ``us_per_sample`` are
    weighted by samples, ``mean_mu_double_support`` by double-support samples. NaN
    values (a statistic over an empty set) are left out of extremes and means."""
    import pandas as pd
    rows = []
    for label, group in table.groupby("strategy", sort=False):
        row = {"strategy": label}
        for column, rule in COMBINE_RULES.items():
            values = group[column].to_numpy(float)
            if rule == "sum":
                row[column] = int(values.sum())
            elif rule in ("max", "min"):
                kept = values[~np.isnan(values)]
                row[column] = float(kept.max() if rule == "max" else kept.min()) if kept.size else np.nan
            else:
                weights = group[rule].to_numpy(float)
                keep = ~np.isnan(values) & (weights > 0)
                row[column] = (float(np.average(values[keep], weights=weights[keep]))
                               if keep.any() else np.nan)
        rows.append(row)
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
