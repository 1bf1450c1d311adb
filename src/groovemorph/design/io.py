"""Design files: TOML <-> :class:`~groovemorph.design.model.Design`.

``load``/``loads``/``from_dict`` collect every problem of a file (units, unknown keys,
unknown material, values that break a rule of :mod:`.validate`) and raise one
:class:`~groovemorph.errors.DesignError` listing them all. ``to_dict``/``dumps``/``save``
write every quantity with its unit, exactly (re-reading gives the same floats), and an
outline read from SVG/DXF as its polygon (so a written design needs no other file).
"""
from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path

import tomli_w

from .. import materials
from ..errors import DesignError, GroovemorphError
from ..units import exact_quantity
from .model import AnnulusSector, Design, Polygon, Rectangle, Sheet
from .reader import Reader
from .sections import (TOP_KEYS, read_groove, read_mesh, read_protocol, read_sheet, read_symmetry)


def load(path) -> Design:
    """Read and validate a design file; ``name`` defaults to the file's stem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")   # a byte-order mark (some Windows editors) is no TOML
    except FileNotFoundError:
        from ..examples import closest_example, list_examples

        hint = ""
        if len(path.parts) == 1:   # a bare name: perhaps a misspelt example
            close = closest_example(path.name)
            hint = (f" ({'did you mean ' + repr(close) + '? ' if close else ''}the built-in examples, by bare "
                    f"name or as builtin:NAME: {', '.join(list_examples())})")
        raise DesignError(f"{path}: no such file{hint}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DesignError(f"{path}: cannot read ({exc})") from None
    return loads(text, base_dir=path.parent, default_name=path.stem, source=str(path))


def load_design(name) -> Design:
    """Read and validate a design file, or a built-in example by its bare name ("pasta_strip":
    ``groovemorph.examples.list_examples()``); a file of that name in the working folder wins."""
    from ..examples import resolve

    return load(resolve(name))


def loads(text: str, base_dir=None, default_name: str = "design", source: str = "design") -> Design:
    """Parse and validate design TOML text; files named in it are relative to ``base_dir``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(f"{source}: not valid TOML ({exc})") from None
    data.setdefault("name", default_name)
    return from_dict(data, base_dir)


def from_dict(data: dict, base_dir=None) -> Design:
    """Build and validate a design from TOML tables (the format of README.md, "Design files",
    and examples/README.md); raises DesignError with every problem found."""
    from .validate import collect_problems

    r = Reader()
    r.keys(data, TOP_KEYS, "design")
    name = r.string(data, "name", "design", default="design")
    min_wall = r.quantity(data, "min_wall", "length", "design", default=0.1)
    material = _read_material(r, data, base_dir)
    sheet_t = r.table(data, "sheet", required=True)
    sheet, thickness = read_sheet(r, sheet_t, base_dir) if sheet_t is not None else (None, None)
    raw_grooves = data.get("grooves", [])
    if not isinstance(raw_grooves, list):
        r.add("grooves: expected [[grooves]] tables")
        raw_grooves = []
    groups = [(i, read_groove(r, t, i)) for i, t in enumerate(raw_grooves)]
    protocol, protocol_ok = read_protocol(r, r.table(data, "protocol"))
    symmetry = read_symmetry(r, r.table(data, "symmetry"))
    mesh = read_mesh(r, r.table(data, "mesh"))
    ok = [(i, g) for i, g in groups if g is not None]
    design = Design(material=material or materials.preset("pdms"),
                    sheet=sheet or Sheet(Rectangle(1.0, 1.0), 1.0),
                    grooves=tuple(g for _, g in ok),
                    protocol=protocol,
                    symmetry=symmetry or _default("symmetry"),
                    mesh=mesh or _default("mesh"),
                    name=name if name is not None else "design",
                    min_wall=min_wall if min_wall is not None else 0.1)
    problems = r.problems + collect_problems(design, indices=[i for i, _ in ok], sheet_ok=sheet is not None,
                                             thickness=thickness, protocol_ok=protocol_ok)
    if problems:
        raise DesignError(problems)
    return design


def _default(name):
    return {f.name: f for f in dataclasses.fields(Design)}[name].default_factory()


def _read_material(r: Reader, data, base_dir=None):
    raw = data.get("material")
    if raw is None:
        r.add("design: missing [material] table (name = \"pdms\" or \"pasta\", or a full parameter set)")
        return None
    if isinstance(raw, str):
        raw = {"file": raw} if raw.lower().endswith(".toml") else {"name": raw}
    if not isinstance(raw, dict):
        r.add(f"material: expected a table, a preset name or a material file, got {raw!r}")
        return None
    try:
        if "file" in raw:
            return _material_file(raw, base_dir)
        return materials.from_dict(raw, where="material")
    except GroovemorphError as exc:
        r.add(str(exc))
        return None


def _material_file(raw: dict, base_dir):
    """[material] file = "fit.toml" (a material file as `groovemorph fit --material-out` writes,
    relative to the design file), its other keys overriding that file's values."""
    from pathlib import Path

    file = raw["file"]
    if not isinstance(file, str) or not file:
        raise GroovemorphError(f"material.file: expected the path of a material TOML file, got {file!r}")
    path = Path(file)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    material = materials.load(path)
    overrides = {k: v for k, v in raw.items() if k != "file"}
    if not overrides:
        return material
    return materials.from_dict({**materials.to_dict(material), **overrides}, where=f"material (from {file})")


# ---------------------------------------------------------------- writing


def fmt(x: float, kind: str, unit: str | None = None) -> str:
    """``x`` (internal units) as a quantity string that parses back to exactly ``x``
    (:func:`groovemorph.units.exact_quantity`)."""
    return exact_quantity(x, kind, unit)


def _point(p):
    return [fmt(p[0], "length"), fmt(p[1], "length")]


def _material_dict(m) -> dict:
    base = materials.PRESETS.get(m.name.lower())
    if base == m:
        return {"name": m.name}
    full = materials.to_dict(m)
    out = {"name": m.name}
    for key, (field, kind) in materials.FIELDS.items():
        value = getattr(m, field)
        if base is not None and getattr(base, field) == value:
            continue
        if kind == "dimensionless":
            out[key] = value
        else:
            unit = full[key].split(" ", 1)[1] if " " in full[key] else None
            out[key] = fmt(value, kind, unit)
    return out


def _sheet_dict(sheet: Sheet) -> dict:
    o = sheet.outline
    if isinstance(o, Rectangle):
        out = {"outline": "rectangle", "length": fmt(o.length, "length"), "width": fmt(o.width, "length")}
    elif isinstance(o, AnnulusSector):
        out = {"outline": "annulus_sector", "inner_radius": fmt(o.inner_radius, "length"),
               "outer_radius": fmt(o.outer_radius, "length"), "angle": fmt(o.angle, "angle")}
        if o.outer_circle is not None:
            out["outer_circle"] = [_point(p) for p in o.outer_circle]
    elif isinstance(o, Polygon):
        out = {"outline": "polygon", "points": [_point(p) for p in o.points]}
        if o.source is not None:
            out["source"] = o.source
    else:
        raise TypeError(f"unknown outline {o!r}")
    out["thickness"] = fmt(sheet.thickness, "length")
    return out


def _groove_dict(g) -> dict:
    out = {"pattern": g.pattern, "side": g.side, "width": fmt(g.width, "length")}
    if g.gap is not None:
        out["gap"] = fmt(g.gap, "length")
    out["depth"] = fmt(g.depth, "length")
    if g.pattern == "parallel":
        out["angle"] = fmt(g.angle, "angle")
    out["wall_tilt"] = fmt(g.wall_tilt, "angle")
    if g.pattern == "radial":
        if g.angular_period is not None:
            out["angular_period"] = fmt(g.angular_period, "angle")
        out["center"] = _point(g.center)
        for key in ("inner_radius", "outer_radius"):
            if getattr(g, key) is not None:
                out[key] = fmt(getattr(g, key), "length")
    if g.count is not None:
        out["count"] = g.count
    if g.offset != 0.0:
        out["offset"] = fmt(g.offset, "angle" if g.pattern == "radial" else "length")
    if g.region is not None:
        out["region"] = {k: fmt(getattr(g.region, k), "length") for k in ("xmin", "xmax", "ymin", "ymax")
                         if abs(getattr(g.region, k)) != float("inf")}
    return out


def to_dict(design: Design) -> dict:
    """The design as TOML tables, every quantity a string with its unit (mm, deg, s)."""
    p = design.protocol
    stages = []
    for s in p.stages:
        st = {"kind": s.kind, "duration": fmt(s.duration, "time")}
        if s.t_d is not None:
            st["t_d"] = fmt(s.t_d, "time")
        stages.append(st)
    protocol = {"stages": stages}
    if p.switch_width is not None:
        protocol["switch_width"] = fmt(p.switch_width, "time")
    out = {"name": design.name, "min_wall": fmt(design.min_wall, "length"),
           "material": _material_dict(design.material), "sheet": _sheet_dict(design.sheet),
           "grooves": [_groove_dict(g) for g in design.grooves], "protocol": protocol,
           "symmetry": {"x": design.symmetry.x, "y": design.symmetry.y}}
    mesh = {k: fmt(getattr(design.mesh, k), "length") for k in ("size", "groove_size", "corner_radius")
            if getattr(design.mesh, k) is not None}
    if design.mesh.corner_segments is not None:
        mesh["corner_segments"] = design.mesh.corner_segments
    if mesh:
        out["mesh"] = mesh
    if not out["grooves"]:
        del out["grooves"]
    return out


_POINT_LIST = re.compile(r"\[\n\s*(\"[^\"\n]*\"),\n\s*(\"[^\"\n]*\"),\n\s*\]")


def dumps(design: Design) -> str:
    """The design as TOML text (points written one per line)."""
    text = tomli_w.dumps(to_dict(design))
    return _POINT_LIST.sub(r"[\1, \2]", text)


def save(design: Design, path) -> None:
    """Write the design as a TOML file (loadable by :func:`load`)."""
    Path(path).write_text(dumps(design), encoding="utf-8")
