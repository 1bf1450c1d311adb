"""Design -> Netgen OCC solid of the grooved sheet (3D), with named faces.

The sheet outline (rectangle, annulus sector incl. the cut variant of Fig. 4E, polygon) is
extruded over 0 <= z <= thickness; every groove of :func:`groovemorph.design.layout.grooves`
is a prism of its trapezoid cross-section (opening ``width`` at the face, ``bottom_width``
at ``depth``, Fig. 2C) swept along its centre line and subtracted. Lengths in mm.

Face names (the convention of the results folder): ``"exposed"`` for every face in
contact with solvent (the whole outer surface by default), ``"symmetry_x"`` /
``"symmetry_y"`` for the mirror planes x = L/2 / y = W/2 of a half/quarter model
(rectangles only; the part x <= L/2, y <= W/2 is kept).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..design.layout import Groove, footprint, grooves
from ..design.model import AnnulusSector, Design, Polygon, Rectangle
from ..design.shapes import circle_through
from ..errors import DesignError, MeshError

EXPOSED = "exposed"
SYMMETRY_X = "symmetry_x"
SYMMETRY_Y = "symmetry_y"

#: how far groove prisms reach beyond the faces/outline they cut, so that no boolean has
#: coplanar or touching faces [mm]
_OVERSHOOT = 0.5


@dataclass(frozen=True)
class GrooveEdge:
    """A straight groove edge inside the sheet (opening or bottom line), for size fields."""

    start: tuple[float, float, float]
    end: tuple[float, float, float]


def _occ():
    import netgen.occ as occ

    return occ


# ---------------------------------------------------------------- outline faces (z = 0)


def outline_face(outline):
    """The outline as a planar OCC face in z = 0 (exact arcs for annulus sectors)."""
    occ = _occ()
    if isinstance(outline, Rectangle):
        return occ.WorkPlane().Rectangle(outline.length, outline.width).Face()
    if isinstance(outline, Polygon):
        pts = list(outline.points)
        if len(pts) > 1 and math.dist(pts[0], pts[-1]) < 1e-12:
            pts = pts[:-1]
        if len(pts) < 3:
            raise DesignError(f"sheet.points: a polygon needs at least 3 points, got {len(pts)}")
        wp = occ.WorkPlane().MoveTo(*pts[0])
        for p in pts[1:]:
            wp.LineTo(*p)
        return wp.Close().Face()
    if isinstance(outline, AnnulusSector):
        return _sector_face(outline)
    raise DesignError(f"sheet.outline: cannot build geometry for {outline!r}")


def _disk(cx, cy, r):
    return _occ().WorkPlane().Circle(cx, cy, r).Face()


def _sector_face(s: AnnulusSector):
    """Annulus sector centred at the origin, symmetric about +y; a cut sector is further
    intersected with the disk through ``outer_circle`` (Fig. 4E)."""
    occ = _occ()
    face = _disk(0.0, 0.0, s.outer_radius)
    if s.inner_radius > 0:
        face = face - _disk(0.0, 0.0, s.inner_radius)
    if s.angle < 2.0 * math.pi - 1e-12:
        # wedge polygon from the origin covering the angular range, corners well outside
        a0, a1 = math.pi / 2 - s.angle / 2, math.pi / 2 + s.angle / 2
        n = max(2, int(math.ceil((a1 - a0) / (math.pi / 6))))
        big = 4.0 * s.outer_radius / math.cos(math.pi / 12)
        wp = occ.WorkPlane().MoveTo(0.0, 0.0)
        for k in range(n + 1):
            a = a0 + (a1 - a0) * k / n
            wp.LineTo(big * math.cos(a), big * math.sin(a))
        face = face * wp.Close().Face()
    if s.outer_circle is not None:
        (cx, cy), rho = circle_through(s.outer_circle)
        face = face * _disk(cx, cy, rho)
    faces = list(face.faces)
    if not faces:
        raise MeshError("annulus sector: the outline is empty after cutting")
    if len(faces) > 1:  # keep the largest piece, as the design's outline polygon does
        faces.sort(key=lambda f: -abs(f.mass))
    return faces[0]


# ---------------------------------------------------------------- grooves


def _point3(gr: Groove, t: float, s: float, z: float):
    x, y = gr.point(t, s)
    return (x, y, z)


def groove_t_range(design: Design, gr: Groove, margin: float = _OVERSHOOT) -> tuple[float, float] | None:
    """Parameter range along the groove for its prism: the closed caps where they lie
    inside the sheet, otherwise the footprint's extent plus ``margin`` (None: no footprint)."""
    fp = footprint(design, gr)
    if fp.is_empty:
        return None
    d = gr.direction
    ts = [d[0] * (x - gr.origin[0]) + d[1] * (y - gr.origin[1])
          for poly in getattr(fp, "geoms", [fp]) for x, y in poly.exterior.coords]
    lo, hi = min(ts) - margin, max(ts) + margin
    if gr.closed_start:
        lo = max(lo, gr.t_start)
    if gr.closed_end:
        hi = min(hi, gr.t_end)
    return (lo, hi) if hi > lo else None


def _section_points(gr: Groove, thickness: float, e: float):
    """Trapezoid cross-section (s, z) reaching ``e`` beyond the face (walls continued)."""
    w2, b2, d = gr.width / 2, gr.bottom_width / 2, gr.depth
    slope = (w2 - b2) / d if d > 0 else 0.0
    we = w2 + slope * e
    if gr.side == "top":
        zb, zo = thickness - d, thickness + e
    else:
        zb, zo = d, -e
    return [(-b2, zb), (b2, zb), (we, zo), (-we, zo)]


def groove_prism(design: Design, gr: Groove):
    """The OCC solid removed by one groove (None if it misses the sheet)."""
    occ = _occ()
    tr = groove_t_range(design, gr)
    if tr is None:
        return None
    t0, t1 = tr
    sec = _section_points(gr, design.sheet.thickness, _OVERSHOOT)
    pts = [occ.Pnt(*_point3(gr, t0, s, z)) for s, z in sec]
    wire = occ.Wire([occ.Segment(pts[k], pts[(k + 1) % len(pts)]) for k in range(len(pts))])
    d = gr.direction
    prism = occ.Face(wire).Extrude(occ.Vec(d[0] * (t1 - t0), d[1] * (t1 - t0), 0.0))
    if gr.region is not None:
        prism = prism * _region_box(gr.region, design.sheet.thickness)
    return prism


def _region_box(region, thickness):
    occ = _occ()
    big = 1e6
    lo = [max(region.xmin, -big), max(region.ymin, -big), -_OVERSHOOT - 1.0]
    hi = [min(region.xmax, big), min(region.ymax, big), thickness + _OVERSHOOT + 1.0]
    return occ.Box(occ.Pnt(*lo), occ.Pnt(*hi))


def groove_edges(design: Design) -> list[GrooveEdge]:
    """The straight long edges of every groove (both opening lines on the face, both bottom
    lines), clipped to the groove's t-range without overshoot: where a size field refines."""
    out = []
    T = design.sheet.thickness
    for gr in grooves(design):
        tr = groove_t_range(design, gr, margin=0.0)
        if tr is None:
            continue
        zf = T if gr.side == "top" else 0.0
        zb = T - gr.depth if gr.side == "top" else gr.depth
        for s, z in ((-gr.width / 2, zf), (gr.width / 2, zf), (-gr.bottom_width / 2, zb),
                     (gr.bottom_width / 2, zb)):
            out.append(GrooveEdge(_point3(gr, tr[0], s, z), _point3(gr, tr[1], s, z)))
    return out


# ---------------------------------------------------------------- solid


def symmetry_planes(design: Design) -> dict[str, float]:
    """{"symmetry_x": L/2, "symmetry_y": W/2} for the planes the design asks for."""
    sym = design.symmetry
    if not (sym.x or sym.y):
        return {}
    o = design.sheet.outline
    if not isinstance(o, Rectangle):
        raise DesignError(f"symmetry: mirror planes need a rectangle outline, not {o.kind}")
    out = {}
    if sym.x:
        out[SYMMETRY_X] = o.length / 2
    if sym.y:
        out[SYMMETRY_Y] = o.width / 2
    return out


def build_solid(design: Design, groove_maxh: float | None = None):
    """The grooved sheet as an OCC solid with named faces (see the module docstring).

    ``groove_maxh`` [mm], if given, is set as the mesh size on every face created by a
    groove (walls and bottom). Raises MeshError if the kernel fails."""
    occ = _occ()
    T = design.sheet.thickness
    base = outline_face(design.sheet.outline)
    solid = base.Extrude(occ.Vec(0, 0, T))
    solid.faces.name = EXPOSED
    prisms = []
    for gr in grooves(design):
        p = groove_prism(design, gr)
        if p is None:
            continue
        p.faces.name = EXPOSED
        if groove_maxh:
            p.faces.maxh = groove_maxh
        prisms.append(p)
    try:
        if prisms:
            tool = prisms[0] if len(prisms) == 1 else occ.Glue(prisms)
            solid = solid - tool
        planes = symmetry_planes(design)
        if planes:
            o = design.sheet.outline
            xmax = planes.get(SYMMETRY_X, o.length + 1.0)
            ymax = planes.get(SYMMETRY_Y, o.width + 1.0)
            solid = solid * occ.Box(occ.Pnt(-1.0, -1.0, -1.0), occ.Pnt(xmax, ymax, T + 1.0))
    except Exception as exc:  # OCC raises its own exception types
        raise MeshError(f"geometry kernel failed on design {design.name!r}: {exc}") from None
    solids = list(solid.solids)
    if not solids:
        raise MeshError(f"design {design.name!r}: the grooved solid is empty")
    if len(solids) > 1:
        raise MeshError(f"design {design.name!r}: the grooves cut the sheet into {len(solids)} pieces")
    solid = solids[0]
    name_faces(solid, design)
    return solid


def name_faces(solid, design: Design, tol: float = 1e-5) -> None:
    """Name every face: on a symmetry plane -> symmetry_x/_y, otherwise exposed (``tol``
    [mm] absorbs the kernel's bounding-box enlargement, ~1e-7)."""
    planes = symmetry_planes(design)
    for f in solid.faces:
        name = EXPOSED
        bb = f.bounding_box
        for key, axis in ((SYMMETRY_X, 0), (SYMMETRY_Y, 1)):
            if key in planes:
                c = planes[key]
                if abs(bb[0][axis] - c) < tol and abs(bb[1][axis] - c) < tol:
                    name = key
        f.name = name
