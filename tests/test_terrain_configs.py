"""The shipped terrain configs run end to end: every strategy solves them in equilibrium,
and the report says which flat-ground rules marked samples and why."""

from pathlib import Path

import numpy as np
import pytest

import grfdist

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


#: CI-sized: fewer samples (min_friction's bisection on tilted soles costs ~14 ms a sample)
SMALL = {"slope_walk": ["motion.plan.n_steps=2", "motion.dt=0.02"],
         "stairs_walk": ["motion.plan.n_steps=2", "motion.dt=0.02"],
         "hand_on_wall": ["motion.dt=0.05"]}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("terrain")
    return {name: grfdist.run_experiment(str(CONFIGS / f"{name}.yaml"), out_dir=out / name,
                                         overrides=["output.figures=false", *extra])
            for name, extra in SMALL.items()}


@pytest.mark.parametrize("name", list(SMALL))
def test_terrain_config_runs_in_equilibrium(name, runs):
    result = runs[name]
    summary = result.summary
    assert (summary["status"] == "solved").all()
    weight = result.problem.weight
    assert (summary["max_force_residual"] < 1e-9 * weight).all()
    assert (summary["max_moment_residual"] < 1e-9 * weight).all()
    assert (summary["unbalanced_samples"] == 0).all()


def test_slope_report_names_the_flat_rules_it_marked(runs):
    result = runs["slope_walk"]
    report = (result.out_dir / "report.md").read_text()
    section = report.split("## Contact frames", 1)[1].split("\n## ", 1)[0]
    for rule in ("zielinska_trojnacki", "kajita_ratio", "smooth_transition", "rocker_lever"):
        assert f"`{rule}`" in section and "tilted supporting sole" in section
        solution = next(s for s in result.solutions if s.strategy == rule)
        double = result.problem.n_support >= 2
        assert (solution.status[double] == grfdist.Status.FALLBACK).all()
    for qp in ("min_norm", "min_friction", "cop_in_foot"):
        assert f"`{qp}`" not in section


def test_the_hand_carries_load_in_the_wall_sweep(runs):
    result = runs["hand_on_wall"]
    assert result.problem.n_contacts == 3
    solution = next(s for s in result.solutions if s.strategy == "min_norm")
    assert (solution.status == grfdist.Status.OK).all()
    hand = list(result.problem.names).index("hand")
    normal = result.problem.contact_normals[:, hand]
    push = np.einsum("ti,ti->t", solution.forces[:, hand], normal)
    assert push.max() > 1.0  # the hand carries load where the CoM is past the feet
