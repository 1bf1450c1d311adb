"""Minimal plane-strain section mesher, used only while groovemorph.mesh provides no mesh_2d.

The x-z section of a rectangle with grooves perpendicular to the length (beta = 90 deg),
trapezoid notches for tilted walls, all edges named "exposed", refined along the exposed edges.
"""
from __future__ import annotations

import ngsolve as ngs

from ..design.layout import grooves
from ..design.model import Design, Rectangle
from ..errors import DesignError


def section_mesh(design: Design, size: float | None = None, min_size: float | None = None) -> ngs.Mesh:
    from netgen.occ import OCCGeometry, Rectangle as OccRectangle, WorkPlane

    sheet = design.sheet
    if not isinstance(sheet.outline, Rectangle):
        raise DesignError("2D simulation needs a rectangular sheet (use --dim 3)")
    L, H = sheet.outline.length, sheet.thickness
    face = OccRectangle(L, H).Face()
    for gr in grooves(design):
        if abs(gr.direction[0]) > 1e-9:
            raise DesignError(f"2D simulation needs grooves perpendicular to the length (angle 90 deg); "
                              f"group {gr.group} is inclined (use --dim 3)")
        xc, w, b, d = gr.origin[0], gr.width / 2, gr.bottom_width / 2, gr.depth
        z0, sgn = (H, -1.0) if gr.side == "top" else (0.0, 1.0)
        over = 0.01  # cut slightly beyond the face so the boolean is clean
        pts = [(xc - w, z0 - sgn * over), (xc + w, z0 - sgn * over), (xc + b, z0 + sgn * d), (xc - b, z0 + sgn * d)]
        area2 = sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(pts, pts[1:] + pts[:1]))
        if area2 < 0:  # OCC faces must be counter-clockwise to be subtracted
            pts.reverse()
        wp = WorkPlane().MoveTo(*pts[0])
        for p in pts[1:]:
            wp = wp.LineTo(*p)
        face = face - wp.Close().Face()
    face.edges.name = "exposed"
    size = size or 0.5
    face.edges.maxh = min_size or size / 2
    return ngs.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=size, grading=0.3))
