"""Disk swelling (Fig. 2A): the radial swelling ratio R/R0 of a free disk versus t and t/tau.

The disk is solved axisymmetrically on its (r, z) half-section, all faces exposed but the axis;
tau = H^2 / D (Eq. 7). This is the experiment the paper used to fit D and t_d.
"""
from __future__ import annotations

from dataclasses import dataclass

import ngsolve as ngs
import numpy as np

from ..design.model import Protocol, Stage
from ..materials import Material
from ..physics.protocol import boundary_potential
from .problem import Discretization, GelProblem
from .stepping import StepSettings, run


@dataclass(frozen=True)
class DiskSwelling:
    times: np.ndarray          #: s
    radius_ratio: np.ndarray   #: R / R0 (largest deformed radius over the initial one)
    tau: float                 #: H^2 / D [s] (Eq. 7)
    dofs: int

    @property
    def normalised_time(self) -> np.ndarray:
        return self.times / self.tau


def disk_mesh(radius: float, thickness: float, size: float | None = None, edge_size: float | None = None) -> ngs.Mesh:
    """(r, z) half-section [0, R] x [0, H]: boundary "axis" at r = 0, "exposed" elsewhere."""
    from netgen.occ import OCCGeometry, Rectangle

    face = Rectangle(radius, thickness).Face()
    face.edges.name = "exposed"
    from netgen.occ import X as OCC_X

    face.edges.Min(OCC_X).name = "axis"
    size = size or thickness / 4
    face.edges.maxh = edge_size or size / 4
    for e in face.edges:
        if e.name == "axis":
            e.maxh = size
    return ngs.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=size, grading=0.2))


def disk_swelling(material: Material, radius: float, thickness: float, end: float, size=None, edge_size=None,
                  t_d: float | None = None, stepping: StepSettings = StepSettings()) -> DiskSwelling:
    """Swell a free disk for ``end`` seconds; R/R0 at every accepted step."""
    mesh = disk_mesh(radius, thickness, size, edge_size)
    problem = GelProblem(mesh, material, Discretization(), axisymmetric=True)
    bc = boundary_potential(material, Protocol((Stage("swell", end, t_d),)))
    pts = problem.vertex_points()
    rim = np.where(np.abs(pts[:, 0] - radius) < 1e-9 * radius)[0]
    times, ratio = [], []
    for t, st in run(problem, bc, end, stepping, thickness=thickness):
        u, _, _ = problem.split(st.x)
        times.append(t)
        ratio.append(float(np.max(pts[rim, 0] + u[rim, 0]) / radius))
    return DiskSwelling(np.array(times), np.array(ratio), thickness ** 2 / material.diffusivity, problem.ndof)
