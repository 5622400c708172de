"""Motion sources are open: a class registered here (or published as an entry point)
becomes a ``motion`` section of experiment configs, with the usual config errors."""

import os
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Literal

import numpy as np
import pytest
from pydantic import Field

import grfdist
from grfdist.experiment import sources
from grfdist.experiment.config import load_config
from grfdist.experiment.loading import ConfigError
from grfdist.experiment.sources import MotionSource, register_motion_source

G = 9.81
SRC = Path(grfdist.__file__).resolve().parents[1]


@register_motion_source
class StandStill(MotionSource):
    """Two samples of quiet standing on two soles ``stance`` apart, the CoM above their
    midpoint accelerating sideways by ``sway`` (m/s^2)."""

    source: Literal["stand_still"]
    stance: float = Field(0.2, gt=0, description="m, between the sole centres")
    sway: float = 0.0

    def build(self, robot, contacts):
        half = self.stance / 2
        feet = [[[0.0, half, 0.0], [0.0, -half, 0.0]]] * 2
        return grfdist.Problem.from_arrays(
            mass=robot.mass, com=[[0.0, 0.0, robot.com_height]] * 2,
            com_acc=[[0.0, self.sway, 0.0]] * 2, contact_positions=feet,
            support=[[True, True]] * 2, half_length=contacts.half_length,
            half_width=contacts.half_width, friction=contacts.friction)


CONFIG = {"name": "still", "motion": {"source": "stand_still", "sway": 0.5},
          "robot": {"mass": 10.0, "com_height": 0.5},
          "strategies": [{"name": "pseudo_inverse"}, {"name": "min_norm"}]}


def test_a_registered_source_runs_through_run_experiment():
    result = grfdist.run_experiment(CONFIG, write=False)
    assert result.problem.n_samples == 2 and result.problem.n_contacts == 2
    # F = m (c'' - g) with c'' = (0, 0.5, 0) m/s^2 and m = 10 kg (from the config's robot)
    np.testing.assert_allclose(result.problem.force, [[0.0, 5.0, 10.0 * G]] * 2, atol=1e-12)
    assert list(result.summary["strategy"]) == ["pseudo_inverse", "min_norm"]
    for solution in result.solutions:
        residual = grfdist.equilibrium_residual(result.problem, solution)
        assert np.abs(residual).max() <= 1e-9 * 10.0 * G
        # the push towards +y loads the -y sole more (ZMP at y = -h c''_y / g < 0)
        assert (solution.forces[:, 1, 2] > solution.forces[:, 0, 2]).all()


def test_config_errors_of_a_registered_source_name_the_key():
    base = {"name": "t", "motion": {"source": "stand_still"}}
    with pytest.raises(ConfigError, match=r"unknown key 'motion.stanse'; did you mean 'stance'\? "
                                          r"\(valid keys here: source, stance, sway\)"):
        load_config(base, ["motion.stanse=0.3"])
    with pytest.raises(ConfigError, match=r"motion.stance: Input should be greater than 0 \(got -1\)"):
        load_config(base, ["motion.stance=-1"])
    with pytest.raises(ConfigError, match=r"motion: Input tag 'walker' .* expected tags: "
                                          r"'generator', 'multibody', 'quadruped', .*'stand_still'"):
        load_config(base, ["motion.source=walker"])


def test_registration_checks_the_class():
    with pytest.raises(ValueError, match=r"'stand_still' is already taken by .*StandStill"):
        @register_motion_source
        class Impostor(MotionSource):
            source: Literal["stand_still"]

            def build(self, robot, contacts):
                raise NotImplementedError

    with pytest.raises(TypeError, match=r"needs a field source: Literal\['<name>'\]"):
        @register_motion_source
        class Untagged(MotionSource):
            source: str

    assert register_motion_source(StandStill) is StandStill  # registering twice is harmless
    assert sources.motion_sources()["stand_still"] is StandStill


PLUGIN = """
from typing import Literal
import grfdist
from grfdist.experiment import MotionSource

class Hop(MotionSource):
    source: Literal["hop_in_place"]
    height: float = 0.1

    def build(self, robot, contacts):
        return grfdist.Problem.from_arrays(
            mass=robot.mass, com=[[0, 0, robot.com_height]] * 2, com_acc=[[0, 0, 0]] * 2,
            contact_positions=[[[0, 0.1, 0], [0, -0.1, 0]]] * 2, support=[[True, True]] * 2,
            half_length=contacts.half_length, half_width=contacts.half_width,
            friction=contacts.friction)
"""


def test_published_sources_join_the_config(tmp_path):
    """A distribution on the path publishing a source under the entry-point group: a
    fresh interpreter knows it from the first config on."""
    (tmp_path / "hop_motion.py").write_text(PLUGIN)
    info = tmp_path / "hop_motion-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: hop-motion\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{sources.ENTRY_POINT_GROUP}]\nhop = hop_motion:Hop\n")
    script = ("import grfdist\n"
              "r = grfdist.run_experiment({'name': 'h', 'motion': {'source': 'hop_in_place'},"
              " 'strategies': [{'name': 'pseudo_inverse'}]}, write=False)\n"
              "print(type(r.config.motion).__module__, r.problem.n_samples)\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(SRC)]))
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["hop_motion", "2"]


def test_a_broken_plug_in_is_skipped_with_a_warning(monkeypatch):
    point = metadata.EntryPoint("broken", "no_such_module_here:Thing", sources.ENTRY_POINT_GROUP)
    monkeypatch.setattr(sources.metadata, "entry_points", lambda group: [point])
    before = sources.motion_sources()
    with pytest.warns(UserWarning, match=r"could not load motion source plug-in 'broken'"):
        sources.load_motion_source_plugins()
    assert sources.motion_sources() == before
