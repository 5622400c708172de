"""Every ```python block of README.md and of the documentation pages runs as written:
the blocks of one file in order, in a fresh interpreter, from the repository root.
Some pages get checks appended: the strategy the guide teaches satisfies equilibrium,
the solver backend it adds agrees with DAQP, the motion source it adds runs through an
experiment."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]

CHECKS = {
    "extend-strategy.md": (
        "from grfdist.demo_problems import double_support_transfer\n"
        "p = double_support_transfer(11)\n"
        "s = grfdist.solve(p, 'equal_shares')\n"
        "assert abs(grfdist.equilibrium_residual(p, s)).max() < 1e-9 * p.mass * 9.81\n"
        "assert 'equal_shares' in grfdist.available_strategies()\n"),
    # the backend: listed, and the same split as DAQP through qpsolvers (1e-6 N of ~500 N)
    "extend-solver.md": (
        "from grfdist.qp import installed_solvers\n"
        "assert 'quadprog-direct' in installed_solvers()\n"
        "ref = grfdist.solve(walk, 'cop_in_foot', solver='daqp')\n"
        "assert (direct.status == ref.status).all() and abs(direct.forces - ref.forces).max() < 1e-6\n"),
    # the motion source: 101 samples of F = m (c'' - g) with c''_y = -A w^2 sin(w t)
    "extend-motion-source.md": (
        "t = sway.problem.time\n"
        "acc_y = -0.05 * (2 * np.pi * 0.5) ** 2 * np.sin(2 * np.pi * 0.5 * t)\n"
        "assert t.size == 101 and np.allclose(sway.problem.force[:, 1], sway.config.robot.mass * acc_y)\n"
        "assert list(sway.summary['strategy']) == ['min_norm', 'pseudo_inverse']\n"
        "for sol in sway.solutions:\n"
        "    assert abs(grfdist.equilibrium_residual(sway.problem, sol)).max() < 1e-9 * sway.problem.mass * 9.81\n"),
    "README.md": (
        "assert abs(grfdist.equilibrium_residual(problem, solution)).max() < 1e-9 * problem.mass * 9.81\n"),
}


def python_blocks(path: Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(), re.S | re.M)


def _id(path: Path) -> str:
    return str(path.relative_to(ROOT))


RUNNABLE = [p for p in PAGES if python_blocks(p)]


@pytest.fixture(scope="module")
def runs():
    """Every page's script started at once (they are independent), collected by the tests."""
    started = {}
    for page in RUNNABLE:
        script = "\n".join(python_blocks(page)) + "\n" + CHECKS.get(page.name, "") + "print('ok')\n"
        started[page] = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, text=True,
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    yield started
    for process in started.values():
        if process.poll() is None:
            process.kill()
            process.communicate()


@pytest.mark.parametrize("page", RUNNABLE, ids=_id)
def test_python_blocks_run(page, runs):
    out, err = runs[page].communicate(timeout=300)
    assert runs[page].returncode == 0, f"{_id(page)}: {err[-2000:]}"
    assert out.strip().endswith("ok")


def test_the_guides_and_the_readme_have_python_blocks():
    names = {p.name for p in PAGES if python_blocks(p)}
    assert set(CHECKS) <= names


def test_no_other_fence_claims_to_be_python():
    # a block meant to run is fenced ```python; ```py or ```python3 would be skipped silently
    for page in PAGES:
        fences = re.findall(r"^```(\S+)", page.read_text(), re.M)
        assert not {f for f in fences if f.startswith("py") and f != "python"}, _id(page)


def test_readme_stays_short():
    # the entry point; the details live in docs/
    assert len((ROOT / "README.md").read_text().splitlines()) <= 150


def test_readme_starts_with_the_two_commands_ci_runs():
    text = (ROOT / "README.md").read_text()
    commands = [line.strip() for line in text.splitlines() if line.startswith("    python3 -m venv")]
    assert len(commands) == 2
    assert commands[0] == "python3 -m venv .venv && .venv/bin/pip install -q -e . && .venv/bin/grfdist run"
    assert commands[1] in (ROOT / ".ci" / "run").read_text()
    # first thing after the title paragraph: nothing but prose before them
    before = text[:text.index(commands[0])]
    assert before.count("\n## ") == 0 and "```" not in before
