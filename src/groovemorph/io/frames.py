"""Observers that write fields: VTU frames + a ParaView .pvd collection, and checkpoints.

Observers are called as ``observer(t, state)`` by whoever iterates the time-stepping
generator; they never drive the solver. Points are the reference (as-made) coordinates in
mm, always with 3 components (2D section: (x, z, 0)); point data: displacement (mm),
chemical_potential ((mu - mu0)/Omega, MPa), polymer_fraction, swelling_ratio, and for a
free-width 2D section (since 0.8.1) width_stretch, F33 = 1 + e + k (z - z_c).

Since 0.4 the cells are quadratic (``triangle6`` / ``tetra10``) on simplex meshes (other
meshes keep linear cells at the vertices): the points are the vertices (numbered as the
mesh's) followed by the edge midpoints (:mod:`groovemorph.solve.nodes`), where the
displacement is the P2 field's own value and mu~, w (P1) are the mean of the edge's two
vertices. ParaView draws the deformed edges curved; ``analyze`` measures the strip's outline
from them as the solver does.
"""
from __future__ import annotations

import os
import sys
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


def point_fields(problem, x, midpoints=None) -> dict:
    """Point data at the vertices, and at the edge midpoints after them when ``midpoints``
    (an :class:`groovemorph.solve.nodes.EdgeMidpoints`) is given."""
    u, mu, w = problem.split(x)
    if midpoints is not None and midpoints.count:
        e = midpoints.edges
        u = np.vstack([u, midpoints.displacement(x)])
        mu = np.concatenate([mu, 0.5 * (mu[e[:, 0]] + mu[e[:, 1]])])
        w = np.concatenate([w, 0.5 * (w[e[:, 0]] + w[e[:, 1]])])
    js = problem.material.phi0 + np.exp(w)
    u3 = np.zeros((len(u), 3))
    u3[:, :problem.dim] = u
    fields = {"displacement": u3, "chemical_potential": np.array(mu),
              "polymer_fraction": problem.material.phi0 / js, "swelling_ratio": js}
    if getattr(problem, "range_width", None) is not None:   # a free-width section: its stretch F33
        z = problem.vertex_points()[:, 1]
        if midpoints is not None and midpoints.count:
            z = np.concatenate([z, midpoints.points[:, 1]])   # the reference edge midpoints
        fields["width_stretch"] = problem.width_stretch(x, z)
    return fields


def frame_geometry(problem, midpoints=None):
    """(points (N, 3) [mm], meshio cell blocks, midpoints or None) of a frame of ``problem``:
    the vertices then the edge midpoints with quadratic cells on simplex meshes, else the
    vertices with linear cells."""
    from ..solve.nodes import CELL_TYPES, EdgeMidpoints

    mid = midpoints if midpoints is not None else EdgeMidpoints(problem)
    mid = mid if mid.cells is not None else None   # quadratic cells: simplex meshes
    pts = problem.vertex_points()
    if mid is not None:
        pts = np.vstack([pts, mid.points])
        cells = [(CELL_TYPES[problem.dim][1], mid.cells)]
    else:
        cells = mesh_cells(problem.mesh)
    points = np.zeros((len(pts), 3))
    points[:, :pts.shape[1]] = pts
    return points, cells, mid


class FrameWriter:
    """Write a VTU frame whenever the time has advanced by ``every`` s (and the first/last)."""

    def __init__(self, out_dir, problem, every: float, start_index: int = 0, frames=None, midpoints=None):
        self.out = Path(out_dir)
        self.problem = problem
        self.every = every
        self.points, self.cells, self.midpoints = frame_geometry(problem, midpoints)
        self.frames = list(frames or [])  # (time, filename)
        self.next_time = (self.frames[-1][0] + every) if self.frames else 0.0

    def __call__(self, t, state, force=False):
        if not force and t + 1e-9 < self.next_time:
            return
        if self.frames and abs(self.frames[-1][0] - t) < 1e-12:
            return
        name = f"fields_{len(self.frames):05d}.vtu"
        meshio.write(self.out / name, meshio.Mesh(self.points, self.cells, point_data=point_fields(self.problem, state.x, self.midpoints)))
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


def read_vtu(path):
    """meshio's mesh of one VTU frame, or a GroovemorphError naming the file (meshio reports a
    file it cannot parse by printing and calling sys.exit, which would end a sweep or a
    notebook: caught here)."""
    import contextlib
    import io

    from ..errors import GroovemorphError

    said = io.StringIO()   # what meshio prints before its sys.exit goes into the message, not the terminal
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            mesh = meshio.read(path)
    except (Exception, SystemExit) as exc:
        why = said.getvalue().strip().removeprefix("Error: ") if isinstance(exc, SystemExit) else ""
        why = why or f"{type(exc).__name__}: {exc}"
        raise GroovemorphError(f"{path}: not a readable VTU frame ({why}; truncated, or not VTU)") from None
    if said.getvalue():
        sys.stderr.write(said.getvalue())   # meshio's warnings about a file it did read
    return mesh


def read_pvd(path) -> list[tuple[float, str]]:
    """(time, file) of every frame in a .pvd collection."""
    import re

    text = Path(path).read_text()
    return [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]
