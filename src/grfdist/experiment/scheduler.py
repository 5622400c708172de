"""Deprecated import path: use :mod:`grfdist.experiment.dask_cluster` (this alias goes in the next release)."""

import warnings

from .dask_cluster import *  # noqa: F401,F403
from .dask_cluster import __all__  # noqa: F401

warnings.warn("grfdist.experiment.scheduler is deprecated, import grfdist.experiment.dask_cluster", DeprecationWarning, stacklevel=2)
