"""The plug-in registry (grfdist.plugins.Registry) and the three registries built on it:
strategies, solver backends (entry-point group grfdist.solvers) and motion sources."""

import sys
import types
import warnings
from importlib import metadata

import numpy as np
import pytest

import grfdist
from grfdist import ProblemError, StrategyError
from grfdist.errors import GrfdistError
from grfdist.plugins import Registry, RegistryError
from grfdist.qp import backends


class Thing:
    pass


class Other:
    pass


def _fruit() -> Registry:
    fruit = Registry("fruit", error=KeyError)
    for name in ("apple", "banana", "cherry"):
        fruit.register(name, Thing)
    return fruit


def test_an_unknown_name_lists_the_known_ones_and_the_closest():
    with pytest.raises(KeyError, match=r"unknown fruit 'banan' \(did you mean 'banana'\?\); "
                                       r"known fruits: apple, banana, cherry"):
        _fruit().lookup("banan")
    with pytest.raises(KeyError) as info:  # nothing close: no guess
        _fruit().lookup("zucchini")
    assert "did you mean" not in str(info.value)
    with pytest.raises(KeyError, match=r"a fruit name must be a string, got int 3; known fruits: apple"):
        _fruit().lookup(3)


def test_the_default_error_is_a_grfdist_error_and_a_value_error():
    registry = Registry("strategy")
    with pytest.raises(RegistryError, match=r"unknown strategy 'x'; known strategies: none"):
        registry.lookup("x")
    assert issubclass(RegistryError, GrfdistError) and issubclass(RegistryError, ValueError)


def test_a_taken_name_is_refused_the_same_object_twice_is_not():
    fruit = _fruit()
    assert fruit.register("apple", Thing) is Thing
    with pytest.raises(KeyError, match=r"fruit name 'apple' is already taken by .*test_plugins\.Thing"):
        fruit.register("apple", Other)
    assert fruit.lookup("apple") is Thing
    strict = Registry("fruit", error=KeyError, duplicate_error=StrategyError)
    strict.register("apple", Thing)
    with pytest.raises(StrategyError, match="already taken"):
        strict.register("apple", Other)


def test_an_alias_resolves_and_warns_once():
    fruit = _fruit()
    fruit.alias("aple", "apple")
    with pytest.warns(FutureWarning, match=r"fruit name 'aple' is deprecated, use 'apple'") as caught:
        assert fruit.lookup("aple") is Thing
    assert caught[0].filename == __file__  # attributed to the caller
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert fruit.lookup("aple") is Thing
        assert fruit.get("aple") is Thing
    assert fruit.names() == ["apple", "banana", "cherry"]  # aliases are not listed


def test_unusable_entries_are_neither_listed_nor_found():
    table = {}
    solver = Registry("solver", error=KeyError, usable=lambda obj: obj is Thing, missing="unknown or uninstalled",
                      listed="installed", entries=lambda: table)
    solver.register("here", Thing)
    solver.register("absent", Other)
    assert table == {"here": Thing, "absent": Other}
    assert solver.names() == ["here", "absent"] and solver.names(usable_only=True) == ["here"]
    with pytest.raises(KeyError, match=r"unknown or uninstalled solver 'absent'; installed solvers: here"):
        solver.lookup("absent")


def _entry_points(monkeypatch, group, *points):
    """Make importlib.metadata report ``points`` (name, value) under ``group``."""
    eps = [metadata.EntryPoint(name, value, group) for name, value in points]
    real = metadata.entry_points
    monkeypatch.setattr(metadata, "entry_points",
                        lambda **kw: eps if kw.get("group") == group else real(**kw))


@pytest.fixture
def plugin_module(monkeypatch):
    """A module ``fake_grfdist_plugin`` importable by entry points."""
    module = types.ModuleType("fake_grfdist_plugin")
    monkeypatch.setitem(sys.modules, module.__name__, module)
    return module


def test_entry_points_load_on_first_use_broken_plug_ins_warn(monkeypatch, plugin_module):
    plugin_module.Fig = Thing
    _entry_points(monkeypatch, "fruit.plugins", ("fig", "fake_grfdist_plugin:Fig"),
                  ("broken", "fake_grfdist_plugin:Missing"))
    loaded = []
    fruit = Registry("fruit", group="fruit.plugins", error=KeyError,
                     on_load=lambda obj: (loaded.append(obj), fruit.register("fig", obj)))
    assert loaded == []  # nothing read before the first use
    with pytest.warns(UserWarning, match=r"could not load fruit plug-in 'broken' \(fake_grfdist_plugin:Missing\)"):
        assert fruit.lookup("fig") is Thing
    fruit.lookup("fig")
    assert loaded == [Thing]  # once


def test_a_plug_in_taking_a_built_in_name_is_the_one_refused(monkeypatch, plugin_module):
    plugin_module.Impostor = Other
    _entry_points(monkeypatch, "fruit.plugins", ("impostor", "fake_grfdist_plugin:Impostor"),
                  ("own", "grfdist.plugins:Registry"))  # listed after the plug-in
    fruit = Registry("fruit", group="fruit.plugins", error=KeyError,
                     on_load=lambda obj: fruit.register("apple", obj))
    with pytest.warns(UserWarning, match=r"plug-in 'impostor'.*'apple' is already taken by grfdist"):
        assert fruit.lookup("apple") is Registry


def test_a_broken_built_in_plug_in_raises(monkeypatch):
    _entry_points(monkeypatch, "fruit.plugins", ("gone", "grfdist.no_such_module:Thing"))
    fruit = Registry("fruit", group="fruit.plugins")
    with pytest.raises(ModuleNotFoundError):
        fruit.names()


@pytest.fixture
def solver_table(monkeypatch):
    """The backend table restored after the test, its plug-ins not yet loaded."""
    monkeypatch.setattr(backends, "BACKENDS", dict(backends.BACKENDS))
    monkeypatch.setattr(backends.SOLVERS, "loaded", False)


def _row(name):
    return backends.SolverBackend(name, "raw", installed=lambda: True,
                                  session=backends.DenseSession)


def test_a_solver_published_under_grfdist_solvers_is_found(monkeypatch, solver_table, plugin_module):
    plugin_module.ROW = _row("fake-direct")
    _entry_points(monkeypatch, backends.ENTRY_POINT_GROUP, ("fake-direct", "fake_grfdist_plugin:ROW"))
    assert backends.ENTRY_POINT_GROUP == "grfdist.solvers"
    assert "fake-direct" in backends.installed_solvers()
    assert backends.resolve_solver("fake-direct").row is plugin_module.ROW
    assert grfdist.get_strategy("min_norm", solver="fake-direct")._backend.row is plugin_module.ROW


def test_a_solver_module_registers_its_rows_on_import(monkeypatch, solver_table, tmp_path):
    (tmp_path / "fake_grfdist_solvers.py").write_text(
        "from grfdist.qp import backends\n"
        "backends.register_backend(backends.SolverBackend('fake-a', 'raw', lambda: True, "
        "backends.DenseSession))\n"
        "NOT_A_ROW = 'text'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "fake_grfdist_solvers", raising=False)
    _entry_points(monkeypatch, backends.ENTRY_POINT_GROUP, ("fake", "fake_grfdist_solvers"),
                  ("odd", "fake_grfdist_solvers:NOT_A_ROW"))
    assert "fake-a" not in backends.BACKENDS  # not imported before the first use
    with pytest.warns(UserWarning, match=r"solver plug-in 'odd'.*must name a SolverBackend or a module"):
        assert backends.resolve_solver("fake-a").label == "fake-a"
    assert "fake_grfdist_solvers" in sys.modules


def test_an_unknown_solver_gets_a_guess():
    with pytest.raises(backends.UnknownSolverError, match=r"'daqpp' \(did you mean 'daqp'\?\); installed solvers: "):
        backends.resolve_solver("daqpp")


def test_a_bad_backend_row_is_refused():
    with pytest.raises(ValueError, match="kind must be one of"):
        backends.SolverBackend("odd", "sparse", lambda: True, backends.DenseSession)
    with pytest.raises(StrategyError, match="installed must be callable"):
        backends.SolverBackend("odd", "raw", True, backends.DenseSession)
    with pytest.raises(StrategyError, match="name must be a non-empty string"):
        backends.SolverBackend("", "raw", lambda: True, backends.DenseSession)
    with pytest.raises(TypeError, match="only SolverBackend rows"):
        backends.register_backend("daqp")
    row = backends.SolverBackend("quadprog-direct", kind="raw", installed=backends.importable("quadprog"),
                                 session=backends.DenseSession)
    assert row.name == "quadprog-direct" and row.solver == "quadprog-direct"


def test_a_taken_motion_source_tag_is_a_config_error():
    from grfdist.experiment import sources
    from grfdist.experiment.loading import ConfigError
    from typing import Literal

    class Again(sources.MotionSource):
        source: Literal["generator"]

        def build(self, robot, contacts):
            raise NotImplementedError

    with pytest.raises(ConfigError, match=r"motion source name 'generator' is already taken by "
                                          r".*GeneratorMotion"):
        sources.register_motion_source(Again)
    assert sources.SOURCES.lookup("generator") is sources.GeneratorMotion
    with pytest.raises(ConfigError, match=r"unknown motion source 'genertor' \(did you mean 'generator'\?\)"):
        sources.SOURCES.lookup("genertor")


@pytest.mark.parametrize("passed", [{"mass": 60.0}, None, np.zeros((3, 3))])
def test_strategy_solve_of_something_else_than_a_problem_is_a_problem_error(passed):
    strategy = grfdist.get_strategy("pseudo_inverse")
    with pytest.raises(ProblemError, match=rf"PseudoInverse.solve\(\) needs a grfdist Problem .*"
                                           rf"got {type(passed).__name__}"):
        strategy.solve(passed)
