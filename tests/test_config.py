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
