"""Deprecated import path: use :mod:`grfdist.demo_problems` (this alias goes in the next release)."""

import warnings

from .demo_problems import *  # noqa: F401,F403
from .demo_problems import __all__  # noqa: F401

warnings.warn("grfdist.examples is deprecated, import grfdist.demo_problems", DeprecationWarning, stacklevel=2)
