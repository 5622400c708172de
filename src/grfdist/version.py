"""The installed version of grfdist, ``__version__`` (its own module, read on first use:
:mod:`importlib.metadata` is a good part of a command's start-up)."""

from importlib.metadata import PackageNotFoundError, version

__all__ = ["__version__"]

try:
    __version__ = version("grfdist")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"
