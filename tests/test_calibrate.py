"""grfdist calibrate: declared fit ranges, the held-out fit on a lab's own plates, the
parameter file and a config's ``params_file`` (Schreiber & Moissenet 2019 data)."""

from __future__ import annotations

import pytest

import grfdist.strategies.rocker_anchored  # noqa: F401  (registered on import)
from grfdist.experiment.calibrate import calibrate, fit_ranges, write_params
from grfdist.experiment.params_file import CalibrationError, read_params_file
from grfdist.human.validation import default_data_dir, prepare

DATA = default_data_dir()
needs_data = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")


def test_fit_ranges_are_declared_and_checked():
    assert fit_ranges("rocker_anchored")["leading_speed_gain"] == (0.0, 2.0)
    assert set(fit_ranges("rocker_lever")) == {"trailing_cop", "leading_cop_start", "leading_cop_gain"}
    with pytest.raises(CalibrationError, match="declares no parameter"):
        fit_ranges("pseudo_inverse")


@needs_data
def test_held_out_calibration_and_the_parameter_file(tmp_path):
    from grfdist.experiment.config import load_config
    folder = DATA / "schreiber2019"
    cases = prepare(DATA, trials=[folder / "2014050/2014050_C5_05.trc", folder / "2014001/2014001_C4_05.trc"])
    ranges = {"leading_speed_gain": (0.5, 1.0)}
    params, report = calibrate(cases, "rocker_anchored", ranges=ranges, points=2, passes=1)
    assert set(params) == {"leading_speed_gain"} and 0.5 <= params["leading_speed_gain"] <= 1.0
    assert list(report.held_out) == ["2014001", "2014050"]
    assert report[["held_out_vertical", "shipped_vertical"]].notna().all().all()
    path = write_params(tmp_path / "params.yaml", "rocker_anchored", params, report)
    assert read_params_file(path, "rocker_anchored") == params
    with pytest.raises(CalibrationError, match="not 'rocker_lever'"):
        read_params_file(path, "rocker_lever")
    config = tmp_path / "cfg.yaml"
    config.write_text(f"name: c\ndata: {{dir: {DATA}}}\nstrategies:\n"
                      f"  - {{name: rocker_anchored, params_file: {path}, params: {{speed_window: 0.05}}}}\n")
    cfg, _ = load_config(config, [])
    assert cfg.strategies[0].params == {**params, "speed_window": 0.05}


@pytest.mark.parametrize("argv, expect", [
    (["--strategy", "rocker_lever", "--points", "0"], "points (values per parameter and pass) must be an integer >= 2, got 0"),
    (["--strategy", "rocker_lever", "--points", "-3"], "must be an integer >= 2, got -3"),
    (["--strategy", "rocker_lever", "--out", "folder"], "--out folder: is a folder"),
    (["--strategy", "rocker_lever", "--out", "nowhere/p.yaml"], "--out nowhere/p.yaml: folder nowhere does not exist"),
    (["--strategy", "pseudo_inverse"], "declares no parameter to fit"),
], ids=["points-zero", "points-negative", "out-folder", "out-under-nothing", "nothing-to-fit"])
def test_calibrate_refuses_bad_arguments_before_reading_any_trial(tmp_path, monkeypatch, capsys, argv, expect):
    from grfdist.cli import main
    monkeypatch.chdir(tmp_path)
    (tmp_path / "folder").mkdir()
    (tmp_path / "c.yaml").write_text("name: c\ndata: {dir: no_such_lab}\n")  # never read: refused first
    assert main(["calibrate", "c.yaml", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expect in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml", "folder"]


def test_a_hand_written_parameter_file_is_read_as_a_configuration(tmp_path):
    """``5e-2`` is a number there too; a duplicate key or a missing file is one line naming it."""
    path = tmp_path / "params.yaml"
    path.write_text("strategy: rocker_anchored\nparams: {speed_window: 5e-2, leading_speed_gain: 0.7}\n")
    assert read_params_file(path, "rocker_anchored") == {"speed_window": 0.05, "leading_speed_gain": 0.7}
    path.write_text("strategy: rocker_anchored\nparams: {speed_window: 0.05}\nparams: {}\n")
    with pytest.raises(CalibrationError, match=r"params_file .*params.yaml:3:1: .*duplicate key 'params'"):
        read_params_file(path)
    with pytest.raises(CalibrationError, match=r"params_file .*nowhere.yaml: no such"):
        read_params_file(tmp_path / "nowhere.yaml")
