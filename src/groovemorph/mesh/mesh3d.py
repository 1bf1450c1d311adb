"""3D tetrahedral meshes of the grooved solid, refined in and around the grooves (mm).

Size field: ``size`` in the bulk; ``groove_size`` on every face a groove creates (walls and
bottom) and along the groove edges (opening and bottom lines), spreading into the
neighbourhood with Netgen's grading (0.3: the size grows by about 30 % per element away
from a groove). Optional anisotropic prism layers along the exposed faces (``min_size``),
split into tetrahedra; measured on the Movie S2 strip (size 0.5, groove_size 0.33 mm)
they raise the DOFs from 104k to 180k (min_size 1/32 mm) and 257k (1/64 mm), and Netgen's
3D layers fail ("Meshing failed") unless ``limit_growth_vectors`` is on, so they are off
by default: 3D is for the shapes the 2D section cannot do.
"""
from __future__ import annotations


import numpy as np

from ..design.model import Design
from ..errors import DesignError, MeshError
from .geometry import EXPOSED, SYMMETRY_X, SYMMETRY_Y, build_solid, groove_edges
from .mesh2d import _check_positive, layer_heights

#: grading of the Netgen size field (how fast sizes grow away from refined places)
GRADING = 0.3


#: default 3D sizes aim at about this many tetrahedra in the bulk (large sheets get coarser)
TARGET_TETS = 40000


def default_size_3d(design: Design) -> float:
    """Bulk element size in 3D [mm]: the design's mesh.size, else thickness / 3, coarsened
    for large sheets so that the bulk has about :data:`TARGET_TETS` tetrahedra (a regular
    tetrahedron of edge h has volume h^3 / 8.5)."""
    if design.mesh.size is not None:
        return design.mesh.size
    from ..design.layout import sheet_volume

    return max(design.sheet.thickness / 3, (8.5 * sheet_volume(design) / TARGET_TETS) ** (1 / 3))


def default_groove_size(design: Design, size: float) -> float:
    """Element size in and around grooves [mm]: the design's mesh.groove_size, else
    min(size / 1.5, half the smallest groove width or depth)."""
    if design.mesh.groove_size is not None:
        return design.mesh.groove_size
    feats = [min(g.width, g.depth) for g in design.grooves]
    return min([size / 1.5] + [f / 2 for f in feats])


def solid_sizes(design: Design, size: float | None = None, groove_size: float | None = None) -> tuple[float, float]:
    """The bulk size and groove size [mm] :func:`mesh_3d` meshes with for the given ones
    (None: :func:`default_size_3d`, :func:`default_groove_size`; grooves never coarser than the bulk)."""
    size = default_size_3d(design) if size is None else size
    groove_size = default_groove_size(design, size) if groove_size is None else groove_size
    return size, min(groove_size, size)


def coarse_grooves_warning(design: Design, groove_size: float | None = None, size: float | None = None) -> str | None:
    """A warning when the grooves' elements -- min(``groove_size``, else the design's [mesh]
    groove_size, and the bulk ``size``, else :func:`default_size_3d`), as mesh_3d makes them; the
    automatic groove size never warns -- exceed half the smallest groove width or depth: fewer
    than two elements across it, where the 3D bending comes out far too small (the Movie S2
    strip at 0.75 mm: 0.0007 /mm at 30 s against 0.019 on the default mesh, 2026-12-25)."""
    given = groove_size if groove_size is not None else design.mesh.groove_size
    feats = [min(g.width, g.depth) for g in design.grooves]
    if given is None or not feats:
        return None
    zone = min(given, size if size is not None else default_size_3d(design))
    if zone <= min(feats) / 2 * (1 + 1e-9):
        return None
    return (f"warning: groove size {zone:g} mm leaves fewer than 2 elements across the grooves' smallest width or "
            f"depth ({min(feats):g} mm): the 3D bending can come out far too small (at most {min(feats) / 2:g} mm; "
            "the default is chosen so)")


def _min_feature_3d(design: Design) -> float:
    """Thinnest solid feature, for capping boundary layers [mm]: thickness, ligament under
    the deepest top + bottom grooves, gaps and min_wall."""
    T = design.sheet.thickness
    dtop = max((g.depth for g in design.grooves if g.side == "top"), default=0.0)
    dbot = max((g.depth for g in design.grooves if g.side == "bottom"), default=0.0)
    sizes = [T, T - dtop - dbot, design.min_wall] + [g.gap for g in design.grooves if g.gap]
    return min(s for s in sizes if s > 0)


def rounded_corners_asked(design) -> list[str]:
    """The design's [mesh] keys that ask for rounded groove corners (``corner_radius``,
    ``corner_segments``): built in 2D sections only, refused by mesh_3d (and by ``check`` on a
    design with no 2D section)."""
    return [key for key in ("corner_radius", "corner_segments") if getattr(design.mesh, key)]


def mesh_3d(design: Design, size: float | None = None, groove_size: float | None = None,
            order: int = 1, min_size: float | None = None, growth: float = 1.35):
    """Tetrahedral mesh (ngsolve.Mesh) of the grooved solid of ``design``.

    ``size`` [mm]: bulk size (default :func:`default_size_3d`); ``groove_size`` [mm]: size
    in and around grooves (default :func:`default_groove_size`); ``order``: curve the mesh
    to this geometric order (arcs of annulus sectors). ``min_size`` [mm], if given, adds
    prism boundary layers of heights min_size * growth**k at the exposed faces (split into
    tetrahedra; then ``order`` is ignored). Material "sheet"; boundaries "exposed" and
    "symmetry_x"/"symmetry_y" for half/quarter models. MeshError if meshing fails; DesignError
    for a design that asks for rounded groove corners (``[mesh] corner_radius`` or
    ``corner_segments``: built in 2D sections only)."""
    import netgen.meshing as nm
    from netgen.occ import OCCGeometry

    asked = rounded_corners_asked(design)   # and not what a 3D mesh would be
    if asked:
        raise DesignError(f"mesh.{asked[0]}: rounded groove corners are built in 2D sections only; "
                          "remove it (3D meshes keep sharp corners) or use --dim 2")
    size = default_size_3d(design) if size is None else size
    _check_positive(size=size, groove_size=groove_size, min_size=min_size)
    size, groove_size = solid_sizes(design, size, groove_size)
    solid = build_solid(design, groove_maxh=groove_size if design.grooves else None)
    solid.mat("sheet")
    mp = nm.MeshingParameters(maxh=size, grading=GRADING)
    for e in groove_edges(design):
        mp.RestrictHLine(nm.Pnt(*e.start), nm.Pnt(*e.end), groove_size)
    kwargs = {}
    if min_size is not None:
        heights = layer_heights(min_size, min(size, groove_size), growth,
                                0.4 * _min_feature_3d(design))
        if heights:
            kwargs["boundary_layers"] = [nm.BoundaryLayerParameters(
                EXPOSED, heights, "sheet", limit_growth_vectors=True)]
    try:
        ngmesh = OCCGeometry(solid).GenerateMesh(mp=mp, **kwargs)
    except Exception as exc:  # netgen raises NgException
        raise MeshError(f"3D meshing of {design.name!r} failed (size {size:g} mm, groove_size "
                        f"{groove_size:g} mm): {exc}") from None
    if kwargs:
        ngmesh.Split2Tets()
        return clean_mesh_3d(ngmesh)
    import ngsolve as ng

    mesh = ng.Mesh(ngmesh)
    if order > 1:
        mesh.Curve(order)
    return mesh


def clean_mesh_3d(ngmesh, keep=(EXPOSED, SYMMETRY_X, SYMMETRY_Y)):
    """Rebuild a Netgen 3D tet mesh with one material "sheet" and only the outer boundaries
    named in ``keep`` (drops the interface Netgen leaves between layers and bulk)."""
    import netgen.meshing as nm
    import ngsolve as ng

    src = ng.Mesh(ngmesh)
    pts = np.array([v.point for v in src.vertices], dtype=float)
    tets = np.array([[v.nr for v in el.vertices] for el in src.Elements(ng.VOL)], dtype=np.int32)
    if tets.ndim != 2 or tets.shape[1] != 4:
        raise MeshError("3D mesh rebuild expects tetrahedra only")
    faces: dict[str, list] = {}
    for el in src.Elements(ng.BND):
        if el.mat in keep:
            faces.setdefault(el.mat, []).append([v.nr for v in el.vertices])
    faces = {name: _orient_outward(pts, np.array(f, dtype=np.int32), tets) for name, f in faces.items()}
    new = nm.Mesh(dim=3)
    new.AddPoints(pts)
    idx = new.AddRegion("sheet", dim=3)
    new.AddElements(dim=3, index=idx, data=tets, base=0)
    for name in keep:
        if name in faces:
            arr = faces[name]
            if arr.shape[1] != 3:
                raise MeshError("3D mesh rebuild expects triangular boundary faces")
            bi = new.AddRegion(name, dim=2)
            new.AddElements(dim=2, index=bi, data=arr, base=0)
    return ng.Mesh(new)


def _orient_outward(pts, tris, tets):
    """Boundary triangles ordered so that their normal (b - a) x (c - a) points away from
    the tetrahedron they bound (outward), whatever order the rebuild found them in."""
    if tris.ndim != 2 or tris.shape[1] != 3:
        return tris
    opposite = {}
    for t in tets:
        for k in range(4):
            face = tuple(sorted(int(v) for v in np.delete(t, k)))
            opposite[face] = int(t[k])
    out = tris.copy()
    for i, (a, b, c) in enumerate(tris):
        d = opposite.get(tuple(sorted((int(a), int(b), int(c)))))
        if d is None:
            continue
        n = np.cross(pts[b] - pts[a], pts[c] - pts[a])
        if np.dot(n, pts[d] - pts[a]) > 0:
            out[i] = (a, c, b)
    return out


def dof_count(mesh) -> int:
    """DOFs of the solver's mixed space on ``mesh``: VectorH1(order=2) x H1(1) x H1(1)
    (Taylor-Hood displacement, potential and one more P1 field, issue 6)."""
    import ngsolve as ng

    fes = ng.VectorH1(mesh, order=2) * ng.H1(mesh, order=1) * ng.H1(mesh, order=1)
    return fes.ndof
