"""Parameter files of ``grfdist calibrate`` (:mod:`.calibrate`): a strategy's fitted
parameters, which a config's strategy entry names with ``params_file:`` (the entry's own
``params`` override the file's)."""

from __future__ import annotations

from pathlib import Path

from ..errors import GrfdistError

__all__ = ["CalibrationError", "read_params_file"]


class CalibrationError(GrfdistError, ValueError):
    """A strategy, data set or parameter file that cannot be calibrated or read; the
    message says why."""


def read_params_file(path, name: str | None = None) -> dict:
    """The ``params`` of a parameter file (checked against ``name`` when given), read as
    a configuration is (:func:`grfdist.experiment.loading.read_yaml`: duplicate keys
    refused, ``5e-3`` a number)."""
    from .loading import ConfigError, read_yaml
    try:
        content = read_yaml(Path(path))
    except ConfigError as exc:
        raise CalibrationError(f"params_file {exc}") from None
    if not isinstance(content.get("params", {}), dict):
        raise CalibrationError(f"params_file {path}: expected a mapping with `params`")
    if name is not None and content.get("strategy") not in (None, name):
        raise CalibrationError(f"params_file {path} is for strategy {content.get('strategy')!r}, "
                               f"not {name!r}")
    return dict(content.get("params") or {})
