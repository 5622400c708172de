"""Deprecated import path: use :mod:`grfdist.strategies.transition_clock` (this alias goes in the next release)."""

import warnings

from .transition_clock import *  # noqa: F401,F403
from .transition_clock import __all__  # noqa: F401

warnings.warn("grfdist.strategies.transition is deprecated, import grfdist.strategies.transition_clock", DeprecationWarning, stacklevel=2)
