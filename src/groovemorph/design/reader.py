"""Reading TOML tables into values while collecting every problem (never stopping at the
first): unknown keys with a "did you mean", missing keys, wrong types, unit errors."""
from __future__ import annotations

import difflib
import math

from ..errors import GroovemorphError
from ..units import parse

_MISSING = object()


def suggest(word, choices) -> str:
    """'; did you mean 'x'?' or ''."""
    hint = difflib.get_close_matches(str(word), list(choices), n=1, cutoff=0.6)
    return f"; did you mean {hint[0]!r}?" if hint else ""


class Reader:
    """Collects one-line problems; every getter returns ``None`` (or the default) on error."""

    def __init__(self):
        self.problems: list[str] = []

    def add(self, msg: str) -> None:
        self.problems.append(msg)

    def table(self, data, key, required=False):
        value = data.get(key, _MISSING)
        if value is _MISSING:
            if required:
                self.add(f"design: missing [{key}] table")
            return None
        if not isinstance(value, dict):
            self.add(f"{key}: expected a table, got {value!r}")
            return None
        return value

    def keys(self, table, allowed, where, unused=None):
        """Report keys of ``table`` not in ``allowed``; ``unused`` maps keys that exist elsewhere
        in the format to a note on why they do not apply here."""
        for key in table:
            if key in allowed:
                continue
            if unused and key in unused:
                self.add(f"{where}.{key}: {unused[key]}")
            else:
                self.add(f"{where}.{key}: unknown key{suggest(key, allowed)}")

    def quantity(self, table, key, kind, where, required=False, default=None):
        value = table.get(key, _MISSING)
        if value is _MISSING:
            if required:
                self.add(f"{where}.{key}: missing (give it with a unit, e.g. {key} = \"{_EXAMPLES[kind]}\")")
            return default
        try:
            return parse(value, kind, f"{where}.{key}")
        except GroovemorphError as exc:
            self.add(str(exc))
            return None

    def choice(self, table, key, choices, where, default=_MISSING):
        value = table.get(key, _MISSING)
        if value is _MISSING:
            if default is _MISSING:
                self.add(f"{where}.{key}: missing (one of {', '.join(choices)})")
                return None
            return default
        if not isinstance(value, str) or value not in choices:
            self.add(f"{where}.{key}: {value!r} is not one of {', '.join(choices)}{suggest(value, choices)}")
            return None
        return value

    def boolean(self, table, key, where, default=False):
        value = table.get(key, default)
        if not isinstance(value, bool):
            self.add(f"{where}.{key}: expected true or false, got {value!r}")
            return None
        return value

    def integer(self, table, key, where, default=None):
        value = table.get(key, _MISSING)
        if value is _MISSING:
            return default
        if isinstance(value, bool) or not isinstance(value, int):
            self.add(f"{where}.{key}: expected a whole number, got {value!r}")
            return None
        return value

    def string(self, table, key, where, default=None):
        value = table.get(key, _MISSING)
        if value is _MISSING:
            return default
        if not isinstance(value, str):
            self.add(f"{where}.{key}: expected a string, got {value!r}")
            return None
        return value

    def point(self, value, where):
        if not (isinstance(value, (list, tuple)) and len(value) == 2):
            self.add(f"{where}: expected a point [\"x mm\", \"y mm\"], got {value!r}")
            return None
        x = self._len(value[0], f"{where}[0]")
        y = self._len(value[1], f"{where}[1]")
        return None if x is None or y is None else (x, y)

    def points(self, table, key, where, required=True):
        value = table.get(key, _MISSING)
        if value is _MISSING:
            if required:
                self.add(f"{where}.{key}: missing (a list of points [[\"0 mm\", \"0 mm\"], ...])")
            return None
        if not isinstance(value, list):
            self.add(f"{where}.{key}: expected a list of points [[\"x mm\", \"y mm\"], ...], got {value!r}")
            return None
        pts = [self.point(p, f"{where}.{key}[{k}]") for k, p in enumerate(value)]
        return None if any(p is None for p in pts) else tuple(pts)

    def _len(self, value, key):
        try:
            return parse(value, "length", key)
        except GroovemorphError as exc:
            self.add(str(exc))
            return None


def finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


_EXAMPLES = {"length": "1.5 mm", "angle": "90 deg", "time": "600 s", "dimensionless": "1"}
