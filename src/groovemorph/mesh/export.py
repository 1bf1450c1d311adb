"""Mesh export (VTU via meshio, ParaView opens it) and measures of a mesh (mm).

Points are always written with 3 components: a 3D mesh as (x, y, z); a 2D plane-strain
section as (x, z, 0), i.e. its own section coordinates (the results-folder convention).
Cells: the volume cells ("triangle"/"quad" in 2D, "tetra"/"wedge" in 3D) and the boundary
cells ("line" in 2D, "triangle"/"quad" in 3D), with cell data ``region`` (an integer tag,
:data:`REGION_TAGS`: 0 sheet, 1 exposed, 2 symmetry_x, 3 symmetry_y, other names from 10
on in order of appearance) and ``dim`` (2/3 for volume cells, 1/2 for boundary cells).
ParaView: Threshold on ``dim`` to see the volume or the boundary only.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import MeshError

#: fixed integer tags of the region names in the VTU cell data "region"
REGION_TAGS = {"sheet": 0, "exposed": 1, "symmetry_x": 2, "symmetry_y": 3}
_VOL_TYPES = {3: "triangle", 4: "quad"}
_VOL_TYPES_3D = {4: "tetra", 6: "wedge", 8: "hexahedron", 5: "pyramid"}
_BND_TYPES_2D = {2: "line"}
_BND_TYPES_3D = {3: "triangle", 4: "quad"}


def mesh_points(mesh) -> np.ndarray:
    """Vertex coordinates (n, 3) [mm], 2D meshes padded with a zero third component."""
    pts = np.array([v.point for v in mesh.vertices], dtype=float)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    return pts


def _cells(mesh, vb, types):
    """{meshio cell type: (connectivity list, region name list)} for elements of kind vb."""
    out: dict[str, tuple[list, list]] = {}
    for el in mesh.Elements(vb):
        vs = [v.nr for v in el.vertices]
        kind = types.get(len(vs))
        if kind is None:
            raise MeshError(f"cannot export a {len(vs)}-vertex element to VTU")
        conn, names = out.setdefault(kind, ([], []))
        conn.append(vs)
        names.append(el.mat)
    return out


def region_tags(mesh) -> dict[str, int]:
    """Tag of every material and boundary name of ``mesh`` (see :data:`REGION_TAGS`)."""
    tags = dict(REGION_TAGS)
    for n in list(mesh.GetMaterials()) + list(mesh.GetBoundaries()):
        if n not in tags:
            tags[n] = 10 + len(tags) - len(REGION_TAGS)
    return tags


def to_meshio(mesh, point_data=None, with_boundary: bool = True):
    """The mesh as a meshio.Mesh (vertices only, see the module docstring)."""
    import meshio
    import ngsolve as ng

    dim = mesh.dim
    vol = _cells(mesh, ng.VOL, _VOL_TYPES if dim == 2 else _VOL_TYPES_3D)
    bnd = _cells(mesh, ng.BND, _BND_TYPES_2D if dim == 2 else _BND_TYPES_3D) if with_boundary else {}
    tags = region_tags(mesh)
    cells, region, cdim = [], [], []
    for group, d in ((vol, dim), (bnd, dim - 1)):
        for kind, (conn, nm) in group.items():
            cells.append((kind, np.array(conn, dtype=np.int64)))
            region.append(np.array([tags[n] for n in nm], dtype=np.int32))
            cdim.append(np.full(len(nm), d, dtype=np.int32))
    return meshio.Mesh(mesh_points(mesh), cells, point_data=point_data or {},
                       cell_data={"region": region, "dim": cdim})


def write_vtu(mesh, path, point_data=None, with_boundary: bool = True) -> Path:
    """Write ``mesh`` (an ngsolve.Mesh) as a VTU file; ``point_data`` maps names to arrays
    with one row per vertex. Returns the path."""
    import meshio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    meshio.write(path, to_meshio(mesh, point_data, with_boundary), file_format="vtu")
    return path


def mesh_volume(mesh) -> float:
    """Volume of a 3D mesh [mm^3] or area of a 2D one [mm^2]: Integrate(1, mesh)."""
    import ngsolve as ng

    return float(ng.Integrate(ng.CoefficientFunction(1.0), mesh))


def boundary_measures(mesh) -> dict[str, float]:
    """Area (3D) or length (2D) of every named boundary [mm^2 or mm]."""
    import ngsolve as ng

    out = {}
    for name in dict.fromkeys(mesh.GetBoundaries()):
        out[name] = float(ng.Integrate(ng.CoefficientFunction(1.0), mesh, ng.BND,
                                       definedon=mesh.Boundaries(name)))
    return out


def mesh_summary(mesh) -> dict:
    """Counts of a mesh: elements, vertices, boundary elements, and the measures above."""
    import ngsolve as ng

    return {"dim": mesh.dim, "elements": mesh.ne, "vertices": mesh.nv,
            "boundary_elements": sum(1 for _ in mesh.Elements(ng.BND)), "volume": mesh_volume(mesh),
            "boundaries": boundary_measures(mesh)}
