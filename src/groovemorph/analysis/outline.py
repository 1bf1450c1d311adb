"""The measured outline of a strip: the P2 displacement along the smooth face, sampled densely.

The paper measures the photographed outline of the smooth face (Supplementary Text). A P2
solution is a quadratic along each straight edge of that face: its values at the edge's two
vertices and its midpoint determine it exactly there. :func:`quadratic_outline` samples that
piecewise quadratic at uniform reference arc length, so the measure sees the computed field,
not the mesh: the vertex polyline of a coarse mesh (28 points on the Movie S2 half strip, 2-6
in an end window) read the end tangents 1-2 % low (docs/convergence.md, "Session 11").
:func:`measured_outline` adds the mirror image of a model cut by a symmetry plane. Used by the
solver's ``curvature.csv`` (solve/measure.py), ``analyze`` (analysis/report.py) and the
benchmarks' DOLFINx peer alike. numpy only.
"""
from __future__ import annotations

import math

import numpy as np

from .curvature import mirrored_outline

#: sample spacing of the measured outline: the whole strip's reference length / this
SAMPLES_PER_STRIP = 1024


def quadratic_outline(reference, deformed, spacing: float) -> np.ndarray:
    """The piecewise quadratic through the outline nodes, at uniform reference arc length.

    reference: (2k+1, d) reference nodes [mm] ordered along the outline, vertices at even
    and edge midpoints at odd rows (each edge straight in the reference, its midpoint half
    way); deformed: (2k+1, m) their deformed positions. The samples are uniform in the
    reference arc length over the whole outline: n = ceil(length / spacing) intervals, both
    ends included. Exact for a P2 field on straight edges. Returns (n + 1, m)."""
    ref = np.asarray(reference, dtype=float)
    cur = np.asarray(deformed, dtype=float)
    if ref.ndim != 2 or len(ref) < 3 or len(ref) % 2 == 0 or len(cur) != len(ref):
        raise ValueError(f"need 2k+1 >= 3 nodes (vertex, midpoint, vertex, ...), got {len(ref)} and {len(cur)}")
    if not spacing > 0:
        raise ValueError(f"spacing must be positive, got {spacing}")
    a, m, b = cur[0:-1:2], cur[1::2], cur[2::2]
    seg = np.linalg.norm(ref[2::2] - ref[0:-1:2], axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(1, math.ceil(s[-1] / spacing - 1e-9))
    t = np.linspace(0.0, s[-1], n + 1)
    e = np.clip(np.searchsorted(s, t, side="right") - 1, 0, len(seg) - 1)
    xi = ((t - s[e]) / np.where(seg[e] > 0, seg[e], 1.0))[:, None]   # 0..1 along the edge
    return (a[e] * (1 - xi) * (1 - 2 * xi) + 4 * m[e] * xi * (1 - xi) + b[e] * xi * (2 * xi - 1))


def measured_outline(reference, deformed, mirror_x: float | None = None, tol: float = 1e-9) -> np.ndarray:
    """The strip's measured outline: :func:`quadratic_outline` with spacing =
    whole reference length / SAMPLES_PER_STRIP; for a model cut by the symmetry plane
    x = ``mirror_x`` (half, quarter) the half is sampled and mirrored there
    (:func:`groovemorph.analysis.curvature.mirrored_outline`), so half and whole models are
    sampled alike. x is the first column of ``reference`` and ``deformed``."""
    ref = np.asarray(reference, dtype=float)
    length = float(np.linalg.norm(ref[2::2] - ref[0:-1:2], axis=1).sum())
    whole = 2.0 * length if mirror_x is not None else length
    p = quadratic_outline(ref, deformed, whole / SAMPLES_PER_STRIP)
    return p if mirror_x is None else mirrored_outline(p, mirror_x, tol)


def measurement_vertices(points, face_z: float, fraction: float = 0.05):
    """The strip's measurement line among mesh vertices (solve/measure.py's module docstring):
    (indices into ``points`` ordered by reference x, tolerance, proxy?). ``points``: reference
    vertex coordinates (n, 2) or (n, 3) [mm]; ``face_z``: z of the smooth face. 2D: the
    vertices on that face; 3D: those on its edge at y = min, or -- when that edge has fewer than
    3 vertices (no straight edge along x there) -- the ``fraction`` (at least 3) of the face's
    vertices nearest its mean y (proxy = True: not a chain of edges). One function for the
    solver's measure and ``analyze``'s, so the two read the same line."""
    points = np.asarray(points, float)
    d = points.shape[1]
    tol = 1e-7 * max(1.0, float(np.ptp(points[:, 0])))
    face = np.abs(points[:, d - 1] - face_z) < tol
    sel, proxy = face.copy(), False
    if d == 3:
        sel &= np.abs(points[:, 1] - points[:, 1].min()) < tol
        if np.count_nonzero(sel) < 3 and np.count_nonzero(face) >= 3:
            idx = np.flatnonzero(face)
            dist = np.abs(points[idx, 1] - points[idx, 1].mean())
            keep = max(3, int(np.ceil(fraction * idx.size)))
            sel = np.zeros(len(points), dtype=bool)
            sel[idx[np.argsort(dist)[:keep]]] = True
            proxy = True
    idx = np.flatnonzero(sel)
    return idx[np.argsort(points[idx, 0])], tol, proxy
