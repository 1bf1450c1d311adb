"""Fabrication limits of a groove pattern: what a mould (stamp or cast) can make.

Lengths in mm. The defaults follow the paper's Methods and Applications: grooves 0.5 to
1.5 mm wide were stamped/cast reliably ("relatively low resolution (groove width, 0.5 to
1.5 mm)"), walls and gaps of 0.5 mm survive demoulding, and a floor of at least 20 % of
the thickness keeps the sheet in one piece (depth <= 0.8 h).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import GroovemorphError
from ..units import format_quantity, is_finite_real


@dataclass(frozen=True)
class FabricationLimits:
    """Limits a proposed (w, g, d) must respect.

    ``min_width`` [mm]: narrowest groove opening; ``min_gap`` [mm]: thinnest wall between
    neighbouring grooves (for radial grooves at the inner radius, where it is thinnest);
    ``max_depth_fraction`` [-]: largest d / h."""

    min_width: float = 0.5
    min_gap: float = 0.5
    max_depth_fraction: float = 0.8

    def __post_init__(self):
        problems = []
        for key in ("min_width", "min_gap"):
            v = getattr(self, key)
            if not (is_finite_real(v) and v > 0):
                problems.append(f"{key} (--{key.replace('_', '-')}) = {v!r} must be a positive length in mm")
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

    def allows(self, width: float, gap: float, depth: float, thickness: float) -> bool:
        return not self.problems(width, gap, depth, thickness)

    def to_dict(self) -> dict:
        return {"min_width": format_quantity(self.min_width, "length"),
                "min_gap": format_quantity(self.min_gap, "length"),
                "max_depth_fraction": self.max_depth_fraction}


def _mm(x):
    return format_quantity(x, "length", digits=6)
