"""The default comparison's friction and CoP summaries do not depend on the sampling interval."""

import pytest

import grfdist

INVARIANT = ("peak_mu", "mean_mu_double_support", "min_cop_margin")


def _summary(dt: float):
    result = grfdist.run_experiment(
        None, overrides=[f"motion.dt={dt}", "output.figures=false", "output.samples=false"],
        write=False)
    return result.summary.set_index("strategy")


@pytest.fixture(scope="module")
def summaries():
    return _summary(0.005), _summary(0.0025)


def test_every_two_foot_strategy_is_compared(summaries):
    from grfdist.registry import available_strategies, strategy_class
    two_feet = [n for n in available_strategies() if strategy_class(n).supports(2)]
    coarse, fine = summaries
    assert list(coarse.index) == list(fine.index) == two_feet


@pytest.mark.parametrize("column", INVARIANT)
def test_halving_dt_moves_a_summary_by_at_most_10_percent(summaries, column):
    coarse, fine = summaries
    assert (fine["samples"] > 1.9 * coarse["samples"]).all()  # the finer run really is finer
    off = {}
    for strategy in coarse.index:
        a, b = coarse.loc[strategy, column], fine.loc[strategy, column]
        if abs(b - a) > max(0.1 * abs(a), 0.005):
            off[strategy] = (a, b)
    assert not off, f"{column} at dt 5 ms vs 2.5 ms: {off}"


def test_light_contacts_are_counted_not_hidden(summaries):
    coarse, _ = summaries
    # the seed method's eq. (14a) and the smooth transition's decaying trailing foot both
    # leave contacts with a vanishing share; they are reported as light
    assert coarse.loc["zielinska_trojnacki", "light_contact_samples"] > 0
    assert coarse.loc["smooth_transition", "light_contact_samples"] > 0
    assert (coarse["mu_p99"] <= coarse["peak_mu"]).all()


def test_load_share_is_configurable_and_reported(tmp_path):
    result = grfdist.run_experiment(
        None, overrides=["metrics.load_share=0.1", "output.figures=false", "output.samples=false"],
        out_dir=tmp_path / "run")
    coarse = _summary(0.005)
    light = result.summary.set_index("strategy")["light_contact_samples"]
    assert (light >= coarse["light_contact_samples"]).all()
    assert light["zielinska_trojnacki"] > coarse.loc["zielinska_trojnacki", "light_contact_samples"]
    report = (tmp_path / "run" / "report.md").read_text()
    assert "at least 0.1 (`metrics.load_share`) of the sample's total normal force" in report
    units = (tmp_path / "run" / "summary.md").read_text().splitlines()[2]
    assert "over loaded contacts" in units and "supporting but not loaded" in units
