"""Subject data besides the mass: the sex that selects the segment tables of
:mod:`grfdist.human.segments` (``anthropometrics.csv``: columns ``subjectID`` and
``gender`` or ``sex``; M / male / H -> 'male', W / F / female -> 'female')."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

__all__ = ["read_sexes"]

_SEX_CODES = {"m": "male", "male": "male", "h": "male", "man": "male",
              "w": "female", "f": "female", "female": "female", "woman": "female"}


def read_sexes(data_dir) -> dict[str, str | None]:
    """subject -> 'male' / 'female' (None: not given or not recognised) from every
    ``anthropometrics.csv`` under ``data_dir``."""
    sexes: dict[str, str | None] = {}
    for path in Path(data_dir).rglob("anthropometrics.csv"):
        table = pd.read_csv(path)
        column = next((c for c in ("gender", "sex") if c in table.columns), None)
        if "subjectID" not in table.columns or column is None:
            continue
        for subject, code in zip(table["subjectID"], table[column]):
            sexes[str(subject)] = _SEX_CODES.get(str(code).strip().lower())
    return sexes
