"""The benchmark tables behind experiments/bench_strategies.py (small sizes; the timings
themselves are not checked, only what the tables say about the solutions)."""

from grfdist.demo_problems import perturbed_transfers, random_double_support, repeated_trot
from grfdist.studies.benchmark import fast_path_table, fast_path_variants, strategy_table
from grfdist.qp import installed_solvers


def test_strategy_table_has_a_row_per_backend_and_tiny_residuals():
    problem = perturbed_transfers(60)
    table = strategy_table(problem, 1, strategies=["pseudo_inverse", "min_norm"], slow_samples=12,
                           cvxpy_samples=6)
    assert list(table["strategy"]).count("min_norm") == len(installed_solvers())
    assert table.loc[table.strategy == "pseudo_inverse", "backend"].tolist() == ["closed form"]
    assert (table["max_force_residual_mg"] < 1e-9).all() and (table["max_moment_residual_mg_m"] < 1e-9).all()
    cvxpy = table[table.backend.str.startswith("cvxpy:")]
    assert (cvxpy["samples"] == 6).all()


def test_fast_path_table_compares_batched_with_daqp():
    trajectories = {"walk": (2, perturbed_transfers), "random": (2, random_double_support),
                    "trot": (4, repeated_trot)}
    table = fast_path_table(trajectories, [80], 1, strategies=("min_norm", "cop_in_foot"))
    # cop_in_foot takes at most two feet: no trot row for it; its soft mode has rows of its own
    soft = "cop_in_foot(net_wrench_weight=10000)"
    assert sorted(zip(table.strategy, table.trajectory)) == [
        ("cop_in_foot", "random"), ("cop_in_foot", "walk"), (soft, "random"), (soft, "walk"),
        ("min_norm", "random"), ("min_norm", "trot"), ("min_norm", "walk")]
    assert (table["statuses"] == "equal").all()
    assert (table["max dev"] < 1e-8).all()


def test_fast_path_variants_label_the_parameters():
    variants = fast_path_variants(("min_norm", "cop_in_foot"))
    assert variants == [("min_norm", "min_norm", {}), ("cop_in_foot", "cop_in_foot", {}),
                        ("cop_in_foot(net_wrench_weight=10000)", "cop_in_foot",
                         {"net_wrench_weight": 1e4})]
