"""The command line, end to end in a subprocess: outputs of a run, bad-input paths."""

import json
import subprocess
import sys

import pandas as pd
import pytest

SMALL = """
name: small
motion:
  source: generator
  plan: {n_steps: 2, initial_standing: 0.2, final_standing: 0.2}
  dt: 0.01
strategies:
  - name: zielinska_trojnacki
  - name: pseudo_inverse
    label: pinv_light_moments
    params: {moment_weight: 10.0}
"""


def grfdist(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "grfdist", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300)


@pytest.fixture
def small_config(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(SMALL)
    return path


def test_run_writes_every_output(small_config, tmp_path):
    out = tmp_path / "out"
    done = grfdist("run", str(small_config), "--out", str(out), "--quiet")
    assert done.returncode == 0, done.stderr
    names = {p.name for p in out.iterdir()}
    assert {"summary.csv", "summary.md", "samples.parquet", "figures", "report.md", "manifest.json",
            "config.yaml"} <= names
    summary = pd.read_csv(out / "summary.csv")
    assert list(summary["strategy"]) == ["zielinska_trojnacki", "pinv_light_moments"]
    assert (summary["max_force_residual"] < 1e-9 * 4 * 9.81).all()
    samples = pd.read_parquet(out / "samples.parquet")
    assert set(samples["strategy"]) == {"zielinska_trojnacki", "pinv_light_moments"}
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["strategies"][1]["params"] == {"moment_weight": 10.0}
    assert manifest["versions"]["numpy"] and "total" in manifest["timings_s"]
    report = (out / "report.md").read_text()
    assert "## Summary" in report and "figures/normal_forces.png" in report


def test_run_prints_a_short_table_and_the_folder(small_config, tmp_path):
    out = tmp_path / "out"
    done = grfdist("run", str(small_config), "--out", str(out))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert max(len(line) for line in lines) <= 100
    assert lines[0].split()[:3] == ["strategy", "status", "admissible"]
    assert [line.split()[:2] for line in lines[2:4]] == [["zielinska_trojnacki", "solved"],
                                                         ["pinv_light_moments", "solved"]]
    assert lines[4].startswith(f"results in {out}/ (") and len(lines) == 5
    summary = pd.read_csv(out / "summary.csv")
    assert float(lines[2].split()[2]) == pytest.approx(summary["admissible_fraction"].iloc[0], abs=5e-4)
    # the full table, every column with its unit, is still the folder's
    assert "max_force_residual" in (out / "summary.md").read_text()


def test_set_overrides_reach_the_run(small_config, tmp_path):
    out = tmp_path / "out"
    done = grfdist("run", str(small_config), "--out", str(out), "--quiet",
                   "--set", "robot.mass=8", "--set", "strategies=[{name: pseudo_inverse}]")
    assert done.returncode == 0, done.stderr
    summary = pd.read_csv(out / "summary.csv")
    assert list(summary["strategy"]) == ["pseudo_inverse"]
    assert summary["peak_normal_force"].iloc[0] == pytest.approx(8 * 9.81, rel=1e-9)


@pytest.mark.parametrize("args, message", [
    (["--set", "motion.plan.n_step=3"], "unknown key 'motion.plan.n_step'; did you mean 'n_steps'?"),
    (["--set", "strategies=[{name: nope}]"], "unknown strategy 'nope'"),
    (["--set", "contacts.half_width=0"], "contacts.half_width: Input should be greater than 0"),
])
def test_bad_input_is_one_line_nonzero_exit_and_no_results(small_config, tmp_path, args, message):
    out = tmp_path / "out"
    done = grfdist("run", str(small_config), "--out", str(out), *args)
    assert done.returncode == 2
    assert message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [small_config]


def test_missing_config_and_yaml_errors(tmp_path):
    done = grfdist("run", str(tmp_path / "absent.yaml"))
    assert done.returncode == 2 and "absent.yaml: no such configuration file" in done.stderr
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: [unclosed\n")
    done = grfdist("check", str(broken))
    assert done.returncode == 2 and "broken.yaml:2:1: YAML syntax error" in done.stderr


def test_a_motion_that_cannot_be_built_fails_cleanly(small_config, tmp_path):
    out = tmp_path / "out"
    # zmp_travel longer than the sole: the generator refuses it
    done = grfdist("run", str(small_config), "--out", str(out), "--set", "motion.zmp_travel=0.5")
    assert done.returncode == 2 and "motion (generator):" in done.stderr and "zmp_travel" in done.stderr
    assert not out.exists()


def test_debug_shows_the_traceback(small_config):
    done = grfdist("--debug", "check", str(small_config), "--set", "robot.mass=-1")
    assert done.returncode != 0 and "Traceback" in done.stderr


def test_check_strategies_and_version(small_config):
    done = grfdist("check", str(small_config))
    assert done.returncode == 0 and "valid" in done.stdout
    done = grfdist("strategies")
    assert done.returncode == 0 and "zielinska_trojnacki" in done.stdout and "<= 2" in done.stdout
    assert "flat coplanar" in done.stdout  # the frames a closed form of flat ground assumes
    done = grfdist("--version")
    assert done.returncode == 0 and done.stdout.startswith("grfdist ")
