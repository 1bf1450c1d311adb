"""TOML tables -> design dataclasses, one function per table. Every problem goes to the
:class:`~groovemorph.design.reader.Reader`; a function returns ``None`` when its table
could not be built. Value rules (positive, fits, ...) live in :mod:`.validate`."""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import GroovemorphError
from .model import (STAGE_KINDS, AnnulusSector, GrooveGroup, MeshSettings, Polygon, Protocol, Rectangle,
                    Region, Sheet, Stage, Symmetry)
from .reader import Reader
from .shapes import counter_clockwise

OUTLINE_KEYS = {
    "rectangle": ("length", "width"),
    "annulus_sector": ("inner_radius", "outer_radius", "angle", "outer_circle"),
    "polygon": ("points", "source"),
    "file": ("path", "scale"),
}
SHEET_KEYS = ("outline", "thickness")
GROOVE_KEYS = ("pattern", "side", "width", "gap", "depth", "wall_tilt", "count", "offset", "region")
PARALLEL_KEYS = ("angle",)
RADIAL_KEYS = ("angular_period", "center", "inner_radius", "outer_radius")
REGION_KEYS = ("xmin", "xmax", "ymin", "ymax")
STAGE_KEYS = ("kind", "duration", "t_d")
PROTOCOL_KEYS = ("stages", "switch_width")
TOP_KEYS = ("name", "min_wall", "material", "sheet", "grooves", "protocol", "symmetry", "mesh")


def _count(r: Reader) -> int:
    return len(r.problems)


def read_sheet(r: Reader, t: dict, base_dir) -> tuple[Sheet | None, float | None]:
    """The sheet (None if any problem) and its thickness (None if unreadable)."""
    before = _count(r)
    kind = r.choice(t, "outline", tuple(OUTLINE_KEYS), "sheet", default="rectangle")
    allowed = SHEET_KEYS + (OUTLINE_KEYS[kind] if kind else sum(OUTLINE_KEYS.values(), ()))
    unused = {k: f"not used by outline {kind!r} (it belongs to outline {o!r})"
              for o, ks in OUTLINE_KEYS.items() for k in ks if kind and o != kind}
    r.keys(t, allowed, "sheet", unused)
    thickness = r.quantity(t, "thickness", "length", "sheet", required=True)
    outline = None
    if kind == "rectangle":
        L = r.quantity(t, "length", "length", "sheet", required=True)
        W = r.quantity(t, "width", "length", "sheet", required=True)
        if None not in (L, W):
            outline = Rectangle(L, W)
    elif kind == "annulus_sector":
        circle = None
        if "outer_circle" in t:
            raw = t["outer_circle"]
            if not (isinstance(raw, list) and len(raw) == 3):
                r.add(f"sheet.outer_circle: expected three points [[\"0 mm\", \"36 mm\"], [\"24 mm\", \"0 mm\"], "
                      f"[\"-24 mm\", \"0 mm\"]], got {raw!r}")
            else:
                circle = r.points(t, "outer_circle", "sheet")
        r1 = r.quantity(t, "inner_radius", "length", "sheet", required=True)
        r2 = r.quantity(t, "outer_radius", "length", "sheet", required=circle is None)
        angle = r.quantity(t, "angle", "angle", "sheet", required=True)
        if r2 is None and circle is not None and "outer_radius" not in t:
            from .shapes import circle_through

            try:
                (cx, cy), rho = circle_through(circle)
                r2 = math.hypot(cx, cy) + rho
            except ValueError:
                r.add("sheet.outer_circle: the three points are collinear, they define no circle")
        if None not in (r1, r2, angle):
            outline = AnnulusSector(r1, r2, angle, circle)
    elif kind == "polygon":
        pts = r.points(t, "points", "sheet")
        source = r.string(t, "source", "sheet")
        if pts is not None:   # counter-clockwise, as the 3D geometry needs (either way is accepted)
            outline = Polygon(counter_clockwise(pts), source)
    elif kind == "file":
        outline = _read_file_outline(r, t, base_dir)
    if _count(r) > before or outline is None or thickness is None:
        return None, thickness
    return Sheet(outline, thickness), thickness


def _read_file_outline(r: Reader, t: dict, base_dir):
    from .outline_file import read_outline

    name = r.string(t, "path", "sheet")
    if name is None:
        if "path" not in t:
            r.add("sheet.path: missing (the SVG or DXF file with the outline, relative to the design file)")
        return None
    scale = r.quantity(t, "scale", "dimensionless", "sheet", default=1.0)
    if scale is None:
        return None
    if not scale > 0:
        r.add(f"sheet.scale: {scale} must be positive")
        return None
    path = Path(name)
    if not path.is_absolute():
        path = Path(base_dir or ".") / path
    try:
        pts = read_outline(path, scale)
    except GroovemorphError as exc:
        r.add(f"sheet.path: {exc}")
        return None
    return Polygon(pts, source=name)   # read_outline returns it counter-clockwise


def read_region(r: Reader, raw, where) -> Region | None:
    if not isinstance(raw, dict):
        r.add(f"{where}: expected a table {{xmin = \"0 mm\", xmax = \"10 mm\", ...}}, got {raw!r}")
        return None
    before = _count(r)
    r.keys(raw, REGION_KEYS, where)
    vals = {k: r.quantity(raw, k, "length", where) for k in REGION_KEYS if k in raw}
    if _count(r) > before:
        return None
    return Region(**vals)


def read_groove(r: Reader, t: dict, i: int) -> GrooveGroup | None:
    where = f"grooves[{i}]"
    if not isinstance(t, dict):
        r.add(f"{where}: expected a table ([[grooves]]), got {t!r}")
        return None
    before = _count(r)
    pattern = r.choice(t, "pattern", ("parallel", "radial"), where)
    side = r.choice(t, "side", ("top", "bottom"), where, default="top")
    extra = {"parallel": PARALLEL_KEYS, "radial": RADIAL_KEYS}.get(pattern, PARALLEL_KEYS + RADIAL_KEYS)
    unused = {}
    if pattern == "parallel":
        unused = {k: "applies to radial grooves only" for k in RADIAL_KEYS}
    elif pattern == "radial":
        unused = {"angle": "applies to parallel grooves only (radial grooves follow rays from center; "
                           "use angular_period or gap)"}
    r.keys(t, GROOVE_KEYS + extra, where, unused)
    kw = dict(pattern=pattern, side=side)
    kw["width"] = r.quantity(t, "width", "length", where, required=True)
    kw["depth"] = r.quantity(t, "depth", "length", where, required=True)
    kw["gap"] = r.quantity(t, "gap", "length", where, required=pattern == "parallel")
    kw["wall_tilt"] = r.quantity(t, "wall_tilt", "angle", where, default=0.0)
    kw["count"] = r.integer(t, "count", where)
    kw["offset"] = r.quantity(t, "offset", "angle" if pattern == "radial" else "length", where, default=0.0)
    if "region" in t:
        kw["region"] = read_region(r, t["region"], f"{where}.region")
    if pattern == "parallel":
        kw["angle"] = r.quantity(t, "angle", "angle", where, default=math.pi / 2)
    elif pattern == "radial":
        kw["angular_period"] = r.quantity(t, "angular_period", "angle", where)
        if "gap" in t and "angular_period" in t:
            r.add(f"{where}: give gap (at the inner radius) or angular_period, not both")
        elif "gap" not in t and "angular_period" not in t:
            r.add(f"{where}: radial grooves need gap (at the inner radius) or angular_period")
        if "center" in t:
            kw["center"] = r.point(t["center"], f"{where}.center")
        kw["inner_radius"] = r.quantity(t, "inner_radius", "length", where)
        kw["outer_radius"] = r.quantity(t, "outer_radius", "length", where)
    if _count(r) > before:
        return None
    return GrooveGroup(**kw)


def read_protocol(r: Reader, t: dict | None) -> tuple[Protocol, bool]:
    """The protocol and whether it was read without problems (if not, stages hold None
    where a value could not be read, so value rules can still check the rest)."""
    if t is None:
        return Protocol(), True
    before = _count(r)
    r.keys(t, PROTOCOL_KEYS, "protocol")
    raw = t.get("stages")
    stages = []
    if raw is None:
        r.add("protocol.stages: missing (e.g. stages = [{ kind = \"swell\", duration = \"600 s\" }])")
    elif not isinstance(raw, list):
        r.add(f"protocol.stages: expected a list of {{kind, duration}} tables, got {raw!r}")
    else:
        for k, st in enumerate(raw):
            where = f"protocol.stages[{k}]"
            if not isinstance(st, dict):
                r.add(f"{where}: expected a table {{ kind = \"swell\", duration = \"600 s\" }}, got {st!r}")
                stages.append(Stage(None, None))   # placeholder: keeps the stage count for the rules
                continue
            r.keys(st, STAGE_KEYS, where)
            kind = r.choice(st, "kind", STAGE_KINDS, where)
            dur = r.quantity(st, "duration", "time", where, required=True)
            t_d = r.quantity(st, "t_d", "time", where)
            stages.append(Stage(kind, dur, t_d))
    switch = r.quantity(t, "switch_width", "time", "protocol")
    return Protocol(tuple(stages), switch), _count(r) == before


def read_symmetry(r: Reader, t: dict | None) -> Symmetry | None:
    if t is None:
        return Symmetry()
    before = _count(r)
    r.keys(t, ("x", "y"), "symmetry")
    x, y = r.boolean(t, "x", "symmetry"), r.boolean(t, "y", "symmetry")
    return None if _count(r) > before else Symmetry(x, y)


def read_mesh(r: Reader, t: dict | None) -> MeshSettings | None:
    if t is None:
        return MeshSettings()
    before = _count(r)
    r.keys(t, ("size", "groove_size", "corner_radius", "corner_segments"), "mesh")
    size = r.quantity(t, "size", "length", "mesh")
    gsize = r.quantity(t, "groove_size", "length", "mesh")
    radius = r.quantity(t, "corner_radius", "length", "mesh")
    segments = r.integer(t, "corner_segments", "mesh")
    return None if _count(r) > before else MeshSettings(size, gsize, radius, segments)
