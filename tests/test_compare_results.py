"""experiments/compare_results.py: equal tables, changed columns and new tables are told apart."""

import subprocess
import sys
from pathlib import Path

import pandas as pd

SCRIPT = Path(__file__).resolve().parents[1] / "experiments" / "compare_results.py"


def test_changed_added_and_new_tables_are_reported(tmp_path):
    for side, peak in (("before", 0.30), ("after", 0.31)):
        folder = tmp_path / side / "walk"
        folder.mkdir(parents=True)
        frame = pd.DataFrame({"strategy": ["a", "b"], "peak_mu": [0.2, peak], "us_per_sample": [1.0, 9.0]})
        if side == "after":
            frame["fallback_fraction"] = 0.0
            frame.to_csv(folder / "validation_summary.csv", index=False)
        frame.to_csv(folder / "summary.csv", index=False)
    done = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "before"), str(tmp_path / "after")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "walk/summary.csv: rows same; CHANGED peak_mu (rel 0.033); added fallback_fraction" in lines
    assert "walk/validation_summary.csv: new" in lines


def test_rows_both_tables_have_are_compared_when_a_row_is_new(tmp_path):
    for side, rows in (("before", ["a"]), ("after", ["a", "b"])):
        folder = tmp_path / side / "walk"
        folder.mkdir(parents=True)
        pd.DataFrame({"strategy": rows, "peak_mu": [0.3 if side == "before" else 0.4] + [0.1] * (len(rows) - 1)}
                     ).to_csv(folder / "summary.csv", index=False)
    done = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "before"), str(tmp_path / "after")],
                          capture_output=True, text=True, timeout=60)
    assert done.stdout.strip() == "walk/summary.csv: rows 1 -> 2 (new: b); CHANGED peak_mu (rel 0.33)"


def test_a_missing_folder_is_one_line_and_exit_2(tmp_path):
    done = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "no"), str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "is not a folder" in done.stderr
