"""A wheel built from the repository runs the default experiment from outside the
source tree (the default config, the py.typed marker, the laboratory presets and the
strategies' entry points travel in the wheel)."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
                          capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        pytest.fail(f"pip wheel failed: {done.stderr[-2000:]}")
    (path,) = out.glob("grfdist-*.whl")
    return path


def test_the_wheel_holds_the_default_config_the_lab_presets_and_the_strategy_entry_points(wheel):
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        assert "grfdist/experiment/default.yaml" in names
        assert "grfdist/py.typed" in names  # PEP 561: the annotations are part of the package
        assert "grfdist/human/recordings/presets/schreiber2019.yaml" in names  # the default lab preset
        (entry_points,) = [n for n in names if n.endswith(".dist-info/entry_points.txt")]
        text = archive.read(entry_points).decode()
    assert "[grfdist.strategies]" in text
    assert "zielinska_trojnacki = grfdist.strategies.zielinska_trojnacki:ZielinskaTrojnacki" in text


def test_the_installed_wheel_runs_the_default_experiment_outside_the_repository(wheel, tmp_path):
    site = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
                           str(wheel)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site))  # the wheel's copy before the editable one
    script = ("import sys, grfdist; from grfdist.cli import main; print(grfdist.__file__); "
              "sys.exit(main(['run', '--quiet']))")
    done = subprocess.run([sys.executable, "-c", script], cwd=work, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.splitlines()[0].startswith(str(site))
    summary = (work / "results" / "default" / "summary.csv").read_text()
    assert "zielinska_trojnacki" in summary and "min_friction" in summary
