"""The points of a sweep: each the base config (without its ``sweep`` section) with the
point's dotted keys set, validated as a run would; and the identity of a point's run,
the SHA-256 of its resolved config's canonical JSON (its result folder's name in
:mod:`.sweep`). Kept apart from the runner so that ``grfdist check`` validates a sweep
without importing it."""

from __future__ import annotations

import hashlib
import json

from .config import ExperimentConfig
from .config_errors import line_of, validate
from .loading import ConfigError, set_dotted

__all__ = ["config_hash", "sweep_points"]


def config_hash(cfg: ExperimentConfig | dict) -> str:
    """SHA-256 of the resolved config's canonical JSON (sections that do not change the
    numbers, ``output`` and ``limits``, excluded); ``cfg`` a config or its JSON dump."""
    data = cfg.model_dump(mode="json") if isinstance(cfg, ExperimentConfig) else dict(cfg)
    data = {k: v for k, v in data.items() if k not in ("output", "limits")}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def sweep_points(cfg: ExperimentConfig, raw: dict) -> list[tuple[dict, ExperimentConfig]]:
    """``(point, config)`` of every sweep point, each config validated as a run would
    (strategy parameters included); errors name the file and the line of the swept key."""
    source = getattr(raw, "source", "config")
    lines = getattr(raw, "lines", {})
    base = {k: v for k, v in raw.items() if k != "sweep"}
    points = []
    for i, point in enumerate(cfg.sweep.expand()):
        data = base
        point_lines = {k: v for k, v in lines.items() if not k.startswith("sweep.")}
        for key, value in point.items():
            where = line_of(f"sweep.grid.{key}", lines) if key in cfg.sweep.grid else \
                line_of(f"sweep.points.{i - _grid_size(cfg)}.{key}", lines)
            try:
                data = set_dotted(data, key, value)
            except ConfigError as exc:
                place = f"{source}:{where}" if where else source
                raise ConfigError(f"{place}: sweep key {key!r}: {str(exc).split(': ', 1)[-1]}") from None
            point_lines = {k: v for k, v in point_lines.items() if not (k == key or k.startswith(key + "."))}
            if where:  # errors at the swept key or a section holding it: the sweep's line
                parts = key.split(".")
                for end in range(1, len(parts) + 1):
                    point_lines[".".join(parts[:end])] = where
        label = "sweep point " + ", ".join(f"{k}={v!r}" for k, v in point.items())
        points.append((point, validate(ExperimentConfig, data, source, point_lines, label)))
    _refuse_repeated_points(points, source)
    return points


def _refuse_repeated_points(points: list[tuple[dict, ExperimentConfig]], source: str) -> None:
    """Two sweep points of one resolved config would run twice into one folder."""
    first: dict[str, dict] = {}
    for point, cfg in points:
        digest = config_hash(cfg)
        if digest in first:
            def shown(p):
                return ", ".join(f"{k}={v!r}" for k, v in p.items()) or "(the base config)"
            raise ConfigError(f"{source}: sweep point {shown(point)} is the same run as sweep "
                              f"point {shown(first[digest])}; list each point once")
        first[digest] = point


def _grid_size(cfg: ExperimentConfig) -> int:
    size = 1
    for values in cfg.sweep.grid.values():
        size *= len(values)
    return size if cfg.sweep.grid else 0
