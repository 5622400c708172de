"""Deprecated import path: use :mod:`grfdist.rotations` (this alias goes in the next release)."""

import warnings

from .rotations import *  # noqa: F401,F403
from .rotations import __all__  # noqa: F401

warnings.warn("grfdist.frames is deprecated, import grfdist.rotations", DeprecationWarning, stacklevel=2)
