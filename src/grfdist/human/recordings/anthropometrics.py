"""Subject data besides the mass: the sex that selects the segment tables of
:mod:`grfdist.human.body.segments` (``anthropometrics.csv``: columns ``subjectID`` and
``gender`` or ``sex``, or the table and columns of ``data.anthropometrics``; M / male /
H -> 'male', W / F / female -> 'female')."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

__all__ = ["read_sexes"]

_SEX_CODES = {"m": "male", "male": "male", "h": "male", "man": "male",
              "w": "female", "f": "female", "female": "female", "woman": "female"}


def read_sexes(data_dir, file=None, subject_column: str = "subjectID",
               sex_column: str | None = None) -> dict[str, str | None]:
    """subject -> 'male' / 'female' (None: not given or not recognised) from the table
    ``file`` (relative to ``data_dir`` unless absolute, comma or semicolon separated)
    or, with ``file`` None, from every ``anthropometrics.csv`` under ``data_dir``.
    ``sex_column`` None takes a ``gender`` or ``sex`` column (any capitals: ``Sex``); a
    table without one gives no sexes."""
    if file is not None:
        paths = [Path(file) if Path(file).is_absolute() else Path(data_dir) / file]
    else:
        paths = sorted(Path(data_dir).rglob("anthropometrics.csv")) if Path(data_dir).is_dir() else []
    sexes: dict[str, str | None] = {}
    for path in paths:
        if not path.is_file():
            continue
        table = pd.read_csv(path, sep=None, engine="python", dtype={subject_column: str})
        if sex_column is not None:
            column = sex_column if sex_column in table.columns else None
        else:  # a gender or sex column, however capitalised
            column = next((c for c in table.columns if str(c).strip().lower() in ("gender", "sex")), None)
        if subject_column not in table.columns or column is None:
            continue
        for subject, code in zip(table[subject_column], table[column]):
            sexes[str(subject).strip()] = _SEX_CODES.get(str(code).strip().lower())
    return sexes
