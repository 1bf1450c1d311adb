"""2D plane-strain section meshes graded toward every exposed face (lengths in mm).

The solvent front in nearly dry PDMS is only ~0.01-0.05 mm thick (issue 6), so the mesh
must be fine *normal* to the exposed faces but need not be fine along them. We use
Netgen's anisotropic boundary layers: along every exposed edge, layers of heights
``min_size * growth**k`` (k = 0, 1, ...) up to ``size`` (or until they would fill 40 % of
the thinnest solid feature), then an isotropic triangle mesh of size ``size`` inside. At
convex corners the layers meet in mitred squares, at re-entrant groove corners in mitred
trapezoids (angles 45/135 deg), so corners stay well shaped. The layer quads are split
into two triangles each, along the diagonal that gives the smaller maximum angle, so the
result is a pure triangle mesh (``quads=True`` keeps the quads).

Measured on the Movie S2 strip (size 0.25 mm, growth 1.35, 2 cores): min_size 1/64,
1/128, 1/256 mm give 23k, 30k, 37k P2/P1/P1 DOFs in < 0.2 s; Netgen's isotropic grading
(edge maxh = min_size, grading 0.3) needs 155k, 306k, 575k DOFs and 5, 12, 31 s.
"""
from __future__ import annotations

import math

import numpy as np

from ..design.model import Design
from ..errors import MeshError
from .geometry import EXPOSED, SYMMETRY_X, SYMMETRY_Y
from .section2d import build_section, feature_size

#: layers may fill at most this fraction of the thinnest solid feature (from each side)
LAYER_FILL = 0.4
#: default bulk element size of the 2D section [mm] (capped at thickness / 8)
DEFAULT_SIZE_2D = 0.25
#: default ratio size / min_size of the 2D section (0.25 mm / 32 = 1/128 mm)
DEFAULT_SIZE_RATIO = 32.0
#: exposed-face element size [mm] above which a 2D section warns (coarse_layers_warning)
COARSE_FACE_2D = 1.0 / 32.0


def default_size_2d(design: Design) -> float:
    """Bulk element size of a 2D section [mm]: the design's mesh.size, else
    min(0.25 mm, thickness / 8)."""
    if design.mesh.size is not None:
        return design.mesh.size
    return min(DEFAULT_SIZE_2D, design.sheet.thickness / 8)


def section_sizes(design: Design, size: float | None = None, min_size: float | None = None) -> tuple[float, float]:
    """The bulk size and exposed-face size [mm] :func:`mesh_2d` meshes with for the given
    ones (None: :func:`default_size_2d`, and size / 32)."""
    size = default_size_2d(design) if size is None else size
    return size, (size / DEFAULT_SIZE_RATIO if min_size is None else min_size)


def layer_heights(min_size: float, size: float, growth: float = 1.35,
                  max_total: float = math.inf) -> list[float]:
    """Boundary-layer heights [mm]: min_size * growth**k while below ``size`` and while the
    total stays within ``max_total``. Empty if min_size >= size."""
    if not (min_size > 0 and size > 0 and growth > 1):
        raise MeshError(f"mesh: need min_size > 0, size > 0 and growth > 1, got min_size = {min_size!r}, "
                        f"size = {size!r}, growth = {growth!r}")
    out, h = [], min_size
    while h < size * (1 - 1e-12) and sum(out) + h <= max_total:
        out.append(h)
        h *= growth
        if len(out) > 200:
            break
    return out


def _check_positive(**kw):
    for key, v in kw.items():
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise MeshError(f"mesh: {key} = {v!r} must be a positive length in mm")


def coarse_layers_warning(size: float | None = None, min_size: float | None = None,
                          option: str = "--min-size") -> str | None:
    """A warning when a 2D section's elements at the exposed faces -- ``min_size``, else
    size / DEFAULT_SIZE_RATIO, and the bulk ``size`` where it is smaller (no layers) -- exceed
    COARSE_FACE_2D: the swelling front and the dried skin are then not resolved, and the
    bending can be far off (the pasta strip on a uniform 0.5 mm section peaked at 0.154 /mm
    with its ends passing through each other, against 0.053 on the default mesh, 2026-12-25;
    layers from 1/32 mm: PDMS -6 %, docs/convergence.md). None when the default sizes apply."""
    if size is None and min_size is None:
        return None
    face = min_size if min_size is not None else size / DEFAULT_SIZE_RATIO
    if size is not None:
        face = min(face, size)
    if face <= COARSE_FACE_2D * (1 + 1e-9):
        return None
    return (f"warning: {face:g} mm elements at the exposed faces (coarser than {COARSE_FACE_2D:g} mm): the swelling "
            "front and the skin are not resolved and the 2D bending can be far off (a uniform 0.5 mm pasta section: "
            f"3x the default mesh's peak); {option} sets them (default: size/32)")


def mesh_2d(design: Design, size: float | None = None, min_size: float | None = None,
            growth: float = 1.35, order: int = 1, quads: bool = False):
    """Triangle mesh (ngsolve.Mesh) of the plane-strain section of ``design``.

    ``size`` [mm]: bulk element size (default :func:`default_size_2d`); ``min_size`` [mm]:
    element height at every exposed edge (default size / 32; ``min_size >= size`` gives a
    uniform mesh); ``growth``: ratio of successive layer heights. ``order`` is accepted for
    symmetry with :func:`mesh_3d` (section edges are straight, nothing to curve).
    Material "sheet"; boundaries "exposed" and, for a half model, "symmetry_x".
    Raises DesignError if the design has no 2D section, MeshError if meshing fails."""
    import netgen.meshing as nm
    from netgen.occ import OCCGeometry

    size = default_size_2d(design) if size is None else size
    _check_positive(size=size, min_size=min_size)
    if not (isinstance(growth, (int, float)) and math.isfinite(growth) and growth > 1):
        raise MeshError(f"mesh: growth = {growth!r} must be a ratio > 1 (of successive layer heights; 1.35 by default)")
    size, min_size = section_sizes(design, size, min_size)
    face = build_section(design)
    heights = layer_heights(min_size, size, growth, LAYER_FILL * feature_size(design)) if min_size < size else []
    kwargs = {}
    if heights:
        kwargs["boundary_layers"] = [nm.BoundaryLayerParameters(EXPOSED, heights, "sheet",
                                                                limit_growth_vectors=True)]
    try:
        ngmesh = OCCGeometry(face, dim=2).GenerateMesh(maxh=size, **kwargs)
    except Exception as exc:  # netgen raises NgException
        raise MeshError(f"2D meshing of {design.name!r} failed (size {size:g} mm, min_size "
                        f"{min_size:g} mm): {exc}") from None
    return clean_mesh_2d(ngmesh, quads=quads)


def _max_angle(p):
    """Largest interior angle [rad] of triangles p (n, 3, 2)."""
    out = np.zeros(len(p))
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        v = p[:, (i + 2) % 3] - p[:, i]
        c = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        out = np.maximum(out, np.arccos(np.clip(c, -1, 1)))
    return out


def split_quads(points: np.ndarray, quads: np.ndarray) -> np.ndarray:
    """Split quads (n, 4) into triangles (2n, 3), each along the diagonal with the smaller
    maximum angle (keeps the orientation)."""
    if len(quads) == 0:
        return np.zeros((0, 3), dtype=quads.dtype)
    a = quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]
    b = quads[:, [0, 1, 3]], quads[:, [1, 2, 3]]
    worst_a = np.maximum(_max_angle(points[a[0]]), _max_angle(points[a[1]]))
    worst_b = np.maximum(_max_angle(points[b[0]]), _max_angle(points[b[1]]))
    use_a = (worst_a <= worst_b)[:, None]
    t1 = np.where(use_a, a[0], b[0])
    t2 = np.where(use_a, a[1], b[1])
    return np.concatenate([t1, t2])


def clean_mesh_2d(ngmesh, quads: bool = False, keep=(EXPOSED, SYMMETRY_X, SYMMETRY_Y)):
    """Rebuild a Netgen 2D mesh as one material "sheet" with only the named outer
    boundaries ``keep`` (drops the interface Netgen leaves between layers and bulk);
    quads are split into triangles unless ``quads``. Returns an ngsolve.Mesh."""
    import netgen.meshing as nm
    import ngsolve as ng

    src = ng.Mesh(ngmesh)
    pts = np.array([v.point for v in src.vertices], dtype=float)
    trigs, quad_list = [], []
    for el in src.Elements(ng.VOL):
        vs = [v.nr for v in el.vertices]
        (trigs if len(vs) == 3 else quad_list).append(vs)
    trigs = np.array(trigs, dtype=np.int32).reshape(-1, 3)
    quad_arr = np.array(quad_list, dtype=np.int32).reshape(-1, 4)
    segs: dict[str, list] = {}
    for el in src.Elements(ng.BND):
        if el.mat in keep:
            segs.setdefault(el.mat, []).append([v.nr for v in el.vertices])
    if not quads and len(quad_arr):
        trigs = np.concatenate([trigs, split_quads(pts, quad_arr)])
        quad_arr = quad_arr[:0]
    trigs = _counter_clockwise(pts, trigs)
    quad_arr = _counter_clockwise(pts, quad_arr)
    segs = {name: _orient_segments(pts, np.array(s, dtype=np.int32), trigs, quad_arr)
            for name, s in segs.items()}
    new = nm.Mesh(dim=2)
    new.AddPoints(pts)
    idx = new.AddRegion("sheet", dim=2)
    if len(trigs):
        new.AddElements(dim=2, index=idx, data=trigs, base=0)
    if len(quad_arr):
        new.AddElements(dim=2, index=idx, data=quad_arr, base=0)
    for name in keep:
        if name in segs:
            bi = new.AddRegion(name, dim=1)
            new.AddElements(dim=1, index=bi, data=segs[name], base=0)
    return ng.Mesh(new)


def _counter_clockwise(pts, cells):
    """Cells (n, 3 or 4) reordered to positive (counter-clockwise) orientation."""
    if len(cells) == 0:
        return cells
    p = pts[cells]
    q = np.roll(p, -1, axis=1)
    signed = np.sum(p[:, :, 0] * q[:, :, 1] - q[:, :, 0] * p[:, :, 1], axis=1)  # shoelace
    out = cells.copy()
    flip = signed < 0
    out[flip] = out[flip][:, ::-1]
    return out


def _orient_segments(pts, segs, trigs, quads):
    """Orient boundary segments with the domain on their left (outward normal), as Netgen
    does; the rebuild would otherwise keep the direction of the cutting tool's edges."""
    inside = {}
    for cells in (trigs, quads):
        n = cells.shape[1] if len(cells) else 0
        for c in cells:
            for i in range(n):
                inside[(int(c[i]), int(c[(i + 1) % n]))] = True  # CCW cells: domain on the left
    out = segs.copy()
    for k, (a, b) in enumerate(segs):
        if (int(a), int(b)) not in inside:
            out[k] = (b, a)
    return out
