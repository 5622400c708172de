"""Recorded data through configuration together with the marker demand: a run with
``data.demand: markers`` over a scanned folder keeps its exclusions, scores each window
against the body-segment demand of its trial (cut at the window's samples, the
markers' clock led by ``marker_lead``), writes the OpenSim files of the scored
windows beside ``validation_excluded.csv``, and the figure's footer is the data's own
citation or none."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from grfdist.experiment.config import load_config
from grfdist.experiment.recorded import run_validation, trial_figure
from grfdist.human import read_trc
from grfdist.human.body.segments import body_demand, body_model
from grfdist.human.recordings.settings import LabSettings
from grfdist.human.validation import TrialSpec, prepare

from recorded_files import SHARED, copy_trial, write_trc

needs_data = pytest.mark.skipif(SHARED is None, reason="gait data folder not found")
TRIAL = "2014050_C5_05"
MASS = 75.0  # kg: any positive mass; the body demand scales with it


@needs_data
def test_a_markers_run_keeps_exclusions_windows_and_opensim_files(tmp_path):
    copy_trial(TRIAL, tmp_path / "data" / "s1")
    t = np.arange(5) * 0.01
    (tmp_path / "data" / "s2").mkdir()
    write_trc(tmp_path / "data" / "s2" / "lonely.trc", t,
              {"A": np.column_stack([t * 1000, np.ones(5), np.zeros(5)])})  # no force file
    cfg, _ = load_config({"name": "m", "strategies": [{"name": "rocker_lever"}, {"name": "min_norm"}],
                          "data": {"dir": str(tmp_path / "data"), "mass": MASS, "demand": "markers",
                                   "windows": "all", "citation": "Lab 2026"},
                          "output": {"figures": False, "opensim": True}})
    result = run_validation(cfg, out_dir=tmp_path / "out")
    rows = result.validation
    assert set(rows.demand) == {"markers"}  # scored and excluded rows alike
    scored = rows[rows.error == ""]
    assert set(scored.trial) == {TRIAL} and set(scored.window) == {0}
    assert np.isfinite(scored["total_vertical_rmse_bw"]).all()
    assert (scored["total_vertical_rmse_bw"] > 0.5).all()  # the markers' demand is not the plates'
    assert set(rows[rows.error.str.startswith("excluded")].trial) == {"lonely"}
    out = tmp_path / "out"
    excluded = pd.read_csv(out / "validation_excluded.csv")
    assert list(excluded.trial) == ["lonely"] and "no force file" in excluded.reason[0]
    manifest = json.loads((out / "manifest.json").read_text())
    assert sorted(p.name for p in (out / "opensim").iterdir()) == [
        f"{TRIAL}_{s}.{e}" for s in ("measured", "min_norm", "rocker_lever")
        for e in ("mot", "xml")]
    assert {"validation_excluded.csv", f"opensim/{TRIAL}_rocker_lever.mot"} <= set(manifest["files"])
    assert "Data: Lab 2026" in (out / "validation_summary.md").read_text()
    # the folder is grfdist's own validation result: a second run replaces it
    run_validation(cfg, out_dir=out)


@needs_data
def test_the_body_demand_of_a_window_is_its_trials_cut_at_the_window(tmp_path):
    trc = copy_trial(TRIAL, tmp_path / "s1")
    settings = LabSettings(marker_lead=0.02)
    item, = prepare(tmp_path, trials=[TrialSpec(trc, mass=MASS)], settings=settings,
                    demand="markers", windows="all")
    model = body_model(read_trc(trc), settings.body_markers, settings.frame, MASS, None,
                       settings.marker_cutoff)
    trial = item.trial
    whole = body_demand(model, np.clip(trial.time - 0.02, model.time[0], model.time[-1]))
    np.testing.assert_allclose(item.problem.com, whole.com[item.index], rtol=0, atol=1e-12)
    np.testing.assert_allclose(item.problem.com_acc, whole.com_acc[item.index], rtol=0, atol=1e-9)
    assert item.demand == "markers" and item.window == 0
    # the plates' own total over the window differs from the body demand
    assert np.abs(item.problem.force[:, 2] - trial.force[item.index, 2]).max() > 10.0  # N


def _trace(citation=None):
    t = np.linspace(0.0, 1.0, 101)
    fz = np.column_stack([700 * (1 - t), 700 * t])
    trace = {"time": t, "measured": fz, "window": (t > 0.3) & (t < 0.7), "feet": ("L", "R"),
             "weight": 700.0, "predicted": {"s": fz}}
    if citation is not None:
        trace["citation"] = citation
    return trace


def _footers(fig) -> list[str]:
    return [text.get_text() for text in fig.texts]


def test_the_figure_footer_is_the_datas_citation_or_none():
    import matplotlib.pyplot as plt
    for trace, citation, expected in ((_trace(), None, []),
                                      (_trace("Lab 2026"), None, ["Data: Lab 2026"]),
                                      (_trace(), "Run 2025", ["Data: Run 2025"])):
        fig = trial_figure("walk", trace, citation)
        assert _footers(fig) == expected
        plt.close(fig)
