"""Compare the result tables of two folders of runs, config by config (a regression check
of a change: which tables are equal, which columns changed and by how much, which are new).

    python experiments/compare_results.py BEFORE AFTER [--rtol 1e-9]

BEFORE and AFTER hold one result folder per config (as ``grfdist run CONFIG --out
BEFORE/<name>`` writes). Tables compared: ``summary.csv``, ``validation_summary.csv``,
``validation.csv``, keyed by strategy (and trial, window, component where present);
``us_per_sample`` (a timing) is left out."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

TABLES = ("summary.csv", "validation_summary.csv", "validation.csv")
KEYS = ("strategy", "trial", "window", "component")
VOLATILE = {"us_per_sample"}


def changed_columns(before: pd.DataFrame, after: pd.DataFrame, rtol: float) -> list[str]:
    """Columns present in both whose values differ (numbers beyond ``rtol``, with their
    largest relative difference; text exactly)."""
    out = []
    for column in before.columns.intersection(after.columns):
        if column in VOLATILE:
            continue
        x, y = before[column], after[column]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
            u, v = x.to_numpy(float), y.to_numpy(float)
            if not np.isclose(u, v, rtol=rtol, atol=1e-12, equal_nan=True).all():
                worst = np.nanmax(np.abs(u - v) / np.maximum(np.abs(u), 1e-12))
                out.append(f"{column} (rel {worst:.2g})")
        elif not (x.fillna("").astype(str) == y.fillna("").astype(str)).all():
            out.append(f"{column} (text)")
    return out


def compare(before: Path, after: Path, name: str, rtol: float) -> str:
    """One line on table ``name`` of one config."""
    if not before.exists() or not after.exists():
        return "new" if after.exists() else "gone"
    x, y = pd.read_csv(before), pd.read_csv(after)
    key = [c for c in KEYS if c in x and c in y]
    if key:
        x, y = x.set_index(key).sort_index(), y.set_index(key).sort_index()
    rows_same = x.index.equals(y.index) if key else len(x) == len(y)
    text = "rows same" if rows_same else f"rows {len(x)} -> {len(y)}"
    if key and not rows_same:  # compare the rows both have; name the others
        common = x.index.intersection(y.index)
        new_rows = sorted({str(k[0] if isinstance(k, tuple) else k) for k in y.index.difference(x.index)})
        text += f" (new: {', '.join(new_rows)})" if new_rows else ""
        x, y = x.loc[common], y.loc[common]
    changed = changed_columns(x, y, rtol) if key or rows_same else []
    text += "; equal" if not changed else "; CHANGED " + ", ".join(changed)
    added = [c for c in y.columns if c not in x.columns]
    removed = [c for c in x.columns if c not in y.columns]
    return (text + (f"; added {', '.join(added)}" if added else "")
            + (f"; removed {', '.join(removed)}" if removed else ""))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--rtol", type=float, default=1e-9)
    args = parser.parse_args(argv)
    for folder in (args.before, args.after):
        if not folder.is_dir():
            print(f"compare_results.py: error: {folder} is not a folder", file=sys.stderr)
            return 2
    for config in sorted(p for p in args.before.iterdir() if p.is_dir()):
        for name in TABLES:
            a, b = config / name, args.after / config.name / name
            if a.exists() or b.exists():
                print(f"{config.name}/{name}: {compare(a, b, name, args.rtol)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
