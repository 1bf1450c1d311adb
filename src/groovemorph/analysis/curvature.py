"""Strip bending curvature, measured as the lab does (Supplementary Text, "Measurement
method for strip-based swelling tests"), plus a least-squares circle fit.

Both measures take the deformed outline as an ordered (N, 2) array of section points
(x, z) or an (N, 3) array, ordered along the strip (reference x increasing).

SIGN CONVENTION (both measures): in the (x, z) plane, the raw curvature is positive when
the tangent turns counter-clockwise while walking along increasing x (the ends rise: the
top face z = thickness becomes concave). It is multiplied by ``side`` (+1 grooves on the top
face, -1 on the bottom face), so a positive result always means *the grooved face became
concave*. This module imports numpy only and is cheap enough to call every time step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._coords import as_points, default_tol, is_section, thickness_column

__all__ = ["EndTangentMeasure", "end_tangent_measure", "end_tangent_curvature", "circle_fit_curvature",
           "strip_curvatures", "bottom_outline_indices", "bottom_outline", "planar_coordinates"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class EndTangentMeasure:
    """Result of :func:`end_tangent_measure`.

    ``curvature`` [1/mm] = ``bending_angle`` / ``length``, the paper's measure, with the end
    lines' tangent points at their nominal places (``mean_curvature`` x (1 - end_fraction): the
    same to a point spacing, and independent of how many points fall into the windows);
    ``bending_angle`` [rad] is the angle between the end tangents (the end windows'
    least-squares lines);
    ``length`` [mm] is the deformed length of the outline; ``turning`` [rad] is the same
    signed angle (its name before 0.8, when ``bending_angle`` was extrapolated); the window
    lines are parallel to the tangents at points ``window_distance`` [mm] apart, so
    ``mean_curvature`` = bending_angle / window_distance is the mean curvature between them
    (exact for a circular arc; the measure before groovemorph 0.8, 1/0.95 = 5.3 % above the
    paper's angle over the length)."""

    curvature: float
    bending_angle: float
    window_distance: float
    length: float

    @property
    def turning(self) -> float:
        """The signed angle between the end tangents [rad]: ``bending_angle`` (its name before 0.8)."""
        return self.bending_angle

    @property
    def mean_curvature(self) -> float:
        """Signed mean curvature between the window lines' tangent points [1/mm]."""
        return self.bending_angle / self.window_distance if self.window_distance > 0 else 0.0


def planar_coordinates(points, plane: str = "fit") -> np.ndarray:
    """Outline points -> in-plane (u, v) coordinates whose orientation matches (x, z).

    (N, 2) input is returned as is (it already is (x, z)). For (N, 3): ``plane="xz"`` drops
    y; ``plane="fit"`` (default) projects on the least-squares plane through the points, its
    normal n oriented so that n . (-e_y) >= 0 (n = e_x x e_z for a strip bending in the x-z
    plane, where the result equals ``"xz"``), u along the projection of e_x and v = n x u.
    A (nearly) collinear outline has no plane; it falls back to ``"xz"`` (its turning is ~0
    in any plane). A bending plane tilted about x by more than 90 degrees flips the sign.
    The least-squares plane is the bending plane only when the bending dominates the
    scatter off it: the node means of an unstructured face's x bins (helix.strip_centreline)
    zig-zag across the width by a fraction of a cell, more than a nearly flat strip bends,
    and their "plane" is the face itself, its normal's sign set by round-off. Measure such
    strips on a line in a known plane (``"xz"``; ``analyze`` measures the solver's line).
    """
    p = as_points(points)
    if p.shape[1] == 2:
        return p
    if plane == "xz":
        return p[:, [0, 2]]
    if plane != "fit":
        raise ValueError(f"plane must be 'fit' or 'xz', got {plane!r}")
    c = p - p.mean(axis=0)
    _, s, vt = np.linalg.svd(c, full_matrices=False)
    if len(s) < 3 or s[1] <= 1e-9 * max(s[0], 1e-300):
        return p[:, [0, 2]]
    n = vt[2]
    if n[1] > 0:
        n = -n
    ex = np.array([1.0, 0.0, 0.0])
    u = ex - n * (n @ ex)
    if np.linalg.norm(u) < 1e-8:  # plane normal along x: use the chord direction instead
        u = c[-1] - c[0]
        u = u - n * (n @ u)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    return np.column_stack([c @ u, c @ v])


def _clean(points, plane):
    p = planar_coordinates(points, plane)
    if len(p) < 2:
        raise ValueError(f"outline needs at least 2 points, got {len(p)}")
    seg = np.diff(p, axis=0)
    ds = np.hypot(seg[:, 0], seg[:, 1])
    keep = np.concatenate([[True], ds > 1e-12 * max(float(np.ptp(p, axis=0).max()), 1e-300)])
    p = p[keep]
    seg = np.diff(p, axis=0)
    ds = np.hypot(seg[:, 0], seg[:, 1])
    return p, np.concatenate([[0.0], np.cumsum(ds)])


def _window_tangent(p, s):
    """Unit least-squares direction of the window points (oriented first -> last) and the
    arc length where the curve is parallel to it: mean(s) + mu3 / (2 var(s)) (exact for a
    parabola, hence for a circle to high order whatever the spacing; the centre of a
    symmetric window)."""
    c = p - p.mean(axis=0)
    if len(p) == 2:
        d = c[1] - c[0]
        sc = 0.5 * (s[0] + s[1])
    else:
        d = np.linalg.svd(c, full_matrices=False)[2][0]
        if d @ (p[-1] - p[0]) < 0:
            d = -d
        ds = s - s.mean()
        var = float(ds @ ds)
        sc = float(s.mean() + (0.5 * float((ds ** 3).sum()) / var if var > 0 else 0.0))
    return d / np.linalg.norm(d), sc


def _coarse(p, s):
    """Unwrapped chord angles, chord mid arc lengths and smoothed length from <= 64 chords
    between evenly spaced points. Chord lengths get the circular-arc correction
    (a/2)/sin(a/2), a the turning across the chord, so the length is that of the smooth
    curve to O(a^4); point noise inflates these long chords far less than the fine polyline."""
    idx = np.unique(np.round(np.linspace(0, len(p) - 1, min(len(p) - 1, 64) + 1)).astype(int))
    ch = p[idx[1:]] - p[idx[:-1]]
    c = np.hypot(ch[:, 0], ch[:, 1])
    ang = np.unwrap(np.arctan2(ch[:, 1], ch[:, 0]))
    smid = 0.5 * (s[idx[1:]] + s[idx[:-1]])
    if len(ang) == 1:
        return ang, smid, float(c.sum())
    kj = np.diff(ang) / (0.5 * (c[:-1] + c[1:]))        # curvature at the chord joints
    kj = np.concatenate([[kj[0]], kj, [kj[-1]]])
    half = np.minimum(0.25 * c * np.abs(kj[:-1] + kj[1:]), 1.5)  # half the turning per chord
    corr = np.where(half > 1e-8, half / np.sin(np.maximum(half, 1e-8)), 1.0)
    return ang, smid, float((c * corr).sum())


def end_tangent_measure(points, side: int = +1, end_fraction: float = 0.05,
                        plane: str = "fit") -> EndTangentMeasure:
    """The paper's bending measure: angle between the end tangents of the deformed outline
    divided by its deformed length (Supplementary Text), signed (module docstring).

    The paper outlines side-view photographs with Bezier curves and measures "the angle between
    the tangential vectors at both ends"; here each end tangent is the least-squares line
    through the points of the first/last ``end_fraction`` of the arc length (at least 2 points),
    the direction of the outline's end portion -- on the grooved strips, their ungrooved ends.
    Its angle to the other end's line, divided by the whole deformed length, is the paper's
    curvature where the ends are straight. The lines are the tangents near the windows' centres,
    so on a uniform arc the measure reads (1 - end_fraction) of the curvature
    (``mean_curvature``, the turning over the distance of the windows' tangent points, is exact
    there). The division is by the length the lines' tangent points would span at their nominal
    places, (1 - end_fraction) L -> turning (1 - end_fraction) / window_distance, so that the
    measure does not jump with the number of points in a window (on an 81-point arc by 0.6 %
    between walking directions); on the dense outlines of simulations (1,025 samples) the two
    differ by up to ~1e-3. Why not the tangent at the very last point: on the Movie S2 strip the
    swollen end face curls the outline's last ~0.5 mm by a few degrees, differently on different
    meshes (the demo's and the default mesh's peaks then differ by 6 %; with the 5 % lines by
    0.7 %). Lengths are those of the smooth curve through the points (coarse chords with a
    circular-arc correction: robust to point noise, no polyline shortening). The angle is
    unwrapped (cumulative turning, may exceed pi and 2 pi for a planar curve that coils, e.g. a
    ring closing on itself) as long as the outline resolves it: 64 chords, each turning less
    than pi. A 3D helix projected on its best plane is not a planar curve: use
    :func:`groovemorph.analysis.helix.fit_helix`.

    points: (N, 2) section (x, z) or (N, 3) [mm], ordered along the strip. side: +1 top
    grooves, -1 bottom. plane: see :func:`planar_coordinates`. Returns curvature in 1/mm.
    """
    if side not in (1, -1):
        raise ValueError(f"side must be +1 or -1, got {side!r}")
    if not 0.0 < end_fraction <= 0.5:
        raise ValueError(f"end_fraction must lie in (0, 0.5], got {end_fraction}")
    p, s = _clean(points, plane)
    fine_length = float(s[-1])
    if len(p) < 3:
        return EndTangentMeasure(0.0, 0.0, 0.0, fine_length)
    k0 = max(2, int(np.count_nonzero(s <= end_fraction * fine_length)))
    k1 = max(2, int(np.count_nonzero(s >= (1.0 - end_fraction) * fine_length)))
    ta, sa = _window_tangent(p[:k0], s[:k0])
    tb, sb = _window_tangent(p[-k1:], s[-k1:])
    ang, smid, length = _coarse(p, s)
    scale = length / fine_length   # fine arc lengths locate; the smooth one measures
    dist = (sb - sa) * scale
    if dist <= 0.0 or length <= 0.0:
        return EndTangentMeasure(0.0, 0.0, 0.0, length)
    wrapped = math.atan2(ta[0] * tb[1] - ta[1] * tb[0], ta @ tb)
    coarse = float(np.interp(sb, smid, ang) - np.interp(sa, smid, ang)) if len(ang) > 1 else 0.0
    turning = wrapped + _TWO_PI * round((coarse - wrapped) / _TWO_PI)
    # the angle over the length with each line's tangent point at its nominal place, end_fraction / 2
    # from its end: turning / length up to how many points fall into the windows (on coarse or
    # uneven outlines that moves the tangent points by up to a point spacing), which this removes
    return EndTangentMeasure(side * turning * (1.0 - end_fraction) / dist, side * turning, dist, length)


def end_tangent_curvature(points, side: int = +1, end_fraction: float = 0.05, plane: str = "fit") -> float:
    """Signed end-tangent bending curvature [1/mm] (see :func:`end_tangent_measure`)."""
    return end_tangent_measure(points, side, end_fraction, plane).curvature


# ---------------------------------------------------------------- circle fit

def _taubin(p):
    """Algebraic circle fit (Taubin, via SVD as in Chernov's book). Returns (centre, radius)
    or None for a line."""
    c = p.mean(axis=0)
    x, y = (p - c).T
    z = x * x + y * y
    zm = z.mean()
    if zm <= 0:
        return None
    z0 = (z - zm) / (2.0 * math.sqrt(zm))
    v = np.linalg.svd(np.column_stack([z0, x, y]), full_matrices=False)[2][-1]
    a0 = v[0] / (2.0 * math.sqrt(zm))
    if abs(a0) < 1e-9 / math.sqrt(zm):  # radius > 1e9 x the point spread: a line
        return None
    a3 = -zm * a0
    centre = -v[1:3] / (2.0 * a0) + c
    r = math.sqrt(max(v[1] ** 2 + v[2] ** 2 - 4 * a0 * a3, 0.0)) / (2.0 * abs(a0))
    return centre, r


def _circle_residuals(prm, w0):
    """Geometric distances of points w0 (relative to a reference point) from the circle
    through q = d n with unit tangent t = (cos phi, sin phi) there, left normal n and signed
    curvature k (centre q + n / k). Smooth through k = 0 (a line); Jacobian analytic."""
    k, phi, d = prm
    t = np.array([math.cos(phi), math.sin(phi)])
    n = np.array([-t[1], t[0]])
    w = w0 - d * n
    wn, wt = w @ n, w @ t
    ww = wn * wn + wt * wt
    a = k * ww - 2.0 * wn
    root = np.sqrt(np.maximum(1.0 + k * a, 0.0))
    den = 1.0 + root
    eps = a / den
    root = np.maximum(root, 1e-12)
    de_da = (den - a * k / (2 * root)) / den ** 2
    de_dk = -a * a / (2 * root * den ** 2)
    jac = np.column_stack([de_da * ww + de_dk,
                           de_da * 2.0 * wt * (1.0 + k * d),
                           de_da * (2.0 - 2.0 * k * wn)])
    return eps, jac


def circle_fit_curvature(points, side: int = +1, plane: str = "fit") -> float:
    """Signed curvature [1/mm] of the least-squares (geometric) circle through the whole
    outline: Taubin algebraic fit for the start, then Levenberg-Marquardt on the true
    point-circle distances in a (curvature, direction, offset) parametrisation that
    contains straight lines (k = 0), so a straight outline gives 0 without division by zero.
    Sign as in the module docstring (ordering of the points gives the direction).
    points: (N, 2) (x, z) or (N, 3) [mm], N >= 3 (fewer -> 0)."""
    if side not in (1, -1):
        raise ValueError(f"side must be +1 or -1, got {side!r}")
    p, s = _clean(points, plane)
    if len(p) < 3:
        return 0.0
    scale = float(np.sqrt(((p - p.mean(axis=0)) ** 2).sum(axis=1).mean()))
    if scale <= 0:
        return 0.0
    q = p / scale
    i = int(np.searchsorted(s, 0.5 * s[-1]))
    i = min(max(i, 1), len(q) - 2)
    q0 = q[i]
    tan0 = q[i + 1] - q[i - 1]
    phi = math.atan2(tan0[1], tan0[0])
    k = 0.0
    init = _taubin(q)
    if init is not None:
        centre, r = init
        cross = tan0[0] * (centre[1] - q0[1]) - tan0[1] * (centre[0] - q0[0])
        k = math.copysign(1.0 / r, cross) if r > 0 else 0.0
    prm = np.array([k, phi, 0.0])
    w0 = q - q0
    eps, jac = _circle_residuals(prm, w0)
    cost = eps @ eps
    lam = 1e-3
    for _ in range(100):
        jtj = jac.T @ jac
        g = jac.T @ eps
        step = np.linalg.solve(jtj + lam * (np.diag(np.diag(jtj)) + 1e-12 * np.eye(3)), -g)
        trial = prm + step
        e2, j2 = _circle_residuals(trial, w0)
        c2 = e2 @ e2
        if c2 <= cost:
            done = cost - c2 <= 1e-15 * max(cost, 1e-300) or np.abs(step).max() < 1e-13
            prm, eps, jac, cost = trial, e2, j2, c2
            lam = max(lam / 3.0, 1e-12)
            if done:
                break
        else:
            lam *= 4.0
            if lam > 1e12:
                break
    k, phi = prm[0], prm[1]
    if math.cos(phi) * tan0[0] + math.sin(phi) * tan0[1] < 0:  # fitted direction reversed
        k = -k
    return float(side * k / scale)


def mirrored_outline(points, plane_x: float, tol: float = 1e-9) -> np.ndarray:
    """The whole strip's outline from the outline of a model cut by the symmetry plane
    x = ``plane_x`` (half and quarter models): the half ordered from its free end to the
    plane, then its mirror image x -> 2 plane_x - x in reverse order, the point on the plane
    (|x - plane_x| <= ``tol`` [mm]) once. The paper's measures are the whole strip's: measured
    on the half outline, the end-tangent windows (5 % of the half length) sit half as far into
    the ends and one sits at the plane (the Movie S2 strip read 1.8-2 % low). points: (N, 2)
    or (N, 3), x first, ordered along the strip, one end near the plane."""
    p = np.asarray(points, dtype=float)
    half = p if abs(p[-1, 0] - plane_x) <= abs(p[0, 0] - plane_x) else p[::-1]
    image = (half[-2::-1] if abs(half[-1, 0] - plane_x) <= tol else half[::-1]).copy()
    image[:, 0] = 2.0 * plane_x - image[:, 0]
    return np.concatenate([half, image])


def strip_curvatures(points, side: int = +1, end_fraction: float = 0.05) -> tuple[float, float]:
    """(end-tangent curvature, circle-fit curvature) in 1/mm of one deformed outline: the two
    columns ``curvature_per_mm`` and ``curvature_fit_per_mm`` of curvature.csv."""
    return end_tangent_curvature(points, side, end_fraction), circle_fit_curvature(points, side)


# ---------------------------------------------------------------- outline selection

def bottom_outline_indices(points_ref, *, face: str = "bottom", line_y: float | None = None,
                           tol: float | None = None) -> np.ndarray:
    """Indices of the outline nodes of a strip, sorted by reference x (compute once, reuse
    every step: ``deformed = points_ref[idx] + displacement[idx]``).

    points_ref: reference vertices [mm], a 2D section (N, 2) (x, z) or (N, 3) (x, z, 0), or a
    3D mesh (N, 3) (x, y, z). face: "bottom" (z = min, default) or "top" (z = max); for
    bottom grooves the flat face is the top one. In 3D the nodes on the face line
    y = ``line_y`` are taken (default: the smallest y, i.e. the edge y = 0 of the face, where
    an unstructured mesh always has nodes; pass W/2 on a symmetry_y half model for the centre
    line). ``tol``: plane tolerance [mm], default 1e-6 of the model size."""
    p = as_points(points_ref, "points_ref")
    tol = default_tol(p) if tol is None else tol
    zc = thickness_column(p)
    z = p[:, zc]
    if face == "bottom":
        mask = z <= z.min() + tol
    elif face == "top":
        mask = z >= z.max() - tol
    else:
        raise ValueError(f"face must be 'bottom' or 'top', got {face!r}")
    if not is_section(p):
        y = p[:, 1]
        y0 = y[mask].min() if line_y is None else line_y
        mask &= np.abs(y - y0) <= tol
    idx = np.flatnonzero(mask)
    if len(idx) < 2:
        raise ValueError(f"found {len(idx)} outline node(s) on the {face} face; need at least 2")
    return idx[np.argsort(p[idx, 0], kind="stable")]


def bottom_outline(points_ref, displacement, **kw) -> np.ndarray:
    """Deformed outline of a strip (see :func:`bottom_outline_indices` for the keywords):
    (M, 2) deformed (x, z) for a section, (M, 3) for a 3D mesh, ordered by reference x.
    displacement: same shape as points_ref (or 3 columns for a 2-column section) [mm]."""
    p = as_points(points_ref, "points_ref")
    u = np.asarray(displacement, dtype=float)
    if u.shape[0] != p.shape[0]:
        raise ValueError(f"displacement has {u.shape[0]} rows, points_ref {p.shape[0]}")
    idx = bottom_outline_indices(p, **kw)
    ncol = 2 if is_section(p) else 3
    return p[idx, :ncol] + u[idx, :ncol]
