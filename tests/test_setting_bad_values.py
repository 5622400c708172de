"""Bad values of the settings added for recorded data (data.settings included), metrics,
limits and outputs: `grfdist check` refuses each in one line that names the key, exit 2,
no traceback."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import grfdist
from grfdist.cli import main

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "human_validation.yaml"

CASES = [
    ("data.demand=both", "data.demand"),
    ("data.windows=some", "data.windows"),
    ("data.mass=-3", "data.mass"),
    ("data.settings.marker_cutoff=-1", "marker_cutoff"),
    ("data.settings.marker_lead=.nan", "marker_lead"),
    ("data.settings.marker_lead=soon", "marker_lead"),
    ("data.settings.marker_lead_bound=0", "marker_lead_bound"),
    ("data.settings.marker_lead=-0.5", "marker_lead_bound"),
    ("data.settings.marker_lead_min_correlation=2", "marker_lead_min_correlation"),
    ("data.settings.foot_length_range=[0.4, 0.1]", "foot_length_range"),
    ("data.settings.mass_tolerance=-0.1", "mass_tolerance"),
    ("data.settings.max_marker_gap=-1", "max_marker_gap"),
    ("data.settings.walking_direction=up", "walking_direction"),
    ("data.settings.treadmill={belt_speed: -1}", "belt_speed"),
    # data.settings is a typed model: values that once failed deep inside a run
    ("data.settings.marker_cutof=15", "unknown key 'data.settings.marker_cutof'; did you mean 'marker_cutoff'?"),
    ("data.settings.feet=[L, R]", "data.settings.feet: Input should be a valid dictionary"),
    ("data.settings.feet.L.hell=L_FCC", "unknown key 'data.settings.feet.L.hell'; did you mean 'heel'?"),
    ("data.settings.feet={L: {heel: L_FCC}}", "data.settings.feet"),
    ("data.settings.marker_cutoff=abc", "data.settings.marker_cutoff: Input should be a valid number"),
    ("data.settings.max_marker_gap=abc", "data.settings.max_marker_gap: Input should be a valid number"),
    ("data.settings.mass_tolerance=1.5", "data.settings.mass_tolerance"),
    ("data.settings.mass_tolerance=true", "data.settings.mass_tolerance: expected a number"),
    ("data.settings.pelvis_markers=L_IAS", "data.settings.pelvis_markers: Input should be a valid tuple"),
    ("data.settings.pelvis_markers={a: 1}", "data.settings.pelvis_markers"),
    ("data.settings.frame=[x, y]", "data.settings.frame"),
    ("data.settings.frame=[x, -z, q]", "data.settings.frame"),
    ("data.settings.marker_units=[mm]", "data.settings.marker_units"),
    ("data.settings.heel_strike_method=42", "data.settings.heel_strike_method"),
    ("data.settings.body_markers.left.elbw=X", "data.settings.body_markers"),
    ("data.settings.plates=[{force: a, point: b, torque: c, foot: X}]", "foot 'X'"),
    ("data.settings.plates.0.force=a", "data.settings.plates"),
    ("data.settings.treadmill={belt_sped: 1}", "did you mean 'belt_speed'"),
    ("data.settings.preset=nolab", "data.settings.preset: Value error, not a shipped preset (presets: schreiber2019"),
    ("data.settings=[1]", "data.settings: Input should be a valid dictionary"),
    ("data.settings.medial_widths.ankle_to_knee=0", "data.settings.medial_widths.ankle_to_knee: Input should be greater than or equal to 0.2"),
    ("data.settings.medial_widths.knee_to_pelvis=.inf", "data.settings.medial_widths.knee_to_pelvis: Input should be a finite number"),
    ("data.settings.medial_widths.knee_to_pelvis=.nan", "data.settings.medial_widths.knee_to_pelvis: Input should be a finite number"),
    ("data.settings.medial_widths.elbow_to_wrist=true", "data.settings.medial_widths.elbow_to_wrist: expected a number"),
    ("data.settings.medial_widths.elbow_to_wrist=4", "data.settings.medial_widths.elbow_to_wrist: Input should be less than or equal to 3"),
    ("data.settings.medial_widths.ankle_to_knee=wide", "data.settings.medial_widths.ankle_to_knee"),
    ("data.settings.medial_widths.ankle_to_kne=0.7", "unknown key 'data.settings.medial_widths.ankle_to_kne'; did you mean 'ankle_to_knee'?"),
    ("data.settings.medial_widths=0.7", "data.settings.medial_widths: Input should be a valid dictionary"),
    ("output.opensim_bodies={L: 3}", "opensim_bodies"),
    ("metrics.load_share=1.5", "metrics.load_share"),
    ("limits.memory_gb=-1", "limits.memory_gb"),
]


@pytest.mark.parametrize("setting, key", CASES, ids=[c[0].split("=")[0] for c in CASES])
def test_bad_setting_is_one_line_naming_the_key(setting, key, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(["check", str(CONFIG), "--set", "data.dir=.", "--set", setting])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and "Traceback" not in err[0] and key in err[0], err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_settings_typo_in_a_file_is_one_line_with_its_line_through_the_cli(tmp_path):
    """The whole command (a process of its own): file:line, the key, the suggestion."""
    config = tmp_path / "typo.yaml"
    config.write_text("name: typo\ndata:\n  dir: .\n  settings:\n    marker_lead: auto\n"
                      "    marker_cutof: 15\n")
    source = str(Path(grfdist.__file__).resolve().parents[1])  # this grfdist, not another install
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([source, os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-m", "grfdist", "check", str(config)], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=300)
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2, done.stderr
    assert len(err) == 1 and "Traceback" not in done.stderr, err
    assert f"{config}:6: unknown key 'data.settings.marker_cutof'; did you mean 'marker_cutoff'?" in err[0]
    assert list(tmp_path.iterdir()) == [config]
