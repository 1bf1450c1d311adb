"""The strip's measurement line: the ungrooved face's outline as seen from the side.

The paper photographs strips from the side and measures the outline of the smooth face
(Supplementary Text). In 2D that is the bottom (or top, for bottom grooves) edge of the
section; in 3D the edge of that face at y = 0. Vertices are ordered by reference x.
"""
from __future__ import annotations

import numpy as np

from ..analysis.curvature import circle_fit_curvature, end_tangent_curvature


class MeasureLine:
    def __init__(self, problem, thickness: float, grooved_side: int = +1):
        pts = problem.vertex_points()
        d = problem.dim
        tol = 1e-7 * max(1.0, float(np.ptp(pts[:, 0])))
        face_z = 0.0 if grooved_side > 0 else thickness
        sel = np.abs(pts[:, d - 1] - face_z) < tol
        if d == 3:
            sel &= np.abs(pts[:, 1] - pts[:, 1].min()) < tol
        idx = np.where(sel)[0]
        self.vertices = idx[np.argsort(pts[idx, 0])]
        self.reference = pts[self.vertices]
        self.side = grooved_side
        self.problem = problem
        if len(self.vertices) < 3:
            raise ValueError("the measurement line has fewer than 3 vertices")

    def deformed(self, x) -> np.ndarray:
        u, _, _ = self.problem.split(x)
        p = self.reference + u[self.vertices]
        if self.problem.dim == 3:
            return p[:, [0, 2]]  # the side view: the (x, z) plane
        return p

    def curvatures(self, x) -> tuple[float, float]:
        """(end-tangent curvature, circle-fit curvature) [1/mm], positive = grooved face concave."""
        p = self.deformed(x)
        return float(end_tangent_curvature(p, side=self.side)), float(circle_fit_curvature(p, side=self.side))
