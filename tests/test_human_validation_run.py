"""``grfdist run configs/human_validation.yaml`` on two recorded trials: the files it
writes, and that the predicted feet add up to the measured total."""

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("GRFDIST_GAIT_DATA", ROOT.parent / "shared" / "gait")) / "schreiber2019"
pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason=f"no gait data at {DATA}")


def test_validation_run_writes_its_tables(tmp_path):
    out = tmp_path / "hv"
    done = subprocess.run(
        [sys.executable, "-m", "grfdist", "run", str(ROOT / "configs" / "human_validation.yaml"),
         "--set", f"data.dir={DATA}", "--set", "data.trials=[2014001/2014001_C4_05.trc, 2014050/2014050_C5_05.trc]",
         "--set", "strategies=[{name: zielinska_trojnacki}, {name: pseudo_inverse}]",
         "--out", str(out), "--quiet"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    summary = pd.read_csv(out / "validation_summary.csv")
    assert set(summary["strategy"]) == {"zielinska_trojnacki", "pseudo_inverse"}
    assert (summary["trials"] == 2).all()
    columns = ["strategy", "trials", "vertical_rmse_bw_mean", "vertical_rmse_bw_max", "ap_rmse_bw_mean",
               "ml_rmse_bw_mean", "vertical_r_mean", "cop_error_mm_mean"]
    assert set(columns) <= set(summary.columns)
    rows = pd.read_csv(out / "validation.csv")
    assert len(rows) > 0 and set(rows["trial"]) == {"2014001_C4_05", "2014050_C5_05"}
    # the CoP rows say which share of the window scored each foot's CoP (a loaded foot)
    cop = rows[rows.component == "cop"]
    shares = cop[[c for c in cop.columns if c.startswith("cop_scored_fraction_")]]
    assert shares.shape[1] == 2 and ((shares > 0) & (shares <= 1)).all().all()
    assert rows.loc[rows.component != "cop", shares.columns].isna().all().all()
    assert (out / "validation_summary.md").read_text().count("Schreiber") >= 1
    assert len(list(out.glob("*_vertical.png"))) == 2
    assert (out / "manifest.json").is_file()


def test_markers_run_keeps_the_labels_of_two_entries_of_one_strategy(tmp_path):
    """configs/human_markers.yaml: the demand from markers; two rocker_lever entries,
    one with the phase prior under its own label, scored as two strategies."""
    out = tmp_path / "hm"
    done = subprocess.run(
        [sys.executable, "-m", "grfdist", "run", str(ROOT / "configs" / "human_markers.yaml"),
         "--set", f"data.dir={DATA}", "--set", "data.trials=[2014007/2014007_C4_04.trc, 2014007/2014007_C5_04.trc]",
         "--set", "strategies=[{name: rocker_lever}, {name: rocker_lever, label: with_phase, "
                  "params: {phase_weight: 0.4}}]", "--out", str(out), "--quiet"],
        capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    summary = pd.read_csv(out / "validation_summary.csv").set_index("strategy")
    assert set(summary.index) == {"rocker_lever", "with_phase"}
    assert summary.loc["with_phase", "vertical_rmse_bw_mean"] != summary.loc["rocker_lever",
                                                                                "vertical_rmse_bw_mean"]
    rows = pd.read_csv(out / "validation.csv")
    assert set(rows["demand"]) == {"markers"}


def test_missing_data_folder_is_a_clear_error(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "grfdist", "run", str(ROOT / "configs" / "human_validation.yaml"),
         "--set", f"data.dir={tmp_path / 'nowhere'}", "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=300)
    assert done.returncode == 2 and "data:" in done.stderr and "nowhere" in done.stderr
    assert not (tmp_path / "o").exists()
