"""Deprecated import path: use :mod:`grfdist.support_phases` (this alias goes in the next release)."""

import warnings

from .support_phases import *  # noqa: F401,F403
from .support_phases import __all__  # noqa: F401

warnings.warn("grfdist.schedule is deprecated, import grfdist.support_phases", DeprecationWarning, stacklevel=2)
