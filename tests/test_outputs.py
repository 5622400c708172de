"""Run outputs: the long samples table, Markdown tables, figures, atomic folders."""

import numpy as np
import pandas as pd
import pytest

import grfdist
from grfdist.demo_problems import double_support_transfer
from grfdist.experiment.figures import write_figures
from grfdist.experiment.output import OutputError, atomic_folder, write_manifest
from grfdist.experiment.tables import markdown_table, samples_table


@pytest.fixture(scope="module")
def solved():
    problem = double_support_transfer(31)
    return problem, [grfdist.solve(problem, n) for n in ("pseudo_inverse", "zielinska_trojnacki")]


def test_samples_table_lets_anyone_recompute_the_residual(solved):
    problem, solutions = solved
    table = samples_table(problem, solutions)
    assert len(table) == problem.n_samples * problem.n_contacts * len(solutions)
    for name, group in table.groupby("strategy", observed=True):
        per_sample = group.groupby("sample")
        f = per_sample[["fx", "fy", "fz"]].sum().to_numpy()
        demand = per_sample[["demand_fx", "demand_fy", "demand_fz"]].first().to_numpy()
        mz = (group["px"] * group["fy"] - group["py"] * group["fx"] + group["tau_z"]).groupby(group["sample"]).sum()
        assert np.abs(f - demand).max() < 1e-9
        assert np.abs(mz.to_numpy() - per_sample["demand_mz"].first().to_numpy()).max() < 1e-9
    for column in ("time", "strategy", "contact", "support", "mu", "status"):
        assert column in table


def test_markdown_table_has_header_units_and_rows():
    frame = pd.DataFrame({"strategy": ["a|b", "c"], "peak_mu": [0.25, float("nan")], "n": [3, 4]})
    text = markdown_table(frame, {"peak_mu": "-"}).splitlines()
    assert text[0] == "| strategy | peak_mu | n |"
    assert text[2] == "|  | *-* |  |"
    assert text[3] == "| a\\|b | 0.25 | 3 |"
    assert text[4] == "| c | n/a | 4 |"


def test_figures_are_written(solved, tmp_path):
    problem, solutions = solved
    paths = write_figures(problem, solutions, tmp_path / "figures")
    assert [p.name for p in paths] == ["normal_forces.png", "friction_demand.png", "cop_traces.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000


def test_atomic_folder_replaces_its_own_result_and_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "run"
    with atomic_folder(target) as staging:
        (staging / "summary.csv").write_text("first\n")
        write_manifest(staging, "run", {"experiment": "t"})
    assert (target / "summary.csv").read_text() == "first\n"
    with pytest.raises(RuntimeError):
        with atomic_folder(target) as staging:
            (staging / "summary.csv").write_text("half")
            raise RuntimeError("interrupted")
    assert (target / "summary.csv").read_text() == "first\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    with atomic_folder(target) as staging:
        (staging / "other.csv").write_text("second\n")
        write_manifest(staging, "run", {"experiment": "t"})
    assert sorted(p.name for p in target.iterdir()) == ["manifest.json", "other.csv"]


def test_atomic_folder_refuses_folders_it_did_not_write(tmp_path):
    foreign = tmp_path / "thesis"
    foreign.mkdir()
    (foreign / "t.txt").write_text("thesis")
    with pytest.raises(OutputError, match="not a grfdist result"):
        with atomic_folder(foreign):
            pass
    assert (foreign / "t.txt").read_text() == "thesis"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["thesis"]
