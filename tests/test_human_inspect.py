"""``grfdist inspect``: landmarks recognised in other naming styles, force column groups,
the guessed foot of each plate, and a suggested configuration that ``grfdist run``
accepts once the mass is filled in."""

from __future__ import annotations

import pytest
import yaml

from grfdist.cli import main
from grfdist.experiment.config import load_config
from grfdist.experiment.recorded import run_validation
from grfdist.human.recordings.inspect import plate_groups, recognise_markers

from recorded_files import SHARED, copy_trial

needs_data = pytest.mark.skipif(SHARED is None, reason="gait data folder not found")

PLUG_IN_GAIT = {f"{s}_{old}": f"{s}{new}" for s in "LR" for old, new in (
    ("FCC", "HEE"), ("FM2", "TOE"), ("FAL", "ANK"), ("FM5", "MT5"), ("IAS", "ASI"), ("IPS", "PSI"))}


def test_landmarks_of_other_naming_styles():
    feet, pelvis = recognise_markers(["LHEE", "LTOE", "LANK", "LMT5", "RHEE", "RTOE", "RANK",
                                      "RMT5", "LASI", "RASI", "LPSI", "RPSI", "LKNE"])
    # Plug-in Gait's TOE marker sits on the second metatarsal head
    assert feet["L"] == {"heel": "LHEE", "second_met": "LTOE", "lateral_malleolus": "LANK",
                         "fifth_met": "LMT5"}
    assert set(pelvis) == {"LASI", "RASI", "LPSI", "RPSI"}
    feet, pelvis = recognise_markers(["R.Heel", "R.Toe.Tip", "R.MT5", "R.Ankle", "L.Heel",
                                      "L.Toe.Tip", "L.MT5", "L.Ankle", "R.ASIS", "L.ASIS", "V.Sacral"])
    assert feet["R"] == {"heel": "R.Heel", "toe": "R.Toe.Tip", "fifth_met": "R.MT5",
                         "lateral_malleolus": "R.Ankle"}
    assert set(pelvis) == {"R.ASIS", "L.ASIS", "V.Sacral"}


def test_force_column_groups_make_plates():
    columns = ["time"] + [f"{p}{a}" for p in ("ground_force_v", "ground_force_p", "1_ground_force_v",
                                              "1_ground_force_p", "ground_torque_", "1_ground_torque_")
                          for a in "xyz"]
    plates = plate_groups(columns)
    assert [(p.force, p.point, p.torque) for p in plates] == [
        ("ground_force_v", "ground_force_p", "ground_torque_"),
        ("1_ground_force_v", "1_ground_force_p", "1_ground_torque_")]
    sides = plate_groups(["time"] + [f"{p}{a}" for p in ("R_F", "R_COP", "R_M") for a in "xyz"])
    assert [(p.force, p.point, p.torque) for p in sides] == [("R_F", "R_COP", "R_M")]


@needs_data
def test_inspect_suggests_a_configuration_that_runs(tmp_path, capsys):
    lab = tmp_path / "lab" / "P1"
    copy_trial("2014001_C4_05", lab, stem="walk", rename=PLUG_IN_GAIT, forces="{stem}.mot",
               drop=("L_FM1", "R_FM1", "L_TAM", "R_TAM"), xml=False)
    assert main(["inspect", str(tmp_path / "lab")]) == 0
    out = capsys.readouterr().out
    assert "foot L landmarks: heel=LHEE, second_met=LTOE, fifth_met=LMT5, lateral_malleolus=LANK" in out
    # no _grf.xml: the plate's foot comes from its CoP against the foot markers
    assert "foot L (its CoP is" in out and "foot R (its CoP is" in out
    config = yaml.safe_load(out.split("# a configuration for `grfdist run`")[1].split("\n", 1)[1])
    assert config["data"]["mass"] is None and config["data"]["trials"][0]["markers"] == "walk.trc"
    config["data"]["mass"] = 67.0
    config["strategies"] = [{"name": "rocker_lever"}]
    cfg, _ = load_config(config)
    result = run_validation(cfg, write=False)
    assert result.summary.loc[0, "trials"] == 1
    assert result.summary.loc[0, "vertical_rmse_bw_mean"] < 3.0


def test_inspect_of_nothing_is_an_error(tmp_path, capsys):
    assert main(["inspect", str(tmp_path)]) == 2
    assert "no .trc" in capsys.readouterr().err


def test_the_documented_mappings_are_valid_configurations():
    import re
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "gait-lab.md").read_text()
    section = text.split("## Your own laboratory's recordings")[1].split("\n## ")[0]
    blocks = re.findall(r"```yaml\n(.*?)```", section, re.S)
    assert len(blocks) == 2
    for block in blocks:
        cfg, _ = load_config(yaml.safe_load(block))
        settings = cfg.data.lab_settings()
        assert settings.feet["L"].heel in ("LHEE", "L.Heel")
    assert cfg.data.lab_settings().treadmill == {"belt_speed": "auto"}
