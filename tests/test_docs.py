"""The documentation site builds with warnings as errors; its generated tables (the
strategies in README.md, the configuration reference) match the code; CITATION.cff is
valid CFF 1.2.0 YAML for this version."""

import importlib.util
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def _gen_tables():
    spec = importlib.util.spec_from_file_location("gen_tables", ROOT / "docs" / "gen_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_mkdocs_build_is_strict_clean(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet",
                           "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    site = tmp_path / "site"
    config = (site / "configuration" / "index.html").read_text()
    assert "<!-- generated" not in config and "load_share" in config and "hand_friction" in config
    strategies = (site / "strategies" / "index.html").read_text()
    assert "Ren, Jones &amp; Howard" in strategies
    api = (site / "api" / "core" / "index.html").read_text()
    for name in ("Problem", "Solution", "Status", "Strategy", "SolvedArrays", "solve", "get_strategy",
                 "register", "available_strategies", "equilibrium_residual", "admissibility",
                 "equivalent_cop", "friction_demand", "cop_margin", "run_experiment"):
        assert re.search(rf'id="grfdist(\.experiment\.runner)?\.{name}"', api), name


def test_every_page_is_in_the_nav():
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    listed = set(re.findall(r"[\w/-]+\.md", str(config["nav"])))
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")}
    assert pages == listed


def test_the_readme_strategy_table_is_generated_from_the_registry():
    gen = _gen_tables()
    text = (ROOT / "README.md").read_text()
    assert gen.readme_with_table(text) == text, \
        f"README.md's strategy table differs from the registry: run `{gen.REGENERATE}`"


def test_the_strategy_table_covers_every_built_in_strategy():
    import grfdist
    gen = _gen_tables()
    rows = {row["name"].strip("`"): row for row in gen.strategy_rows()}
    assert set(rows) == {n for n in grfdist.available_strategies()
                         if grfdist.strategy_class(n).__module__.startswith("grfdist.")}
    assert set(rows) <= set(gen.SOURCES)  # every built-in names its source
    assert rows["min_norm"]["kind"] == "QP" and rows["kajita_ratio"]["kind"] == "closed form"
    assert "flat coplanar" in rows["zielinska_trojnacki"]["assumptions"]
    assert "`trailing_cop=0.68`" in rows["rocker_lever"]["parameters"]


def test_the_configuration_reference_lists_every_section_and_motion_source():
    from grfdist.experiment.config import ExperimentConfig
    from grfdist.experiment.sources import motion_sources
    reference = _gen_tables().config_reference()
    for key in ExperimentConfig.model_fields:
        assert f"| `{key}` |" in reference, key
    for name, cls in motion_sources().items():
        assert f"### {cls.__name__}" in reference and f"`source: {name}`" in reference
    assert "| `load_share` | float | `0.05` | >= 0.0, < 1.0 |" in reference
    assert "| `name` | str | required | length <= 100 |" in reference


def test_citation_cff_is_cff_1_2_0_for_this_version():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    for key in ("cff-version", "message", "title", "authors", "version", "license", "type"):
        assert key in cff, key
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert cff["title"] == "grfdist" and cff["license"] == "BSD-3-Clause"
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert cff["version"] == project["version"]
    assert all("name" in a or "family-names" in a for a in cff["authors"])
    dois = [r.get("doi") for r in cff["references"]]
    assert "10.1038/s41597-019-0124-4" in dois
    assert any("Zielinska" in str(r["authors"]) for r in cff["references"])
    for ref in cff["references"]:
        assert {"type", "title", "authors"} <= set(ref)


def test_the_changelog_has_an_unreleased_section_with_the_renamed_modules():
    text = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in text
    for old, new in (("grfdist.frames", "grfdist.rotations"), ("grfdist.schedule", "grfdist.support_phases"),
                     ("grfdist.examples", "grfdist.demo_problems")):
        assert re.search(rf"`{re.escape(old)}`\s*\|\s*`{re.escape(new)}`", text), old


#: the public functions whose docstrings carry numpy-style Parameters / Returns sections
DOCUMENTED_API = ["grfdist.solve", "grfdist.get_strategy", "grfdist.register",
                  "grfdist.available_strategies", "grfdist.strategy_class",
                  "grfdist.equilibrium_residual", "grfdist.Problem.from_arrays",
                  "grfdist.Problem.from_wrench", "grfdist.experiment.runner.run_experiment"]


def _resolve(dotted: str):
    import importlib
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


def _sections(doc: str) -> set[str]:
    """Names of the numpy-style sections (a title line underlined with dashes)."""
    lines = [line.strip() for line in (doc or "").splitlines()]
    return {a for a, b in zip(lines, lines[1:]) if b and set(b) == {"-"} and len(b) == len(a)}


def test_the_section_reader_sees_numpy_sections():
    assert _sections("Text.\n\n    Parameters\n    ----------\n    x : int\n\n    Returns\n    -------\n")\
        == {"Parameters", "Returns"}
    assert _sections("Parameters: none, in prose.") == set()


def test_the_public_api_documents_parameters_and_returns():
    import inspect
    missing = {}
    for name in DOCUMENTED_API:
        function = _resolve(name)
        wanted = {"Returns"}
        if [p for p in inspect.signature(function).parameters if p not in ("self", "cls")]:
            wanted.add("Parameters")  # a function without arguments needs none
        if wanted - _sections(function.__doc__):
            missing[name] = sorted(wanted - _sections(function.__doc__))
    assert missing == {}
