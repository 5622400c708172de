"""A strategy that raises does not take the others down: it is recorded as failed in
the summary, the report and the manifest, and the command line exits non-zero naming it."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

import grfdist
from grfdist.registry import _REGISTRY

CONFIG = """
name: isolation
motion:
  source: generator
  plan: {n_steps: 2, initial_standing: 0.1, final_standing: 0.1}
  dt: 0.02
strategies: all
output: {figures: false}
"""


class Exploding(grfdist.Strategy):
    name = "exploding_test_only"
    summary = "raises"

    def _solve(self, problem):
        raise RuntimeError("no split\nfor you")


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "isolation.yaml"
    path.write_text(CONFIG)
    return path


def test_a_failing_plug_in_is_recorded_and_the_built_ins_are_reported(config, tmp_path, monkeypatch):
    built_in = grfdist.available_strategies()
    monkeypatch.setitem(_REGISTRY, Exploding.name, Exploding)
    out = tmp_path / "out"
    result = grfdist.run_experiment(config, out_dir=out)
    assert result.failed == {"exploding_test_only": "RuntimeError: no split for you"}  # one line
    assert [s.strategy for s in result.solutions] == built_in
    summary = pd.read_csv(out / "summary.csv")
    assert set(summary["strategy"]) == set(built_in) | {"exploding_test_only"}
    row = summary.set_index("strategy").loc["exploding_test_only"]
    assert row["status"] == "failed" and row["error"] == "RuntimeError: no split for you"
    assert np.isnan(row["peak_mu"])
    solved = summary[summary["strategy"] != "exploding_test_only"]
    assert (solved["status"] == "solved").all() and solved["peak_mu"].notna().all()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["failed_strategies"] == {"exploding_test_only": "RuntimeError: no split for you"}
    assert set(manifest["status_counts"]) == set(built_in)
    report = (out / "report.md").read_text()
    assert "Failed strategies" in report and "`exploding_test_only`: RuntimeError: no split for you" in report
    samples = pd.read_parquet(out / "samples.parquet")
    assert set(samples["strategy"]) == set(built_in)


def test_when_every_strategy_fails_the_run_is_an_error(config, tmp_path, monkeypatch):
    from grfdist.experiment.results import RunError
    monkeypatch.setitem(_REGISTRY, Exploding.name, Exploding)
    config.write_text(CONFIG.replace("strategies: all", "strategies: [{name: exploding_test_only}]"))
    with pytest.raises(RunError, match="every strategy failed: 'exploding_test_only': RuntimeError"):
        grfdist.run_experiment(config, out_dir=tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_the_command_line_writes_the_others_and_exits_non_zero_naming_the_failed_one(config, tmp_path):
    out = tmp_path / "out"
    script = textwrap.dedent(f"""
        import sys, numpy as np, grfdist
        from grfdist.cli import main

        @grfdist.register
        class Nine(grfdist.Strategy):
            name = "nine_test_only"

            def _solve(self, problem):
                z = np.zeros(problem.contact_positions.shape)
                return grfdist.SolvedArrays(z, np.array(problem.contact_positions), z,
                                            np.full(problem.n_samples, 9))

        sys.exit(main(["run", {str(config)!r}, "--out", {str(out)!r}, "--quiet"]))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith("grfdist: error: strategy 'nine_test_only' failed: StrategyError: "
                               "strategy 'nine_test_only' returned status 9 at sample 0")
    summary = pd.read_csv(out / "summary.csv")
    assert (summary.set_index("strategy")["status"].drop("nine_test_only") == "solved").all()
    assert len(summary) == len(grfdist.available_strategies()) + 1


def test_a_sweep_collects_the_failures_of_its_points(tmp_path, monkeypatch):
    monkeypatch.setitem(_REGISTRY, Exploding.name, Exploding)
    sweep = {
        "name": "tiny_sweep",
        "motion": {"source": "generator", "plan": {"n_steps": 2, "initial_standing": 0.1,
                                                   "final_standing": 0.1}, "dt": 0.02},
        "strategies": [{"name": "pseudo_inverse"}, {"name": "exploding_test_only"}],
        "output": {"samples": False, "figures": False},
        "sweep": {"grid": {"motion.plan.step_length": [0.03, 0.06]}},
    }
    result = grfdist.run_experiment(sweep, out_dir=tmp_path / "s")
    assert len(result.failed) == 2
    assert all(k.startswith("exploding_test_only (point ") for k in result.failed)
    summary = pd.read_csv(tmp_path / "s" / "summary.csv")
    assert sorted(summary["status"]) == ["failed", "failed", "solved", "solved"]
    manifest = json.loads((tmp_path / "s" / "manifest.json").read_text())
    assert manifest["failed_strategies"] == result.failed
