"""Prism meshes by extruding a 2D section along y (straight strips with grooves across them).

The section's triangles become one layer of prisms between consecutive ``ys``; its named
edges become quadrilateral faces with the same names; the two y faces get ``end_names``
(("exposed", "exposed") by default; "symmetry_y" gives u_y = 0 and no flux, so
("symmetry_y", "symmetry_y") is plane strain, and ("exposed", "symmetry_y") a model cut by
the mirror plane y = W/2). :func:`width_layers` grades the layers toward the exposed y faces
like the section's boundary layers.

Used by the plane-strain cross-check of the 3D code path (tests/test_solve_plane_strain_3d.py)
and the prism-mesh study of issue 7 (benchmarks/prisms_3d.py); 3D runs mesh tetrahedra
(mesh3d.py: what the study found is in benchmarks/README.md, "Session 17").
"""
from __future__ import annotations

import netgen.meshing as nm
import ngsolve as ngs
import numpy as np
from netgen.csg import Pnt

from .mesh2d import layer_heights


def width_layers(width: float, min_size: float, size: float, growth: float = 1.35,
                 graded=(True, True)) -> np.ndarray:
    """y levels 0 = y_0 < ... < y_n = ``width`` [mm]: layer heights min_size * growth**k from
    each end marked in ``graded`` (an exposed face) while below ``size`` and within half of the
    end's share of the width, then a uniform division of the rest into layers of at most ``size``."""
    share = width / (2 * max(1, sum(graded)))
    lo, hi = [layer_heights(min_size, size, growth, share) if g else [] for g in graded]
    rest = width - sum(lo) - sum(hi)
    k = int(np.ceil(rest / size - 1e-9)) if rest > 1e-12 * width else 0
    steps = list(lo) + [rest / k] * k + list(reversed(hi))
    return np.concatenate([[0.0], np.cumsum(steps)]) * (width / sum(steps))


def extrude_section(mesh2: ngs.Mesh, ys, end_names=("exposed", "exposed")) -> ngs.Mesh:
    """3D prism mesh of the (x, z) section ``mesh2`` extruded over the y levels ``ys`` [mm]
    (increasing; a number w means [0, w] in one layer); faces at ys[0], ys[-1] named
    ``end_names``."""
    ys = np.atleast_1d(np.asarray(ys, dtype=float))
    ys = np.array([0.0, ys[0]]) if len(ys) == 1 else ys
    if not np.all(np.diff(ys) > 0):
        raise ValueError(f"extrude_section: y levels must increase, got {ys}")
    pts = np.array([v.point for v in mesh2.vertices])
    nv, n = len(pts), len(ys) - 1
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
    top = n * nv
    for el in mesh2.Elements(ngs.VOL):
        a, b, c = (v.nr for v in el.vertices)
        p = pts[[a, b, c]]
        if (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[2, 0] - p[0, 0]) * (p[1, 1] - p[0, 1]) < 0:
            b, c = c, b
        for k in range(n):
            lo, hi = k * nv, (k + 1) * nv
            m.Add(nm.Element3D(1, [ids[a + lo], ids[b + lo], ids[c + lo], ids[a + hi], ids[b + hi], ids[c + hi]]))
        m.Add(nm.Element2D(descriptor(end_names[0]), [ids[a], ids[b], ids[c]]))
        m.Add(nm.Element2D(descriptor(end_names[1]), [ids[a + top], ids[c + top], ids[b + top]]))
    for el in mesh2.Elements(ngs.BND):
        a, b = (v.nr for v in el.vertices)
        for k in range(n):
            lo, hi = k * nv, (k + 1) * nv
            m.Add(nm.Element2D(descriptor(el.mat), [ids[a + lo], ids[a + hi], ids[b + hi], ids[b + lo]]))
    return ngs.Mesh(m)
