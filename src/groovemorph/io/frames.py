"""Observers that write fields: VTU frames + a ParaView .pvd collection, and checkpoints.

Observers are called as ``observer(t, state)`` by whoever iterates the time-stepping
generator; they never drive the solver. Points are the reference (as-made) coordinates in
mm, always with 3 components (2D section: (x, z, 0)); point data at vertices:
displacement (mm), chemical_potential ((mu - mu0)/Omega, MPa), polymer_fraction, swelling_ratio.
"""
from __future__ import annotations

import os
from pathlib import Path

import meshio
import numpy as np


def mesh_cells(mesh):
    """Vertex connectivity of the volume elements as meshio cell blocks."""
    names = {3: "triangle", 4: "tetra"}
    blocks = {}
    for el in mesh.Elements():
        verts = [v.nr for v in el.vertices]
        kind = names.get(len(verts), "quad" if mesh.dim == 2 else "wedge" if len(verts) == 6 else "hexahedron")
        blocks.setdefault(kind, []).append(verts)
    return [(k, np.array(v, dtype=np.int64)) for k, v in blocks.items()]


def point_fields(problem, x) -> dict:
    u, mu, w = problem.split(x)
    js = problem.material.phi0 + np.exp(w)
    u3 = np.zeros((problem.nv, 3))
    u3[:, :problem.dim] = u
    return {"displacement": u3, "chemical_potential": mu.copy(),
            "polymer_fraction": problem.material.phi0 / js, "swelling_ratio": js}


class FrameWriter:
    """Write a VTU frame whenever the time has advanced by ``every`` s (and the first/last)."""

    def __init__(self, out_dir, problem, every: float, start_index: int = 0, frames=None):
        self.out = Path(out_dir)
        self.problem = problem
        self.every = every
        pts = problem.vertex_points()
        self.points = np.zeros((len(pts), 3))
        self.points[:, :pts.shape[1]] = pts
        self.cells = mesh_cells(problem.mesh)
        self.frames = list(frames or [])  # (time, filename)
        self.next_time = (self.frames[-1][0] + every) if self.frames else 0.0

    def __call__(self, t, state, force=False):
        if not force and t + 1e-9 < self.next_time:
            return
        if self.frames and abs(self.frames[-1][0] - t) < 1e-12:
            return
        name = f"fields_{len(self.frames):05d}.vtu"
        meshio.write(self.out / name, meshio.Mesh(self.points, self.cells, point_data=point_fields(self.problem, state.x)))
        self.frames.append((float(t), name))
        self.next_time = t + self.every
        self.write_pvd()

    def write_pvd(self):
        lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1">', "  <Collection>"]
        lines += [f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{f}"/>' for t, f in self.frames]
        lines += ["  </Collection>", "</VTKFile>", ""]
        tmp = self.out / "fields.pvd.tmp"
        tmp.write_text("\n".join(lines))
        os.replace(tmp, self.out / "fields.pvd")


def read_pvd(path) -> list[tuple[float, str]]:
    """(time, file) of every frame in a .pvd collection."""
    import re

    text = Path(path).read_text()
    return [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]
