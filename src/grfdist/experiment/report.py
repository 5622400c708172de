"""Deprecated import path: use :mod:`grfdist.experiment.run_writer` (this alias goes in the next release)."""

import warnings

from .run_writer import *  # noqa: F401,F403
from .run_writer import __all__  # noqa: F401

warnings.warn("grfdist.experiment.report is deprecated, import grfdist.experiment.run_writer", DeprecationWarning, stacklevel=2)
