"""Helix of a 3D strip from the screw motion between its cross-sections (Fig. 3C/D, Eq. 1).

A strip that coils uniformly maps each cross-section onto the next by one rigid screw motion
(Chasles): rotation by theta about an axis a, advance d along it. Fit the rigid motion of
cross-sections of the as-made strip at reference x_1 < ... < x_m to their deformed positions
(Kabsch); the relative motion of neighbours k, k+1, Q = R_k+1 R_k^T, y -> Q (y - c_k) + c_k+1,
is one piece of that screw, with rotation vector theta_k a_k. Summed over the pieces
(omega = sum theta_k a_k, theta = |omega|, axis a = omega / theta) and taken over x_m - x_1:

    loops      n = theta / (2 pi) * L / (x_m - x_1)     (the whole strip, uniform coiling)
    pitch      p = 2 pi |d| / theta,   d = a . (c_m - c_1)
    radius     r = distance of the sections' mid-points from the pieces' axes (weighted by theta_k)
    gamma      = atan(p / (2 pi r)),   kappa_b = cos(gamma) / r   (as analysis.helix, Eq. 1)
    coherence  = theta / sum theta_k   (1: one screw axis; lower: not one helix)

Unlike the least-squares helix fit of the centre line (:mod:`.helix`), nothing here needs the
axis to be seen: each piece is local, so the measure stays well conditioned below a full turn,
where the fit trades radius, pitch and axis against each other within its rms (docs/inverse.md,
session 6). The sections are taken ``trim`` of the length in from the ends (the ends curl
differently); with the mesh's tetrahedra they are the same grid of points at every x
(displacements interpolated), whole groove periods apart when the period is given, so they are
congruent; without, the nodes within ``width`` of each x.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ._coords import as_points

__all__ = ["ScrewHelix", "screw_helix"]


@dataclass(frozen=True)
class ScrewHelix:
    """Helix of a strip from the screw motions between its cross-sections; mm and rad."""

    loops: float
    pitch: float
    radius: float
    gamma: float
    kappa_b: float
    axis: tuple[float, float, float]
    handedness: int
    sections_mm: tuple[float, float]   #: reference x of the first and the last section
    misfit: float                      #: rms distance of the section nodes from their rigid fits [mm]
    #: |sum theta_k a_k| / sum theta_k over the pieces between sections: 1 for a uniform coil
    #: (one screw axis); lower where the pieces turn about different axes (not one helix)
    coherence: float = 1.0

    def to_dict(self) -> dict:
        return asdict(self)


def _rigid_fit(ref, cur):
    """R, c0, c with cur ~ R (ref - c0) + c (Kabsch); rms misfit."""
    c0, c = ref.mean(axis=0), cur.mean(axis=0)
    h = (ref - c0).T @ (cur - c)
    u, _, vt = np.linalg.svd(h)
    dfix = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    rot = vt.T @ np.diag([1.0, 1.0, dfix]) @ u.T
    res = cur - ((ref - c0) @ rot.T + c)
    return rot, c0, c, float(np.sqrt(np.mean(np.sum(res ** 2, axis=1))))


def _section(p, u, x, xs, width, length):
    """Rigid fit of the nodes within ``width`` of reference x = ``xs`` (no mesh given)."""
    sel = np.abs(x - xs) <= 0.5 * width
    if sel.sum() < 3 or np.linalg.matrix_rank(p[sel] - p[sel].mean(axis=0), tol=1e-9 * length) < 2:
        sel = np.argsort(np.abs(x - xs))[:max(8, int(0.02 * len(x)))]   # at least a few nodes
    return _rigid_fit(p[sel], p[sel] + u[sel])


def _sample_sections(p, u, tets, xs, n_y=9, n_z=5):
    """Rigid fits of congruent cross-sections: the same (y, z) grid at every x in ``xs``,
    displacements interpolated linearly in the tetrahedra that contain the points; grid points
    outside the body (grooves) in any section are left out of all of them."""
    tets = np.asarray(tets, dtype=int)
    lo, hi = p[:, 1:].min(axis=0), p[:, 1:].max(axis=0)
    pad = 1e-6 * (hi - lo)
    yy, zz = np.meshgrid(np.linspace(lo[0] + pad[0], hi[0] - pad[0], n_y), np.linspace(lo[1] + pad[1], hi[1] - pad[1], n_z))
    yz = np.column_stack([yy.ravel(), zz.ravel()])
    v = p[tets]                                            # (M, 4, 3)
    xmin, xmax = v[:, :, 0].min(axis=1), v[:, :, 0].max(axis=1)
    found = []
    for xk in xs:
        cand = np.flatnonzero((xmin <= xk + 1e-12) & (xmax >= xk - 1e-12))
        q = np.column_stack([np.full(len(yz), xk), yz])
        vc = v[cand]
        inv = np.linalg.inv(np.transpose(vc[:, 1:] - vc[:, :1], (0, 2, 1)))      # (C, 3, 3)
        lam = np.einsum("cij,pcj->pci", inv, q[:, None, :] - vc[None, :, 0, :])   # (P, C, 3)
        bary = np.concatenate([1.0 - lam.sum(axis=2, keepdims=True), lam], axis=2)
        inside = np.all(bary >= -1e-9, axis=2)
        hit = inside.any(axis=1)
        which = np.argmax(inside, axis=1)
        w = bary[np.arange(len(q)), which]                  # (P, 4)
        uq = np.einsum("pk,pkd->pd", w, u[tets[cand[which]]])
        found.append((q, uq, hit))
    keep = np.all([h for _, _, h in found], axis=0)
    if keep.sum() < 3:
        raise ValueError("screw_helix: fewer than 3 sample points lie inside every cross-section")
    return [_rigid_fit(q[keep], q[keep] + uq[keep]) for q, uq, _ in found]


#: a piece between neighbouring sections turning less than this [rad] is straight
STRAIGHT = 1e-7


def _screw(f1, f2, dx, mids):
    """(rotation vector theta a, theta in [0, pi]; translation t of the section's reference
    point; radii of the section mid-points ``mids`` about the screw axis) of the relative motion
    of two section fits whose reference points are dx apart along x."""
    (r1, c01, c1, _), (r2, c02, c2, _) = f1, f2
    q = r2 @ r1.T
    # where section 2's rigid fit puts the reference point c01 + dx e_x (equal to c02 when the
    # sections have the same shape): then y -> q (y - c1) + c2 maps section 1 onto section 2
    c2 = c2 + r2 @ (np.array([dx, 0.0, 0.0]) - (c02 - c01))
    w = np.array([q[2, 1] - q[1, 2], q[0, 2] - q[2, 0], q[1, 0] - q[0, 1]])
    theta = math.atan2(0.5 * float(np.linalg.norm(w)), 0.5 * (float(np.trace(q)) - 1.0))  # no acos floor
    if theta < STRAIGHT:
        return np.zeros(3), c2 - c1, (math.inf, math.inf)
    a = w / np.linalg.norm(w) if np.linalg.norm(w) > 1e-12 else np.linalg.eigh(0.5 * (q + q.T))[1][:, -1]
    d = float(a @ (c2 - c1))
    y0 = np.linalg.lstsq(np.eye(3) - q, c2 - q @ c1 - d * a, rcond=None)[0]   # a point of the axis
    return theta * a, c2 - c1, tuple(float(np.linalg.norm(np.cross(m - y0, a))) for m in mids)


def screw_helix(points_ref, displacement, *, tets=None, trim: float = 0.1, width: float | None = None,
                sections: int = 17, period: float | None = None) -> ScrewHelix:
    """The helix a strip along reference x makes (module doc). ``points_ref`` and
    ``displacement`` (N, 3) [mm]; ``tets`` (M, 4) vertex indices of the mesh: sections are then
    the same grid of points at each x with interpolated displacements (exactly congruent; without
    a mesh: the nodes within ``width`` of x, default 2 % of the length); ``trim``: fraction of
    the length left out at each end; ``sections``:
    sections between the trimmed ends, whose consecutive screws are summed (each turns by
    less than half a turn, so the rotation is unwrapped up to ~8 turns); ``period`` [mm]: the
    groove pattern's period along x, (g + w) / sin(beta): sections are then whole periods apart,
    so each has the same shape and neighbours differ by exactly one screw of a periodic coil."""
    p = as_points(points_ref, "points_ref")
    u = np.asarray(displacement, dtype=float)[:, :3]
    if u.shape != p.shape:
        raise ValueError(f"screw_helix: displacement shape {u.shape} does not match points {p.shape}")
    if not 0.0 <= trim < 0.5:
        raise ValueError(f"screw_helix: trim = {trim!r} must lie in [0, 0.5)")
    x = p[:, 0]
    lo, length = float(x.min()), float(np.ptp(x))
    if length <= 0:
        raise ValueError("screw_helix: all nodes have the same reference x")
    width = 0.02 * length if width is None else width
    x1, x2 = lo + trim * length, lo + (1.0 - trim) * length
    if period:
        step = period * max(1, math.ceil((x2 - x1) / (max(2, sections) - 1) / period))
        xs = x1 + step * np.arange(int((x2 - x1) // step) + 1)
        if len(xs) < 2:
            raise ValueError(f"screw_helix: period {period:g} mm exceeds the measured span {x2 - x1:g} mm")
    else:
        xs = np.linspace(x1, x2, max(2, sections))
    if tets is not None and len(tets):
        fits = _sample_sections(p, u, tets, xs)
    else:
        fits = [_section(p, u, x, xk, width, length) for xk in xs]
    misfit = math.sqrt(float(np.mean([f[3] ** 2 for f in fits])))
    # the radius is that of the sections' mid-points (the middle of the strip's y-z extent),
    # not of their centroids, which grooves pull off the mid-plane
    mid_yz = 0.5 * (p[:, 1:].min(axis=0) + p[:, 1:].max(axis=0))
    mids = [r @ (np.array([xk, *mid_yz]) - c0) + c for xk, (r, c0, c, _) in zip(xs, fits)]
    pieces = [_screw(fits[k], fits[k + 1], xs[k + 1] - xs[k], (mids[k], mids[k + 1])) for k in range(len(xs) - 1)]
    turns = [float(np.linalg.norm(rv)) for rv, _, _ in pieces]
    if max(turns) > 0.9 * math.pi:
        raise ValueError("screw_helix: a piece between neighbouring sections turns by more than 0.9 pi "
                         "(too many turns for the sections: raise 'sections' or shorten 'period')")
    # the pieces' rotation vectors add up to the strip's (exactly so for a uniform coil, and
    # without a reference axis to sign them against otherwise); its axis carries the advance
    rotvec = np.sum([rv for rv, _, _ in pieces], axis=0)
    theta = float(np.linalg.norm(rotvec))
    span = float(xs[-1] - xs[0])
    if theta < STRAIGHT * len(pieces):
        t = fits[-1][2] - fits[0][2]
        return ScrewHelix(0.0, math.nan, math.inf, 0.5 * math.pi, 0.0, tuple(float(v) for v in t / np.linalg.norm(t)),
                          0, (float(xs[0]), float(xs[-1])), misfit)
    ref_axis = rotvec / theta
    coherence = theta / float(sum(turns))
    adv = float(ref_axis @ np.sum([t for _, t, _ in pieces], axis=0))
    radii = [r for (_, _, rr), th in zip(pieces, turns) if th > 0 for r in rr]
    weights = [th for th in turns if th > 0 for _ in range(2)]
    radius = float(np.average(radii, weights=weights))   # weighted by turning: straight-ish pieces say little
    pitch = 2.0 * math.pi * abs(adv) / theta
    gamma = math.atan2(pitch, 2.0 * math.pi * radius)
    return ScrewHelix(theta / (2.0 * math.pi) * length / span, pitch, radius, gamma, math.cos(gamma) / radius,
                      tuple(float(v) for v in ref_axis), int(np.sign(adv)) or 1, (float(xs[0]), float(xs[-1])), misfit,
                      coherence)
