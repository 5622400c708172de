"""Parameter classes of the motion generators, validated by pydantic.

:func:`parameters` makes a class a frozen pydantic dataclass (``extra="forbid"``):
it stays a dataclass (``dataclasses.replace``/``asdict``/``fields`` keep working, and
configs embed it as a section whose errors name the dotted key, e.g.
``motion.plan.step_width``), while a direct construction with a bad value raises the
module's own error class (a ``ValueError`` subclass such as ``PlanError``) in one line
that names the class, the field and the value. A cross-field check raises that error
class itself from a ``model_validator(mode="after")``; it is passed through unchanged.

Field types: :data:`Finite` (a real number, not a bool or a string, finite),
:data:`Integer` (an int, not a bool or a float), :data:`FloatArray` (anything
array-like, stored as a read-only float array).
"""

from __future__ import annotations

import dataclasses
import functools
from numbers import Integral, Real
from typing import Annotated

import numpy as np
from pydantic import AllowInfNan, BeforeValidator, ConfigDict, PlainValidator, ValidationError
from pydantic.dataclasses import dataclass as pydantic_dataclass

__all__ = ["Finite", "FloatArray", "Integer", "parameters"]

#: pydantic errors that are a wrong call rather than a wrong value (Python's TypeError)
_SIGNATURE_ERRORS = {"missing", "missing_argument", "unexpected_keyword_argument", "unexpected_positional_argument",
                     "multiple_argument_values", "missing_keyword_only_argument",
                     "missing_positional_only_argument"}


def _real(value):
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError("must be a number")
    return value


def _integer(value):
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ValueError("must be an integer")
    return value


def _float_array(value) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("must be an array of numbers") from None
    array.setflags(write=False)
    return array


#: a finite real number (no bool, no string); combine with ``Field(gt=..., ...)``
Finite = Annotated[float, BeforeValidator(_real), AllowInfNan(False)]
#: an integer (no bool, no float)
Integer = Annotated[int, BeforeValidator(_integer)]
#: anything array-like, stored as a read-only float array (a copy)
FloatArray = Annotated[np.ndarray, PlainValidator(_float_array)]


def _message(err: dict) -> str:
    msg = err["msg"]
    ctx = err.get("ctx") or {}
    got = err.get("input")
    if isinstance(got, float) and not np.isfinite(got):  # nan fails a bound before finiteness
        return "must be a finite number"
    if err["type"] == "greater_than" and ctx.get("gt") == 0:
        return "must be positive"
    if err["type"] == "greater_than_equal" and ctx.get("ge") == 0:
        return "must be >= 0"
    if msg.startswith("Value error, "):
        return msg[len("Value error, "):]
    if msg.startswith("Input should be "):
        return "must be " + msg[len("Input should be "):]
    return msg[:1].lower() + msg[1:]


def _field_path(cls, loc: tuple) -> str:
    """Dotted field of an error location; positional arguments by their field name."""
    names = [f.name for f in dataclasses.fields(cls)]
    parts = [names[part] if i == 0 and isinstance(part, int) and part < len(names) else part
             for i, part in enumerate(loc)]
    return ".".join(str(part) for part in parts)


def _one_line(cls, errors: list) -> str:
    """``Class.field <what is wrong>, got <value>`` for the first of ``errors``."""
    err = errors[0]
    field = _field_path(cls, err["loc"])
    where = f"{cls.__name__}.{field}" if field else cls.__name__
    got = f", got {err['input']!r}" if field and "input" in err else ""
    more = f" (+{len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{where} {_message(err)}{got}{more}"


def parameters(error: type[ValueError], *, eq: bool = True):
    """Class decorator: a frozen pydantic dataclass (unknown keys forbidden) whose
    direct construction raises ``error`` (a ValueError subclass) instead of pydantic's
    ValidationError; a wrong call (a missing or unknown argument) is a TypeError as
    for any Python function."""
    config = ConfigDict(extra="forbid")

    def decorate(cls):
        cls = pydantic_dataclass(frozen=True, eq=eq, config=config)(cls)
        init = cls.__init__

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            try:
                init(self, *args, **kwargs)
            except ValidationError as exc:
                errors = exc.errors()
                original = (errors[0].get("ctx") or {}).get("error")
                if isinstance(original, error) and not errors[0]["loc"]:
                    raise original from None  # a cross-field check's own message
                wrong_call = [e for e in errors if e["type"] in _SIGNATURE_ERRORS]
                if wrong_call:  # as Python itself, before any value is looked at
                    err = wrong_call[0]
                    what = "missing argument" if err["type"] == "missing" else err["msg"].lower()
                    raise TypeError(f"{cls.__name__}(): {what} {_field_path(cls, err['loc'])!r}") from None
                raise error(_one_line(cls, errors)) from None

        cls.__init__ = __init__
        return cls

    return decorate
