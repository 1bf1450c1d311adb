"""The P2 displacement at the edge midpoints: the quadratic nodes of the mesh.

The displacement is P2 (Taylor-Hood, docs/model.md); its values at the vertices alone are a
P1 picture of it. Together with its values at the edge midpoints they determine it exactly
on every straight edge (a quadratic along the edge). The strip's measured outline
(:mod:`groovemorph.solve.measure`) and the VTU frames (quadratic cells ``triangle6`` /
``tetra10``, :mod:`groovemorph.io.frames`) both use these nodes, so ``analyze`` on the frames
reproduces ``curvature.csv`` to round-off.

Values come from NGSolve's own evaluation at the local edge midpoints of every element
(``Mesh.MapToAllElements``: also right on curved elements), a few ms per call even in 3D.
Node numbering: vertices 0..nv-1 first, then one node per edge, ``nv + k``.
"""
from __future__ import annotations

import numpy as np

#: local vertex pairs of the midpoint nodes, in VTK/meshio order (triangle6, tetra10)
_PAIRS = {2: ((0, 1), (1, 2), (2, 0)), 3: ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))}
#: NGSolve's reference vertices of a triangle and a tetrahedron
_CORNERS = {2: ((1.0, 0.0), (0.0, 1.0), (0.0, 0.0)), 3: ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0),
                                                       (0.0, 0.0, 0.0))}
CELL_TYPES = {2: ("triangle", "triangle6"), 3: ("tetra", "tetra10")}


class EdgeMidpoints:
    """Edge midpoints of the mesh and the P2 displacement there.

    Simplex meshes (triangles, tetrahedra: every mesh groovemorph makes by default) evaluate
    in each element at its local edge midpoints and provide the quadratic ``cells``
    (``triangle6`` / ``tetra10`` connectivity). Other meshes (prism slabs, ``quads=True``)
    locate the straight edges' midpoints instead and have no ``cells`` (None): their frames
    stay linear. ``available`` is False (``count`` 0: the measure keeps the vertex polyline)
    for a displacement of order 1 and for curved non-simplex meshes (none are made)."""

    def __init__(self, problem):
        import ngsolve as ngs

        mesh, d = problem.mesh, problem.dim
        self.problem, self.dim = problem, d
        self.nv = mesh.nv
        self.count, self.cells = 0, None
        self.edges = np.zeros((0, 2), dtype=np.int64)
        self.points = np.zeros((0, d))
        self.available = problem.X.components[0].globalorder >= 2
        if not self.available:
            return
        els = list(mesh.Elements(ngs.VOL))
        coords = ngs.CF((ngs.x, ngs.y, ngs.z)[:d])
        if all(len(el.vertices) == d + 1 for el in els):
            ir_pts = [tuple(0.5 * (np.array(_CORNERS[d][a]) + np.array(_CORNERS[d][b]))) for a, b in _PAIRS[d]]
            self._mp = mesh.MapToAllElements(ngs.IntegrationRule(ir_pts, [0.0] * len(ir_pts)), ngs.VOL)
            xyz = np.asarray(coords(self._mp)).reshape(-1, d)
            verts = np.array([[v.nr for v in el.vertices] for el in els], dtype=np.int64)
            pairs = np.sort(verts[:, np.array(_PAIRS[d])], axis=2).reshape(-1, 2)   # (ne * k, 2)
            self.edges, self._first, inverse = np.unique(pairs, axis=0, return_index=True, return_inverse=True)
            self.points = xyz[self._first]              #: reference midpoints [mm] (count, dim)
            #: self._first: the row of self._mp (element, local edge) that evaluates each edge
            self.cells = np.concatenate([verts, self.nv + inverse.reshape(len(els), -1)], axis=1)
        else:
            self.edges = np.sort(np.array([[v.nr for v in e.vertices] for e in mesh.edges], dtype=np.int64), axis=1)
            pts = np.array([v.point for v in mesh.vertices])
            self.points = 0.5 * (pts[self.edges[:, 0]] + pts[self.edges[:, 1]])
            self._mp = mesh(*self.points.T)
            self._first = np.arange(len(self.edges))
            found = np.asarray(coords(self._mp)).reshape(-1, d)
            if np.abs(found - self.points).max() > 1e-9 * max(1.0, float(np.ptp(pts))):
                self.available = False    # a midpoint outside the mesh (curved non-simplex elements)
                self.edges, self.points = self.edges[:0], self.points[:0]
                return
        self.count = len(self.edges)
        self._index = {(int(a), int(b)): k for k, (a, b) in enumerate(self.edges)}
        self._gu = ngs.GridFunction(problem.X.components[0])

    def edge(self, a: int, b: int) -> int | None:
        """Index of the edge between vertices a and b (None: they share no edge)."""
        return self._index.get((min(a, b), max(a, b)))

    def displacement(self, x, edges=None) -> np.ndarray:
        """u at the edge midpoints (count, dim) [mm] of the full vector ``x``; only at the
        edge indices ``edges`` when given (evaluated there alone: the measure's few edges)."""
        if not self.available:
            return np.zeros((0, self.dim))
        r = self.problem.range_u
        self._gu.vec.FV().NumPy()[:] = x[r.start:r.stop]
        at = self._first if edges is None else self._first[edges]   # one mesh point per edge
        return np.asarray(self._gu(self._mp[at])).reshape(-1, self.dim)
