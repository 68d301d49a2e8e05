"""What an algorithm's constructor takes: its keyword arguments along the MRO (:func:`constructor_arguments`) and their
type hints (:func:`constructor_types`), and a check of a hyperparameter's value against its hint, so that a value of
the wrong type (a string where SB3 wants an int, a list for a float) is reported by name before it fails somewhere deep
inside training.

Deliberately lenient: a hint it cannot read passes, an integral float passes for an int (YAML's ``1e6`` needs
``!!float``, and rl-zoo3's files use it), a list passes for a tuple, and generic arguments (``dict[str, Any]``'s
key and value types) are not checked."""

from __future__ import annotations

import collections.abc
import inspect
import numbers
import types
import typing
from typing import Any


def constructor_arguments(cls: type) -> tuple[set[str], bool]:
    """Names of the keyword arguments the constructor of ``cls`` takes, and whether that list is complete.

    A mixin's ``__init__(*args, **kwargs)`` forwards to the next class, so signatures are collected along the MRO up
    to the first ``__init__`` without ``**kwargs``; if every one has ``**kwargs`` the list is incomplete.
    """
    names: set[str] = set()
    inits, complete = constructors(cls)
    for init in inits:
        parameters = inspect.signature(init).parameters.values()
        names |= {p.name for p in parameters if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)} - {"self"}
    return names, complete


def constructors(cls: type) -> tuple[list[Any], bool]:
    """The ``__init__`` methods along the MRO of ``cls`` that take its keyword arguments: each class's own, up to the
    first without ``**kwargs`` (then True: they cover every argument) or to the end (False)."""
    inits = []
    for klass in cls.__mro__:
        if "__init__" not in vars(klass):
            continue
        inits.append(klass.__init__)  # type: ignore[misc]
        parameters = inspect.signature(klass.__init__).parameters.values()  # type: ignore[misc]
        if not any(p.kind == p.VAR_KEYWORD for p in parameters):
            return inits, True
    return inits, False


def constructor_types(cls: type) -> dict[str, Any]:
    """The type hints of the keyword arguments of ``cls``'s constructors (along its MRO; the first hint wins)."""
    hints: dict[str, Any] = {}
    for init in constructors(cls)[0]:
        for name, parameter in inspect.signature(init).parameters.items():
            hint = parameter.annotation
            if isinstance(hint, str):  # postponed annotation: resolve it where the constructor was written
                try:
                    hint = eval(hint, getattr(init, "__globals__", {}))
                except Exception:  # a name imported for type checking only: no check for this one
                    continue
            if hint is not inspect.Parameter.empty:
                hints.setdefault(name, hint)
    return hints


def describe(hint: Any) -> str:
    """``hint`` for a message: ``int``, ``float or callable``, ..."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(dict.fromkeys(describe(arg) for arg in typing.get_args(hint)))
    if hint is type(None):
        return "None"
    if origin is collections.abc.Callable or hint is collections.abc.Callable:
        return "callable"
    if origin is typing.Literal:
        return " or ".join(repr(arg) for arg in typing.get_args(hint))
    base = origin or hint
    return getattr(base, "__name__", str(base))


def matches(value: Any, hint: Any) -> bool:
    """Whether ``value`` fits ``hint``, as far as this check looks (see the module docstring)."""
    origin = typing.get_origin(hint)
    if hint is Any or isinstance(hint, (str, typing.TypeVar)):
        return True
    if origin in (typing.Union, types.UnionType):
        return any(matches(value, arg) for arg in typing.get_args(hint))
    if origin is typing.Literal:
        return value in typing.get_args(hint)
    if hint is type(None):
        return value is None
    if origin is collections.abc.Callable or hint is collections.abc.Callable:
        return callable(value)
    if origin is type:
        return isinstance(value, type)
    base = origin or hint
    if not isinstance(base, type):
        return True  # a construct this check does not know
    if base is bool:
        return isinstance(value, bool)
    if base is int:
        integral = isinstance(value, numbers.Integral) or (isinstance(value, float) and value.is_integer())
        return integral and not isinstance(value, bool)
    if base is float:
        return isinstance(value, numbers.Real) and not isinstance(value, bool)
    if base in (tuple, list):
        return isinstance(value, (tuple, list))
    if base is dict:
        return isinstance(value, collections.abc.Mapping)
    return isinstance(value, base)


def as_hinted(value: Any, hint: Any) -> Any:
    """``value``, or ``int(value)`` for an integral float where ``hint`` takes an int but no float (``n_steps: 2e3``
    passes the check, and SB3 would fail on the float)."""
    if isinstance(value, float) and value.is_integer() and matches(value, hint) and not matches(0.5, hint):
        return int(value)
    return value
