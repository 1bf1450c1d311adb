"""The one place where units are handled.

Internal unit system (stated once, used everywhere inside groovemorph):

    length  mm        time  s        stress / energy density  MPa (= N/mm^2 = mJ/mm^3)
    amount  mol       temperature K  angle  rad

Derived: diffusivity mm^2/s, molar volume mm^3/mol, chemical potential per
molar volume (mu - mu0)/Omega in MPa, gas constant R = 8314.462618 mJ/(mol K).
Design and material files carry units as strings ("1.5 mm", "90 deg", "2e-9 m^2/s");
``parse`` turns them into floats in these units.
"""
from __future__ import annotations

import math
import numbers
import re

import pint

ureg = pint.UnitRegistry()
ureg.formatter.default_format = "~P"  # pint >= 0.24

#: internal unit for each physical kind used in design/material files
INTERNAL = {
    "length": "mm",
    "time": "s",
    "angle": "rad",
    "stress": "MPa",
    "diffusivity": "mm**2/s",
    "molar_volume": "mm**3/mol",
    "temperature": "K",
    "curvature": "1/mm",
    "dimensionless": "",
}

#: gas constant in internal units, mJ/(mol K)
GAS_CONSTANT = 8314.462618


def _dimensionality(kind):
    return ureg.Quantity(1, INTERNAL[kind]).dimensionality


#: a quantity as written: a number first (or nan/inf, which are refused later as not finite),
#: then its unit on the same line
_NUMBER_FIRST = re.compile(r"\s*([-+]?(?:nan|inf)|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)[ \t]*([^\n\r]*)",
                           flags=re.I)


def parse(value, kind: str, key: str = "value") -> float:
    """Parse ``value`` ("1.5 mm") as a quantity of ``kind`` and return it in internal units.

    ``key`` names the entry in error messages. Raises :class:`UnitError` for a bare
    number (except for ``kind='dimensionless'``), an unknown unit, a wrong dimension or
    a non-finite value.
    """
    from .errors import UnitError

    if kind not in INTERNAL:
        raise ValueError(f"unknown quantity kind {kind!r}")
    if isinstance(value, str):
        # a minus sign pasted from a PDF (U+2212) is a minus: pint would drop it, silently
        value = value.replace("\u2212", "-")
        if re.fullmatch(r"\s*[-+]?\d+,\d+\b.*", value):
            raise UnitError(f"{key}: {value.strip()!r}: write numbers with a decimal point and without thousands "
                            f"separators (e.g. {value.strip().replace(',', '.', 1)!r} for a decimal comma)")
    if kind == "dimensionless":
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise UnitError(f"{key}: expected a number, got {value!r}")
        try:
            if isinstance(value, str):
                m = _NUMBER_FIRST.fullmatch(value)   # no expressions: "pi", "1/3" or a unit alone are no numbers
                x = float(ureg.Quantity(float(m.group(1)), m.group(2).strip() or "").to("").magnitude)
            else:
                x = float(value)
        except Exception:
            raise UnitError(f"{key}: {value!r} is not a dimensionless number") from None
        if not math.isfinite(x):
            raise UnitError(f"{key}: value {value!r} is not finite")
        return x
    unit = INTERNAL[kind]
    if isinstance(value, bool) or isinstance(value, (int, float)):
        raise UnitError(f"{key}: {value!r} has no unit; write it with one, e.g. \"{value} {_example_unit(kind)}\"")
    if not isinstance(value, str):
        raise UnitError(f"{key}: expected a quantity with a unit as a string, got {value!r}")
    text = value.strip()
    if kind == "temperature":
        text = text.replace("°C", "degC").replace("° C", "degC")
    m = _NUMBER_FIRST.fullmatch(text)
    if m is None:   # pint would evaluate it: "mm" as 1 mm, "a" as a year, "1 mm\n/4" as 0.25 mm
        raise UnitError(f"{key}: {value!r} is not a number followed by its unit, e.g. \"1.5 {_example_unit(kind)}\"")
    try:
        unit_text = m.group(2).strip()
        if unit_text.startswith("/"):  # "0.078/mm" means 0.078 (1/mm)
            unit_text = "1" + unit_text
        q = ureg.Quantity(float(m.group(1)), unit_text)
    except Exception as exc:  # pint raises several error types
        raise UnitError(f"{key}: cannot read {value!r} as a quantity ({type(exc).__name__}: {exc}"
                        f"{_case_hint(m.group(1), m.group(2).strip(), kind)})") from None
    if not isinstance(q, ureg.Quantity) or q.unitless:
        raise UnitError(f"{key}: {value!r} has no unit; write it with one, e.g. \"{value} {_example_unit(kind)}\"")
    if q.dimensionality != _dimensionality(kind):
        article = "an" if kind[0] in "aeiou" else "a"
        raise UnitError(f"{key}: {value!r} is not {article} {kind.replace('_', ' ')} "
                        f"(expected a unit like {_example_unit(kind)}{_case_hint(m.group(1), unit_text, kind)})")
    x = float(q.to(unit).magnitude)
    if not math.isfinite(x):
        raise UnitError(f"{key}: value {value!r} is not finite")
    return x


def _case_hint(number: str, unit_text: str, kind: str) -> str:
    """"; units are case-sensitive: did you mean '15 mm'?" when the unit in lower case is one of
    ``kind`` ("15 MM" reads as megamolar), else ""."""
    lower = unit_text.lower()
    if lower == unit_text:
        return ""
    try:
        if ureg.Quantity(1.0, lower).dimensionality == _dimensionality(kind):
            return f"; units are case-sensitive: did you mean '{number} {lower}'?"
    except Exception:  # noqa: BLE001 -- pint raises several error types; no hint then
        pass
    return ""


def _example_unit(kind):
    return {"length": "mm", "time": "s", "angle": "deg", "stress": "MPa", "diffusivity": "m^2/s",
            "molar_volume": "m^3/mol", "temperature": "K", "curvature": "1/mm"}.get(kind, "")


def format_quantity(x: float, kind: str, unit: str | None = None, digits: int = 12) -> str:
    """Inverse of :func:`parse`: float in internal units -> string with a unit ("1.5 mm")."""
    unit = unit or {"angle": "deg"}.get(kind, INTERNAL[kind])
    q = ureg.Quantity(x, INTERNAL[kind]).to(unit) if unit != INTERNAL[kind] else ureg.Quantity(x, unit)
    mag = float(f"{q.magnitude:.{digits}g}")
    if mag == int(mag) and abs(mag) < 1e15:
        mag_s = str(int(mag))
    else:
        mag_s = repr(mag)
    return f"{mag_s} {unit}".strip() if unit else mag_s


def exact_quantity(x: float, kind: str, unit: str | None = None) -> str:
    """``x`` (internal units) as a quantity string that :func:`parse` reads back to exactly ``x``:
    in ``unit`` (default: the kind's, degrees for angles) with 12 significant digits when they
    suffice, more when not; in the internal unit when no decimal in ``unit`` converts back to
    ``x`` (the conversion's rounding: 2.2e-3 mm^2/s is no m^2/s decimal's image)."""
    same_unit = (unit or {"angle": "deg"}.get(kind, INTERNAL[kind])) == INTERNAL[kind]
    for digits in (12, 15, 16, 17):
        if same_unit:   # no conversion: exact as soon as the digits carry the float
            if float(f"{x:.{digits}g}") == x:
                return format_quantity(x, kind, unit, digits=digits)
            continue
        text = format_quantity(x, kind, unit, digits=digits)
        if parse(text, kind) == x:
            return text
    if same_unit or not math.isfinite(x):
        return format_quantity(x, kind, unit, digits=17)
    return exact_quantity(x, kind, INTERNAL[kind])


def is_real(value) -> bool:
    """A real number given in Python (int, float, a numpy scalar), not a bool (True is an int
    to Python, no length); finiteness is the caller's to check."""
    return isinstance(value, numbers.Real) and type(value).__name__ not in ("bool", "bool_")


def is_finite_real(value) -> bool:
    """:func:`is_real` and finite."""
    return is_real(value) and math.isfinite(value)
