"""Moulds for making a design (Methods "Fabrication", fig. S1): a stamp for dough, a
casting mould for PDMS. Solids are built with manifold3d booleans, which guarantee a
closed, oriented 2-manifold; the result is a :class:`trimesh.Trimesh` in mm, written as
STL or 3MF by :func:`save_mould`.

Ridges. Every groove of :func:`groovemorph.design.layout.grooves` becomes a ridge, its
negative: the groove's trapezoid cross-section (``width`` at the face, ``bottom_width`` at
``depth``; tilted walls make a trapezoid ridge, Fig. 2C) swept along the centre line and
clipped by the same vertical walls as the groove (outline, region, radial caps). A
ridge's volume therefore equals the groove's, :func:`groovemorph.design.layout.groove_volume`.
Its two tip edges -- the groove's bottom corners -- are rounded as the design is simulated
(since 0.8.3): a 2D section rounds the groove-bottom corners by ``mesh.corner_radius``
(default 0.1 mm, as a polyline of ``mesh.corner_segments`` per 90 deg), and 0.1 against
0.2 mm moves the PDMS strip's peak by 17 %, so a sharp ridge would stamp another strip than
the one predicted; designs meshed in 3D keep sharp corners, and so do their moulds
(``corner_radius`` overrides either).

Stamp (:func:`stamp_mould`). A plate ``plate_thickness`` thick whose face carries the
ridges (height = groove depth d) over the outline, and two stopper bars, one each side in
y, ``margin`` clear of the outline's bounding box, running the plate's length. Stopper
height: the dough sheet (thickness h) lies on a table and the stamp is pressed face down
until the stoppers rest on the table. The plate face is then at height s (the stopper
height) and the ridge tips at s - d; the groove depth in the sheet is h - (s - d), which
equals d for every press exactly when s = h. So the stoppers stand h (the sheet thickness)
above the plate face, and at full press the face just meets the top of the sheet.

Cast (:func:`cast_mould`). An open box: a floor ``floor`` thick and walls ``wall`` thick
around a cavity of the sheet outline, h deep, with the ridges standing on the cavity floor.
PDMS poured level with the rim is a sheet of thickness h whose grooves are on the face
that lay on the floor, i.e. its *bottom* as cast. A design's top-face grooves are made by
turning the cured sheet over; its bottom-face grooves come out as they are. A sheet with
grooves on both faces needs a two-part mould (not made here).

Orientation of the files: ready to print, plate/floor on z = 0, ridges pointing +z, the
bounding box starting at the origin. For grooves on the design's *top* face the layout is
mirrored in y (y -> -y), because a stamp is turned face down to press and a cast is turned
over after demoulding; pressing/turning then puts every groove at its design position
(x, y), with the same handedness (this matters for inclined grooves, Fig. 3). For
*bottom*-face grooves nothing is mirrored: the dough is laid on the stamp (ridges up) and
pressed down with a flat board until the board rests on the stoppers.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import DesignError, GroovemorphError
from ..units import is_finite_real

#: how far ridges and stoppers reach into the plate below its face [mm], at most half the
#: plate/floor thickness (so unions never meet on coplanar faces)
_EMBED = 0.5


def _manifold():
    try:
        import manifold3d
    except ImportError:  # pragma: no cover - dependency missing
        raise GroovemorphError("moulds need the manifold3d package: pip install manifold3d") from None
    return manifold3d


def _cross_section(geom):
    """shapely (multi)polygon -> manifold3d CrossSection. Exteriors are oriented
    counter-clockwise and holes clockwise, so the positive fill rule (winding number > 0: the
    only one manifold3d >= 4 offers, the default of earlier versions' FillRule) keeps the holes."""
    from shapely.geometry.polygon import orient

    m3d = _manifold()
    contours = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        poly = orient(poly, sign=1.0)
        for ring in [poly.exterior, *poly.interiors]:
            contours.append(np.asarray(ring.coords, float)[:-1])
    if hasattr(m3d, "FillRule"):   # manifold3d < 4
        return m3d.CrossSection(contours, m3d.FillRule.Positive)
    return m3d.CrossSection(contours)


def _prism(geom, z0, z1):
    """Vertical prism over a shapely polygon from z0 to z1."""
    return _manifold().Manifold.extrude(_cross_section(geom), z1 - z0).translate((0.0, 0.0, z0))


def _box(x0, y0, z0, x1, y1, z1):
    return _manifold().Manifold.cube((x1 - x0, y1 - y0, z1 - z0)).translate((x0, y0, z0))


def _grooves_on(design, side):
    from ..design.layout import grooves

    return [g for g in grooves(design) if g.side == side]


def simulated_corner_radius(design) -> float:
    """Radius [mm] of the groove-bottom corners the design is simulated with: a design that has
    a 2D section has the section's rounded corners (``mesh.corner_radius``, default 0.1 mm capped
    by the groove's size: :func:`groovemorph.mesh.section2d.corner_radius`), one that has none
    is meshed in 3D with sharp corners (0). A design with a section that you simulate in 3D
    (sharp there) wants ``corner_radius=0`` (``--corner-radius 0mm``)."""
    from ..mesh import has_section
    from ..mesh.section2d import corner_radius

    return corner_radius(design) if has_section(design) else 0.0


def _tip_profile(groove, r, segments):
    """Cross-section of a ridge's tip in (offset s, height z): the groove bottom's corners
    (+-b, d), each rounded by a polyline fillet of radius ``r`` as the 2D section rounds the
    groove's (mesh/section2d.py); the solid area one fillet takes off [mm^2]; and the offsets
    (lo, hi) the right-hand one spans (the left one: -hi .. -lo)."""
    from ..mesh.section2d import _fillet_geometry

    w, b, d = groove.width / 2, groove.bottom_width / 2, groove.depth
    if r <= 0:
        return [(-b, d), (b, d)], 0.0, (b, b)
    right, area, t, _ = _fillet_geometry((w, 0.0), (b, d), (-b, d), r, segments)
    if t > b or t > math.hypot(w - b, d):
        raise GroovemorphError(f"mould: corner radius {r:g} mm does not fit a groove {2 * b:g} mm wide at its "
                               f"bottom and {d:g} mm deep (the fillet's tangent length {t:.3g} mm)")
    left = [(-s, z) for s, z in reversed(right)]
    return left + right, area, (min(s for s, _ in right), max(s for s, _ in right))


def _ridge(groove, extent, embed, r=0.0, segments=6):
    """Convex ridge of one groove: face at z = 0, tip at z = depth with its corners rounded by
    ``r`` [mm], reaching ``embed`` below."""
    t0 = groove.t_start if groove.closed_start else groove.t_start - extent
    t1 = groove.t_end if groove.closed_end else groove.t_end + extent
    w = groove.width / 2
    profile = [(-w, -embed), (w, -embed), (-w, 0.0), (w, 0.0), *_tip_profile(groove, r, segments)[0]]
    pts = []
    for t in (t0, t1):
        for s, z in profile:
            x, y = groove.point(t, s)
            pts.append((x, y, z))
    return _manifold().Manifold.hull_points(np.array(pts))


def _ridges(design, side, tol, base, r=0.0):
    """Union of the ridges of every groove on ``side``, clipped like the grooves (vertical
    walls of outline and region); face at z = 0, pointing +z, on a base ``base`` mm thick;
    tip corners rounded by ``r`` [mm]."""
    from ..design.shapes import clipped_outline

    m3d = _manifold()
    grooves = _grooves_on(design, side)
    if not grooves:
        raise DesignError(f"design {design.name!r}: no {side}-face groove fits in the outline")
    top = max(g.depth for g in grooves) + 1.0
    by_region = {}
    for g in grooves:
        by_region.setdefault(g.region, []).append(g)
    parts = []
    for region, group in by_region.items():
        area = clipped_outline(design.sheet.outline, region, tol)
        x0, y0, x1, y1 = area.bounds
        extent = 1.0 + math.hypot(x1 - x0, y1 - y0)
        embed = min(_EMBED, 0.5 * base)
        segments = _corner_segments(design)
        ridges = m3d.Manifold.batch_boolean([_ridge(g, extent, embed, r, segments) for g in group], m3d.OpType.Add)
        parts.append(ridges ^ _prism(area, -2 * embed, top))
    return m3d.Manifold.batch_boolean(parts, m3d.OpType.Add)


def _corner_segments(design):
    from ..mesh.section2d import corner_segments

    return corner_segments(design)


def _radius(design, corner_radius):
    """The tip corners' radius [mm]: ``corner_radius`` if given, else as simulated."""
    if corner_radius is None:
        return simulated_corner_radius(design)
    _check_lengths("mould", not_negative={"corner_radius": corner_radius})
    return float(corner_radius)


def _sides(design):
    sides = sorted({g.side for g in design.grooves})
    if not sides:
        raise DesignError(f"design {design.name!r} has no grooves: a mould would be a flat plate")
    return sides


def _stamp_side(design, side):
    """The face a stamp is for: ``side`` if grooved, else the only grooved face."""
    sides = _sides(design)
    side = side or (sides[0] if len(sides) == 1 else None)
    if side is None:
        raise DesignError(f"design {design.name!r} has grooves on both faces: make one stamp per face "
                          "(--side top and --side bottom)")
    if side not in sides:
        raise DesignError(f"design {design.name!r} has no grooves on the {side} face")
    return side


def _check_depths(design, side):
    h = design.sheet.thickness
    bad = [f"grooves[{i}]: depth {g.depth:g} mm must be less than the sheet thickness {h:g} mm"
           for i, g in enumerate(design.grooves) if g.side == side and not g.depth < h]
    if bad:
        raise DesignError(bad)


def _finish(solid, side, kind, info):
    """Mirror top-face layouts (see module docstring), put the box at the origin, -> Trimesh."""
    import trimesh

    if side == "top":
        solid = solid.mirror((0.0, 1.0, 0.0))
    (x0, y0, z0, _, _, _) = solid.bounding_box()
    solid = solid.translate((-x0, -y0, -z0))
    if solid.status().name != "NoError" or solid.is_empty():
        raise GroovemorphError(f"{kind} mould: the geometry kernel failed ({solid.status().name})")
    mesh = solid.to_mesh64()
    out = trimesh.Trimesh(np.asarray(mesh.vert_properties, float)[:, :3], np.asarray(mesh.tri_verts),
                          process=True)
    out.metadata.update({"kind": kind, "side": side, "mirrored_y": side == "top", **info})
    return out


def _check_lengths(where, positive=(), not_negative=()) -> None:
    """Each a finite length in mm (a string such as "3 mm", inf or NaN is refused: inf reached
    the geometry kernel as "Manifold constructed with invalid parameters"), none beyond the
    10 m a design may measure (a 1e12 mm plate made a broken STL of 90 mm^3), and the
    ``positive`` ones (but the tolerance) and a non-zero one of the others at least the 1 um
    smallest feature (a 1e-12 mm stopper vanished, a 1e-300 mm corner divided by zero)."""
    from ..design.validate import MAX_LENGTH, MIN_FEATURE

    problems = []
    for names, least, what in ((positive, None, "positive"), (not_negative, 0.0, "not negative")):
        for name, v in dict(names).items():
            if not (is_finite_real(v) and (v > 0 if least is None else v >= least)):
                problems.append(f"{name} = {v!r} must be a finite length in mm, {what}")
            elif v > MAX_LENGTH:
                problems.append(f"{name} = {v:g} mm is beyond the {MAX_LENGTH:g} mm (10 m) a mould may measure")
            elif name != "tol" and 0 < v < MIN_FEATURE:
                problems.append(f"{name} = {v:g} mm is below the {MIN_FEATURE:g} mm (1 um) smallest feature"
                                + ("" if least is None else "; 0 for none"))
    if problems:
        raise GroovemorphError(f"{where}: " + "; ".join(problems))


def _checked_stamp(design, plate_thickness, margin, stopper_width, side, tol, what) -> str:
    """The stamped face after the checks :func:`stamp_mould` and :func:`stamp_volume` share."""
    from ..design.model import expect_design

    expect_design(design, what)
    side = _stamp_side(design, side)
    _check_lengths("stamp mould", positive={"plate_thickness": plate_thickness, "stopper_width": stopper_width,
                                            "tol": tol}, not_negative={"margin": margin})
    _check_depths(design, side)
    return side


def _checked_cast(design, wall, floor, tol, what) -> str:
    """The moulded face after the checks :func:`cast_mould` and :func:`cast_volume` share."""
    from ..design.model import expect_design

    expect_design(design, what)
    sides = _sides(design)
    if len(sides) > 1:
        raise DesignError(f"design {design.name!r} has grooves on both faces: a one-part casting mould "
                          "makes one face only (stamp each face, or make a two-part mould)")
    _check_lengths("cast mould", positive={"wall": wall, "floor": floor, "tol": tol})
    _check_depths(design, sides[0])
    return sides[0]


def stamp_mould(design, plate_thickness: float = 3.0, margin: float = 2.0, stopper_width: float = 3.0,
                side: str | None = None, tol: float = 1e-3, corner_radius: float | None = None):
    """Stamping mould for the grooves on one face (``side``; default: the only grooved face).

    Plate ``plate_thickness`` [mm] under the outline's bounding box grown by ``margin`` [mm]
    in x and by ``margin + stopper_width`` in y; ridges of groove depth, their tip corners
    rounded by ``corner_radius`` [mm] (None: as the design is simulated,
    :func:`simulated_corner_radius`; 0: sharp); two stoppers ``stopper_width`` wide and
    sheet-thickness high (see module docstring). Arcs of curved outlines are polygons within
    ``tol`` [mm]. Returns a watertight trimesh [mm].
    """
    from ..design.shapes import outline_polygon

    side = _checked_stamp(design, plate_thickness, margin, stopper_width, side, tol, "stamp_mould")
    h = design.sheet.thickness
    x0, y0, x1, y1 = outline_polygon(design.sheet.outline, tol).bounds
    X0, X1 = x0 - margin, x1 + margin
    Y0, Y1 = y0 - margin - stopper_width, y1 + margin + stopper_width
    plate = _box(X0, Y0, -plate_thickness, X1, Y1, 0.0)
    embed = min(_EMBED, 0.5 * plate_thickness)
    stoppers = (_box(X0, Y0, -embed, X1, Y0 + stopper_width, h)
                + _box(X0, Y1 - stopper_width, -embed, X1, Y1, h))
    r = _radius(design, corner_radius)
    solid = plate + stoppers + _ridges(design, side, tol, plate_thickness, r)
    return _finish(solid, side, "stamp", {"design": design.name, "plate_thickness": plate_thickness, "margin": margin,
                                          "stopper_width": stopper_width, "stopper_height": h, "corner_radius": r})


def cast_mould(design, wall: float = 3.0, floor: float | None = None, tol: float = 1e-3,
               corner_radius: float | None = None):
    """Open casting mould: the outline's bounding box grown by ``wall`` [mm], a floor
    ``floor`` [mm] thick (default ``wall``), a cavity of the outline as deep as the sheet is
    thick, ridges on the cavity floor with their tip corners rounded as :func:`stamp_mould`'s
    (see module docstring for the orientation)."""
    from ..design.shapes import outline_polygon

    floor = wall if floor is None else floor
    side = _checked_cast(design, wall, floor, tol, "cast_mould")
    h = design.sheet.thickness
    poly = outline_polygon(design.sheet.outline, tol)
    x0, y0, x1, y1 = poly.bounds
    block = _box(x0 - wall, y0 - wall, -floor, x1 + wall, y1 + wall, h)
    r = _radius(design, corner_radius)
    solid = block - _prism(poly, 0.0, h + 1.0) + _ridges(design, side, tol, floor, r)
    return _finish(solid, side, "cast", {"design": design.name, "wall": wall, "floor": floor, "cavity_depth": h, "corner_radius": r})


# --- analytic volumes (for checks and for the material estimate) --------------------------

def _ridge_volume(design, side, r=0.0, tol=1e-3):
    """The ridges' volume: each its groove's, less its two rounded tip corners (the fillets'
    area times the mean clipped length over the band of offsets they span)."""
    from ..design.layout import footprint, groove_volume

    total, segments = 0.0, _corner_segments(design)
    for g in _grooves_on(design, side):
        total += groove_volume(design, g)
        if r > 0:
            _, lost, (lo, hi) = _tip_profile(g, r, segments)   # (the radius must fit, as for the mould)
            for a, c in ((lo, hi), (-hi, -lo)):
                total -= lost * footprint(design, g, tol, half_lo=a, half_hi=c).area / (c - a)
    return total


def stamp_volume(design, plate_thickness: float = 3.0, margin: float = 2.0, stopper_width: float = 3.0,
                 side: str | None = None, tol: float = 1e-3, corner_radius: float | None = None) -> float:
    """Volume [mm^3] of :func:`stamp_mould` with the same arguments: plate + 2 stoppers
    + ridges (each equal to its groove's volume, exact; less its rounded tip corners, whose
    thin bands at oblique clipping walls are taken at their mean length: ~1e-7 relative)."""
    from ..design.shapes import outline_polygon

    side = _checked_stamp(design, plate_thickness, margin, stopper_width, side, tol, "stamp_volume")
    x0, y0, x1, y1 = outline_polygon(design.sheet.outline, tol).bounds
    lx, ly = x1 - x0 + 2 * margin, y1 - y0 + 2 * (margin + stopper_width)
    return (lx * ly * plate_thickness + 2 * lx * stopper_width * design.sheet.thickness
            + _ridge_volume(design, side, _radius(design, corner_radius), tol))


def cast_volume(design, wall: float = 3.0, floor: float | None = None, tol: float = 1e-3,
                corner_radius: float | None = None) -> float:
    """Volume [mm^3] of :func:`cast_mould`: block - cavity + ridges (as :func:`stamp_volume`'s;
    for curved outlines the cavity is the arc polygon of the mould and the ridges use true
    arcs, which differ by O(tol))."""
    from ..design.shapes import outline_polygon

    floor = wall if floor is None else floor
    side = _checked_cast(design, wall, floor, tol, "cast_volume")
    poly = outline_polygon(design.sheet.outline, tol)
    x0, y0, x1, y1 = poly.bounds
    h = design.sheet.thickness
    block = (x1 - x0 + 2 * wall) * (y1 - y0 + 2 * wall) * (floor + h)
    return block - poly.area * h + _ridge_volume(design, side, _radius(design, corner_radius), tol)


# --- files ------------------------------------------------------------------------------------

def save_mould(mesh, path) -> None:
    """Write ``mesh`` [mm] as binary STL (``.stl``) or 3MF (``.3mf``, unit millimetre);
    missing parent folders are created."""
    import os

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".stl", ".3mf"):
        raise GroovemorphError(f"{path}: unknown mould format {ext!r} (use .stl or .3mf)")
    parent = os.path.dirname(os.path.abspath(os.fspath(path)))
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as exc:
        raise GroovemorphError(f"{path}: cannot create the folder {parent} ({exc.strerror})") from None
    about = _about(mesh)
    if ext == ".stl":   # binary STL: its 80-byte header says what made it (never "solid": ASCII's mark)
        data = bytearray(mesh.export(file_type="stl"))
        data[:80] = about.encode("ascii", "replace")[:80].ljust(80, b" ")
        with open(path, "wb") as fh:
            fh.write(data)
    elif ext == ".3mf":
        _write_3mf(mesh, path, about)


def _about(mesh) -> str:
    """What made a mould file, one line: the version and source, the kind, face and design."""
    from ..provenance import made_by

    by, m = made_by(), mesh.metadata
    what = f"{m.get('kind', '')} mould of {m.get('design', '?')!r} ({m.get('side', '?')}-face grooves)".strip()
    return f"groovemorph {by['version']} {what} source {by['source']}"


def _write_3mf(mesh, path, about: str = "") -> None:
    """Minimal 3MF core package: one object, one build item, millimetres; ``about`` as its
    Application metadata."""
    import zipfile
    from xml.sax.saxutils import escape

    verts = "".join(f'<vertex x="{x:.9g}" y="{y:.9g}" z="{z:.9g}"/>' for x, y, z in mesh.vertices)
    tris = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in mesh.faces)
    model = ('<?xml version="1.0" encoding="UTF-8"?>\n'
             '<model unit="millimeter" xml:lang="en-US" '
             'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">'
             f'<metadata name="Application">{escape(about)}</metadata>'
             '<resources><object id="1" type="model"><mesh>'
             f'<vertices>{verts}</vertices><triangles>{tris}</triangles>'
             '</mesh></object></resources><build><item objectid="1"/></build></model>')
    types = ('<?xml version="1.0" encoding="UTF-8"?>\n'
             '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
             '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
             '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
             '</Types>')
    rels = ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
            '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
            'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("[Content_Types].xml", types)
        z.writestr("_rels/.rels", rels)
        z.writestr("3D/3dmodel.model", model)
