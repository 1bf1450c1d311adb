"""Field averages over named regions of the as-made sheet (Fig. 1E: centre of a
protrusion, top surface, bottom surface), e.g. of the polymer fraction phi or J^s.

Regions are defined on REFERENCE coordinates in design axes (x, y, z) (a 2D section's
(x, z) is read as (x, 0, z)): a :class:`Box`, any callable ``points (N, 3) -> bool (N,)``,
or a boolean mask. Averages are weighted by the lumped measure of each vertex (a third of
each triangle's area / a quarter of each tetrahedron's volume) when cells are given.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._coords import default_tol, design_xyz

__all__ = ["Box", "region_mask", "nodal_measure", "region_average", "region_averages",
           "protrusion_tops", "strip_regions"]

_INF = math.inf


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in reference design coordinates [mm] (bounds inclusive)."""

    xmin: float = -_INF
    xmax: float = _INF
    ymin: float = -_INF
    ymax: float = _INF
    zmin: float = -_INF
    zmax: float = _INF

    def __call__(self, xyz: np.ndarray) -> np.ndarray:
        x, y, z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
        return ((x >= self.xmin) & (x <= self.xmax) & (y >= self.ymin) & (y <= self.ymax)
                & (z >= self.zmin) & (z <= self.zmax))


def region_mask(points_ref, region) -> np.ndarray:
    """Boolean mask of the reference points in ``region`` (Box, callable or mask)."""
    xyz = design_xyz(points_ref)
    if callable(region):
        m = np.asarray(region(xyz), dtype=bool)
    else:
        m = np.asarray(region, dtype=bool)
    if m.shape != (len(xyz),):
        raise ValueError(f"region mask has shape {m.shape}, expected ({len(xyz)},)")
    return m


def nodal_measure(points, cells) -> np.ndarray:
    """Lumped length/area/volume per vertex [mm^k] of triangles (M, 3) or tetrahedra (M, 4)."""
    p = np.asarray(points, dtype=float)
    c = np.asarray(cells, dtype=np.int64)
    if c.shape[1] == 3:
        if p.shape[1] == 2:
            p = np.column_stack([p, np.zeros(len(p))])
        m = 0.5 * np.linalg.norm(np.cross(p[c[:, 1]] - p[c[:, 0]], p[c[:, 2]] - p[c[:, 0]]), axis=1)
    elif c.shape[1] == 4:
        m = np.abs(np.einsum("ij,ij->i", p[c[:, 1]] - p[c[:, 0]],
                             np.cross(p[c[:, 2]] - p[c[:, 0]], p[c[:, 3]] - p[c[:, 0]]))) / 6.0
    else:
        raise ValueError(f"cells must be triangles or tetrahedra, got {c.shape[1]} vertices")
    out = np.zeros(len(p))
    for k in range(c.shape[1]):
        np.add.at(out, c[:, k], m / c.shape[1])
    return out


def region_average(points_ref, values, region, weights=None, name: str = "region") -> float:
    """Weighted mean of ``values`` (N,) over the vertices in ``region``; ValueError naming
    ``name`` if it holds no vertex."""
    v = np.asarray(values, dtype=float)
    m = region_mask(points_ref, region)
    if v.shape[0] != m.shape[0]:
        raise ValueError(f"{name}: {v.shape[0]} values for {m.shape[0]} points")
    if not np.any(m):
        raise ValueError(f"{name}: no vertex lies in the region")
    w = np.ones(len(v)) if weights is None else np.asarray(weights, dtype=float)
    if w[m].sum() <= 0:
        return float(v[m].mean())
    return float(np.average(v[m], weights=w[m]))


def region_averages(points_ref, values, regions: dict, cells=None) -> dict:
    """{name: average} over several named regions; lumped-measure weights from ``cells``."""
    w = nodal_measure(points_ref, cells) if cells is not None else None
    return {name: region_average(points_ref, values, reg, w, name) for name, reg in regions.items()}


def protrusion_tops(points_ref, cells, face: str = "top", tol: float | None = None) -> list[tuple[float, float]]:
    """x-intervals [mm] of the flat tops of the protrusions between grooves on ``face``
    ("top": z = max, "bottom": z = min): the connected runs of boundary edges (2D) or
    boundary triangles (3D, x-projections) lying on that plane. For grooves across the strip
    (perpendicular to x); sorted by x."""
    xyz = design_xyz(points_ref)
    c = np.asarray(cells, dtype=np.int64)
    tol = default_tol(xyz) if tol is None else tol
    z = xyz[:, 2]
    level = z.max() if face == "top" else z.min()
    on = np.abs(z - level) <= tol
    k = c.shape[1]
    sub = [(0, 1), (1, 2), (2, 0)] if k == 3 else [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]
    f = np.sort(np.concatenate([c[:, list(s)] for s in sub]), axis=1)
    uniq, cnt = np.unique(f, axis=0, return_counts=True)
    f = uniq[(cnt == 1) & np.all(on[uniq], axis=1)]
    if len(f) == 0:
        return []
    lo, hi = xyz[f, 0].min(axis=1), xyz[f, 0].max(axis=1)
    order = np.argsort(lo)
    runs = []
    for a, b in zip(lo[order], hi[order]):
        if runs and a <= runs[-1][1] + tol:
            runs[-1][1] = max(runs[-1][1], b)
        else:
            runs.append([a, b])
    return [(float(a), float(b)) for a, b in runs]


def strip_regions(points_ref, cells, *, groove_depth: float, side: str = "top",
                  skin: float | None = None, symmetry_x: float | None = None) -> dict:
    """Fig. 1E regions of a strip with grooves across it: ``"top"`` and ``"bottom"``
    surfaces (vertices within ``skin`` of z = max / z = min; default: exactly on them), and
    ``"protrusion_centre"``: a box around the centre of the protrusion nearest the middle of
    the strip, at mid-depth of the grooves (x half-width a quarter of the protrusion width,
    z half-height a quarter of the groove depth; always holds the nearest vertex).
    groove_depth [mm]; side: the grooved face, "top" or "bottom"; ``symmetry_x`` [mm]: the
    symmetry plane of a half model, x = L/2, whose middle protrusion is the whole strip's (a
    protrusion cut by the plane counts whole: its box is centred on the plane; until 0.8.3 a
    half model took the protrusion in the middle of its own half)."""
    xyz = design_xyz(points_ref)
    tol = default_tol(xyz)
    skin = tol if skin is None else skin
    zmin, zmax = float(xyz[:, 2].min()), float(xyz[:, 2].max())
    regions = {"top": Box(zmin=zmax - skin), "bottom": Box(zmax=zmin + skin)}
    tops = [t for t in protrusion_tops(points_ref, cells, side, tol) if t[1] - t[0] > tol]
    if tops:
        xmid = 0.5 * (xyz[:, 0].min() + xyz[:, 0].max()) if symmetry_x is None else symmetry_x
        if symmetry_x is not None:   # the mirror image completes a protrusion the plane cuts
            tops = [(a, 2 * symmetry_x - a) if abs(b - symmetry_x) <= tol else (a, b) for a, b in tops]
        a, b = min(tops, key=lambda t: abs(0.5 * (t[0] + t[1]) - xmid))
        xc, hw = 0.5 * (a + b), 0.25 * (b - a)
        zc = zmax - 0.5 * groove_depth if side == "top" else zmin + 0.5 * groove_depth
        hz = 0.25 * groove_depth
        box = Box(xmin=xc - hw, xmax=xc + hw, zmin=zc - hz, zmax=zc + hz)
        if not np.any(box(xyz)):  # coarse mesh: take the nearest vertex
            i = int(np.argmin((xyz[:, 0] - xc) ** 2 + (xyz[:, 2] - zc) ** 2))
            box = Box(xmin=xyz[i, 0], xmax=xyz[i, 0], zmin=xyz[i, 2], zmax=xyz[i, 2])
        regions["protrusion_centre"] = box
    return regions
