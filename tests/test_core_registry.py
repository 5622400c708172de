"""The strategy registry: names, parameters, errors, third-party entry points."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import grfdist
from grfdist import Status, StrategyError


def test_built_in_strategies_are_listed():
    names = grfdist.available_strategies()
    assert {"zielinska_trojnacki", "pseudo_inverse"} <= set(names)
    assert names == sorted(names)


def test_unknown_name_lists_the_known_ones():
    with pytest.raises(StrategyError, match="did you mean 'pseudo_inverse'.*known strategies: .*zielinska_trojnacki"):
        grfdist.get_strategy("pseudo_invers")


def test_unknown_parameter_lists_the_parameters():
    with pytest.raises(StrategyError, match="no parameter 'weight'.*force_weight=1.0, moment_weight=100.0"):
        grfdist.get_strategy("pseudo_inverse", weight=2)


def test_parameters_reach_the_strategy_and_the_solution():
    from grfdist.demo_problems import double_support_transfer
    sol = grfdist.solve(double_support_transfer(11), "pseudo_inverse", moment_weight=5.0)
    assert sol.params == {"force_weight": 1.0, "moment_weight": 5.0}
    assert sol.strategy == "pseudo_inverse"


def test_a_strategy_that_loads_a_swing_foot_is_caught():
    class Leaky(grfdist.Strategy):
        name = "leaky_test_only"

        def _solve(self, problem):
            f = np.ones(problem.contact_positions.shape)
            return grfdist.SolvedArrays(f, np.array(problem.contact_positions), 0 * f,
                                        np.zeros(problem.n_samples, np.int8))

    problem = grfdist.Problem.from_arrays(
        mass=10, com=[[0, 0, 0.3]] * 2, com_acc=[[0, 0, 0]] * 2,
        contact_positions=[[[0, 0.1, 0], [0, -0.1, 0]]] * 2, support=[[True, True], [True, False]],
        half_length=0.05, half_width=0.03, friction=0.6)
    with pytest.raises(StrategyError, match="swing contact at sample 1"):
        Leaky().solve(problem)


def test_duplicate_names_are_refused():
    class Clash(grfdist.Strategy):
        name = "pseudo_inverse"

        def _solve(self, problem):
            raise AssertionError

    with pytest.raises(StrategyError, match="already taken"):
        grfdist.register(Clash)


def test_third_party_strategy_through_a_real_entry_point(tmp_path):
    """A package installed on the path with a grfdist.strategies entry point is found
    by importlib.metadata and registered, in a fresh interpreter."""
    (tmp_path / "halfhalf_plugin.py").write_text(textwrap.dedent('''
        import numpy as np
        import grfdist

        class HalfHalf(grfdist.Strategy):
            name = "half_half"
            summary = "equal split at the sole centres (plug-in example)"

            def _solve(self, problem):
                n = problem.n_support[:, None, None]
                f = np.where(problem.support[..., None], problem.force[:, None] / n, 0.0)
                return grfdist.SolvedArrays(f, np.array(problem.contact_positions), 0 * f,
                                            np.zeros(problem.n_samples, np.int8))
        '''))
    info = tmp_path / "halfhalf_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: halfhalf-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[grfdist.strategies]\nhalf_half = halfhalf_plugin:HalfHalf\n")
    script = ("import grfdist; from grfdist.demo_problems import double_support_transfer as d;"
              "print(grfdist.available_strategies());"
              "s = grfdist.solve(d(5), 'half_half'); print(s.forces[0, 0, 2] == s.forces[0, 1, 2])")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env={"PYTHONPATH": str(tmp_path), "PATH": ""}, check=True)
    names_line, equal_line = out.stdout.strip().splitlines()
    assert "'half_half'" in names_line and "'zielinska_trojnacki'" in names_line
    assert equal_line == "True"


def test_status_counts_name_every_status():
    from grfdist.demo_problems import double_support_transfer
    sol = grfdist.solve(double_support_transfer(), "zielinska_trojnacki")
    counts = sol.status_counts()
    assert set(counts) == {s.name.lower() for s in Status}
    assert sum(counts.values()) == sol.n_samples
    assert counts["singular"] >= 1  # the phase starts and ends with a vanishing share
