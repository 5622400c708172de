"""Scores of a predicted split against the measured per-foot wrenches.

Over the scoring window (samples where both feet's plates carry more than the
threshold, 20 N, intersected with the Problem's samples), per foot k and component
c in {vertical, antero-posterior, medio-lateral} (the latter two along and across
the walking heading ``psi``: ``ap = f_x cos psi + f_y sin psi``,
``ml = -f_x sin psi + f_y cos psi``, ml positive to the left):

- ``rmse_bw = 100 sqrt(mean_t (f_pred - f_meas)^2) / (m g)`` [% body weight];
- ``r``: Pearson correlation of predicted and measured (NaN if either is constant);
- CoP error: mean horizontal distance ``|p_pred - p_meas|`` [mm] over the samples
  where the predicted foot is loaded, ``f_z,pred,k >= load_share * sum_j f_z,meas,j``
  (``load_share`` 0.05 as in :mod:`grfdist.metrics`; the count is ``cop_samples``, the
  validation tables give ``cop_scored_fraction_<foot>``, its share of the window):
  a split that leaves a foot a vanishing share may put its CoP anywhere, and that
  point says nothing about where the foot presses (its force error is scored above);
- free moment: ``sqrt(mean_t (tau_z,pred - tau_z,meas)^2)`` [N m].

The pooled scores of a trial are the means over its two feet.

The total (:func:`score_total`, over the Problem's whole window, where the plates see
the whole ground reaction): RMSE of the predicted total force against the plates'
sum per component [% BW], and the mean horizontal distance [mm] between the
predicted wrench's ZMP and the plates' combined CoP on the same plane (both the point
of that plane about which the wrench has no horizontal moment).

Whole-cycle scores (:func:`score_cycle`, the quantity the literature reports for
bilateral decompositions of a measured total): over the plate-covered stance of both
feet in the Problem's window, the samples where at least one foot's plate carries more
than the threshold (single support included: there the split is trivial, the supported
foot carries the whole demand, and a foot predicted loaded while its plate reads
nothing, or the reverse, is an error), per foot and component
``cycle_rmse_bw = 100 sqrt(mean_t (f_pred - f_meas)^2) / (m g)``; the validation
rows give it as ``cycle_value`` (mean over the two feet) and ``cycle_value_<foot>``,
the summary as ``cycle_<component>_rmse_bw_mean`` (mean over windows). A mean over
samples, like every score here: independent of the sampling interval. A window runs
over one double support with the single supports next to it (:mod:`.windows`), so the
cycle score covers the stance that the plates see around that double support.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...metrics import DEFAULT_LOAD_SHARE
from ...problem import line_of_action_point

__all__ = ["COMPONENTS", "FootScores", "pearson_r", "rmse", "score_cycle", "score_split", "score_total"]

COMPONENTS = ("vertical", "ap", "ml")


class FootScores(NamedTuple):
    """Scores of one foot (keys of the component dicts: :data:`COMPONENTS`)."""

    rmse_bw: dict
    r: dict
    cop_error_mm: float
    free_moment_rmse: float
    samples: int
    cop_samples: int  # samples of the CoP error: the predicted foot loaded


def rmse(pred: np.ndarray, meas: np.ndarray) -> float:
    """Root-mean-square difference; NaN for no samples."""
    pred, meas = np.asarray(pred, float), np.asarray(meas, float)
    if pred.size == 0:
        return float("nan")
    return float(np.sqrt(np.mean((pred - meas) ** 2)))


def pearson_r(pred: np.ndarray, meas: np.ndarray) -> float:
    """Pearson correlation ``cov(a, b) / (sd(a) sd(b))``; NaN with fewer than two
    samples or a constant series."""
    a, b = np.asarray(pred, float), np.asarray(meas, float)
    if a.size < 2:
        return float("nan")
    da, db = a - a.mean(), b - b.mean()
    den = np.sqrt((da * da).sum() * (db * db).sum())
    if den <= 1e-12 * max(1.0, np.abs(a).max() * np.abs(b).max()):
        return float("nan")
    return float((da * db).sum() / den)


def _components(forces: np.ndarray, heading: np.ndarray) -> dict:
    c, s = np.cos(heading), np.sin(heading)
    return {"vertical": forces[:, 2], "ap": c * forces[:, 0] + s * forces[:, 1],
            "ml": -s * forces[:, 0] + c * forces[:, 1]}


def score_split(pred_forces, pred_cops, pred_free, meas_forces, meas_cops, meas_free,
                heading, weight: float, load_share: float = DEFAULT_LOAD_SHARE) -> list[FootScores]:
    """Scores per foot. Arrays over the scoring window only: forces and CoPs (S, N, 3),
    free moments (S, N) [N m, vertical], ``heading`` (S,) rad, ``weight`` m g [N];
    ``load_share`` of the measured total normal force below which a predicted foot's
    CoP is not scored."""
    if not weight > 0:
        raise ValueError(f"weight must be a positive body weight in N, got {weight}")
    pred_forces = np.asarray(pred_forces, float)
    loaded = pred_forces[..., 2] >= load_share * np.asarray(meas_forces, float)[..., 2].sum(axis=1,
                                                                                          keepdims=True)
    out = []
    for k in range(pred_forces.shape[1]):
        p = _components(pred_forces[:, k], heading)
        m = _components(np.asarray(meas_forces, float)[:, k], heading)
        cop_err = np.linalg.norm(np.asarray(pred_cops)[loaded[:, k], k, :2]
                                 - np.asarray(meas_cops)[loaded[:, k], k, :2], axis=1)
        out.append(FootScores(
            rmse_bw={c: 100.0 * rmse(p[c], m[c]) / weight for c in COMPONENTS},
            r={c: pearson_r(p[c], m[c]) for c in COMPONENTS},
            cop_error_mm=float(1000.0 * np.mean(cop_err)) if cop_err.size else float("nan"),
            free_moment_rmse=rmse(np.asarray(pred_free)[:, k], np.asarray(meas_free)[:, k]),
            samples=int(pred_forces.shape[0]), cop_samples=int(cop_err.size)))
    return out


def score_total(pred_force, pred_moment, meas_force, meas_moment, heading, weight: float,
                height) -> dict:
    """Scores of a predicted total wrench against the measured one, both (S, 3) force
    [N] and moment about the origin [N m]: ``total_<component>_rmse_bw`` [% BW] for
    :data:`COMPONENTS` and ``zmp_error_mm``, the ZMPs on the plane z = ``height`` [m]."""
    if not weight > 0:
        raise ValueError(f"weight must be a positive body weight in N, got {weight}")
    pred_force, meas_force = np.asarray(pred_force, float), np.asarray(meas_force, float)
    p, m = _components(pred_force, heading), _components(meas_force, heading)
    out = {f"total_{c}_rmse_bw": 100.0 * rmse(p[c], m[c]) / weight for c in COMPONENTS}
    if pred_force.shape[0] == 0:
        return {**out, "zmp_error_mm": float("nan")}
    zmp_pred = line_of_action_point(pred_force, np.asarray(pred_moment, float), height)
    zmp_meas = line_of_action_point(meas_force, np.asarray(meas_moment, float), height)
    out["zmp_error_mm"] = float(1000.0 * np.mean(np.linalg.norm(zmp_pred[:, :2] - zmp_meas[:, :2],
                                                                axis=1)))
    return out


def score_cycle(pred_forces, meas_forces, heading, weight: float) -> list[dict]:
    """Per foot, ``{component: RMSE [% BW]}`` over the given samples (the plate-covered
    stance of the window: see the module docstring); forces (S, N, 3) [N], ``heading``
    (S,) rad, ``weight`` m g [N]."""
    if not weight > 0:
        raise ValueError(f"weight must be a positive body weight in N, got {weight}")
    pred_forces, meas_forces = np.asarray(pred_forces, float), np.asarray(meas_forces, float)
    out = []
    for k in range(pred_forces.shape[1]):
        p = _components(pred_forces[:, k], heading)
        m = _components(meas_forces[:, k], heading)
        out.append({c: 100.0 * rmse(p[c], m[c]) / weight for c in COMPONENTS})
    return out
