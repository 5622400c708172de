"""Type and finiteness checks of strategy parameters, read from each ``__init__``.

Every :class:`grfdist.Strategy` subclass gets them (:meth:`Strategy.__init_subclass__`
wraps its ``__init__``), so a plug-in is checked like a built-in. The rule of a
parameter comes from its annotation, else from the type of its default:

- ``float`` (or a default that is a number): a real number, finite (``inf`` and
  ``nan`` are refused: a parameter that can be unbounded is written ``float | None``);
  a string that reads as a finite number (YAML 1.1 reads ``1e-3`` as a string) is
  converted to ``float``;
- ``int``: an integer (not a bool); ``bool``: ``True`` or ``False``; ``str``: a string;
- ``Literal[...]``: one of the listed values; ``X | None``: ``None`` or the rule of X;
  another class: an instance of it; anything else (``Any``, no annotation and no
  default, a default of ``None``): not checked.

Only the arguments given are checked; :func:`check_defaults` checks the defaults
(``grfdist.testing.check_strategy`` runs it). A broken rule is a
:class:`ParameterError` naming the parameter; the strategy base class turns it into a
``StrategyError`` that also names the strategy.
"""

from __future__ import annotations

import builtins
import inspect
import math
import numbers
import types
import typing
from typing import Any, Callable, NamedTuple

import numpy as np

from .errors import GrfdistError

__all__ = ["ParameterError", "ParameterRule", "check_arguments", "check_defaults", "check_value",
           "parameter_rules"]


class ParameterError(GrfdistError, ValueError):
    """A parameter value breaks its rule (the message names the parameter)."""


class ParameterRule(NamedTuple):
    """What a parameter accepts: ``kinds`` among ``"real"``, ``"integer"``, ``"bool"``,
    ``"str"``, ``"none"``; ``classes`` other accepted classes; ``choices`` the values of
    a ``Literal`` (empty when there is none)."""

    kinds: frozenset
    classes: tuple = ()
    choices: tuple = ()

    def describe(self) -> str:
        words = {"real": "a finite number", "integer": "an integer", "bool": "true or false",
                 "str": "a string", "none": "None"}
        parts = [f"one of {', '.join(map(repr, self.choices))}"] if self.choices else []
        parts += [words[k] for k in ("real", "integer", "bool", "str") if k in self.kinds]
        parts += [f"a {c.__name__}" for c in self.classes]
        if "none" in self.kinds:
            parts.append(words["none"])
        return " or ".join(parts)


_SIMPLE = {float: "real", int: "integer", bool: "bool", str: "str", type(None): "none"}
_rules_cache: dict[Callable, dict[str, ParameterRule | None]] = {}


def _rule_of_type(tp) -> ParameterRule | None:
    """The rule of a resolved annotation, or None when it is not checked."""
    origin = typing.get_origin(tp)
    if origin is typing.Literal:
        return ParameterRule(frozenset(), (), tuple(typing.get_args(tp)))
    if origin is typing.Union or origin is types.UnionType:
        rules = [_rule_of_type(arg) for arg in typing.get_args(tp)]
        if any(r is None for r in rules):
            return None
        return ParameterRule(frozenset().union(*(r.kinds for r in rules)),
                             tuple(c for r in rules for c in r.classes),
                             tuple(c for r in rules for c in r.choices))
    if tp in _SIMPLE:
        return ParameterRule(frozenset({_SIMPLE[tp]}))
    if inspect.isclass(tp) and tp is not object and origin is None:
        return ParameterRule(frozenset(), (tp,))
    return None


def _rule_of_text(text: str) -> ParameterRule | None:
    """The rule of an annotation left as text (``"float | None"``) when it cannot be resolved."""
    kinds = set()
    for word in (w.strip() for w in text.split("|")):
        tp = type(None) if word == "None" else getattr(builtins, word, None)
        if tp not in _SIMPLE:
            return None
        kinds.add(_SIMPLE[tp])
    return ParameterRule(frozenset(kinds))


def _rule_of_default(default) -> ParameterRule | None:
    if isinstance(default, (bool, np.bool_)):
        return ParameterRule(frozenset({"bool"}))
    if isinstance(default, numbers.Real):
        return ParameterRule(frozenset({"real"}))
    if isinstance(default, str):
        return ParameterRule(frozenset({"str"}))
    return None


def parameter_rules(init: Callable) -> dict[str, ParameterRule | None]:
    """Rule of every keyword parameter of ``init`` (a strategy's ``__init__``), by name."""
    if init in _rules_cache:
        return _rules_cache[init]
    try:
        hints = typing.get_type_hints(init)
    except Exception:  # an annotation that names something not importable here
        hints = None
    rules: dict[str, ParameterRule | None] = {}
    for p in list(inspect.signature(init).parameters.values())[1:]:
        if p.kind not in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD):
            continue
        rule = None
        if hints is not None and p.name in hints:
            rule = _rule_of_type(hints[p.name])
        elif p.annotation is not p.empty:
            ann = p.annotation
            rule = _rule_of_text(ann) if isinstance(ann, str) else _rule_of_type(ann)
        elif p.default is not p.empty:
            rule = _rule_of_default(p.default)
        rules[p.name] = rule
    _rules_cache[init] = rules
    return rules


def _accepts(rule: ParameterRule, value) -> tuple[bool, Any]:
    """Whether ``rule`` accepts ``value``, and the value to pass on."""
    if value is None:
        return "none" in rule.kinds, value
    if rule.choices and any(value == c and type(value) is type(c) for c in rule.choices):
        return True, value
    is_bool = isinstance(value, (bool, np.bool_))
    if "bool" in rule.kinds and is_bool:
        return True, bool(value)
    if "integer" in rule.kinds and isinstance(value, (numbers.Integral, np.integer)) and not is_bool:
        return True, value
    if "real" in rule.kinds and not is_bool:
        number = value
        if isinstance(value, str):
            try:
                number = float(value)
            except ValueError:
                number = None
        if isinstance(number, numbers.Real) and math.isfinite(float(number)):
            return True, number
    if "str" in rule.kinds and isinstance(value, str):
        return True, value
    if rule.classes and isinstance(value, rule.classes):
        return True, value
    return False, value


def check_value(name: str, rule: ParameterRule | None, value):
    """``value`` (converted where the rule says so) or a :class:`ParameterError`."""
    if rule is None:
        return value
    ok, out = _accepts(rule, value)
    if not ok:
        raise ParameterError(f"parameter {name!r} must be {rule.describe()}, got {value!r}")
    return out


def check_arguments(init: Callable, args: tuple, kwargs: dict) -> tuple[tuple, dict]:
    """``(args, kwargs)`` of a call ``init(self, *args, **kwargs)`` with every given
    argument checked against its rule; an argument that does not bind is left to
    ``init`` (which raises its own TypeError)."""
    try:
        bound = inspect.signature(init).bind(None, *args, **kwargs)
    except TypeError:
        return args, kwargs
    rules = parameter_rules(init)
    for name in list(bound.arguments)[1:]:
        if name in rules:
            bound.arguments[name] = check_value(name, rules[name], bound.arguments[name])
    return bound.args[1:], bound.kwargs


def check_defaults(init: Callable) -> None:
    """Every default of ``init`` meets its own rule (a :class:`ParameterError` if not)."""
    rules = parameter_rules(init)
    for p in list(inspect.signature(init).parameters.values())[1:]:
        if p.name in rules and p.default is not p.empty:
            check_value(p.name, rules[p.name], p.default)
