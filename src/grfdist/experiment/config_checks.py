"""Checks of configuration values that need more than a type: OpenSim names and the
trial list (used by the validators of :mod:`.config`)."""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["check_opensim_bodies", "check_trial_list"]


def check_opensim_bodies(bodies: dict[str, str]) -> dict[str, str]:
    """Contact and body names non-empty without spaces (they become OpenSim column labels
    and body names), each body given to one contact only."""
    for contact, body in bodies.items():
        for what, name in (("contact name", contact), ("body name", body)):
            if not name.strip() or re.search(r"\s", name):
                raise ValueError(f"{what} {name!r} (of contact {contact!r}) must be non-empty "
                                 "without spaces: OpenSim column labels and bodies cannot hold them")
    values = list(bodies.values())
    repeated = sorted({b for b in values if values.count(b) > 1})
    if repeated:
        raise ValueError(f"body {repeated[0]!r} is given to several contacts; each contact "
                         "needs its own OpenSim body")
    return bodies


def check_trial_list(value):
    """``data.trials``: not empty, each marker file once."""
    if value == []:
        raise ValueError("the trial list is empty: list marker files, or leave data.trials "
                         "out to score every trial under data.dir")
    seen: dict[str, int] = {}
    for k, item in enumerate(value or []):
        key = Path(item if isinstance(item, str) else item.markers).as_posix().removeprefix("./")
        if key in seen:
            raise ValueError(f"trial {k} ({key}) is listed twice (also trial {seen[key]}): "
                             "its rows would count twice; list each trial once")
        seen[key] = k
    return value
