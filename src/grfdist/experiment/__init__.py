"""The experiment layer: validated YAML configurations (:mod:`.config`, :mod:`.loading`),
motion sources of configs (:mod:`.sources`), the runner (:mod:`.runner`: a single run
:mod:`.single`, sweeps :mod:`.sweep`, validations over recorded data :mod:`.recorded`),
and the outputs (:mod:`.tables`, :mod:`.figures`, :mod:`.report`, :mod:`.output`). The
shared result types are in the leaf module :mod:`.results`.

It sits on top of the numpy core (:mod:`grfdist.problem`, the strategies, the metrics)
and nothing below imports it.
"""

from ..lazy_names import lazy_attributes

from .sources import MotionSource, load_motion_source_plugins, register_motion_source

# the rest is loaded on first use: the runner brings matplotlib, pandas and the solvers,
# which ``grfdist check`` and ``grfdist strategies`` do not need
_LAZY = {"DEFAULT_CONFIG": "config", "ExperimentConfig": "config", "config_yaml": "config",
         "load_config": "config", "ConfigError": "loading", "Result": "results", "RunError": "results",
         "RunFailure": "results", "run_experiment": "runner"}

__all__ = ["ConfigError", "DEFAULT_CONFIG", "ExperimentConfig", "MotionSource", "Result", "RunError",
           "RunFailure", "config_yaml", "load_config", "register_motion_source", "run_experiment"]


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, __all__)


# published motion sources join the config model here, once the whole experiment layer is
# importable (a plug-in may import it)
load_motion_source_plugins()
