"""Recordings laid out the way other laboratories lay them out: trial names repeated in
each subject's folder, other frames, units and rates, only C3D files. Each variant is a
copy of a shared trial (Schreiber & Moissenet 2019) transformed in tmp_path, and the
same motion must score the same."""

from __future__ import annotations

import pandas as pd
import pytest

from grfdist.experiment.config import load_config
from grfdist.experiment.recorded import run_validation

from recorded_files import SHARED, copy_trial

needs_data = pytest.mark.skipif(SHARED is None, reason="gait data folder not found")
TRIALS = {"2014001_C4_05": 67.0, "2015026_C5_03": 51.5}  # kg, anthropometrics.csv
STRATEGIES = [{"name": "rocker_lever"}, {"name": "pseudo_inverse"}]


def _run(data: dict, tmp_path, strategies=STRATEGIES):
    cfg, _ = load_config({"name": "lab", "data": data, "strategies": strategies,
                          "output": {"figures": False}})
    return run_validation(cfg, out_dir=tmp_path / "out", write=False)


def _vertical(result, strategy="rocker_lever") -> pd.Series:
    rows = result.validation
    rows = rows[(rows.component == "vertical") & (rows.strategy == strategy)]
    return rows.set_index(["subject", "trial"])["value"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """Scores of the unchanged shared trials."""
    folder = tmp_path_factory.mktemp("ref")
    for name in TRIALS:
        copy_trial(name, folder / name.split("_")[0])
    return _run({"dir": str(folder), "masses": {n.split("_")[0]: m for n, m in TRIALS.items()}},
                folder)


@needs_data
def test_one_trial_name_in_every_subject_folder(tmp_path, reference):
    for k, name in enumerate(TRIALS):
        copy_trial(name, tmp_path / "lab" / f"S{k + 1}", stem="walk01")
    result = _run({"dir": str(tmp_path / "lab"), "masses": {"S1": 67.0, "S2": 51.5}}, tmp_path)
    got = _vertical(result)
    assert sorted(got.index) == [("S1", "S1_walk01"), ("S2", "S2_walk01")]
    expected = _vertical(reference)
    for k, name in enumerate(TRIALS):
        assert got[(f"S{k + 1}", f"S{k + 1}_walk01")] == pytest.approx(
            expected[(name.split("_")[0], name)], rel=1e-9)
