"""The 2D plane-strain cross-section of a strip along its length axis (the fast mode).

Only for rectangles whose grooves are all parallel at beta = 90 deg (groove lines across the
width, Fig. 1B) and run across the full width: then every section y = const is the same
notched rectangle and plane strain in the (x, z) plane applies. Section coordinates are
NGSolve's 2D (x, y) = (x, z): x along the length [0, L], second coordinate through the
thickness [0, T]. Top grooves are notches cut from z = T down by ``depth``, bottom ones from
z = 0 up; ``wall_tilt`` gives trapezoid notches (opening ``width``, bottom ``bottom_width``).
Edge names: ``"exposed"`` everywhere, ``"symmetry_x"`` on the cut x = L/2 of a half model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..design.layout import footprint, grooves
from ..design.model import Design, Rectangle
from ..errors import DesignError, GroovemorphError, MeshError
from .geometry import EXPOSED, SYMMETRY_X

_TOL = 1e-9
#: radius of the rounded groove-bottom corners when the design does not say [mm]
DEFAULT_CORNER_RADIUS = 0.1
#: segments of a rounded corner per 90 deg of turn when the design does not say
#: (``mesh.corner_segments``; a polyline: the meshed area stays exact). Not a converged choice:
#: on the Movie S2 strip 4 segments read -2 %, 12 read +5 % and 8 or 24 fail where the
#: compressed corner folds (docs/convergence.md, "Session 16")
DEFAULT_CORNER_SEGMENTS = 6


@dataclass(frozen=True)
class Notch:
    """One groove seen in the section [mm]: x-range of the opening on its face and of the
    bottom, depth, and the x-range the group's region leaves (clipping walls)."""

    side: str
    x_open: tuple[float, float]
    x_bottom: tuple[float, float]
    depth: float
    x_clip: tuple[float, float]

    @property
    def x_extent(self) -> tuple[float, float]:
        """x-range of solid removed on the face, after clipping [mm]."""
        return (max(self.x_open[0], self.x_clip[0]), min(self.x_open[1], self.x_clip[1]))


def check_sectionable(design: Design) -> Rectangle:
    """Raise DesignError unless the design has a 2D plane-strain section (see module doc)."""
    o = design.sheet.outline
    problems = []
    if not isinstance(o, Rectangle):
        problems.append(f"2D section needs a rectangle outline (a strip), not {o.kind}; "
                        "use 3D (--dim 3, SolverSettings(dim=3))")
    for i, g in enumerate(design.grooves):
        if g.pattern != "parallel":
            problems.append(f"grooves[{i}]: 2D section needs parallel grooves at angle 90 deg, "
                            f"not {g.pattern} ones; use 3D (--dim 3, SolverSettings(dim=3))")
        elif abs(math.cos(g.angle)) > 1e-9:
            problems.append(f"grooves[{i}]: 2D section needs beta = 90 deg (grooves across the width), "
                            f"got angle {math.degrees(g.angle):.6g} deg; use 3D (--dim 3, SolverSettings(dim=3))")
    if problems:
        raise DesignError(problems)
    if design.symmetry.y:
        raise DesignError("symmetry.y: a 2D section has no y direction; use symmetry.x only, "
                          "or 3D (--dim 3, SolverSettings(dim=3))")
    return o


def notches(design: Design) -> list[Notch]:
    """The grooves of a sectionable design as notches of the section (DesignError if a
    groove does not run across the full width, so that the section would not be plane)."""
    o = check_sectionable(design)
    out = []
    for gr in grooves(design):
        fp = footprint(design, gr)
        if fp.is_empty:
            continue
        x0, y0, x1, y1 = fp.bounds
        if y0 > _TOL or y1 < o.width - _TOL or fp.area < (x1 - x0) * o.width * (1 - 1e-9):
            raise DesignError(f"grooves[{gr.group}]: groove {gr.index} does not run across the full width "
                              f"(y from {y0:.6g} to {y1:.6g} mm of 0 to {o.width:.6g} mm), so a 2D "
                              f"plane-strain section does not represent it; use 3D (--dim 3, SolverSettings(dim=3))")
        cx = gr.origin[0]
        clip = (-math.inf, math.inf)
        if gr.region is not None:
            clip = (gr.region.xmin, gr.region.xmax)
        out.append(Notch(gr.side, (cx - gr.width / 2, cx + gr.width / 2),
                         (cx - gr.bottom_width / 2, cx + gr.bottom_width / 2), gr.depth, clip))
    return out


def section_area(design: Design) -> float:
    """Exact area of the section (half model: of the kept half) [mm^2]."""
    o = check_sectionable(design)
    T = design.sheet.thickness
    xmax = o.length / 2 if design.symmetry.x else o.length
    area = xmax * T
    for n in notches(design):
        area -= _trapezoid_area_in(n, max(0.0, n.x_clip[0]), min(xmax, n.x_clip[1]))
    return area + _fillet_area(design)


def _trapezoid_area_in(n: Notch, a: float, b: float) -> float:
    """Area of the notch trapezoid between x = a and x = b (midpoint rule on the pieces
    where the depth is linear: exact)."""
    (o0, o1), (b0, b1), d = n.x_open, n.x_bottom, n.depth

    def depth(x):
        if x <= o0 or x >= o1:
            return 0.0
        if x < b0:
            return d * (x - o0) / (b0 - o0)
        if x > b1:
            return d * (o1 - x) / (o1 - b1)
        return d

    knots = sorted({a, b, *[k for k in (o0, b0, b1, o1) if a < k < b]})
    return sum(depth(0.5 * (u + v)) * (v - u) for u, v in zip(knots, knots[1:]) if v > u)


def feature_size(design: Design) -> float:
    """Thinnest solid feature of the section [mm]: thickness, ligament under the grooves,
    wall between neighbouring grooves on a face, end margins. Boundary layers growing from
    both sides of a feature must stay below half of it."""
    o = check_sectionable(design)
    T = design.sheet.thickness
    L = o.length
    ns = notches(design)
    sizes = [T]
    dtop = max((n.depth for n in ns if n.side == "top"), default=0.0)
    dbot = max((n.depth for n in ns if n.side == "bottom"), default=0.0)
    sizes.append(T - dtop - dbot)
    for side in ("top", "bottom"):
        ext = sorted(n.x_extent for n in ns if n.side == side)
        edges = [0.0] + [v for e in ext for v in e] + [L]
        for k in range(0, len(edges) - 1, 2):
            gap = edges[k + 1] - edges[k]
            if gap > _TOL:
                sizes.append(gap)
    # (a half model keeps the full-length walls here: a wall cut at x = L/2 grows layers
    # from one side only, so half of it limits them just as the whole wall does)
    positive = [s for s in sizes if s > _TOL]
    if not positive:
        raise MeshError(f"design {design.name!r}: the section has no solid left")
    return min(positive)


def corner_radius(design: Design) -> float:
    """Radius of the rounded groove-bottom corners of the section [mm]: ``mesh.corner_radius``
    if given (0 = sharp), else DEFAULT_CORNER_RADIUS capped at a quarter of the narrowest
    groove bottom and half the shallowest depth."""
    if design.mesh.corner_radius is not None:
        return design.mesh.corner_radius
    ns = notches(design)
    if not ns:
        return 0.0
    caps = [min((n.x_bottom[1] - n.x_bottom[0]) / 4, n.depth / 2) for n in ns]
    return min([DEFAULT_CORNER_RADIUS] + caps)


def corner_segments(design: Design) -> int:
    """Segments per 90 deg of turn of the rounded corners' polylines: ``mesh.corner_segments``
    if given, else DEFAULT_CORNER_SEGMENTS."""
    n = design.mesh.corner_segments
    return DEFAULT_CORNER_SEGMENTS if n is None else n


def _fillet_geometry(a, v, c, r, segments_per_90=DEFAULT_CORNER_SEGMENTS):
    """Polyline fillet of radius r at corner v between neighbours a and c, ``segments_per_90``
    segments per 90 deg of turn (at least 2): (points replacing v, area between the corner and
    the polyline [mm^2], tangent length t [mm], centre of the arc (x, z) [mm])."""
    ax, ay = a[0] - v[0], a[1] - v[1]
    cx, cy = c[0] - v[0], c[1] - v[1]
    la, lc = math.hypot(ax, ay), math.hypot(cx, cy)
    ux, uy, wx, wy = ax / la, ay / la, cx / lc, cy / lc
    theta = math.acos(max(-1.0, min(1.0, ux * wx + uy * wy)))
    t = r / math.tan(theta / 2)
    bx, by = ux + wx, uy + wy
    bl = math.hypot(bx, by)
    dist = r / math.sin(theta / 2)
    ox, oy = v[0] + dist * bx / bl, v[1] + dist * by / bl
    ta = (v[0] + t * ux, v[1] + t * uy)
    tc = (v[0] + t * wx, v[1] + t * wy)
    sweep = math.pi - theta
    n = max(2, math.ceil(sweep / (math.pi / 2) * segments_per_90 - 1e-9))
    a0 = math.atan2(ta[1] - oy, ta[0] - ox)
    a1 = math.atan2(tc[1] - oy, tc[0] - ox)
    d = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi  # the short way round
    pts = [ta] + [(ox + r * math.cos(a0 + d * k / n), oy + r * math.sin(a0 + d * k / n)) for k in range(1, n)] + [tc]
    area = r * t - n * r * r * math.sin(sweep / n) / 2
    return pts, area, t, (ox, oy)


def _notch_tool_points(n: Notch, T: float, e: float):
    """Corners of the cutting tool of a notch (counter-clockwise) and the indices of its two
    groove-bottom corners."""
    (o0, o1), (b0, b1), d = n.x_open, n.x_bottom, n.depth
    s = (b0 - o0) / d if d > 0 else 0.0
    if n.side == "top":
        return [(b0, T - d), (b1, T - d), (o1 + s * e, T + e), (o0 - s * e, T + e)], (0, 1)
    return [(o0 - s * e, -e), (o1 + s * e, -e), (b1, d), (b0, d)], (2, 3)


def _rounded_corners(design: Design, n: Notch, pts, corners, r):
    """Indices of the bottom corners that get a fillet (clear of clips, the symmetry cut and
    the ends by the tangent length) with (their polyline fillets, the area they add, the arc's
    centre). ``design`` is sectionable (its callers checked)."""
    out = {}
    if r <= 0:
        return out
    length = design.sheet.outline.length
    cuts = [0.0, length, *[c for c in n.x_clip if math.isfinite(c)]]
    if design.symmetry.x:
        cuts.append(length / 2)
    segments = corner_segments(design)
    for i in corners:
        a, v, c = pts[i - 1], pts[i], pts[(i + 1) % len(pts)]
        fpts, area, t, centre = _fillet_geometry(a, v, c, r, segments)
        if all(abs(v[0] - x) > t + 1e-9 for x in cuts):
            out[i] = (fpts, area, centre)
    return out


def _kept_fillets(design: Design):
    """(area, arc centre) of every rounded corner in the kept part of the section."""
    r = corner_radius(design)
    T = design.sheet.thickness
    o = check_sectionable(design)
    xmax = o.length / 2 if design.symmetry.x else o.length
    for n in notches(design):
        pts, corners = _notch_tool_points(n, T, 0.5)
        for i, (_, area, centre) in _rounded_corners(design, n, pts, corners, r).items():
            x = pts[i][0]
            if 0.0 < x < xmax and n.x_clip[0] < x < n.x_clip[1]:
                yield area, centre


def _fillet_area(design: Design) -> float:
    """Solid area the rounded corners add to the section (kept part) [mm^2]."""
    return sum(area for area, _ in _kept_fillets(design))


def rounded_corner_centres(design: Design) -> list[tuple[float, float]]:
    """Centres (x, z) [mm] of the arcs of the section's rounded groove corners (kept part);
    empty for sharp corners."""
    return [centre for _, centre in _kept_fillets(design)]


def corner_fold_hint(design: Design, point) -> str | None:
    """A hint for a solver failure at ``point`` (x, z) [mm], or None: at a rounded groove
    corner (within two radii of its arc's centre) the swollen corner folds as the groove closes,
    and on finely resolved corners the quasi-static run cannot follow the fold
    (docs/convergence.md, "Session 16")."""
    if point is None:
        return None
    try:
        r = corner_radius(design)
        centres = rounded_corner_centres(design) if r > 0 else []
    except GroovemorphError:   # not a sectionable design: no rounded corners
        return None
    x, z = float(point[0]), float(point[1])
    if not any(math.hypot(x - cx, z - cz) <= 2 * r for cx, cz in centres):
        return None
    n = corner_segments(design)
    fewer = (f"fewer mesh.corner_segments (the default {DEFAULT_CORNER_SEGMENTS} ran through there on the default mesh)"
             if n > DEFAULT_CORNER_SEGMENTS else
             "finer boundary layers at the faces (a smaller min_size: --min-size, or [run] min_size in a sweep) "
             "or fewer corner segments")
    # the fold needs a groove that closes: early in a run (a stiff material's first seconds)
    # the corner is merely where the increment was largest, so the hint says "if"
    return (f"this is at a rounded groove corner (radius {r:g} mm, {n} segments per 90 deg): if the groove "
            "was closing there, the swollen corner folds, and on finely resolved corners the run cannot follow "
            f"the fold (docs/convergence.md, \"Session 16\"); {fewer} or a larger mesh.corner_radius make the "
            "fold blunter")


def build_section(design: Design):
    """The section as a planar OCC face in NGSolve 2D coordinates (x, z), edges named."""
    import netgen.occ as occ

    o = check_sectionable(design)
    L, T = o.length, design.sheet.thickness
    face = occ.WorkPlane().Rectangle(L, T).Face()
    cut_faces = []
    e = 0.5  # overshoot beyond the face, walls continued
    r = corner_radius(design)
    for n in notches(design):
        corners_pts, corners = _notch_tool_points(n, T, e)
        rounded = _rounded_corners(design, n, corners_pts, corners, r)
        pts = []
        for i, p in enumerate(corners_pts):
            pts.extend(rounded[i][0] if i in rounded else [p])
        wp = occ.WorkPlane().MoveTo(*pts[0])
        for p in pts[1:]:
            wp.LineTo(*p)
        tool = wp.Close().Face()
        if n.x_clip != (-math.inf, math.inf):
            lo, hi = max(n.x_clip[0], -1.0), min(n.x_clip[1], L + 1.0)
            tool = tool * occ.WorkPlane().MoveTo(lo, -1.0 - e).Rectangle(hi - lo, T + 2 + 2 * e).Face()
        cut_faces.append(tool)
    try:
        for tool in cut_faces:
            face = face - tool
        if design.symmetry.x:
            face = face * occ.WorkPlane().MoveTo(-1.0, -1.0).Rectangle(L / 2 + 1.0, T + 2.0).Face()
    except Exception as exc:  # OCC raises its own exception types
        raise MeshError(f"geometry kernel failed on the section of {design.name!r}: {exc}") from None
    faces = list(face.faces)
    if len(faces) != 1:
        raise MeshError(f"design {design.name!r}: the grooves cut the section into {len(faces)} pieces")
    face = faces[0]
    face.name = "sheet"
    for edge in face.edges:
        bb = edge.bounding_box
        on_cut = design.symmetry.x and abs(bb[0][0] - L / 2) < 1e-5 and abs(bb[1][0] - L / 2) < 1e-5
        edge.name = SYMMETRY_X if on_cut else EXPOSED
    return face
