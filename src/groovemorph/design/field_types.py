"""The Python types of a design's fields (and of solver settings read back), checked against
the dataclasses' annotations.

A design read from a file has the right types by construction (the reader parses every value);
one built or changed in Python may not (``GrooveGroup(depth="1 mm")``, ``mesh=None``), and the
design rules would then fail with a TypeError deep inside. :func:`type_problems` lists such
fields first, one line each, in the design rules' naming (``grooves[0].depth``)."""
from __future__ import annotations

import dataclasses
import functools
import numbers
import types
import typing

import numpy as np

from ..materials import Material
from ..units import is_real

#: how an expected type reads in a message (a Material is not walked: Material.check checks it)
_NAMES = {float: "a number", int: "a whole number", bool: "True or False", str: "a string",
          type(None): "None"}


@functools.cache
def _hints(cls) -> dict:
    return typing.get_type_hints(cls)


def type_problems(obj, where: str = "design") -> list[str]:
    """Fields of ``obj`` (a design dataclass) whose value does not have the annotated type."""
    out = []
    hints = _hints(type(obj))
    for f in dataclasses.fields(obj):
        out += _against(getattr(obj, f.name), hints[f.name], f"{where}.{f.name}")
    return out


def field_problems(cls, name: str, value, where: str) -> list[str]:
    """``value`` against the annotation of field ``name`` of the dataclass ``cls`` (a design's
    or the solver settings'): one line if it does not have the annotated type, else none."""
    return _against(value, _hints(cls)[name], where)


def _describe(t) -> str:
    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_describe(a) for a in args)
    if origin is typing.Literal:
        return " or ".join(repr(a) for a in args)
    if origin is tuple:
        return "a sequence"
    name = getattr(t, "__name__", str(t))
    return _NAMES.get(t, f"{'an' if name[:1] in 'AEIOU' else 'a'} {name}")


def _matches(v, t) -> bool:
    if t is float:
        return is_real(v)
    if t is int:
        return is_real(v) and isinstance(v, numbers.Integral)
    if t is bool:
        return isinstance(v, (bool, np.bool_))
    return isinstance(v, t)


def _against(v, t, where) -> list[str]:
    origin, args = typing.get_origin(t), typing.get_args(t)
    if origin in (typing.Union, types.UnionType):
        for a in args:   # one of the union's dataclasses (an outline): what is wrong inside it
            if dataclasses.is_dataclass(a) and isinstance(v, a):
                return _against(v, a, where)
        for a in args:
            if not _against(v, a, where):
                return []
        if v is not None and type(None) in args and len(args) == 2:   # "float | None": say what is wrong inside
            return _against(v, next(a for a in args if a is not type(None)), where)
        return [f"{where}: {v!r} is not {_describe(t)}"]
    if origin is typing.Literal:
        return [] if isinstance(v, str) and v in args else [f"{where}: {v!r} is not {_describe(t)}"]
    if origin is tuple:
        if not isinstance(v, (tuple, list, np.ndarray)):
            return [f"{where}: {v!r} is not a sequence ({_describe_items(args)})"]
        items = args[:1] * len(v) if len(args) == 2 and args[1] is Ellipsis else args
        if len(items) != len(v):
            return [f"{where}: {len(v)} values where {len(items)} are needed"]
        out = []
        for k, (x, a) in enumerate(zip(v, items)):
            out += _against(x, a, f"{where}[{k}]")
        return out
    if dataclasses.is_dataclass(t):
        if not isinstance(v, t):
            return [f"{where}: {v!r} is not {_describe(t)}"]
        return [] if t is Material else type_problems(v, where)
    return [] if _matches(v, t) else [f"{where}: {v!r} is not {_describe(t)}"]


def _describe_items(args) -> str:
    if len(args) == 2 and args[1] is Ellipsis:
        return f"of {_describe(args[0])}"
    return f"of {len(args)} values"
