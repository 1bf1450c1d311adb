"""Disk swelling measures (Fig. 2A): radial swelling ratio R/R0 and the diffusion time
scale tau = H^2 / D (Methods, Eq. 7)."""
from __future__ import annotations

import numpy as np

from ._coords import as_points

__all__ = ["diffusion_time", "normalised_time", "paper_disk_time_scales", "disk_radii",
           "radial_swelling_ratio", "PAPER_DISKS"]

#: Fig. 2A disks: thickness H [mm] and the paper's tau [s] (Methods after Eq. 7)
PAPER_DISKS = {"pasta": {"thickness": 2.0, "tau": 2000.0}, "pdms": {"thickness": 0.9, "tau": 405.0}}


def diffusion_time(thickness: float, diffusivity: float) -> float:
    """tau = H^2 / D [s] (Eq. 7); thickness H [mm], diffusivity D [mm^2/s]."""
    if not (thickness > 0 and diffusivity > 0):
        raise ValueError(f"thickness and diffusivity must be positive, got {thickness}, {diffusivity}")
    return thickness * thickness / diffusivity


def normalised_time(t, thickness: float, diffusivity: float):
    """t / tau (dimensionless) for times t [s] (scalar or array)."""
    return np.asarray(t, dtype=float) / diffusion_time(thickness, diffusivity) if np.ndim(t) else \
        float(t) / diffusion_time(thickness, diffusivity)


def paper_disk_time_scales() -> dict:
    """tau of the Fig. 2A disks from the Table S1 presets' D: {"pasta": ..., "pdms": ...} [s];
    the paper states 2000 s (H = 2 mm) and 405 s (H = 0.9 mm)."""
    from ..materials import preset

    return {name: diffusion_time(d["thickness"], preset(name).diffusivity) for name, d in PAPER_DISKS.items()}


def disk_radii(points_ref, displacement, centre=(0.0, 0.0)) -> tuple[float, float]:
    """(R0, R) [mm] of a disk seen from the top, as measured on photographs (Fig. 2A):
    R0 = largest reference distance of a node from the axis through ``centre`` (x, y) [mm],
    R = largest deformed distance in the x-y plane from the deformed centre (the centre plus
    the mean displacement of the nodes within 0.1 R0 of the axis, or of all nodes if none).
    points_ref, displacement: (N, 3) [mm] (a quarter/half model with the centre on its
    symmetry planes works too)."""
    p = as_points(points_ref, "points_ref")
    u = np.asarray(displacement, dtype=float)
    if p.shape[1] != 3 or u.shape[0] != p.shape[0]:
        raise ValueError("disk_radii needs (N, 3) points and a displacement of the same length")
    c = np.asarray(centre, dtype=float)[:2]
    r0 = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])
    R0 = float(r0.max())
    near = r0 <= 0.1 * R0
    shift = u[near, :2].mean(axis=0) if np.any(near) else u[:, :2].mean(axis=0)
    q = p[:, :2] + u[:, :2] - (c + shift)
    return R0, float(np.hypot(q[:, 0], q[:, 1]).max())


def radial_swelling_ratio(points_ref, displacement, centre=(0.0, 0.0)) -> float:
    """R / R0 of a disk (see :func:`disk_radii`), dimensionless."""
    R0, R = disk_radii(points_ref, displacement, centre)
    return R / R0
