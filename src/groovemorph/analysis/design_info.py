"""What the analysis needs to know about a design, from a Design or a raw design.toml dict
(so ``analyze`` works whether or not groovemorph.design.load accepts the file)."""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["GrooveInfo", "DesignInfo", "describe"]


@dataclass(frozen=True)
class GrooveInfo:
    pattern: str            #: "parallel" | "radial"
    side: str               #: "top" | "bottom"
    depth: float            #: [mm]
    width: float            #: [mm]
    angle: float            #: beta [rad], parallel grooves
    gap: float | None = None  #: [mm], parallel grooves

    @property
    def period_along_x(self) -> float | None:
        """(g + w) / sin(beta) [mm]: the parallel pattern's period along the strip (x)."""
        if self.pattern != "parallel" or not self.gap or not math.sin(self.angle):
            return None
        return (self.gap + self.width) / abs(math.sin(self.angle))


@dataclass(frozen=True)
class DesignInfo:
    """Lengths in mm, angles in rad; None where the design does not say."""

    outline: str
    thickness: float | None = None
    length: float | None = None
    width: float | None = None
    inner_radius: float | None = None
    outer_radius: float | None = None
    angle: float | None = None
    polygon: tuple | None = None
    grooves: tuple = ()
    material: str | None = None
    diffusivity: float | None = None
    #: the model is cut by the symmetry plane x = length / 2 (a half or quarter model)
    symmetry_x: bool = False

    @property
    def side(self) -> int:
        """+1 if the grooves are on the top face (or on both, or none), -1 if all on the bottom."""
        sides = {g.side for g in self.grooves}
        return -1 if sides == {"bottom"} else 1

    @property
    def double_sided(self) -> bool:
        return len({g.side for g in self.grooves}) > 1

    @property
    def inclined(self) -> bool:
        """Parallel grooves not perpendicular to the length axis (helix designs, Fig. 3A)."""
        return any(g.pattern == "parallel" and abs(g.angle - math.pi / 2) > math.radians(1) for g in self.grooves)

    @property
    def max_depth(self) -> dict:
        out = {"top": 0.0, "bottom": 0.0}
        for g in self.grooves:
            out[g.side] = max(out[g.side], g.depth)
        return out

    @property
    def is_disk(self) -> bool:
        """An ungrooved disk (Fig. 2A): a circular polygon, a full annulus of inner radius 0,
        or an outline named disk/circle."""
        if self.grooves:
            return False
        if self.outline in ("disk", "circle"):
            return True
        if self.outline == "annulus_sector" and self.angle and self.angle >= 2 * math.pi - 1e-6 \
                and not self.inner_radius:
            return True
        if self.outline == "polygon" and self.polygon and len(self.polygon) >= 12:
            cx = sum(p[0] for p in self.polygon) / len(self.polygon)
            cy = sum(p[1] for p in self.polygon) / len(self.polygon)
            r = [math.hypot(p[0] - cx, p[1] - cy) for p in self.polygon]
            mean = sum(r) / len(r)
            return mean > 0 and max(abs(x - mean) for x in r) < 0.01 * mean
        return False

    @property
    def disk_centre(self) -> tuple[float, float]:
        if self.outline == "polygon" and self.polygon:
            return (sum(p[0] for p in self.polygon) / len(self.polygon),
                    sum(p[1] for p in self.polygon) / len(self.polygon))
        return (0.0, 0.0)


def _num(value, kind, key):
    if value is None:
        return None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    from ..units import parse

    return parse(value, kind, key)


def _from_dict(d: dict) -> DesignInfo:
    sheet = d.get("sheet", {}) or {}
    outline = str(sheet.get("outline", "rectangle"))
    grooves = []
    for i, g in enumerate(d.get("grooves", []) or []):
        where = f"grooves[{i}]"
        grooves.append(GrooveInfo(str(g.get("pattern", "parallel")), str(g.get("side", "top")),
                                  _num(g.get("depth", 0.0), "length", f"{where}.depth") or 0.0,
                                  _num(g.get("width", 0.0), "length", f"{where}.width") or 0.0,
                                  _num(g.get("angle", math.pi / 2), "angle", f"{where}.angle"),
                                  _num(g.get("gap"), "length", f"{where}.gap")))
    mat = d.get("material", {}) or {}
    diff = _num(mat.get("diffusivity"), "diffusivity", "material.diffusivity")
    name = mat.get("name")
    if diff is None and name:
        try:
            from ..materials import preset

            diff = preset(name).diffusivity
        except Exception:
            diff = None
    pts = sheet.get("points")
    return DesignInfo(
        outline=outline,
        thickness=_num(sheet.get("thickness"), "length", "sheet.thickness"),
        length=_num(sheet.get("length"), "length", "sheet.length"),
        width=_num(sheet.get("width"), "length", "sheet.width"),
        inner_radius=_num(sheet.get("inner_radius"), "length", "sheet.inner_radius"),
        outer_radius=_num(sheet.get("outer_radius"), "length", "sheet.outer_radius"),
        angle=_num(sheet.get("angle"), "angle", "sheet.angle"),
        polygon=tuple(tuple(_num(c, "length", "sheet.points") for c in p) for p in pts) if pts else None,
        grooves=tuple(grooves), material=name, diffusivity=diff,
        symmetry_x=bool((d.get("symmetry", {}) or {}).get("x", False)))


def _from_design(ds) -> DesignInfo:
    o = ds.sheet.outline
    kind = getattr(o, "kind", type(o).__name__.lower())
    grooves = tuple(GrooveInfo(g.pattern, g.side, g.depth, g.width, g.angle, getattr(g, "gap", None))
                    for g in ds.grooves)
    return DesignInfo(outline=kind, thickness=ds.sheet.thickness,
                      length=getattr(o, "length", None), width=getattr(o, "width", None),
                      inner_radius=getattr(o, "inner_radius", None), outer_radius=getattr(o, "outer_radius", None),
                      angle=getattr(o, "angle", None), polygon=getattr(o, "points", None), grooves=grooves,
                      material=ds.material.name, diffusivity=ds.material.diffusivity,
                      symmetry_x=bool(ds.symmetry.x))


def describe(design) -> DesignInfo:
    """DesignInfo from a Design, a design.toml dict, or None (an empty 'unknown' outline)."""
    if design is None:
        return DesignInfo(outline="unknown")
    if isinstance(design, dict):
        return _from_dict(design)
    return _from_design(design)
