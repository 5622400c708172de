"""Experiment configuration (validated YAML).

Sections: ``name``, ``description``, ``motion`` (the motion source, selected by its
``source`` key among the registered ones, :mod:`.sources`) or ``data`` (recorded trials validated against their force plates), ``robot`` (mass, CoM height), ``contacts`` (sole sizes, friction, ankle height), ``strategies``
(``all`` or a list of ``{name, label, params}``), ``metrics`` (admissibility
tolerances, the load share of a loaded contact), ``output`` (folder, figures, samples),
``limits`` (the memory a run may need) and an optional ``sweep``.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from os import PathLike
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import Field, NonNegativeFloat, PositiveFloat, PositiveInt, \
    field_validator, model_validator
from pydantic.fields import FieldInfo

from ..metrics import DEFAULT_LOAD_SHARE
from .config_checks import check_opensim_bodies
from .config_errors import validate
from .data_config import RecordedData, Strict
from .loading import ConfigError, RawConfig, apply_overrides, read_yaml_lines
from ..sole import AdmissibilityTolerance
from .sources import ContactsConfig, RobotConfig, motion_config_type, on_new_source

__all__ = ["ExperimentConfig", "config_yaml", "load_config", "DEFAULT_CONFIG"]

#: the configuration ``grfdist run`` uses without arguments (package data, so it is there
#: in a wheel install too; the repository's ``configs/default.yaml`` links to it)
DEFAULT_CONFIG = Path(__file__).resolve().parent / "default.yaml"


class StrategyEntry(Strict):
    """One strategy of the comparison; ``label`` tells apart two entries of one strategy."""

    name: str
    label: str | None = None
    params: dict[str, Any] = Field(default_factory=dict)
    #: a parameter file of ``grfdist calibrate`` (:mod:`.params_file`); ``params`` override it
    params_file: str | None = None

    @field_validator("label")
    @classmethod
    def _label_names_files(cls, value):
        """A label names the strategy's rows, columns and files (``<trial>_<label>.mot``),
        so it keeps to the characters a file name keeps."""
        if value is not None and not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.=+-]*", value):
            raise ValueError(f"label {value!r} must be letters, digits, '_', '.', '=', '+' and "
                             "'-', not empty and not starting with '.', '=', '+' or '-'")
        return value

    @model_validator(mode="after")
    def _read_params_file(self):
        if self.params_file is not None:
            from .params_file import read_params_file
            self.params = {**read_params_file(self.params_file, self.name), **self.params}
        return self

    @model_validator(mode="after")
    def _known_to_the_registry(self):
        from ..registry import get_strategy
        from ..strategy import StrategyError
        try:
            get_strategy(self.name, **self.params)
        except StrategyError as exc:
            raise ValueError(str(exc)) from None
        except Exception as exc:  # a parameter the strategy's constructor cannot use
            raise ValueError(f"strategy {self.name!r}: parameters {self.params!r} rejected: "
                             f"{type(exc).__name__}: {exc}") from None
        return self

    @property
    def display_name(self) -> str:
        return self.label or self.name


class MetricsConfig(Strict):
    """Slack before a contact counts as violating a limit, and the share of the sample's
    total normal force from which a supporting contact is loaded (the summary's friction
    demand and CoP margins are taken over loaded contacts, see :mod:`grfdist.metrics`)."""

    normal_force_tol: NonNegativeFloat = 1e-6  # N
    cop_tol: NonNegativeFloat = 1e-6  # m
    friction_tol: NonNegativeFloat = 1e-6  # relative
    load_share: float = Field(DEFAULT_LOAD_SHARE, ge=0.0, lt=1.0,
                              description="loaded: f_z >= load_share x the sample's sum of f_z")

    def tolerance(self) -> AdmissibilityTolerance:
        return AdmissibilityTolerance(self.normal_force_tol, self.cop_tol, self.friction_tol)


class OutputConfig(Strict):
    """Where and what a run writes. ``dir``: ``~`` is expanded; grfdist writes only a new
    or empty folder or one holding its own earlier result of the same kind (see
    :mod:`grfdist.experiment.output`)."""

    dir: Path | None = Field(None, description="default: results/<name>/")
    figures: bool = True
    samples: bool = True
    opensim: bool = Field(False, description="write each split as an OpenSim .mot and "
                          "ExternalLoads .xml (grfdist.experiment.opensim)")
    opensim_bodies: dict[str, str] = Field(
        default_factory=lambda: {"L": "calcn_l", "R": "calcn_r"},
        description="contact name -> OpenSim body the ExternalLoads apply its force to")

    @field_validator("opensim_bodies")
    @classmethod
    def _opensim_names(cls, bodies):
        return check_opensim_bodies(bodies)


class LimitsConfig(Strict):
    """Resources a run may use (see :mod:`grfdist.experiment.guards`)."""

    memory_gb: PositiveFloat | None = Field(
        None, description="GB a run may need; None: $GRFDIST_MEMORY_LIMIT_GB, else the available memory")


#: most points a sweep may have (each is validated up front, about 3 ms apiece)
MAX_SWEEP_POINTS = 10_000


class SweepConfig(Strict):
    """Runs over a grid (every combination) and/or explicit points of dotted keys."""

    grid: dict[str, list[Any]] = Field(default_factory=dict)
    points: list[dict[str, Any]] = Field(default_factory=list)
    executor: Literal["local", "dask"] = "local"
    jobs: PositiveInt = 1
    address: str | None = Field(None, description="dask scheduler address on this machine (loopback), "
                                "e.g. tcp://127.0.0.1:8786; a remote one only from --dask-address or "
                                "$GRFDIST_DASK_ADDRESS")
    connect_timeout: PositiveFloat = Field(10.0, description="s, to reach the dask scheduler")

    @model_validator(mode="after")
    def _has_points(self):
        if not self.grid and not self.points:
            raise ValueError("a sweep needs a 'grid' or 'points'")
        for key in list(self.grid) + [k for p in self.points for k in p]:
            if key.split(".")[0] in ("sweep", "output"):
                raise ValueError(f"cannot sweep over {key!r}")
        for key, values in self.grid.items():
            if not values:
                raise ValueError(f"grid key {key!r} has no values")
            seen = [json.dumps(v, sort_keys=True) for v in values]
            repeated = sorted({v for v in seen if seen.count(v) > 1})
            if repeated:
                raise ValueError(f"grid key {key!r} repeats the value(s) {', '.join(repeated)}: "
                                 "each point would run more than once; list each value once")
        size = math.prod(len(v) for v in self.grid.values()) if self.grid else 0
        if size + len(self.points) > MAX_SWEEP_POINTS:
            raise ValueError(f"a sweep of {size + len(self.points)} points is more than "
                             f"{MAX_SWEEP_POINTS}; split it into several sweeps")
        return self

    @field_validator("address")
    @classmethod
    def _on_this_machine(cls, value):
        if value is not None:
            from .dask_cluster import check_config_address
            check_config_address(value)
        return value

    def expand(self) -> list[dict[str, Any]]:
        """Every sweep point as a {dotted key: value} mapping: the grid's product, then
        the explicit points."""
        keys = list(self.grid)
        grid = [dict(zip(keys, values)) for values in itertools.product(*self.grid.values())] if keys else []
        return grid + [dict(p) for p in self.points]


class ExperimentConfig(Strict):
    name: str = Field(max_length=100, description="names the default result folder results/<name>/")
    description: str = ""
    motion: motion_config_type() | None = None
    data: RecordedData | None = None
    robot: RobotConfig = RobotConfig()
    contacts: ContactsConfig = ContactsConfig()
    strategies: Literal["all"] | list[StrategyEntry] = "all"
    metrics: MetricsConfig = MetricsConfig()
    output: OutputConfig = OutputConfig()
    limits: LimitsConfig = LimitsConfig()
    sweep: SweepConfig | None = None

    @field_validator("name")
    @classmethod
    def _a_folder_name(cls, value):
        if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", value):
            raise ValueError(f"{value!r} cannot name a result folder: use letters, digits, '_', '.' "
                             "and '-', not starting with '.' or '-'")
        return value

    @field_validator("strategies")
    @classmethod
    def _distinct_labels(cls, value):
        if isinstance(value, list):
            labels = [s.display_name for s in value]
            repeated = sorted({x for x in labels if labels.count(x) > 1})
            if repeated:
                raise ValueError(f"strategy entries must have distinct labels, repeated: {repeated}")
            if not value:
                raise ValueError("the strategy list is empty")
        return value

    @model_validator(mode="after")
    def _one_source(self):
        if (self.motion is None) == (self.data is None):
            raise ValueError("give exactly one of 'motion' (a generated or multibody gait) "
                             "and 'data' (recorded trials to validate against)")
        if self.data is not None and self.sweep is not None:
            raise ValueError("a validation over recorded data ('data') cannot be swept")
        n = getattr(self.motion, "n_contacts", None)
        if n is not None and isinstance(self.strategies, list):
            from ..registry import strategy_class
            if not any(strategy_class(e.name).supports(n) for e in self.strategies):
                limits = sorted({f"{e.name} at most {strategy_class(e.name).max_contacts}"
                                 for e in self.strategies})
                raise ValueError(f"no configured strategy handles the {n} contacts of the "
                                 f"{self.motion.source!r} motion ({', '.join(limits)})")
        if self.data is not None and self.output.opensim:
            missing = [f for f in self.data.settings.feet if f not in self.output.opensim_bodies]
            if missing:
                raise ValueError(f"output.opensim_bodies has no body for foot {missing[0]!r} "
                                 f"(data.settings.feet); add {missing[0]}: <body> to it")
        return self

    def output_dir(self) -> Path:
        return self.output.dir if self.output.dir is not None else Path("results") / self.name


def _add_new_motion_sources() -> None:
    """Re-type ``motion`` with every registered source (called after a registration)."""
    ExperimentConfig.model_fields["motion"] = FieldInfo.from_annotated_attribute(
        motion_config_type() | None, None)
    ExperimentConfig.model_rebuild(force=True)


on_new_source(_add_new_motion_sources)


def load_config(source: str | Path | dict | ExperimentConfig | None = None,
                overrides: list[str] | tuple[str, ...] = ()) -> tuple[ExperimentConfig, dict]:
    """Validated config and the raw mapping it came from (after ``overrides``).
    ``source``: a YAML path (None: :data:`DEFAULT_CONFIG`), a mapping or a config."""
    lines: dict[str, int] = {}
    if isinstance(source, ExperimentConfig):
        raw = source.model_dump(mode="json", exclude_none=True)
        label = f"config {source.name!r}"
    elif isinstance(source, dict):
        raw, label = source, "config"
    elif source is None or isinstance(source, (str, PathLike)):
        path = Path(source) if source is not None else DEFAULT_CONFIG
        raw, lines = read_yaml_lines(path)
        label = str(path)
    else:
        raise ConfigError(f"config must be a YAML path, a mapping or an ExperimentConfig, "
                          f"got {type(source).__name__}")
    raw = apply_overrides(raw, overrides)
    keys = apply_overrides({}, overrides) if overrides else {}
    lines = {k: v for k, v in lines.items() if not _overridden(k, keys)}
    raw = RawConfig(raw, source=label, lines=lines)
    return validate(ExperimentConfig, raw, label, lines), raw


def _overridden(dotted: str, overrides: dict) -> bool:
    """Whether ``dotted`` lies under a key that the overrides (as a nested mapping) set."""
    node = overrides
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return not isinstance(node, dict)
        node = node[part]
    return True


__all__ += ["ConfigError"]


def config_yaml(cfg: ExperimentConfig) -> str:
    """The resolved configuration as YAML."""
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)
