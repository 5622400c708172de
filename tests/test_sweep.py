"""Sweeps: grid and points, swept columns, resume by config hash, both executors."""

import pandas as pd
import pytest

import grfdist.experiment.runner as runner
from grfdist.experiment.results import RunError

SWEEP = {
    "name": "tiny_sweep",
    "motion": {"source": "generator", "plan": {"n_steps": 2, "initial_standing": 0.2,
                                               "final_standing": 0.2}, "dt": 0.01},
    "strategies": [{"name": "zielinska_trojnacki"}, {"name": "pseudo_inverse"}],
    "output": {"samples": False, "figures": False},
    "sweep": {"grid": {"motion.plan.step_length": [0.03, 0.06]}},
}


def test_local_sweep_aggregates_and_resumes(tmp_path, monkeypatch):
    result = runner.run_experiment(SWEEP, out_dir=tmp_path / "s")
    summary = pd.read_csv(tmp_path / "s" / "summary.csv")
    assert list(summary.columns[:3]) == ["motion.plan.step_length", "point", "strategy"]
    assert sorted(set(summary["motion.plan.step_length"])) == [0.03, 0.06]
    assert len(summary) == 4 and len(result.summary) == 4
    assert len(list((tmp_path / "s" / "points").iterdir())) == 2

    calls = []
    monkeypatch.setattr("grfdist.experiment.sweep._run_point", lambda *a: calls.append(a))
    extended = dict(SWEEP, sweep={"grid": {"motion.plan.step_length": [0.03, 0.06]},
                                  "points": [{"motion.plan.step_length": 0.06, "robot.mass": 5.0}]})
    with pytest.raises(RunError, match="unreadable point summary"):  # the stub wrote nothing
        runner.run_experiment(extended, out_dir=tmp_path / "s")
    assert len(calls) == 1 and "5.0" in calls[0][0]  # only the new point was submitted


def test_process_pool_and_dask_give_the_same_table(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    local = runner.run_experiment(dict(SWEEP, sweep=dict(SWEEP["sweep"], jobs=2)), out_dir=tmp_path / "a")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        config = dict(SWEEP, sweep=dict(SWEEP["sweep"], executor="dask", address=cluster.scheduler_address))
        remote = runner.run_experiment(config, out_dir=tmp_path / "b")
    cols = ["motion.plan.step_length", "strategy", "samples", "peak_mu", "max_moment_residual"]
    pd.testing.assert_frame_equal(local.summary[cols], remote.summary[cols])
