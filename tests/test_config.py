"""Experiment configs: the shipped ones validate; bad input gives one clear line."""

from pathlib import Path

import pytest

from grfdist.experiment.config import load_config
from grfdist.experiment.loading import ConfigError, apply_overrides

CONFIGS = sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.yaml"))
BASE = {"name": "t", "motion": {"source": "generator", "plan": {"n_steps": 2}}}


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_configs_validate(path):
    cfg, _ = load_config(path)
    assert cfg.name


def test_overrides_are_typed_and_dotted():
    cfg, raw = load_config(BASE, ["motion.plan.step_length=0.07", "robot.mass=5",
                                  "strategies=[{name: pseudo_inverse, params: {moment_weight: 3}}]"])
    assert cfg.motion.plan.step_length == 0.07 and cfg.robot.mass == 5.0
    assert cfg.strategies[0].params == {"moment_weight": 3}
    assert raw["motion"]["plan"]["n_steps"] == 2  # untouched keys stay


@pytest.mark.parametrize("overrides, message", [
    (["motion.plan.n_step=3"], r"unknown key 'motion.plan.n_step'; did you mean 'n_steps'\?"),
    (["motion.dtt=0.01"], r"unknown key 'motion.dtt'; did you mean 'dt'\?"),
    (["contact.friction=0.5"], r"unknown key 'contact'; did you mean 'contacts'\?"),
    (["contacts.friction=-1"], r"contacts.friction: Input should be greater than 0 \(got -1\)"),
    (["motion.support_from=spring"], r"motion.support_from: Input should be 'timing' or 'springs'"),
    (["motion.plan.step_width=-0.1"], r"motion.plan.step_width: Input should be greater than 0 \(got -0.1\)"),
    (["motion.source=walker"], r"motion: Input tag 'walker'"),
    (["strategies=[{name: min_nrm}]"], r"unknown strategy 'min_nrm' \(did you mean 'min_norm'\?\); known strategies: .*zielinska_trojnacki"),
    (["strategies=[{name: pseudo_inverse, params: {weight: 1}}]"], r"no parameter 'weight'"),
    (["strategies=[{name: pseudo_inverse}, {name: pseudo_inverse}]"], r"distinct labels"),
    (["sweep={grid: {robot.mass: []}}"], r"grid key 'robot.mass' has no values"),
    (["sweep={grid: {robot.mass: [1, 2]}, executor: dask, address: 'tcp://10.1.2.3:8786'}"],
     r"sweep.address: Value error, 'tcp://10.1.2.3:8786' is not a loopback address"),
    (["robot.mass"], r"expected KEY=VALUE"),
    (["metrics.load_share=1.5"], r"metrics.load_share: Input should be less than 1 \(got 1.5\)"),
])
def test_bad_values_name_the_key(overrides, message):
    with pytest.raises(ConfigError, match=message):
        load_config(BASE, overrides)


def test_exponent_numbers_without_a_dot_are_numbers_in_files_and_overrides(tmp_path):
    """``5e-2`` is a float (YAML 1.2); YAML 1.1 reads it as text, which a strictly
    numeric field refused ("must be a number") while others coerced it."""
    path = tmp_path / "sci.yaml"
    path.write_text("name: t\nmotion:\n  source: generator\n  dt: 5e-3\n"
                    "  plan: {n_steps: 2, step_length: 6E-2}\n")
    cfg, _ = load_config(path, ["robot.mass=4e0"])
    assert cfg.motion.dt == 0.005 and cfg.motion.plan.step_length == 0.06 and cfg.robot.mass == 4.0
    with pytest.raises(ConfigError, match=r"contacts.friction: Input should be greater than 0 \(got -0.7\)"):
        load_config(path, ["contacts.friction=-7e-1"])
    cfg, _ = load_config(BASE, ["motion.plan.step_length=5e-2"])
    assert cfg.motion.plan.step_length == 0.05


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nmotion:\n  source: generator\n  plan: {n_steps: 2\n")
    with pytest.raises(ConfigError, match=r"broken.yaml:5:1: YAML syntax error"):
        load_config(path)


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(ConfigError, match=r"nowhere.yaml: no such configuration file"):
        load_config(tmp_path / "nowhere.yaml")


def test_overrides_do_not_modify_the_input():
    data = {"name": "t", "motion": {"source": "generator"}}
    apply_overrides(data, ["motion.dt=0.01"])
    assert data == {"name": "t", "motion": {"source": "generator"}}


DATA = {"name": "t", "data": {"dir": "."}}


def test_data_settings_are_built_once_and_lab_settings_returns_that_object(monkeypatch):
    from grfdist.human.recordings import settings as module
    built = []
    real = module.over_preset
    monkeypatch.setattr(module, "over_preset", lambda values: built.append(1) or real(values))
    cfg, _ = load_config(DATA, ["data.settings={marker_lead: auto, marker_cutoff: 12}"])
    assert len(built) == 1
    settings = cfg.data.lab_settings()
    assert settings is cfg.data.settings is cfg.data.lab_settings()
    assert isinstance(settings, module.LabSettings) and len(built) == 1
    assert (settings.marker_lead, settings.marker_cutoff) == ("auto", 12.0)
    assert settings.feet["L"].heel == "L_FCC"  # the default preset fills the rest


def test_data_settings_default_to_the_default_preset_and_survive_a_round_trip():
    import yaml
    from grfdist.experiment.config import config_yaml
    from grfdist.human.recordings.settings import LabSettings
    cfg, _ = load_config(DATA)
    assert cfg.data.settings == LabSettings() and cfg.data.settings.preset == "schreiber2019"
    cfg, _ = load_config(DATA, ["data.settings={frame: [y, -x, z], body_markers: {left: {mc2: null}}}"])
    assert load_config(cfg)[0].data.settings == cfg.data.settings
    again, _ = load_config(yaml.safe_load(config_yaml(cfg)))  # the resolved config of a run
    assert again.data.settings == cfg.data.settings
    assert again.data.settings.frame == ("y", "-x", "z")
    assert again.data.settings.body_markers["left"]["mc2"] is None


@pytest.mark.parametrize("overrides, message", [
    (["data.settings.preset=elsewhere"], r"data.settings.preset: Value error, not a shipped preset "
                                         r"\(presets: .*schreiber2019"),
    (["data.settings.marker_cutof=15"], r"unknown key 'data.settings.marker_cutof'; did you mean 'marker_cutoff'\?"),
    (["data.settings.feet=[L, R]"], r"data.settings.feet: Input should be a valid dictionary"),
    (["data.settings.marker_cutoff=abc"], r"data.settings.marker_cutoff: Input should be a valid number"),
    (["data.settings.max_marker_gap=abc"], r"data.settings.max_marker_gap: Input should be a valid number"),
    (["data.settings.pelvis_markers=L_IAS"], r"data.settings.pelvis_markers: Input should be a valid tuple"),
    (["data.settings.marker_lead=[0.01]"], r"data.settings.marker_lead: Value error, must be a finite time"),
    (["data.settings.feet.R.first_mt=R_FM1"], r"unknown key 'data.settings.feet.R.first_mt'; did you mean 'first_met'\?"),
])
def test_bad_data_settings_name_the_key(overrides, message):
    with pytest.raises(ConfigError, match=message) as caught:
        load_config(DATA, overrides)
    assert "\n" not in str(caught.value)
