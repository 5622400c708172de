"""Laboratory presets: the YAML files shipped in ``presets/`` that hold a laboratory's
names (feet markers, plate columns, frames, units), and how the keys a configuration
gives are laid over them (:func:`over_preset`)."""

from __future__ import annotations

import copy
import difflib
import functools
from pathlib import Path
from typing import Any, Mapping

import yaml

from ...errors import GrfdistError

__all__ = ["DEFAULT_PRESET", "PRESETS_DIR", "SettingsError", "did_you_mean", "over_preset",
           "preset_names", "read_preset", "unknown_preset"]

#: the folder of the shipped laboratory presets (package data)
PRESETS_DIR = Path(__file__).resolve().parent / "presets"
#: the preset of settings that name none (the shared data's laboratory)
DEFAULT_PRESET = "schreiber2019"


class SettingsError(GrfdistError, ValueError):
    """Invalid laboratory settings; the message names the field."""


def did_you_mean(word, choices) -> str:
    close = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.5)
    return f"; did you mean {close[0]!r}?" if close else ""


def preset_names() -> tuple[str, ...]:
    """Names of the shipped laboratory presets (``presets/<name>.yaml``)."""
    return tuple(sorted(path.stem for path in PRESETS_DIR.glob("*.yaml")))


@functools.lru_cache(maxsize=None)
def _preset(name: str) -> dict:
    path = PRESETS_DIR / f"{name}.yaml"
    values = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(values, dict) or "preset" in values:
        raise SettingsError(f"{path}: a preset is a mapping of settings keys other than 'preset'")
    return values


def read_preset(name: str) -> dict:
    """The values of the shipped preset ``name`` as plain data (a fresh copy)."""
    if name not in preset_names():
        raise SettingsError(f"preset {name!r}: {unknown_preset(name)}")
    return copy.deepcopy(_preset(name))


def unknown_preset(name) -> str:
    shipped = preset_names()
    return f"not a shipped preset{did_you_mean(name, shipped)} (presets: {', '.join(shipped)})"


def over_preset(values: Mapping[str, Any]) -> dict:
    """``values`` over the preset they name: each key given replaces the preset's, but
    ``body_markers`` replaces it role by role and ``medial_widths`` ratio by ratio. An
    unknown preset name fills in the default one, so that the name alone is reported."""
    values = dict(values)
    name = values.get("preset", DEFAULT_PRESET)
    if name is None:
        return values
    base = read_preset(name if isinstance(name, str) and name in preset_names() else DEFAULT_PRESET)
    merged = {**base, **values}
    given, preset_body = values.get("body_markers"), base.get("body_markers")
    if isinstance(given, Mapping) and isinstance(preset_body, Mapping):
        body = {part: dict(roles) for part, roles in preset_body.items()}
        for part, roles in given.items():
            if isinstance(roles, Mapping) and isinstance(body.get(part), dict):
                body[part].update(roles)
            else:
                body[part] = roles  # not a mapping of roles: its validation says so
        merged["body_markers"] = body
    given, preset_widths = values.get("medial_widths"), base.get("medial_widths")
    if isinstance(given, Mapping) and isinstance(preset_widths, Mapping):
        merged["medial_widths"] = {**preset_widths, **given}
    return merged
