"""The solve loop every run shares (grfdist.comparison) and the pooling of summaries over
several problems (grfdist.metrics.combine_summaries)."""

import numpy as np
import pandas as pd
import pytest

import grfdist
from grfdist.comparison import StrategyEntry, entry_label, solve_each, strategy_entries
from grfdist.demo_problems import double_support_transfer
from grfdist.metrics import COMBINE_RULES, SUMMARY_COLUMNS, combine_summaries, summary_table


class _Exits(grfdist.Strategy):
    """A plug-in that ends the interpreter from inside its solve."""
    name = "_exits_in_solve"
    summary = "raises SystemExit"

    def _solve(self, problem):
        raise SystemExit(0)


def test_entries_keep_labels_and_default_to_the_parameters():
    entries = strategy_entries(["min_norm", ("rocker_lever", {"phase_weight": 0.3}),
                                ("rocker_lever", {}, "plain")])
    assert [e.label for e in entries] == ["min_norm", "rocker_lever(phase_weight=0.3)", "plain"]
    assert entry_label("x", {"b": 1, "a": 2}) == "x(a=2, b=1)"
    assert [e.name for e in strategy_entries("all")] == grfdist.available_strategies()
    with pytest.raises(TypeError, match="'all' or a list"):
        strategy_entries("min_norm")


def test_a_failure_or_a_plug_ins_system_exit_is_isolated_and_labels_are_kept(monkeypatch):
    from grfdist import registry
    monkeypatch.setitem(registry._REGISTRY, _Exits.name, _Exits)  # gone after the test
    problem = double_support_transfer(11)
    solved = solve_each(problem, [StrategyEntry("exits", "_exits_in_solve", {}),
                                  StrategyEntry("a", "pseudo_inverse", {}),
                                  StrategyEntry("bad", "rocker_lever", {"phase_weight": 2.0})])
    assert [s.strategy for s in solved.solutions] == ["a"]
    assert solved.failed["exits"].startswith("SystemExit")
    assert "phase_weight" in solved.failed["bad"] and "\n" not in solved.failed["bad"]
    np.testing.assert_array_equal(solved.solutions[0].forces,
                                  grfdist.solve(problem, "pseudo_inverse").forces)


def test_every_summary_column_has_a_pooling_rule():
    assert set(COMBINE_RULES) == set(SUMMARY_COLUMNS) - {"strategy"}


def test_pooling_two_problems_counts_weights_and_takes_extremes():
    problems = [double_support_transfer(11), double_support_transfer(31)]
    rows = pd.concat([summary_table(p, [grfdist.solve(p, "min_norm")]) for p in problems],
                     ignore_index=True)
    pooled = combine_summaries(rows).iloc[0]
    assert pooled["samples"] == 42
    assert pooled["peak_mu"] == rows["peak_mu"].max()
    assert pooled["min_cop_margin"] == rows["min_cop_margin"].min()
    admissible = (rows["admissible_fraction"] * rows["samples"]).sum() / 42
    assert pooled["admissible_fraction"] == pytest.approx(admissible, rel=1e-12)
    # a statistic over an empty set (NaN) is left out, not propagated
    rows.loc[0, "peak_mu"] = np.nan
    assert combine_summaries(rows).iloc[0]["peak_mu"] == rows.loc[1, "peak_mu"]
