"""Helix fit of a 3D strip centre line (Fig. 3C/D): axis, radius, pitch, helix angle, loops.

Definitions (consistent with Eq. 1, gamma_bar = pi/2 - beta, n = L kappa_b / 2 pi,
p = (2 pi / kappa_b) sin(gamma)):

* helix angle gamma in [0, pi/2]: angle between the tangent and the plane normal to the
  axis (gamma = 0: a planar ring, the beta = 90 deg strip; gamma -> pi/2: a straight line
  along the axis). For any helix tan(gamma) = p / (2 pi r).
* pitch p >= 0 [mm]: axial advance per full turn; handedness +1 right-handed, -1 left.
* loops n: total turning about the axis / 2 pi (partial loops n < 1 allowed).
* ``kappa_b`` = cos(gamma) / r = 2 pi / (arc length per turn) [1/mm] = |Darboux vector|:
  the developed bending curvature for which Eq. 1 holds identically for this helix
  (p = (2 pi / kappa_b) sin gamma = 2 pi r tan gamma, n = L kappa_b / 2 pi). Note that the
  alternative "strip wrapped on a cylinder of radius 1/kappa about the groove lines" picture
  gives r = 1/kappa instead; the paper's Eq. 1 is the former.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ._coords import as_points

__all__ = ["HelixFit", "fit_helix", "strip_centreline"]


@dataclass(frozen=True)
class HelixFit:
    """A fitted helix; lengths in mm, angles in rad. ``axis`` is a unit vector oriented so
    that the axial coordinate grows from the first to the last point (if that advance is below
    1 % of the radius, a ring, so that the curve turns counter-clockwise about it); ``centre`` is the point of the axis
    level with the first point. ``rms``: RMS distance of the points from the helix [mm].
    A straight input gives radius = inf, pitch = nan, gamma = pi/2, loops = 0."""

    axis: tuple[float, float, float]
    centre: tuple[float, float, float]
    radius: float
    pitch: float
    gamma: float
    loops: float
    handedness: int
    rms: float
    arc_length: float

    @property
    def kappa_b(self) -> float:
        """cos(gamma) / r [1/mm]: the Eq. 1 bending curvature of this helix (module doc)."""
        return math.cos(self.gamma) / self.radius if math.isfinite(self.radius) else 0.0

    def to_dict(self) -> dict:
        d = asdict(self)
        d["kappa_b"] = self.kappa_b
        return d


def _frame(a):
    ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(a, ref)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(a, e1)


def _circle2d(uv):
    c = uv.mean(axis=0)
    x, y = (uv - c).T
    z = x * x + y * y
    zm = z.mean()
    z0 = (z - zm) / (2 * math.sqrt(zm))
    v = np.linalg.svd(np.column_stack([z0, x, y]), full_matrices=False)[2][-1]
    a0 = v[0] / (2 * math.sqrt(zm))
    if abs(a0) < 1e-9 / math.sqrt(zm):
        return None
    centre = -v[1:3] / (2 * a0) + c
    r = math.sqrt(max(v[1] ** 2 + v[2] ** 2 + 4 * a0 * a0 * zm, 0.0)) / (2 * abs(a0))
    return centre, r


def _geometry(p, a, c):
    """Axial coordinate h, radial distance rho and unwrapped angle theta about axis (a, c)."""
    e1, e2 = _frame(a)
    w = p - c
    h = w @ a
    x, y = w @ e1, w @ e2
    return h, np.hypot(x, y), np.unwrap(np.arctan2(y, x))


def _residuals(prm, p, a0, e1, e2, c0):
    a = a0 + prm[0] * e1 + prm[1] * e2
    a = a / np.linalg.norm(a)
    c = c0 + prm[2] * e1 + prm[3] * e2
    r, slope, h0 = prm[4], prm[5], prm[6]
    h, rho, th = _geometry(p, a, c)
    cosg = abs(r) / math.hypot(r, slope) if (r or slope) else 1.0
    return np.concatenate([rho - r, (h - h0 - slope * th) * cosg])


def _initial(p, a):
    e1, e2 = _frame(a)
    uv = np.column_stack([p @ e1, p @ e2])
    circ = _circle2d(uv)
    if circ is None:
        return None
    (cu, cv), r = circ
    c = cu * e1 + cv * e2
    h, _, th = _geometry(p, a, c)
    A = np.column_stack([np.ones_like(th), th])
    h0, slope = np.linalg.lstsq(A, h, rcond=None)[0]
    return c, np.array([0.0, 0.0, 0.0, 0.0, r, slope, h0])


def _candidate_axes(p):
    """Start directions for the axis: the best-fit plane normal (rings, short arcs), the
    normal of the principal normals and of the tangent cone of a smoothed copy (exact for a
    clean helix), and 64 directions spread over the half sphere (noisy or partial loops)."""
    c = p - p.mean(axis=0)
    axes = [np.linalg.svd(c, full_matrices=False)[2][2]]
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0], np.cumsum(seg)])
    m = min(len(p), 40)                           # block means: coarse, less noisy copy
    edges = np.linspace(0, s[-1], m + 1)
    blk = np.minimum(np.searchsorted(edges, s, side="right") - 1, m - 1)
    cnt = np.bincount(blk, minlength=m)
    q = np.column_stack([np.bincount(blk, weights=p[:, i], minlength=m) for i in range(3)])
    q = q[cnt > 0] / cnt[cnt > 0, None]
    if len(q) >= 4:
        d2 = q[2:] - 2 * q[1:-1] + q[:-2]         # principal normals are perpendicular to the axis
        axes.append(np.linalg.eigh(d2.T @ d2)[1][:, 0])
        t = np.diff(q, axis=0)
        t /= np.maximum(np.linalg.norm(t, axis=1), 1e-300)[:, None]
        tc = t - t.mean(axis=0)                   # tangents keep a constant angle with the axis
        axes.append(np.linalg.eigh(tc.T @ tc)[1][:, 0])
    k = np.arange(_N_SPHERE) + 0.5                # Fibonacci points on the upper half sphere
    z = k / _N_SPHERE
    ang = math.pi * (1 + 5 ** 0.5) * k
    rr = np.sqrt(1 - z * z)
    axes.extend(np.column_stack([rr * np.cos(ang), rr * np.sin(ang), z]))
    return axes


_N_SPHERE = 64
_N_REFINED = 5


def fit_helix(points) -> HelixFit:
    """Least-squares helix through an ordered 3D centre line ``points`` (N, 3) [mm], N >= 6.

    Minimises, over axis direction and position, radius, pitch and phase, the radial
    residuals |rho_i - r| and the axial residuals at the same angle times cos(gamma)
    (together ~ the distance of each point from the helix), by Levenberg-Marquardt from
    several axis starts (best-fit plane normal, normal of the principal normals and of the
    tangent cone of a smoothed copy, 64 directions over the half sphere), ranked by their
    initial cost; the best 5 are refined and the lowest minimum kept, so partial loops
    (n < 1) and noisy lines reach the global minimum. Conditioning degrades as n -> 0: with
    noise of 0.4 % of r, r and p come within ~1 % for n >= 1 and ~5 % for n = 0.5.
    Units: mm, rad (see HelixFit)."""
    from scipy.optimize import least_squares

    p = as_points(points)
    if p.shape[1] != 3 or len(p) < 6:
        raise ValueError(f"fit_helix needs an (N, 3) centre line with N >= 6, got shape {p.shape}")
    arc = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
    mean = p.mean(axis=0)
    q = p - mean
    scale = float(np.sqrt((q ** 2).sum(axis=1).mean()))
    if scale == 0:
        raise ValueError("fit_helix: all points coincide")
    q = q / scale
    sv, vt = np.linalg.svd(q, full_matrices=False)[1:]
    if sv[1] <= 1e-9 * sv[0]:
        d = vt[0] if vt[0] @ (q[-1] - q[0]) >= 0 else -vt[0]
        return HelixFit(tuple(float(v) for v in d), tuple(float(v) for v in p[0]), math.inf, math.nan,
                        math.pi / 2, 0.0, 1, 0.0, arc)
    starts = []
    for a0 in _candidate_axes(q):
        init = _initial(q, a0)
        if init is not None:
            e1, e2 = _frame(a0)
            r0 = _residuals(init[1], q, a0, e1, e2, init[0])
            starts.append((float(r0 @ r0), a0, e1, e2, init))
    starts.sort(key=lambda t: t[0])
    best = None
    for cost0, a0, e1, e2, (c0, x0) in starts[:_N_REFINED]:
        if best is not None and cost0 > 100.0 * best[0].cost + 1e-24:
            continue  # a start this far above the best minimum found is another basin
        sol = least_squares(_residuals, x0, args=(q, a0, e1, e2, c0), method="lm", xtol=1e-12,
                            ftol=1e-12, gtol=1e-12, max_nfev=800)
        if best is None or sol.cost < best[0].cost:
            best = (sol, a0, e1, e2, c0)
    if best is None:  # every projection looked straight: a planar, nearly straight curve
        d = vt[0] if vt[0] @ (q[-1] - q[0]) >= 0 else -vt[0]
        return HelixFit(tuple(float(v) for v in d), tuple(float(v) for v in p[0]), math.inf, math.nan,
                        math.pi / 2, 0.0, 1, 0.0, arc)
    sol, a0, e1, e2, c0 = best
    x = sol.x
    a = a0 + x[0] * e1 + x[1] * e2
    a /= np.linalg.norm(a)
    c = c0 + x[2] * e1 + x[3] * e2
    r, slope = abs(x[4]), x[5]
    h, _, th = _geometry(q, a, c)
    turn = th[-1] - th[0]
    dh = h[-1] - h[0]
    foot = c + h[0] * a                      # point of the axis level with the first point
    # orient the axis along the advance, or, if that is below 1 % of the radius (a ring),
    # so that the curve turns counter-clockwise about it
    flip = dh < 0 if abs(dh) > 1e-2 * r else turn < 0
    if flip:
        a = -a
    hand = 1 if slope >= 0 else -1            # h grows with theta about a: right-handed
    pitch = 2 * math.pi * abs(slope) * scale
    radius = r * scale
    gamma = math.atan2(pitch, 2 * math.pi * radius)
    rms = math.sqrt(2 * sol.cost / len(q)) * scale
    return HelixFit(tuple(float(v) for v in a), tuple(float(v) for v in foot * scale + mean),
                    float(radius), float(pitch), float(gamma), float(abs(turn) / (2 * math.pi)),
                    hand, float(rms), arc)


def strip_centreline(points_ref, displacement, *, nbins: int | None = None, mask=None) -> np.ndarray:
    """Deformed centre line of a 3D strip: the mean deformed position of the nodes in each
    bin of reference x, ordered by x. (N_bins, 3) [mm].

    points_ref (N, 3) and displacement (N, 3) [mm]. ``mask`` restricts the nodes (e.g. the
    bottom face). ``nbins``: default one bin per distinct reference x if there are at most
    400 of them (structured meshes: exact columns), else 100 equal bins. Mean positions of
    a cross-section lie slightly inside a bent strip, but a helical strip maps bin to bin by
    one screw motion, so the centre line is still an exact helix of the same axis and pitch."""
    p = as_points(points_ref, "points_ref")
    u = np.asarray(displacement, dtype=float)[:, :3]
    if mask is not None:
        p, u = p[mask], u[mask]
    x = p[:, 0]
    span = float(np.ptp(x))
    if span <= 0:
        raise ValueError("strip_centreline: all nodes have the same reference x")
    if nbins is None:
        key = np.round((x - x.min()) / (span * 1e-9)).astype(np.int64)
        uniq, inv = np.unique(key, return_inverse=True)
        if len(uniq) > 400:
            nbins = 100
    if nbins is not None:
        inv = np.minimum(((x - x.min()) / span * nbins).astype(int), nbins - 1)
    d = p + u
    cnt = np.bincount(inv)
    ok = cnt > 0
    out = np.column_stack([np.bincount(inv, weights=d[:, i])[ok] / cnt[ok] for i in range(3)])
    return out
