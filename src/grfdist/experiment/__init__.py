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
from .sources import MotionSource, load_motion_source_plugins, register_motion_source

__all__ = ["ConfigError", "DEFAULT_CONFIG", "ExperimentConfig", "MotionSource", "Result", "RunError",
           "config_yaml", "load_config", "register_motion_source", "run_experiment"]

# published motion sources join the config model here, once the whole experiment layer is
# importable (a plug-in may import it)
load_motion_source_plugins()
