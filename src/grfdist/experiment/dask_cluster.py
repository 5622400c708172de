"""Dask schedulers of sweeps: which address may be used, and connecting to it.

A dask scheduler can make its clients unpickle data it sends, so whoever controls the
scheduler can run code in the process that submits a sweep. A configuration file is
easily shared and run without reading, so it may only name a scheduler on this machine
(a loopback address: ``127.0.0.0/8``, ``::1``, ``localhost``, or ``inproc://``). A
remote scheduler must come from the person running the sweep: the ``--dask-address``
option of ``grfdist run`` or the ``GRFDIST_DASK_ADDRESS`` environment variable (in that
order of precedence, both before ``sweep.address``). Connecting gives up after
``sweep.connect_timeout`` seconds with one line.
"""

from __future__ import annotations

import ipaddress
import os
from urllib.parse import urlsplit

from .loading import ConfigError
from .results import RunError

__all__ = ["ADDRESS_ENV", "check_config_address", "connect", "is_loopback", "scheduler_address"]

ADDRESS_ENV = "GRFDIST_DASK_ADDRESS"


def _host(address: str) -> tuple[str, str | None]:
    text = address.strip()
    if "://" not in text:
        text = "tcp://" + text
    try:
        parts = urlsplit(text)
        return parts.scheme, parts.hostname
    except ValueError:
        return "", None


def is_loopback(address: str) -> bool:
    """Whether the scheduler ``address`` is on this machine (module docstring)."""
    scheme, host = _host(address)
    if scheme == "inproc":
        return True
    if not host:
        return False
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_config_address(address: str) -> None:
    """Refuse (ValueError) a ``sweep.address`` that is not a loopback address."""
    if not is_loopback(address):
        raise ValueError(f"{address!r} is not a loopback address; a configuration may only name a "
                         f"scheduler on this machine, give a remote one with --dask-address or "
                         f"${ADDRESS_ENV}")


def scheduler_address(config_address: str | None, command_line: str | None = None) -> str:
    """The scheduler address a dask sweep uses: ``command_line``, else
    ``$GRFDIST_DASK_ADDRESS``, else the configuration's (loopback) address."""
    for address in (command_line, os.environ.get(ADDRESS_ENV), config_address):
        if address and address.strip():
            return address.strip()
    raise ConfigError("sweep.executor 'dask' needs a scheduler address: sweep.address (on this "
                      f"machine), --dask-address or ${ADDRESS_ENV}")


def connect(address: str, timeout: float):
    """A dask.distributed Client of the scheduler at ``address``; an unreachable or
    malformed address is a :class:`RunError` after at most ``timeout`` seconds."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise ConfigError("sweep.executor 'dask' needs dask.distributed: pip install 'grfdist[dask]'") from None
    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise RunError(f"sweep: cannot reach the dask scheduler at {address!r} within {timeout:g} s: "
                       f"{reason}") from None
