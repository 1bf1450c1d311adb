"""Fabrication limits of a groove pattern: what a mould (stamp or cast) can make.

Lengths in mm. The defaults follow the paper's Methods and Applications: grooves 0.5 to
1.5 mm wide were stamped/cast reliably ("relatively low resolution (groove width, 0.5 to
1.5 mm)"), walls and gaps of 0.5 mm survive demoulding, and a floor of at least 20 % of
the thickness keeps the sheet in one piece (depth <= 0.8 h).

The numbers the inverse chooses (the solved length, the groove angle beta, a cone's angular
period, a peak time) are rounded to ``length_step``, ``angle_step`` and ``time_step`` before
the design's prediction is made, so a design file says "gap = 2.415 mm", not
"2.4145334277527843 mm", and what is predicted is what the file holds. 1 um and 0.01 deg are
finer than stamps and moulds are made (the paper's: 0.5-1.5 mm grooves) and move the predicted
curvature by < 0.1 %; a peak time to 0.1 s sits on the flat top of the history.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import GroovemorphError
from ..units import format_quantity, is_finite_real, parse


@dataclass(frozen=True)
class FabricationLimits:
    """Limits a proposed (w, g, d) must respect.

    ``min_width`` [mm]: narrowest groove opening; ``min_gap`` [mm]: thinnest wall between
    neighbouring grooves (for radial grooves at the inner radius, where it is thinnest);
    ``max_depth_fraction`` [-]: largest d / h; ``length_step`` [mm], ``angle_step`` [rad],
    ``time_step`` [s]: what the inverse's chosen numbers are rounded to (module docstring;
    0 = not rounded)."""

    min_width: float = 0.5
    min_gap: float = 0.5
    max_depth_fraction: float = 0.8
    length_step: float = 0.001
    angle_step: float = math.radians(0.01)
    time_step: float = 0.1

    def __post_init__(self):
        problems = []
        for key in ("min_width", "min_gap"):
            v = getattr(self, key)
            if not (is_finite_real(v) and v > 0):
                problems.append(f"{key} (--{key.replace('_', '-')}) = {v!r} must be a positive length in mm")
        for key, kind in (("length_step", "length"), ("angle_step", "angle"), ("time_step", "time")):
            v = getattr(self, key)
            if not (is_finite_real(v) and v >= 0):
                problems.append(f"{key} (--{key.replace('_', '-')}) = {v!r} must be a {kind} >= 0 (0: not rounded)")
        f = self.max_depth_fraction
        if not (is_finite_real(f) and 0 < f < 1):
            problems.append(f"max_depth_fraction (--max-depth-fraction) = {f!r} must lie in (0, 1)")
        if problems:
            raise GroovemorphError("fabrication limits: " + "; ".join(problems))

    def max_depth(self, thickness: float) -> float:
        """Deepest groove allowed in a sheet of ``thickness`` [mm], in mm."""
        return self.max_depth_fraction * thickness

    def problems(self, width: float, gap: float, depth: float, thickness: float, tol: float = 1e-9) -> list[str]:
        """The limits broken by grooves of ``width``, ``gap``, ``depth`` on a sheet of
        ``thickness`` (all mm), as one-line messages (empty = within limits)."""
        out = []
        if width < self.min_width - tol:
            out.append(f"groove width {_mm(width)} < minimum {_mm(self.min_width)}")
        if gap < self.min_gap - tol:
            out.append(f"gap {_mm(gap)} < minimum wall {_mm(self.min_gap)}")
        if depth > self.max_depth(thickness) + tol:
            out.append(f"depth {_mm(depth)} > {self.max_depth_fraction:g} x thickness {_mm(thickness)}")
        return out

    def round_length(self, x: float, lo: float = -math.inf, hi: float = math.inf) -> float:
        """``x`` [mm] to the nearest multiple of ``length_step`` within [lo, hi] (module docstring)."""
        return _snap(x, self.length_step, lo, hi, "length", 1.0)

    def round_angle(self, x: float, lo: float = -math.inf, hi: float = math.inf) -> float:
        """``x`` [rad] to the nearest multiple of ``angle_step`` within [lo, hi], as the design
        file's degrees read back."""
        return _snap(x, self.angle_step, lo, hi, "angle", math.pi / 180.0)

    def round_time(self, x: float, lo: float = -math.inf, hi: float = math.inf) -> float:
        """``x`` [s] to the nearest multiple of ``time_step`` within [lo, hi]."""
        return _snap(x, self.time_step, lo, hi, "time", 1.0)

    def allows(self, width: float, gap: float, depth: float, thickness: float) -> bool:
        return not self.problems(width, gap, depth, thickness)

    def to_dict(self) -> dict:
        return {"min_width": format_quantity(self.min_width, "length"),
                "min_gap": format_quantity(self.min_gap, "length"),
                "max_depth_fraction": self.max_depth_fraction,
                "length_step": format_quantity(self.length_step, "length"),
                "angle_step": format_quantity(self.angle_step, "angle"),
                "time_step": format_quantity(self.time_step, "time")}


def _snap(x: float, step: float, lo: float, hi: float, kind: str, unit: float) -> float:
    """``x`` (internal units) to the multiple of ``step`` nearest to it within [lo, hi], as the
    decimal in the design file's unit (``unit``: internal units per file unit) reads back: the
    design written and read again holds the same float. ``x`` itself where no multiple lies
    within [lo, hi] or the step is 0."""
    if not step > 0:
        return x
    n = round(x / step)
    for k in (n, n + 1, n - 1):
        y = k * step
        if lo - 1e-12 <= y <= hi + 1e-12:
            shown = float(f"{y / unit:.12g}")   # the decimal the file will say (12 digits: no float noise)
            return parse(f"{shown!r} {_FILE_UNIT[kind]}", kind)
    return x


_FILE_UNIT = {"length": "mm", "angle": "deg", "time": "s"}


def _mm(x):
    return format_quantity(x, "length", digits=6)
