"""Design rules. Each problem is one line naming the offending table/group and value, e.g.
``grooves[1] (top, parallel): depth 2 mm >= sheet thickness 2 mm``. :func:`validate`
returns them all (empty list = valid design); loading a file raises them all at once."""
from __future__ import annotations

import dataclasses
import math
import re

from shapely.ops import unary_union
from shapely.validation import explain_validity

from ..units import format_quantity
from .layout import _bands, footprint, label, layout_group
from .model import STAGE_KINDS, AnnulusSector, Design, GrooveGroup, Polygon, Rectangle
from .shapes import circle_through, outline_polygon, signed_area

_AREA_EPS = 1e-9
#: allowed segments of a rounded corner per 90 deg (mesh.corner_segments): 2 is the coarsest
#: polyline that still rounds; beyond 48 the arc's segments are far below any layer height
MIN_CORNER_SEGMENTS, MAX_CORNER_SEGMENTS = 2, 48
#: smallest length of a feature the solid is built from [mm] (1 um): sheet sizes, groove
#: width/gap/depth/bottom width, floors and walls left between grooves, regions, mesh sizes.
#: OpenCASCADE merges whatever is closer than its tolerance (Precision::Confusion, 1e-7 in the
#: mm units of the models): a groove 1e-7 mm deep or wide vanishes from the solid without a
#: word, and at 1e-9 mm `mesh` failed ("BRep_API: command not done"), the 2D mesher hung and
#: `mould --kind cast` silently dropped the ridges. 1 um keeps four orders of magnitude above
#: that tolerance (a 1 um deep groove in a 10 mm square builds and meshes in 3D), and is well
#: below anything the PDMS moulds or pasta dies of the paper make (grooves of 0.1-2 mm).
MIN_FEATURE = 1e-3
#: the largest length a design may have [mm]: 10 m, far beyond any sheet of the paper (tens of
#: mm) and far below where the geometry kernel breaks (a 1e12 mm sheet crashed the mesher, a
#: 1e300 mm one overflowed the area's integral)
MAX_LENGTH = 1e4
#: groove groups a design may have: the paper's designs have 1-4; checking groups against each
#: other grows fast (50 took ~8 s, 300 more than 90 s)
MAX_GROUPS = 50


def _mm(x):
    return format_quantity(x, "length", digits=6)


def _deg(x):
    return format_quantity(x, "angle", digits=6)


def _tiny(where, what, value):
    """The problem of a positive length below :data:`MIN_FEATURE` (None if it is not); ``what``
    names the length before its value ("" for a key named by ``where``), a phrase ending in
    "of" reads "... of 1e-09 mm, below ..."."""
    if 0 < value < MIN_FEATURE:
        lead = f"{what} " if what else ""
        verb = ", below" if what.endswith(" of") else " is below"
        return (f"{where}: {lead}{_mm(value)}{verb} the smallest feature size {_mm(MIN_FEATURE)} "
                f"(1 um) that the geometry kernel builds reliably")
    return None


def _tinies(*problems):
    return [p for p in problems if p is not None]


def validate(design: Design) -> list[str]:
    """Every rule broken by ``design``, as one-line messages (empty list if valid); for a design
    built in Python also its material's (``Material.check``; a file's reader checks that itself)."""
    from ..materials import MaterialError
    from .field_types import type_problems

    if not isinstance(design, Design):
        return [f"design: expected a Design, got {type(design).__name__}"]
    problems = [_short(p) for p in type_problems(design)]
    if problems:   # the rules below would fail on them (a TypeError deep inside)
        return problems
    problems = collect_problems(design)
    if not any(p.startswith("design.material") for p in problems):   # non-finite ones are reported already
        try:
            design.material.check()
        except MaterialError as exc:
            problems = [str(exc)] + problems
    return problems


def collect_problems(design: Design, indices=None, sheet_ok=True, thickness=None,
                     protocol_ok=True) -> list[str]:
    """:func:`validate` for a design read from a file: ``indices`` are the file's group numbers
    of ``design.grooves``; ``sheet_ok`` False skips rules that need the outline (``thickness``,
    if it could be read, still serves the depth rules); ``protocol_ok`` False: the protocol
    table had problems already reported, its unreadable values are None."""
    indices = list(range(len(design.grooves))) if indices is None else list(indices)
    if len(design.grooves) > MAX_GROUPS:
        return [f"grooves: {len(design.grooves)} groove groups, more than the {MAX_GROUPS} a design may have "
                "(one group lays out any number of parallel or radial grooves)"]
    problems = _non_finite(design) if sheet_ok and protocol_ok else []
    if sheet_ok and not problems:
        problems = _too_large(design)
    if problems:
        return problems
    if sheet_ok:
        thickness = design.sheet.thickness
    if design.min_wall < 0:
        problems.append(f"design.min_wall: {_mm(design.min_wall)} must not be negative")
    if sheet_ok:
        sheet_problems = _sheet(design)
        problems += sheet_problems
        sheet_ok = not sheet_problems
    good = []
    for i, g in zip(indices, design.grooves):
        local = _group(design, i, g, thickness if thickness is not None and thickness > 0 else None)
        problems += local
        if not local:
            good.append(i)
    if sheet_ok:
        problems += _layout(design, indices, good)
    problems += _protocol(design.protocol)
    problems += _mesh_and_symmetry(design, sheet_ok and len(good) == len(indices), indices)
    return problems


# ---------------------------------------------------------------- NaN / inf


def _floats(obj, where):
    """(path, value) of every float in a design's dataclass tree (``design.grooves[0].depth``)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _floats(getattr(obj, f.name), f"{where}.{f.name}")
    elif isinstance(obj, (tuple, list)):
        for k, v in enumerate(obj):
            yield from _floats(v, f"{where}[{k}]")
    elif isinstance(obj, float):
        yield where, obj


#: a groove region's bounds, which may be infinite (no bound), not NaN
_REGION_BOUND = re.compile(r"region\.[xy](?:min|max)$")


def _non_finite(design):
    out = []
    for where, v in _floats(design, "design"):
        if _REGION_BOUND.search(where):
            if math.isnan(v):
                out.append(f"{where}: nan is not a number")
        elif not math.isfinite(v):
            out.append(f"{where}: {v} is not finite")
    return [_short(p) for p in out]


def _too_large(design) -> list[str]:
    """Lengths of the sheet, grooves and mesh (and their angles, far below the bound when valid)
    beyond MAX_LENGTH; infinite region bounds stand for no bound and pass."""
    return [_short(f"{where}: {v:g} mm is beyond the {MAX_LENGTH:g} mm (10 m) a design may measure")
            for part in ("sheet", "grooves", "mesh", "min_wall")
            for where, v in _floats(getattr(design, part), f"design.{part}")
            if math.isfinite(v) and abs(v) > MAX_LENGTH]


def _short(problem):
    """A problem's field path as the design file names it (``grooves[0].depth``, ``sheet.length``)."""
    return (problem.replace("design.grooves", "grooves").replace("design.sheet.outline.", "sheet.")
            .replace("design.sheet.", "sheet.").replace("design.protocol.", "protocol.")
            .replace("design.mesh.", "mesh."))


# ---------------------------------------------------------------- sheet


def _sheet(design):
    s, o, out = design.sheet, design.sheet.outline, []
    if s.thickness <= 0:
        out.append(f"sheet.thickness: {_mm(s.thickness)} must be positive")
    out += _tinies(_tiny("sheet.thickness", "", s.thickness))
    if isinstance(o, Rectangle):
        for key in ("length", "width"):
            if getattr(o, key) <= 0:
                out.append(f"sheet.{key}: {_mm(getattr(o, key))} must be positive")
            out += _tinies(_tiny(f"sheet.{key}", "", getattr(o, key)))
    elif isinstance(o, AnnulusSector):
        if o.inner_radius < 0:
            out.append(f"sheet.inner_radius: {_mm(o.inner_radius)} must not be negative")
        if o.outer_radius <= max(o.inner_radius, 0.0):
            out.append(f"sheet.outer_radius: {_mm(o.outer_radius)} must exceed inner_radius {_mm(o.inner_radius)}")
        else:
            out += _tinies(_tiny("sheet.inner_radius", "", o.inner_radius),
                           _tiny("sheet.outer_radius", "minus inner_radius", o.outer_radius - max(o.inner_radius, 0.0)))
        if not 0 < o.angle <= 2 * math.pi + 1e-12:
            out.append(f"sheet.angle: {_deg(o.angle)} must lie in (0, 360] deg")
        if o.outer_circle is not None:
            if len(o.outer_circle) != 3:
                out.append(f"sheet.outer_circle: needs exactly 3 points, got {len(o.outer_circle)}")
            else:
                try:
                    circle_through(o.outer_circle)
                except ValueError:
                    out.append("sheet.outer_circle: the three points are collinear, they define no circle")
        if not out and outline_polygon(o).area <= 0:
            out.append("sheet.outer_circle: the circle does not overlap the annulus sector")
    elif isinstance(o, Polygon):
        where = f"sheet ({o.source})" if o.source else "sheet.points"
        before = len(out)    # this polygon's own problems decide whether its orientation is told
        if len(o.points) < 3:
            out.append(f"{where}: a polygon needs at least 3 points, got {len(o.points)}")
        else:
            poly = outline_polygon(o)
            if not poly.is_valid:
                out.append(f"{where}: the polygon is not simple: {explain_validity(poly)}")
            elif poly.area <= 0:
                out.append(f"{where}: the polygon has no area")
            else:
                pts = list(o.points)
                if pts[0] == pts[-1]:
                    pts = pts[:-1]
                edges = [math.dist(a, b) for a, b in zip(pts, pts[1:] + pts[:1])]
                k = min(range(len(edges)), key=edges.__getitem__)
                if edges[k] == 0:
                    out.append(f"{where}: point {(k + 1) % len(pts)} repeats point {k} (a zero-length edge); "
                               "drop one of them")
                out += _tinies(_tiny(where, f"edge {k} (from point {k})", edges[k]))
            if len(out) == before and signed_area(o.points) < 0:
                # design files are turned counter-clockwise on reading (io, outline_file); a
                # Polygon built in Python is not, and its 3D solid cannot be meshed
                out.append(f"{where}: the points run clockwise; list them counter-clockwise "
                           f"(groovemorph.design.shapes.counter_clockwise turns them; design files are "
                           f"turned on reading)")
    return out


# ---------------------------------------------------------------- one group


def _group(design, i, g: GrooveGroup, thickness):
    lab, out = label(i, g), []
    if g.pattern not in ("parallel", "radial"):
        return [f"grooves[{i}].pattern: {g.pattern!r} is not parallel or radial"]
    if g.side not in ("top", "bottom"):
        out.append(f"grooves[{i}].side: {g.side!r} is not top or bottom")
    for key in ("width", "depth"):
        if getattr(g, key) <= 0:
            out.append(f"{lab}: {key} {_mm(getattr(g, key))} must be positive")
        out += _tinies(_tiny(lab, key, getattr(g, key)))
    if g.gap is not None and g.gap <= 0:
        out.append(f"{lab}: gap {_mm(g.gap)} must be positive")
    elif g.gap is not None and g.gap < design.min_wall:
        out.append(f"{lab}: gap {_mm(g.gap)} leaves walls thinner than min_wall {_mm(design.min_wall)}")
    elif g.gap is not None:
        out += _tinies(_tiny(lab, "gap", g.gap))
    if g.pattern == "parallel" and g.gap is None:
        out.append(f"{lab}: parallel grooves need a gap")
    if g.pattern == "radial" and g.gap is None and g.angular_period is None:
        out.append(f"{lab}: radial grooves need gap (at the inner radius) or angular_period")
    if g.angular_period is not None and not 0 < g.angular_period < 2 * math.pi:
        out.append(f"{lab}: angular_period {_deg(g.angular_period)} must lie in (0, 360) deg")
    if g.count is not None and g.count < 1:
        out.append(f"{lab}: count {g.count} must be at least 1")
    if g.pattern == "parallel" and not -1e-12 <= g.angle < math.pi * (1 - 1e-12):
        # a line's direction: beta and beta + 180 deg are the same lines (from Python the angle is
        # in rad: 60 meant as degrees is 3438 deg)
        folded = g.angle % math.pi if math.isfinite(g.angle) else None
        if folded is not None and math.isclose(folded, math.pi, rel_tol=1e-12):
            folded = 0.0
        same = "" if folded is None else f"; {_deg(g.angle)} gives the same lines as {_deg(folded)}"
        out.append(f"{lab}: angle {_deg(g.angle)} must lie in [0, 180) deg (beta of Fig. 3A, from the length axis"
                   f"{same}; in a design built in Python, radians: math.radians(60))")
    if not 0 <= g.wall_tilt < math.pi / 2:
        out.append(f"{lab}: wall_tilt {_deg(g.wall_tilt)} must lie in [0, 90) deg")
    elif g.width > 0 and g.depth > 0 and g.bottom_width <= 0:
        out.append(f"{lab}: wall_tilt {_deg(g.wall_tilt)} closes the groove: bottom width "
                   f"w - 2 d tan(tilt) = {_mm(g.bottom_width)} <= 0")
    elif g.width >= MIN_FEATURE and g.depth >= MIN_FEATURE:
        out += _tinies(_tiny(lab, f"wall_tilt {_deg(g.wall_tilt)} leaves a groove bottom w - 2 d tan(tilt) of",
                             g.bottom_width))
    if thickness is not None and g.depth > 0:
        h = thickness
        if g.depth >= h:
            out.append(f"{lab}: depth {_mm(g.depth)} >= sheet thickness {_mm(h)}")
        elif h - g.depth < design.min_wall:
            out.append(f"{lab}: depth {_mm(g.depth)} leaves a floor of {_mm(h - g.depth)} under the "
                       f"grooves, thinner than min_wall {_mm(design.min_wall)}")
        else:
            out += _tinies(_tiny(lab, f"depth {_mm(g.depth)} leaves a floor under the grooves of", h - g.depth))
    if g.region is not None:
        r = g.region
        if not r.xmin < r.xmax or not r.ymin < r.ymax:
            out.append(f"{lab}: region is empty (needs xmin < xmax and ymin < ymax)")
        else:
            out += _tinies(_tiny(lab, "region width xmax - xmin", r.xmax - r.xmin),
                           _tiny(lab, "region height ymax - ymin", r.ymax - r.ymin))
    if g.inner_radius is not None and g.inner_radius < 0:
        out.append(f"{lab}: inner_radius {_mm(g.inner_radius)} must not be negative")
    if g.outer_radius is not None and g.outer_radius <= (g.inner_radius or 0.0):
        out.append(f"{lab}: outer_radius {_mm(g.outer_radius)} must exceed inner_radius {_mm(g.inner_radius or 0.0)}")
    elif g.outer_radius is not None:
        out += _tinies(_tiny(lab, "outer_radius - inner_radius", g.outer_radius - (g.inner_radius or 0.0)))
    return out


# ---------------------------------------------------------------- layout


def _layout(design, indices, good):
    out, prints = [], {}
    pos = {i: k for k, i in enumerate(indices)}
    for i in good:
        k = pos[i]
        lay = layout_group(design, k)
        out += [p.replace(f"grooves[{k}]", f"grooves[{i}]", 1) for p in lay.problems]
        if lay.problems:
            continue
        g = design.grooves[k]
        fps = [footprint(design, gr) for gr in lay.grooves]
        missing = [gr.index for gr, fp in zip(lay.grooves, fps) if fp.area <= _AREA_EPS]
        if missing:
            out.append(f"{label(i, g)}: groove(s) {_index_list(missing)} miss the outline")
        if g.pattern == "radial" and len(fps) > 1:
            pairs = list(zip(fps[:-1], fps[1:])) + ([(fps[-1], fps[0])] if lay.full_circle else [])
            wall = min(a.distance(b) for a, b in pairs)
            if wall < design.min_wall - 1e-9:
                out.append(f"{label(i, g)}: neighbouring grooves leave walls of only {_mm(wall)} "
                           f"(at the inner radius {_mm(lay.inner_radius)}), thinner than min_wall "
                           f"{_mm(design.min_wall)}")
            else:
                out += _tinies(_tiny(label(i, g), "neighbouring grooves leave walls (at the inner radius "
                                     f"{_mm(lay.inner_radius)}) of", wall))
        prints[i] = (g, lay.grooves, fps)
    out += _between_groups(design, prints)
    return out


def _index_list(indices, shown: int = 8) -> str:
    """'0, 1, 2' -- or, for a long list, its first ``shown`` and how many more ('0, 1, ... (62 in all)')."""
    if len(indices) <= shown:
        return ", ".join(map(str, indices))
    return f"{', '.join(map(str, indices[:shown]))}, ... ({len(indices)} in all)"


def _between_groups(design, prints):
    out, keys = [], sorted(prints)
    h, wall_min = design.sheet.thickness, design.min_wall
    for a_pos, a in enumerate(keys):
        for b in keys[a_pos + 1:]:
            ga, gra, fpa = prints[a]
            gb, grb, fpb = prints[b]
            if ga.side == gb.side:
                ua, ub = unary_union(fpa), unary_union(fpb)
                overlap = ua.intersection(ub).area
                if overlap > _AREA_EPS:
                    out.append(f"{label(a, ga)} and {label(b, gb)}: grooves overlap on the {ga.side} face "
                               f"({format_quantity(overlap, 'dimensionless', digits=4)} mm^2): crossing grooves "
                               "on one face (a waffle) are not modelled; put one group on the other face (the "
                               "paper's orthogonal double-sided grooves) or in its own region")
                else:
                    dist = ua.distance(ub)
                    if dist < wall_min - 1e-9:
                        out.append(f"{label(a, ga)} and {label(b, gb)}: grooves leave a wall of only "
                                   f"{_mm(dist)} between them, thinner than min_wall {_mm(wall_min)}")
                    else:
                        out += _tinies(_tiny(f"{label(a, ga)} and {label(b, gb)}",
                                             "grooves leave a wall between them of", dist))
                continue
            deepest = _deepest_crossing(design, gra, fpa, grb, fpb)
            if deepest is None:
                continue
            if deepest >= h - 1e-12:
                out.append(f"{label(a, ga)} and {label(b, gb)}: top and bottom grooves cut through where "
                           f"they cross: depths {_mm(ga.depth)} + {_mm(gb.depth)} >= sheet thickness {_mm(h)}")
            elif h - deepest < wall_min - 1e-12:
                out.append(f"{label(a, ga)} and {label(b, gb)}: where top and bottom grooves cross they leave "
                           f"{_mm(h - deepest)} of material, thinner than min_wall {_mm(wall_min)}")
            else:
                out += _tinies(_tiny(f"{label(a, ga)} and {label(b, gb)}",
                                     "where top and bottom grooves cross they leave a layer of", h - deepest))
    return out


def _deepest_crossing(design, gra, fpa, grb, fpb):
    """Largest depth_a + depth_b over points where the footprints overlap (None if nowhere)."""
    best = None
    for ga, fa in zip(gra, fpa):
        for gb, fb in zip(grb, fpb):
            if not fa.intersects(fb) or fa.intersection(fb).area <= _AREA_EPS:
                continue
            for lo_a, hi_a, *_ in _bands(ga):
                pa = footprint(design, ga, half_lo=lo_a, half_hi=hi_a)
                for lo_b, hi_b, *_ in _bands(gb):
                    piece = pa.intersection(footprint(design, gb, half_lo=lo_b, half_hi=hi_b))
                    if piece.area <= _AREA_EPS:
                        continue
                    for poly in getattr(piece, "geoms", [piece]):
                        if poly.geom_type != "Polygon":
                            continue
                        for x, y in poly.exterior.coords:
                            d = ga.depth_at(_offset(ga, x, y)) + gb.depth_at(_offset(gb, x, y))
                            best = d if best is None else max(best, d)
    return best


def _offset(gr, x, y):
    n = gr.normal
    return n[0] * (x - gr.origin[0]) + n[1] * (y - gr.origin[1])


# ---------------------------------------------------------------- protocol, mesh, symmetry


#: the shortest stage [s]
MIN_STAGE_DURATION = 1e-3
#: the largest switch_width as a fraction of the shortest stage (docs/model.md, "Balance laws")
SWITCH_WIDTH_MAX_FRACTION = 0.05


def _protocol(p):
    out = []
    if not p.stages:
        out.append("protocol.stages: needs at least one stage (swell or deswell)")
    for k, s in enumerate(p.stages):
        where = f"protocol.stages[{k}]"
        if s.kind is not None and s.kind not in STAGE_KINDS:
            out.append(f"{where}.kind: {s.kind!r} is not 'swell' or 'deswell'")
        if s.duration is not None and s.duration <= 0:
            out.append(f"{where}.duration: {format_quantity(s.duration, 'time')} must be positive")
        elif s.duration is not None and s.duration < MIN_STAGE_DURATION:   # (--end 1e-13 s crashed the stepper)
            out.append(f"{where}.duration: {format_quantity(s.duration, 'time')} is shorter than "
                       f"{format_quantity(MIN_STAGE_DURATION, 'time')}, the shortest stage (time steps stop at 1 us)")
        if s.t_d is not None and s.t_d <= 0:
            out.append(f"{where}.t_d: {format_quantity(s.t_d, 'time')} must be positive")
    if p.switch_width is not None and p.switch_width <= 0:
        out.append(f"protocol.switch_width: {format_quantity(p.switch_width, 'time')} must be positive")
    # the stages a switch eats into: every one but the last (--end may cut the last one short)
    before = [s.duration for s in p.stages[:-1] if s.duration is not None and s.duration > 0]
    if p.switch_width is not None and p.switch_width > 0 and before \
            and p.switch_width > SWITCH_WIDTH_MAX_FRACTION * min(before):
        # the Fermi-Dirac smoothing is centred on the switch: the next stage starts a few widths
        # early (a 300 s width on 600 s stages never let the sheet swell)
        out.append(f"protocol.switch_width: {format_quantity(p.switch_width, 'time')} is more than "
                   f"{SWITCH_WIDTH_MAX_FRACTION:g} of the shortest stage before a switch "
                   f"({format_quantity(min(before), 'time')}): the smoothing would start the next stage several "
                   "widths early (leave it out for the default, t_d / 8 of each stage)")
    return out


def _mesh_and_symmetry(design, layout_ok, indices):
    out = []
    for key in ("size", "groove_size"):
        v = getattr(design.mesh, key)
        if v is not None and v <= 0:
            out.append(f"mesh.{key}: {_mm(v)} must be positive")
        elif v is not None:
            out += _tinies(_tiny(f"mesh.{key}", "", v))
    r = design.mesh.corner_radius
    if r is not None and r < 0:
        out.append(f"mesh.corner_radius: {_mm(r)} must be >= 0 (0 = sharp corners)")
    elif r and r < MIN_FEATURE:
        out.append(_tiny("mesh.corner_radius", "", r) + " (0 = sharp corners)")
    elif r:
        for i, g in enumerate(design.grooves):
            cap = min(g.bottom_width / 2, g.depth) if g.width > 0 and g.depth > 0 else math.inf
            if r >= cap:
                out.append(f"mesh.corner_radius: {_mm(r)} does not fit grooves[{i}] (must be below half the "
                           f"groove bottom width and below the depth: {_mm(cap)})")
    n = design.mesh.corner_segments
    if n is not None and not (isinstance(n, int) and MIN_CORNER_SEGMENTS <= n <= MAX_CORNER_SEGMENTS):
        out.append(f"mesh.corner_segments: {n!r} must be a whole number from {MIN_CORNER_SEGMENTS} to "
                   f"{MAX_CORNER_SEGMENTS} (segments of a rounded corner per 90 deg)")
    sym = design.symmetry
    if not (sym.x or sym.y):
        return out
    o = design.sheet.outline
    if not isinstance(o, Rectangle):
        return out + [f"symmetry: mirror planes need a rectangle outline, not {o.kind}"]
    if not layout_ok:
        return out
    from .layout import grooves

    prints = [(gr.side, footprint(design, gr)) for gr in grooves(design)]
    for axis, on, mid in (("x", sym.x, o.length / 2), ("y", sym.y, o.width / 2)):
        if not on:
            continue
        for side in ("top", "bottom"):
            union = unary_union([fp for s, fp in prints if s == side])
            if union.is_empty:
                continue
            from shapely import affinity

            mirror = affinity.scale(union, xfact=-1 if axis == "x" else 1, yfact=-1 if axis == "y" else 1,
                                    origin=(mid, 0) if axis == "x" else (0, mid))
            if union.symmetric_difference(mirror).area > 1e-6 * max(union.area, 1e-12):
                out.append(f"symmetry.{axis}: the {side} grooves are not mirror-symmetric about "
                           f"{axis} = {_mm(mid)}, so a {'half' if not (sym.x and sym.y) else 'quarter'} "
                           f"model would be wrong")
    return out
