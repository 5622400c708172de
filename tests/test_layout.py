"""The package's layout: no import cycle anywhere in src/ (module-level and
function-level imports alike), the experiment layer above the core, no runtime module
importing the study code (:mod:`grfdist.studies`), no module over 400 lines and no
function over 80, the renamed seed strategy with its old name as an alias, the default
experiment as package data, and every exception class of the package derived from
:class:`grfdist.GrfdistError`."""

import ast
import importlib
import inspect
import pkgutil
import textwrap
import types
import warnings
from pathlib import Path

import pytest

import grfdist

SRC = Path(grfdist.__file__).resolve().parent
PACKAGE = "grfdist"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in SRC.rglob("*.py")}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """grfdist modules that ``name`` imports anywhere in its body (in functions too);
    ``from X import y`` counts as importing ``X.y`` when that is a module, else ``X``."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [f"{module}.{a.name}" if f"{module}.{a.name}" in known else module
                       for a in node.names]
        else:
            continue
        found |= {t for t in targets if t in known and t != name}
    return found


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    known = set(modules)
    return {name: _imports(name, path, known) for name, path in modules.items()}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_graph_walker_sees_cycles():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]


def test_the_graph_walker_reads_relative_and_lazy_imports():
    graph = _graph()
    # relative, module-level: ``from ..problem import Problem`` in a strategy
    assert "grfdist.problem" in graph["grfdist.strategies.pseudo_inverse"]
    # function-level import of a submodule through its package: ``from . import experiment``
    assert "grfdist.experiment" in graph["grfdist"]


def test_no_import_cycle_in_src():
    assert _cycles(_graph()) == []


def _is_study(module: str) -> bool:
    return module == "grfdist.studies" or module.startswith("grfdist.studies.")


def test_the_core_does_not_import_the_experiment_layer():
    graph = _graph()
    below = [m for m in graph if m != PACKAGE and not m.startswith("grfdist.experiment")
             and m != "grfdist.cli" and m != "grfdist.__main__" and not _is_study(m)]
    offenders = {m: sorted(d for d in graph[m] if d.startswith("grfdist.experiment")) for m in below}
    assert {m: d for m, d in offenders.items() if d} == {}


def _study_importers(graph: dict[str, set[str]]) -> dict[str, list[str]]:
    """Runtime modules (outside :mod:`grfdist.studies`) -> the study modules they import."""
    found = {m: sorted(d for d in deps if _is_study(d)) for m, deps in graph.items()
             if not _is_study(m)}
    return {m: d for m, d in found.items() if d}


def test_no_runtime_module_imports_the_study_code():
    assert _study_importers(_graph()) == {}


def test_the_study_check_sees_an_import_of_the_studies():
    graph = {"grfdist.metrics": {"grfdist.studies.fitting"}, "grfdist.studies.fitting": set(),
             "grfdist.studies.transfer": {"grfdist.studies.fitting"}}
    assert _study_importers(graph) == {"grfdist.metrics": ["grfdist.studies.fitting"]}


MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 80


def _sizes(source: str) -> tuple[int, list[tuple[str, int]]]:
    """(lines of the module, [(qualified name, lines)] of every function and method):
    a function's lines are ``end_lineno - lineno + 1`` (from its ``def``, decorators
    left out); a nested function counts on its own (and inside its parent's lines)."""
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                found.append((prefix + child.name, child.end_lineno - child.lineno + 1))
                visit(child, f"{prefix}{child.name}.")
            elif isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.")
            else:
                visit(child, prefix)

    visit(ast.parse(source), "")
    return len(source.splitlines()), found


def _oversized(paths, root: Path) -> list[str]:
    """One line per module over :data:`MAX_MODULE_LINES` and function over
    :data:`MAX_FUNCTION_LINES` among ``paths``, with its length."""
    out = []
    for path in paths:
        lines, functions = _sizes(path.read_text())
        name = path.relative_to(root).as_posix()
        if lines > MAX_MODULE_LINES:
            out.append(f"{name}: {lines} lines")
        out += [f"{name}: {function}() {n} lines" for function, n in functions if n > MAX_FUNCTION_LINES]
    return out


def test_no_module_over_400_lines_and_no_function_over_80():
    offenders = _oversized(sorted(SRC.rglob("*.py")), SRC.parent)
    assert offenders == [], (f"over the layout limits ({MAX_MODULE_LINES} lines a module, "
                             f"{MAX_FUNCTION_LINES} a function):\n" + "\n".join(offenders))


def test_the_size_measure_counts_lines_of_modules_and_functions(tmp_path):
    source = textwrap.dedent("""\
        def outer():
            def inner():
                return 1
            return inner


        class A:
            @property
            def method(self):
                x = 1
                return x
        """)
    assert _sizes(source) == (11, [("outer", 4), ("outer.inner", 2), ("A.method", 3)])
    body = "".join(f"    x{i} = {i}\n" for i in range(MAX_FUNCTION_LINES - 1))
    (tmp_path / "long_function.py").write_text("def f():\n" + body)  # 80 lines: within
    (tmp_path / "too_long.py").write_text("def g():\n" + body + "    return 0\n"
                                          + "\n" * (MAX_MODULE_LINES - MAX_FUNCTION_LINES))
    assert _oversized(sorted(tmp_path.glob("*.py")), tmp_path) == [
        "too_long.py: 401 lines", "too_long.py: g() 81 lines"]


def test_the_renamed_seed_strategy_is_listed_and_the_old_name_warns_once():
    from grfdist import registry
    names = grfdist.available_strategies()
    assert "zielinska_trojnacki" in names and "zielinska_trojnecki" not in names
    registry._warned_aliases.discard("zielinska_trojnecki")
    with pytest.warns(FutureWarning, match="'zielinska_trojnecki' is deprecated, use 'zielinska_trojnacki'"):
        cls = grfdist.strategy_class("zielinska_trojnecki")
    assert cls is grfdist.strategy_class("zielinska_trojnacki")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert grfdist.get_strategy("zielinska_trojnecki").name == "zielinska_trojnacki"


def test_an_old_config_with_the_old_name_still_runs():
    from grfdist.demo_problems import double_support_transfer
    problem = double_support_transfer(11)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        old = grfdist.solve(problem, "zielinska_trojnecki")
    new = grfdist.solve(problem, "zielinska_trojnacki")
    assert (old.forces == new.forces).all()


def test_the_default_experiment_ships_inside_the_package():
    from grfdist.experiment import DEFAULT_CONFIG
    assert DEFAULT_CONFIG.is_file()
    assert SRC in DEFAULT_CONFIG.resolve().parents
    repo_copy = SRC.parents[1] / "configs" / "default.yaml"
    if repo_copy.exists():  # a source checkout: the repository's file is the same one
        assert repo_copy.resolve() == DEFAULT_CONFIG.resolve()


def _all_modules() -> list[types.ModuleType]:
    """Every module of the package, imported (``__main__`` runs the command line: left out)."""
    found = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the old module paths warn on import
        for info in pkgutil.walk_packages(grfdist.__path__, f"{PACKAGE}."):
            if info.name.rpartition(".")[2] != "__main__":
                found.append(importlib.import_module(info.name))
    return [grfdist, *found]


def _exception_classes(modules) -> dict[str, type]:
    """Exception classes defined in grfdist (by where they are defined), whichever
    module they are found in."""
    return {f"{obj.__module__}.{obj.__qualname__}": obj for module in modules
            for obj in vars(module).values()
            if inspect.isclass(obj) and issubclass(obj, BaseException)
            and obj.__module__.split(".")[0] == PACKAGE}


def _outside_the_base(modules) -> list[str]:
    return sorted(name for name, cls in _exception_classes(modules).items()
                  if not issubclass(cls, grfdist.GrfdistError))


@pytest.fixture(scope="module")
def all_modules():
    return _all_modules()


def test_every_grfdist_exception_derives_from_grfdist_error(all_modules):
    classes = _exception_classes(all_modules)
    assert len(classes) >= 20  # the walk reached the subpackages
    assert "grfdist.motion.robot.RobotUnavailable" in classes
    assert _outside_the_base(all_modules) == []


def test_the_exception_check_sees_a_class_outside_the_base():
    module = types.ModuleType("grfdist.somewhere")
    exec("class Loose(ValueError):\n    pass\n"
         "class Kept(grfdist.GrfdistError, ValueError):\n    pass\n",
         {"__name__": "grfdist.somewhere", "grfdist": grfdist}, vars(module))
    module.ValueError = ValueError  # a builtin seen through a module: not grfdist's
    assert _outside_the_base([module]) == ["grfdist.somewhere.Loose"]


def test_the_errors_keep_their_builtin_bases():
    from grfdist import errors
    assert issubclass(errors.ProblemError, ValueError)
    assert issubclass(errors.RunError, RuntimeError)
    assert issubclass(errors.RobotUnavailable, ImportError)
    assert issubclass(errors.ContractViolation, AssertionError)
    assert issubclass(errors.UnknownSolverError, errors.StrategyError)
    for caught in (ValueError, grfdist.GrfdistError):  # an old except clause and the new one
        with pytest.raises(caught, match="needs a grfdist Problem"):
            grfdist.solve({}, "pseudo_inverse")


def test_grfdist_errors_names_every_exception_class(all_modules):
    from grfdist import errors
    for qualified, cls in _exception_classes(all_modules).items():
        assert getattr(errors, cls.__name__) is cls, qualified
        assert cls.__name__ in dir(errors)
    with pytest.raises(AttributeError, match="no attribute 'NoSuchError'"):
        errors.NoSuchError


def test_grfdist_errors_imports_nothing_at_import_time():
    """``import grfdist.errors`` stays cheap: the module imports only the standard
    library at its top level, the defining modules on first use of a name."""
    tree = ast.parse((SRC / "errors.py").read_text())
    imported = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            imported |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported.add("." * node.level + (node.module or ""))
    assert imported <= {"__future__", "importlib"}
