"""A recorded run takes the generated run's path: its ``samples.parquet`` holds what is
needed to recompute every score and residual without grfdist, and the ``metrics.*``
settings act on it.

The recomputation below uses pandas and numpy only, from the file's columns: the per-foot
vertical RMSE over the scored samples, ``100 sqrt(mean (f_z - f_z,meas)^2) / (m g)``,
pooled as the mean over the feet, and the residuals ``sum_k f_k - F`` and
``sum_k (p_k x f_k + tau_k) - M_O`` from the demand columns."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("GRFDIST_GAIT_DATA", ROOT.parent / "shared" / "gait")) / "schreiber2019"
pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason=f"no gait data at {DATA}")

TRIALS = "data.trials=[2014001/2014001_C4_05.trc, 2014050/2014050_C5_05.trc]"
STRATEGIES = ("strategies=[{name: rocker_lever}, {name: zielinska_trojnacki}, {name: min_norm}, "
              "{name: rocker_lever, label: rocker_phase, params: {phase_weight: 0.3}}]")


def _run(out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "grfdist", "run", str(ROOT / "configs" / "human_validation.yaml"),
         "--set", f"data.dir={DATA}", "--set", TRIALS, "--set", STRATEGIES,
         "--set", "output.figures=false", *extra, "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("recorded")
    done = _run(base / "default")
    assert done.returncode == 0, done.stderr
    heavier = _run(base / "share", "--set", "metrics.load_share=0.2")
    assert heavier.returncode == 0, heavier.stderr
    return base / "default", base / "share"


def _recomputed_vertical(samples: pd.DataFrame) -> pd.Series:
    """(strategy, trial, window) -> the mean over the feet of the vertical RMSE [% BW]."""
    scored = samples[samples["scored"]]
    error = (scored["fz"] - scored["measured_fz"]) ** 2
    per_foot = (error.groupby([scored["strategy"], scored["trial"], scored["window"], scored["contact"]],
                              observed=True).mean() ** 0.5
                * 100.0 / scored.groupby(["strategy", "trial", "window", "contact"],
                                         observed=True)["body_weight"].first())
    return per_foot.groupby(level=[0, 1, 2]).mean()


def test_the_vertical_scores_are_recomputed_from_the_samples_alone(runs):
    out, _ = runs
    samples = pd.read_parquet(out / "samples.parquet")
    validation = pd.read_csv(out / "validation.csv")
    vertical = validation[(validation.component == "vertical") & (validation.error.isna() | (validation.error == ""))]
    expected = vertical.set_index(["strategy", "trial", "window"])["value"].sort_index()
    recomputed = _recomputed_vertical(samples).sort_index()
    assert set(expected.index) == set(recomputed.index)
    assert set(expected.index.get_level_values(0)) == {"rocker_lever", "zielinska_trojnacki",
                                                       "min_norm", "rocker_phase"}
    np.testing.assert_allclose(recomputed.loc[expected.index].to_numpy(), expected.to_numpy(),
                               rtol=0, atol=1e-9)


def test_the_equilibrium_residuals_are_recomputed_from_the_samples_alone(runs):
    out, _ = runs
    samples = pd.read_parquet(out / "samples.parquet")
    f = samples[["fx", "fy", "fz"]].to_numpy()
    p = samples[["px", "py", "pz"]].to_numpy()
    tau = samples[["tau_x", "tau_y", "tau_z"]].to_numpy()
    parts = pd.DataFrame(np.hstack([f, np.cross(p, f) + tau]), columns=list("abcdef"))
    keys = [samples["strategy"].astype(str), samples["trial"], samples["window"], samples["sample"]]
    total = parts.groupby(keys).sum()
    demand = samples.groupby(keys)[["demand_fx", "demand_fy", "demand_fz", "demand_mx", "demand_my",
                                    "demand_mz"]].first()
    residual = total.to_numpy() - demand.to_numpy()
    force = np.linalg.norm(residual[:, :3], axis=1)
    weight = samples.groupby(keys)["body_weight"].first().to_numpy()
    assert force.max() < 1e-6 * weight.max()  # the contract's force tolerance, 1e-6 m g
    # the file's own residual column (about the CoM) says the same force residual
    stored = samples.groupby(keys)["force_residual"].first().to_numpy()
    np.testing.assert_allclose(force, stored, rtol=0, atol=1e-9)
    summary = pd.read_csv(out / "validation_summary.csv").set_index("strategy")
    moment = pd.Series(np.abs(residual[:, 3:]).max(axis=1), index=total.index).groupby(level=0).max()
    # about the origin and about the CoM differ by c x (force residual), below 1e-6 N x 2 m
    np.testing.assert_allclose(moment.loc[summary.index], summary["max_moment_residual"],
                               rtol=0, atol=1e-5)


def test_the_samples_carry_the_generated_runs_columns_and_the_truth(runs, tmp_path):
    out, _ = runs
    recorded = set(pd.read_parquet(out / "samples.parquet").columns)
    done = subprocess.run([sys.executable, "-m", "grfdist", "run", "--set", "output.figures=false",
                           "--out", str(tmp_path / "gen"), "--quiet"], capture_output=True, text=True,
                          timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    generated = set(pd.read_parquet(tmp_path / "gen" / "samples.parquet").columns)
    assert generated <= recorded
    assert {"trial", "subject", "window", "measured_fx", "measured_fy", "measured_fz", "measured_px",
            "measured_py", "measured_pz", "measured_tau_z", "scored", "body_weight",
            "heading"} <= recorded - generated


def test_the_load_share_acts_on_a_recorded_run_and_the_manifest_records_it(runs):
    default, heavier = runs
    first = pd.read_csv(default / "summary.csv").set_index("strategy")
    second = pd.read_csv(heavier / "summary.csv").set_index("strategy")
    assert (second["light_contact_samples"] > first["light_contact_samples"]).all()
    changed = (first[["peak_mu", "mu_p99", "min_cop_margin"]]
               != second[["peak_mu", "mu_p99", "min_cop_margin"]]).any(axis=1)
    assert changed.all()
    # the validation summary carries the same metric columns
    validation = pd.read_csv(heavier / "validation_summary.csv").set_index("strategy")
    np.testing.assert_array_equal(validation.loc[second.index, "peak_mu"], second["peak_mu"])
    for folder, share in ((default, 0.05), (heavier, 0.2)):
        manifest = json.loads((folder / "manifest.json").read_text())
        assert manifest["metrics"]["load_share"] == share
        assert manifest["config"]["metrics"]["load_share"] == share
        assert "samples.parquet" in manifest["files"] and "summary.csv" in manifest["files"]
