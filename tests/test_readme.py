"""The README's Python examples run as written (in a fresh interpreter); the strategy it
teaches satisfies equilibrium, the solver backend it adds agrees with DAQP and the
motion source it adds runs through an experiment."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 4
    check = (
        "\nfrom grfdist.demo_problems import double_support_transfer\n"
        "p = double_support_transfer(11)\n"
        "s = grfdist.solve(p, 'equal_shares')\n"
        "assert abs(grfdist.equilibrium_residual(p, s)).max() < 1e-9 * p.mass * 9.81\n"
        "assert 'equal_shares' in grfdist.available_strategies()\n"
        # the backend: listed, and the same split as DAQP through qpsolvers (1e-6 N of ~500 N)
        "from grfdist.qp import installed_solvers\n"
        "assert 'quadprog-direct' in installed_solvers()\n"
        "ref = grfdist.solve(walk, 'cop_in_foot', solver='daqp')\n"
        "assert (direct.status == ref.status).all() and abs(direct.forces - ref.forces).max() < 1e-6\n"
        # the motion source: 101 samples of F = m (c'' - g) with c''_y = -A w^2 sin(w t)
        "import numpy as np\n"
        "t = sway.problem.time\n"
        "acc_y = -0.05 * (2 * np.pi * 0.5) ** 2 * np.sin(2 * np.pi * 0.5 * t)\n"
        "assert t.size == 101 and np.allclose(sway.problem.force[:, 1], sway.config.robot.mass * acc_y)\n"
        "assert list(sway.summary['strategy']) == ['min_norm', 'pseudo_inverse']\n"
        "for sol in sway.solutions:\n"
        "    assert abs(grfdist.equilibrium_residual(sway.problem, sol)).max() < 1e-9 * sway.problem.mass * 9.81\n"
        "print('ok')\n")
    script = "\n".join(blocks) + check
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("ok")


def test_readme_starts_with_the_two_commands_ci_runs():
    text = (ROOT / "README.md").read_text()
    commands = [line.strip() for line in text.splitlines() if line.startswith("    python3 -m venv")]
    assert len(commands) == 2
    assert commands[0].endswith("grfdist run")
    assert commands[1] in (ROOT / ".ci" / "run").read_text()
