"""Conical frustum measures of a deformed annulus sector (Fig. 4C/D, Eqs. 4-6).

Reference polar coordinates of the sector (design convention: centred at the origin,
symmetric about +y, opening angle theta_a): slant radius s = |(x, y)| and the angle theta
measured from the straight edge at polar angle pi/2 - theta_a/2 (the edge with x > 0), so
theta = 0 and theta = theta_a are the two edges and theta_a/2 the centre line.

Cone angle alpha (Eq. 4): angle between a generator and the plane normal to the cone axis,
so the principal curvature at slant distance s is tan(alpha)/s and the height between the
inner and outer circle is h = (s2 - s1) sin(alpha) (Eq. 6). Heights and alpha are signed:
positive when the outer rim rises towards +z (the reference top face, z = thickness)
relative to the inner rim.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ._coords import as_points

__all__ = ["ConeFit", "FrustumMeasures", "sector_polar", "fit_cone", "frustum_measures"]


def sector_polar(points_ref, angle: float, center=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Reference (s [mm], theta [rad]) of points of an annulus sector of opening ``angle``
    [rad] (module docstring). points_ref: (N, 2|3), x and y in the first two columns."""
    p = as_points(points_ref, "points_ref")
    dx, dy = p[:, 0] - center[0], p[:, 1] - center[1]
    psi = np.arctan2(dy, dx)
    return np.hypot(dx, dy), psi - (0.5 * math.pi - 0.5 * angle)


@dataclass(frozen=True)
class ConeFit:
    """Least-squares cone: apex [mm], unit axis (oriented with axis . e_z >= 0), signed cone
    angle alpha [rad] (module docstring), rms point-cone distance [mm]."""

    apex: tuple[float, float, float]
    axis: tuple[float, float, float]
    alpha: float
    rms: float


@dataclass(frozen=True)
class FrustumMeasures:
    """Heights of the deformed sector along ``direction`` (unit vector): outer rim minus
    inner rim at the centre line (theta = theta_a/2) and at the edges (theta = 0 and
    theta_a; ``height_edge`` is their mean), in mm; ``s_inner``/``s_outer`` are the
    reference radii of the rims used on the centre line; ``alpha_centre`` =
    asin(h / (s_outer - s_inner)) (Eq. 6 solved for alpha), ``alpha_edge`` the mean of the
    two edge lines' angles, each by its own rims' radii (since 0.8.2: a cut sector's edge
    lines are shorter than its centre line); ``cone`` the fitted cone."""

    height_centre: float
    height_edge: float
    height_edge_0: float
    height_edge_a: float
    alpha_centre: float
    alpha_edge: float
    s_inner: float
    s_outer: float
    direction: tuple[float, float, float]
    cone: ConeFit | None

    def to_dict(self) -> dict:
        return asdict(self)


def _line(p):
    c = p.mean(axis=0)
    d = np.linalg.svd(p - c, full_matrices=False)[2][0]
    return c, d


def _orient(a):
    a = np.asarray(a, dtype=float)
    a = a / np.linalg.norm(a)
    return -a if a[2] < 0 else a


def _cone_residuals(prm, p, a0, e1, e2):
    v = prm[:3]
    a = a0 + prm[3] * e1 + prm[4] * e2
    a = a / np.linalg.norm(a)
    w = p - v
    h = w @ a
    rho = np.linalg.norm(w - h[:, None] * a, axis=1)
    return h * math.cos(prm[5]) - rho * math.sin(prm[5])


def fit_cone(points, s, theta, nbins: int = 7) -> ConeFit:
    """Least-squares cone through deformed points (N, 3) [mm] of a sector whose reference
    polar coordinates are (s, theta) (:func:`sector_polar`).

    Start: lines fitted to the points of ``nbins`` bins of theta (generators); apex = their
    least-squares intersection, axis = normal of the plane through the generator
    directions' tips, alpha from their mean angle with it. Then Levenberg-Marquardt on the
    point-cone distances h cos(alpha) - rho sin(alpha). A flat sector gives alpha ~ 0 (the
    apex is then not determined; the axis is the plane normal)."""
    from scipy.optimize import least_squares

    p = as_points(points)
    s = np.asarray(s, dtype=float)
    theta = np.asarray(theta, dtype=float)
    if p.shape[1] != 3 or len(p) < 6 or s.shape != (len(p),) or theta.shape != (len(p),):
        raise ValueError("fit_cone needs (N, 3) points (N >= 6) and (N,) s and theta")
    mean = p.mean(axis=0)
    scale = float(np.sqrt(((p - mean) ** 2).sum(axis=1).mean())) or 1.0
    q = (p - mean) / scale
    edges = np.linspace(theta.min(), theta.max(), nbins + 1)
    b = np.clip(np.searchsorted(edges, theta, side="right") - 1, 0, nbins - 1)
    pts, dirs = [], []
    for k in range(nbins):
        sel = b == k
        if np.count_nonzero(sel) < 2 or np.ptp(s[sel]) <= 0:
            continue
        c, d = _line(q[sel])
        if d @ (q[sel][np.argmax(s[sel])] - q[sel][np.argmin(s[sel])]) < 0:
            d = -d
        pts.append(c)
        dirs.append(d)
    plane_n = _orient(np.linalg.svd(q, full_matrices=False)[2][2])
    if len(dirs) >= 3:
        D = np.array(dirs)
        a0 = np.linalg.svd(D - D.mean(axis=0), full_matrices=False)[2][2]
        a0 = _orient(a0 if np.linalg.norm(a0) > 0 else plane_n)
        if abs(a0 @ plane_n) < 0.2:  # degenerate tips (nearly flat sector): use the plane normal
            a0 = plane_n
        A = sum(np.eye(3) - np.outer(d, d) for d in dirs)
        rhs = sum((np.eye(3) - np.outer(d, d)) @ c for d, c in zip(dirs, pts))
        v0 = np.linalg.lstsq(A, rhs, rcond=None)[0]
        alpha0 = math.asin(float(np.clip(np.mean(D @ a0), -1, 1)))  # g . a = sin(alpha)
    else:
        a0, v0, alpha0 = plane_n, q.mean(axis=0), 0.0
    e1 = np.cross(a0, [1.0, 0, 0] if abs(a0[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a0, e1)
    x0 = np.concatenate([v0, [0.0, 0.0, alpha0]])
    sol = least_squares(_cone_residuals, x0, args=(q, a0, e1, e2), method="lm", xtol=1e-12,
                        ftol=1e-12, gtol=1e-12, max_nfev=2000)
    x = sol.x
    a = a0 + x[3] * e1 + x[4] * e2
    a /= np.linalg.norm(a)
    alpha = x[5]
    if a[2] < 0:
        a, alpha = -a, -alpha
    # alpha and alpha + pi describe the same cone; alpha > 0: h = rho tan(alpha) grows outwards
    alpha = (alpha + math.pi / 2) % math.pi - math.pi / 2
    rms = math.sqrt(2 * sol.cost / len(q)) * scale
    return ConeFit(tuple(float(t) for t in x[:3] * scale + mean), tuple(float(t) for t in a),
                   float(alpha), float(rms))


def _rim_rise(p, s, theta, theta0, span, band, direction):
    """Outer-rim minus inner-rim position along ``direction`` on the radial line theta0:
    mean of the points within a theta band (widened until both rims have points) and within
    ``band`` of the local inner / outer radius."""
    width = band * span
    while True:
        sel = np.abs(theta - theta0) <= width
        if np.count_nonzero(sel) >= 2 and np.ptp(s[sel]) > 0:
            ss, ps = s[sel], p[sel]
            ds = band * (ss.max() - ss.min())
            inner = ss <= ss.min() + ds
            outer = ss >= ss.max() - ds
            rise = (ps[outer].mean(axis=0) - ps[inner].mean(axis=0)) @ direction
            return float(rise), float(ss[inner].mean()), float(ss[outer].mean())
        if width >= span:
            raise ValueError(f"no points near theta = {theta0:.4g} rad to measure a height")
        width *= 2.0


def _eq6_angle(height: float, span: float) -> float:
    """Eq. 6, h = (s2 - s1) sin(alpha), solved for alpha [rad] (clipped at +-90 deg)."""
    return math.asin(max(-1.0, min(1.0, height / span)))


def frustum_measures(deformed, s, theta, angle: float, *, direction="axis", band: float = 0.02,
                     fit: bool = True) -> FrustumMeasures:
    """Fig. 4D measures of a deformed annulus sector.

    deformed: (N, 3) deformed points [mm] (e.g. the bottom face); s, theta: their reference
    polar coordinates (:func:`sector_polar`); angle: theta_a [rad]. direction: "axis" (the
    fitted cone axis, the height of Eq. 6; the flat-plane normal if the fit is degenerate),
    "z" (e_z, the as-made normal, valid if the solver keeps the sheet's orientation) or a
    3-vector. band: relative width of the theta band and of the rims (fraction of theta_a
    and of the local radial span). Heights in mm, angles in rad (signs: module docstring)."""
    p = as_points(deformed)
    s = np.asarray(s, dtype=float)
    theta = np.asarray(theta, dtype=float)
    cone = fit_cone(p, s, theta) if fit else None
    if isinstance(direction, str):
        if direction == "axis":
            if cone is None:
                raise ValueError("direction='axis' needs fit=True")
            d = np.array(cone.axis)
        elif direction == "z":
            d = np.array([0.0, 0.0, 1.0])
        else:
            raise ValueError(f"direction must be 'axis', 'z' or a vector, got {direction!r}")
    else:
        d = _orient(direction)
    hc, s_in, s_out = _rim_rise(p, s, theta, 0.5 * angle, angle, band, d)
    h0, s_in0, s_out0 = _rim_rise(p, s, theta, 0.0, angle, band, d)
    ha, s_ina, s_outa = _rim_rise(p, s, theta, angle, angle, band, d)
    he = 0.5 * (h0 + ha)
    ac = _eq6_angle(hc, s_out - s_in)
    # each edge line by its own radial span (a cut sector's edges are shorter than its centre line)
    ae = 0.5 * (_eq6_angle(h0, s_out0 - s_in0) + _eq6_angle(ha, s_outa - s_ina))
    return FrustumMeasures(hc, he, h0, ha, ac, ae, s_in, s_out, tuple(float(t) for t in d), cone)
