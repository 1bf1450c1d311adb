"""Prism meshes by extruding a 2D section along y (straight strips with grooves across them).

The section's triangles become one layer of prisms per ``layers`` over the width; its named
edges become quadrilateral faces with the same names; the two y faces get ``end_name``
(default "exposed"; "symmetry_y" gives u_y = 0 and no flux on both, i.e. plane strain).
"""
from __future__ import annotations

import netgen.meshing as nm
import ngsolve as ngs
import numpy as np
from netgen.csg import Pnt


def extrude_section(mesh2: ngs.Mesh, width: float, layers: int = 1, end_name: str = "exposed") -> ngs.Mesh:
    """3D prism mesh of the (x, z) section ``mesh2`` extruded over 0 <= y <= ``width`` [mm]."""
    pts = np.array([v.point for v in mesh2.vertices])
    nv = len(pts)
    ys = np.linspace(0.0, width, layers + 1)
    m = nm.Mesh(dim=3)
    ids = [m.Add(nm.MeshPoint(Pnt(x, y, z))) for y in ys for x, z in pts]
    faces: dict[str, int] = {}

    def descriptor(name):
        if name not in faces:
            k = len(faces) + 1
            faces[name] = m.Add(nm.FaceDescriptor(surfnr=k, domin=1, domout=0, bc=k))
            m.SetBCName(k - 1, name)
        return faces[name]

    m.SetMaterial(1, "sheet")
    for el in mesh2.Elements(ngs.VOL):
        a, b, c = (v.nr for v in el.vertices)
        p = pts[[a, b, c]]
        if (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1]) < 0:
            b, c = c, b
        for k in range(layers):
            lo, hi = k * nv, (k + 1) * nv
            m.Add(nm.Element3D(1, [ids[a + lo], ids[b + lo], ids[c + lo], ids[a + hi], ids[b + hi], ids[c + hi]]))
        m.Add(nm.Element2D(descriptor(end_name), [ids[a], ids[b], ids[c]]))
        top = layers * nv
        m.Add(nm.Element2D(descriptor(end_name), [ids[a + top], ids[c + top], ids[b + top]]))
    for el in mesh2.Elements(ngs.BND):
        a, b = (v.nr for v in el.vertices)
        for k in range(layers):
            lo, hi = k * nv, (k + 1) * nv
            m.Add(nm.Element2D(descriptor(el.mat), [ids[a + lo], ids[a + hi], ids[b + hi], ids[b + lo]]))
    return ngs.Mesh(m)
