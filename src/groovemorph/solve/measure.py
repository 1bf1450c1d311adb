"""The strip's measurement line: the ungrooved face's outline as seen from the side.

The paper photographs strips from the side and measures "the pasta outlines" (Supplementary
Text) without naming a face; we measure the ungrooved (smooth) face, whose outline the grooves
do not notch. In 2D that is the bottom (or top, for bottom grooves) edge of the
section; in 3D the edge of that face at y = min. Outlines without a straight edge along x there
(an annulus sector centred on the x axis) use the smooth-face vertices nearest the face's
mid-line y = mean instead: a side-view proxy that keeps ``curvature.csv`` defined; the shape
measures of such sheets (cone heights, curvature maps) come from ``groovemorph analyze``.
Vertices are ordered by reference x.

The outline is the P2 displacement along the face's edges sampled densely (vertices and edge
midpoints determine it exactly; :func:`groovemorph.analysis.outline.measured_outline`), not
the polyline of the vertices (until 0.4: read 1-2 % low on coarse meshes). The mid-line proxy
above is not a chain of edges and keeps the vertex polyline.

A model cut by the symmetry plane x = const (``symmetry_x``: half and quarter models) measures
the whole strip: its outline is mirrored about the plane before it is measured, so the end
tangents are the two free ends' and the curvature is the whole strip's, as the paper measures
it. (Until 0.3 the half outline was measured as it was: analysis.curvature.mirrored_outline.)
"""
from __future__ import annotations

import numpy as np

from ..analysis.curvature import circle_fit_curvature, end_tangent_curvature, mirrored_outline
from ..analysis.outline import measured_outline, measurement_vertices
from .nodes import EdgeMidpoints


class MeasureLine:
    """The smooth (ungrooved) face's outline of a problem, measured as simulate measures it:
    ``curvatures(x)`` gives the end-tangent bending curvature (the paper's angle between the end
    tangents over the deformed length) and the circle fit [1/mm] of state vector ``x``; half
    models are mirrored at their symmetry plane. ``grooved_side`` +1: grooves on top (the bottom
    face is measured), -1: on the bottom."""

    def __init__(self, problem, thickness: float, grooved_side: int = +1, midpoints: EdgeMidpoints | None = None):
        pts = problem.vertex_points()
        d = problem.dim
        self.vertices, tol, _ = measurement_vertices(pts, 0.0 if grooved_side > 0 else thickness)
        self.reference = pts[self.vertices]
        self.side = grooved_side
        self.problem = problem
        if len(self.vertices) < 3:
            raise ValueError("the measurement line has fewer than 3 vertices")
        #: x of the symmetry plane when the model is cut by one (the outline is mirrored there)
        self.tol = tol
        self.mirror_x = self._symmetry_plane(problem, self.reference, tol)
        self.midpoints = midpoints if midpoints is not None else EdgeMidpoints(problem)
        #: edge index of each consecutive vertex pair (None: the vertex polyline is measured)
        self.edges = self._line_edges(self.midpoints, self.vertices)
        #: reference nodes of the measured outline: vertex, edge midpoint, vertex, ... when
        #: dense, else the vertices
        self.nodes = self.reference
        if self.dense:
            self.nodes = np.empty((2 * len(self.vertices) - 1, d))
            self.nodes[0::2], self.nodes[1::2] = self.reference, self.midpoints.points[self.edges]

    @staticmethod
    def _line_edges(mid, vertices):
        if not mid.available:
            return None
        edges = [mid.edge(int(a), int(b)) for a, b in zip(vertices[:-1], vertices[1:])]
        return None if any(e is None for e in edges) else np.array(edges, dtype=np.int64)

    @property
    def dense(self) -> bool:
        """True when the P2 field is sampled along the edges (module docstring)."""
        return self.edges is not None

    @staticmethod
    def _symmetry_plane(problem, reference, tol):
        """x of the plane ``symmetry_x`` if the model has one and the line ends on it, else None."""
        if getattr(problem, "axisymmetric", False) or "symmetry_x" not in problem.mesh.GetBoundaries():
            return None
        xs = problem.vertex_points()[problem._boundary_vertices("symmetry_x"), 0]
        x = float(np.mean(xs))
        if np.ptp(xs) > tol or min(abs(reference[0, 0] - x), abs(reference[-1, 0] - x)) > tol:
            return None
        return x

    def deformed(self, x) -> np.ndarray:
        """The deformed outline, ordered along the strip; mirrored about the symmetry plane
        (module docstring) when the model has one: the whole strip's outline."""
        u, _, _ = self.problem.split(x)
        p = self.reference + u[self.vertices]
        if self.dense:
            cur = np.empty_like(self.nodes)
            cur[0::2] = p
            cur[1::2] = self.nodes[1::2] + self.midpoints.displacement(x, self.edges)
            cols = [0, 2] if self.problem.dim == 3 else [0, 1]  # the side view: the (x, z) plane
            return measured_outline(self.nodes[:, cols], cur[:, cols], self.mirror_x, self.tol)
        if self.problem.dim == 3:
            p = p[:, [0, 2]]  # the side view: the (x, z) plane
        if self.mirror_x is None:
            return p
        return mirrored_outline(p, self.mirror_x, self.tol)  # u_x = 0 on the plane: its vertex stays there

    def curvatures(self, x) -> tuple[float, float]:
        """(end-tangent curvature, circle-fit curvature) [1/mm], positive = grooved face concave."""
        p = self.deformed(x)
        return float(end_tangent_curvature(p, side=self.side)), float(circle_fit_curvature(p, side=self.side))
