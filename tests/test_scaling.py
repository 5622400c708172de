"""The scaling measurements behind experiments/bench_scale.py (what they compute, not
how fast anything is)."""

import numpy as np
import pandas as pd
import pytest

from grfdist.studies.scaling import growth, motion_scaling, steps_for, sweep_throughput


def test_steps_for_hits_the_sample_count_within_one_step():
    table = motion_scaling([4000, 9000], repeats=1)
    per_step = 0.8 / 0.005  # samples in one step of the default plan
    assert (abs(table["samples"] - [4000, 9000]) <= per_step / 2 + 1).all()
    assert list(table["n_steps"]) == [steps_for(4000), steps_for(9000)]


def test_growth_between_the_rows_nearest_1e5_and_4e5():
    table = pd.DataFrame({"samples": [99961, 199961, 399961], "wall_s": [10.0, 17.0, 30.0]})
    assert growth(table, ["wall_s"]) == {"wall_s": 3.0}
    assert growth(table.iloc[:2], ["wall_s"]) == {}


def test_sweep_throughput_runs_both_ways():
    table = sweep_throughput(points=4, jobs=2, n_steps=1)
    assert list(table["points"]) == [4, 4]
    serial, swept = table["wall_s"]
    assert table["ratio_to_in_process_per_worker"].iloc[1] == swept / (serial / 2)


def test_sweep_throughput_times_the_same_sweep_on_a_local_dask_cluster():
    pytest.importorskip("distributed")
    table = sweep_throughput(points=4, jobs=2, n_steps=1, dask=True)
    assert list(table["runner"]) == ["in process, one by one", "sweep, 2 pool workers",
                                     "sweep, dask, 2 workers"]
    assert table["wall_s"].gt(0).all() and np.isnan(table["ratio_to_in_process_per_worker"].iloc[0])
    serial, dask_wall = table["wall_s"].iloc[0], table["wall_s"].iloc[2]
    assert table["ratio_to_in_process_per_worker"].iloc[2] == pytest.approx(dask_wall / (serial / 2))
