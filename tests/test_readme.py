"""The README's Python examples run as written (in a fresh interpreter) and the strategy
it teaches satisfies equilibrium."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) >= 2
    check = (
        "\nfrom grfdist.examples import double_support_transfer\n"
        "p = double_support_transfer(11)\n"
        "s = grfdist.solve(p, 'equal_shares')\n"
        "assert abs(grfdist.equilibrium_residual(p, s)).max() < 1e-9 * p.mass * 9.81\n"
        "assert 'equal_shares' in grfdist.available_strategies()\n"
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
