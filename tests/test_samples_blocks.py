"""The long per-sample table built and written in blocks of samples equals the table made
in one shot from the whole run (same rows, same values), and a written run's
Result.samples reads it back."""

import dataclasses

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

import grfdist
from grfdist.metrics import contact_metrics
from grfdist.motion import SMALL_BIPED_PLAN, lipm_walk
from grfdist.experiment.tables import DEMAND_COLUMNS, sample_blocks, samples_table, write_samples

STRATEGIES = ("pseudo_inverse", "zielinska_trojnacki", "min_norm")


@pytest.fixture(scope="module")
def solved():
    gait = lipm_walk(dataclasses.replace(SMALL_BIPED_PLAN, n_steps=2), dt=0.01)
    problem = gait.to_problem(**gait.info["contact"])
    solutions = []
    for name in STRATEGIES:
        solution = grfdist.solve(problem, name)
        solution.strategy = name
        solutions.append(solution)
    return problem, solutions


def one_shot_table(problem, solutions):
    """The whole table at once: every strategy's metrics over the whole run, the demand
    repeated per contact, labels as categories of the values present."""
    n = problem.n_contacts
    demand = np.repeat(np.hstack([problem.force, problem.moment]), n, axis=0)
    frames = []
    for solution in solutions:
        frame = contact_metrics(problem, solution)
        frame.insert(2, "strategy", solution.strategy)
        for j, name in enumerate(DEMAND_COLUMNS):
            frame[name] = demand[:, j]
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True)
    for name in ("strategy", "contact", "status"):
        table[name] = table[name].astype("category")
    return table


def test_samples_table_equals_the_one_shot_table(solved):
    problem, solutions = solved
    pd.testing.assert_frame_equal(samples_table(problem, solutions), one_shot_table(problem, solutions))


def test_blocks_cover_every_row_once_in_order(solved):
    problem, solutions = solved
    blocks = list(sample_blocks(problem, solutions, block=37))
    assert len(blocks) == len(solutions) * -(-problem.n_samples // 37)
    assert sum(len(b) for b in blocks) == problem.n_samples * problem.n_contacts * len(solutions)
    first = blocks[0]
    assert first["sample"].iloc[0] == 0 and blocks[1]["sample"].iloc[0] == 37


def test_parquet_written_in_blocks_equals_the_one_shot_table(solved, tmp_path):
    problem, solutions = solved
    path = tmp_path / "samples.parquet"
    rows = write_samples(path, problem, solutions, block=37)
    expected = one_shot_table(problem, solutions)
    assert rows == len(expected)
    assert pq.ParquetFile(path).num_row_groups == len(solutions) * -(-problem.n_samples // 37)
    written = pd.read_parquet(path)
    # the categories of a streamed file are fixed in advance (every status), the values match
    pd.testing.assert_frame_equal(written, expected, check_categorical=False)
    for name in ("strategy", "contact"):
        assert list(written[name].cat.categories) == list(expected[name].cat.categories)
    expected.to_parquet(tmp_path / "one_shot.parquet", index=False)
    pd.testing.assert_frame_equal(written, pd.read_parquet(tmp_path / "one_shot.parquet"),
                                  check_categorical=False)


def test_a_written_run_reads_its_samples_back(tmp_path):
    config = {"name": "small", "motion": {"source": "generator", "dt": 0.01, "plan": {"n_steps": 2}},
              "strategies": [{"name": "pseudo_inverse"}, {"name": "min_norm"}],
              "output": {"figures": False}}
    kept = grfdist.run_experiment(config, write=False)
    written = grfdist.run_experiment(config, out_dir=tmp_path / "run")
    assert isinstance(kept.samples, pd.DataFrame) and kept.samples_file is None
    assert written.samples_file == tmp_path / "run" / "samples.parquet"
    pd.testing.assert_frame_equal(written.samples, kept.samples, check_categorical=False)


def test_a_written_run_never_builds_the_whole_table(tmp_path, monkeypatch):
    from grfdist.experiment import single

    def whole_table(*args, **kwargs):
        raise AssertionError("a written run built the whole samples table in memory")

    monkeypatch.setattr(single, "samples_table", whole_table)
    config = {"name": "small", "motion": {"source": "generator", "dt": 0.01, "plan": {"n_steps": 2}},
              "strategies": [{"name": "pseudo_inverse"}], "output": {"figures": False}}
    result = grfdist.run_experiment(config, out_dir=tmp_path / "run")
    assert pq.ParquetFile(result.samples_file).metadata.num_rows == result.problem.n_samples * 2


def test_the_memory_estimate_counts_the_table_only_when_a_run_holds_it():
    from grfdist.experiment.config import load_config
    from grfdist.experiment.guards import estimate_memory
    cfg, _ = load_config("configs/default.yaml", [])
    held, streamed = estimate_memory(cfg, table_in_memory=True), estimate_memory(cfg, table_in_memory=False)
    assert held[0] == streamed[0] == 1721 and streamed[1] < held[1]
    unwritten, _ = load_config("configs/default.yaml", ["output.samples=false"])
    assert estimate_memory(unwritten)[1] == streamed[1]
