"""Coordinate conventions shared by the measures (numpy only).

Results store points with 3 components: a 3D mesh as (x, y, z), a 2D plane-strain section
as (x, z, 0) (docs/results.md). Solvers may also pass 2-column section arrays (x, z).
"""
from __future__ import annotations

import numpy as np


def as_points(points, name="points") -> np.ndarray:
    """``points`` as a finite float (N, 2|3) array; ValueError naming ``name`` otherwise."""
    arr = np.asarray(points, dtype=float)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise ValueError(f"{name}: expected an (N, 2) or (N, 3) array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite coordinates")
    return arr


def is_section(points: np.ndarray) -> bool:
    """True for a 2D section: two columns, or three with the third identically zero."""
    return points.shape[1] == 2 or (points.shape[0] > 0 and not np.any(points[:, 2]))


def design_xyz(points) -> np.ndarray:
    """Reference points in design coordinates (x, y, z): a section (x, z[, 0]) -> (x, 0, z)."""
    p = as_points(points)
    if is_section(p):
        return np.column_stack([p[:, 0], np.zeros(len(p)), p[:, 1]])
    return p.copy()


def thickness_column(points: np.ndarray) -> int:
    """Index of the through-thickness coordinate: 1 in a section, 2 in 3D."""
    return 1 if is_section(points) else 2


def default_tol(points: np.ndarray) -> float:
    """Geometric tolerance for "on this plane" tests: 1e-6 of the bounding-box size."""
    if len(points) == 0:
        return 1e-12
    return 1e-6 * float(np.ptp(points, axis=0).max()) + 1e-12
