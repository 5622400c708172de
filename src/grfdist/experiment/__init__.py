"""The experiment layer: validated YAML configurations (:mod:`.config`, :mod:`.loading`),
motion sources of configs (:mod:`.sources`), the runner (:mod:`.runner`: a single run
:mod:`.single`, sweeps :mod:`.sweep`, validations over recorded data :mod:`.recorded`),
and the outputs (:mod:`.tables`, :mod:`.figures`, :mod:`.report`, :mod:`.output`). The
shared result types are in the leaf module :mod:`.results`.

It sits on top of the numpy core (:mod:`grfdist.problem`, the strategies, the metrics)
and nothing below imports it.
"""

from .config import DEFAULT_CONFIG, ExperimentConfig, config_yaml, load_config
from .loading import ConfigError
from .results import Result, RunError
from .runner import run_experiment

__all__ = ["ConfigError", "DEFAULT_CONFIG", "ExperimentConfig", "Result", "RunError", "config_yaml",
           "load_config", "run_experiment"]
