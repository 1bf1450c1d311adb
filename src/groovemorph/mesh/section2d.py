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
from ..errors import DesignError, MeshError
from .geometry import EXPOSED, SYMMETRY_X

_TOL = 1e-9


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
        problems.append(f"2D section needs a rectangle outline (a strip), not {o.kind}; use --dim 3")
    for i, g in enumerate(design.grooves):
        if g.pattern != "parallel":
            problems.append(f"grooves[{i}]: 2D section needs parallel grooves at angle 90 deg, "
                            f"not {g.pattern} ones; use --dim 3")
        elif abs(math.cos(g.angle)) > 1e-9:
            problems.append(f"grooves[{i}]: 2D section needs beta = 90 deg (grooves across the width), "
                            f"got angle {math.degrees(g.angle):.6g} deg; use --dim 3")
    if problems:
        raise DesignError(problems)
    if design.symmetry.y:
        raise DesignError("symmetry.y: a 2D section has no y direction; use symmetry.x only, or --dim 3")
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
                              f"plane-strain section does not represent it; use --dim 3")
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
    return area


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


def build_section(design: Design):
    """The section as a planar OCC face in NGSolve 2D coordinates (x, z), edges named."""
    import netgen.occ as occ

    o = check_sectionable(design)
    L, T = o.length, design.sheet.thickness
    face = occ.WorkPlane().Rectangle(L, T).Face()
    cut_faces = []
    e = 0.5  # overshoot beyond the face, walls continued
    for n in notches(design):
        (o0, o1), (b0, b1), d = n.x_open, n.x_bottom, n.depth
        s = (b0 - o0) / d if d > 0 else 0.0
        if n.side == "top":
            pts = [(b0, T - d), (b1, T - d), (o1 + s * e, T + e), (o0 - s * e, T + e)]
        else:
            pts = [(o0 - s * e, -e), (o1 + s * e, -e), (b1, d), (b0, d)]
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
