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


def _frame_floats(ax, ay, az):
    """The orthonormal frame normal to the unit axis a = (ax, ay, az): e1 = a x ref / |a x ref|
    with ref = x (y where |a_x| >= 0.9), e2 = a x e1, in floats (numpy's overhead dominates at
    this size): the rows a, e1, e2 and |a x ref|."""
    if abs(ax) < 0.9:                              # a x (1, 0, 0)
        gx, gy, gz = 0.0, az, -ay
    else:                                          # a x (0, 1, 0)
        gx, gy, gz = -az, 0.0, ax
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    gx, gy, gz = gx / g, gy / g, gz / g
    return ((ax, ay, az), (gx, gy, gz), (ay * gz - az * gy, az * gx - ax * gz, ax * gy - ay * gx)), g


def _frames(A):
    """The frames (e1, e2), each (K, 3), of the unit axes A (K, 3) (_frame_floats)."""
    rows = [_frame_floats(*a)[0] for a in A.tolist()]
    return np.array([r[1] for r in rows]), np.array([r[2] for r in rows])


def _cross(u, v):
    """u x v of 3-tuples, in floats."""
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def _tilt_derivatives(rows, g, norm, E):
    """Derivatives of the unit axis a and of its frame (e1, e2) (rows of _frame_floats,
    g = |a x ref|) along the 2 tilts a0 + t_k e_k of the unnormalised axis (|.| = norm),
    E = (e_1, e_2) tuples: [(da, de1, de2)] per tilt, in floats."""
    a, f1 = rows[0], rows[1]
    ref = (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0)
    out = []
    for e in E:
        ae = a[0] * e[0] + a[1] * e[1] + a[2] * e[2]
        da = tuple((e[i] - a[i] * ae) / norm for i in range(3))
        dg = _cross(da, ref)                       # d(a x ref), then the normalisation's
        f1dg = f1[0] * dg[0] + f1[1] * dg[1] + f1[2] * dg[2]
        de1 = tuple((dg[i] - f1[i] * f1dg) / g for i in range(3))
        u, v = _cross(da, f1), _cross(a, de1)      # d(a x e1)
        out.append((da, de1, tuple(u[i] + v[i] for i in range(3))))
    return out


def _unwrap(t):
    """np.unwrap along the last axis, in place, for angles from arctan2 (steps below 2 pi):
    the same result at a third of the cost."""
    k = np.rint((t[..., 1:] - t[..., :-1]) * (0.5 / math.pi))
    t[..., 1:] -= (2 * math.pi) * k.cumsum(axis=-1)
    return t


def _geometry(p, a, c):
    """Axial coordinate h, radial distance rho and unwrapped angle theta about axis (a, c)."""
    F = np.array(_frame_floats(*a.tolist())[0]).T
    h, x, y = ((p - c) @ F).T
    return h, np.hypot(x, y), _unwrap(np.arctan2(y, x))


def _cos_gamma(r, slope):
    """cos(gamma) = |r| / hypot(r, slope) and its derivatives in r and slope."""
    if not (r or slope):
        return 1.0, 0.0, 0.0
    H = math.hypot(r, slope)
    return abs(r) / H, math.copysign(slope * slope, r) / H ** 3, -abs(r) * slope / H ** 3


class _Model:
    """Residuals of a helix about the start axis a0 (frame e1, e2) and centre c0 in the 7
    parameters (axis tilt along e1, e2; centre shift along e1, e2; r; slope = dh/dtheta; h0),
    and their analytic Jacobian. The geometry of the last parameters is kept: MINPACK asks
    for the Jacobian where it last evaluated the residuals. ``best`` = (cost, parameters) of
    the lowest cost evaluated; residuals() raises _Stalled when the fit stalls (_STALL_EVALS)."""

    def __init__(self, p, a0, e1, e2, c0):
        self.p, self.a0, self.c0 = p, a0, c0
        self.E = np.array([e1, e2])
        self._E = (tuple(e1.tolist()), tuple(e2.tolist()))
        self._key, self._geo = None, None
        self.best, self._evals, self._mark = (math.inf, None), 0, math.inf

    def _state(self, prm):
        key = prm.tobytes()
        if key != self._key:
            u = (self.a0 + prm[0:2] @ self.E).tolist()
            norm = math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
            rows, g = _frame_floats(u[0] / norm, u[1] / norm, u[2] / norm)
            F = np.array(rows).T                   # columns a, e1, e2
            w = self.p - (self.c0 + prm[2:4] @ self.E)
            h, x, y = (w @ F).T
            self._key = key
            self._geo = (norm, rows, g, F, w, h, x, y, np.hypot(x, y), _unwrap(np.arctan2(y, x)))
        return self._geo

    def residuals(self, prm):
        """Radial residuals rho - r, then axial ones (h - h0 - slope theta) cos(gamma)."""
        geo = self._state(prm)
        h, rho, th = geo[5], geo[8], geo[9]
        cosg = _cos_gamma(prm[4], prm[5])[0]
        out = np.empty(2 * len(h))
        n = len(h)
        np.subtract(rho, prm[4], out=out[:n])
        np.multiply(h - prm[6] - prm[5] * th, cosg, out=out[n:])
        self._watch(0.5 * float(out @ out), prm)
        return out

    def _watch(self, cost, prm):
        """Keep the best point; raise _Stalled when the last _STALL_EVALS evaluations lowered
        the cost by less than _STALL_GAIN of the mean squared residual (2 cost / 2N)."""
        if cost < self.best[0]:
            self.best = (cost, prm.copy())
        self._evals += 1
        if self._evals % _STALL_EVALS == 1:
            cost = self.best[0]                    # mean squared residual: 2 cost / 2N
            if self._mark - cost < _STALL_GAIN * cost / len(self.p):
                raise _Stalled
            self._mark = cost

    def jacobian(self, prm):
        """d residuals / d prm, (2N, 7)."""
        norm, rows, g, F, w, h, x, y, rho, th = self._state(prm)
        r, slope, h0 = prm[4], prm[5], prm[6]
        cosg, dc_dr, dc_ds = _cos_gamma(r, slope)
        n = len(h)
        # dh, dx, dy per point for the 4 geometric parameters, w @ C + b: the 2 tilts turn the
        # unit axis and its frame, the 2 centre shifts move every w by -e
        (da1, d11, d21), (da2, d12, d22) = _tilt_derivatives(rows, g, norm, self._E)
        sh = (self.E @ F).tolist()                     # e_k . (a, e1, e2)
        C = np.array([[da1[i], da2[i], 0.0, 0.0, d11[i], d12[i], 0.0, 0.0, d21[i], d22[i], 0.0, 0.0]
                      for i in range(3)])
        b = np.array([0.0, 0.0, -sh[0][0], -sh[1][0], 0.0, 0.0, -sh[0][1], -sh[1][1], 0.0, 0.0,
                      -sh[0][2], -sh[1][2]])
        m = w @ C + b
        inv = 1.0 / np.where(rho > 0, rho, np.inf)    # on the axis: 0
        xi, yi = (x * inv)[:, None], (y * inv)[:, None]
        dx, dy = m[:, 4:8], m[:, 8:12]
        J = np.empty((2 * n, 7))
        J[:n, :4] = xi * dx + yi * dy                 # d rho; d theta = (x dy - y dx) / rho^2
        J[n:, :4] = (m[:, 0:4] - (slope * inv)[:, None] * (xi * dy - yi * dx)) * cosg
        J[:n, 4:] = 0.0
        J[:n, 4] = -1.0
        A = h - h0 - slope * th
        J[n:, 4] = A * dc_dr
        J[n:, 5] = A * dc_ds - th * cosg
        J[n:, 6] = -cosg
        return J


class _Stalled(Exception):
    """A fit that no longer improves (_Model._watch)."""


_STALL_EVALS = 50     # a fit stalls when this many evaluations lower its cost by less
_STALL_GAIN = 1e-3    # than this fraction of the mean squared residual (far below noise)


def _circles2d(U, V):
    """Algebraic circle fits to the rows of point sets (U, V) (K, N) at once: centres (K, 2),
    radii (K,), and a mask of the fits that are circles (not straight lines)."""
    c = np.column_stack([U.mean(axis=1), V.mean(axis=1)])
    x, y = U - c[:, :1], V - c[:, 1:]
    z = x * x + y * y
    zm = z.mean(axis=1)
    ok = zm > 0
    sq = np.sqrt(np.where(ok, zm, 1.0))[:, None]
    z0 = (z - zm[:, None]) / (2 * sq)
    v = np.linalg.svd(np.stack([z0, x, y], axis=2), full_matrices=False)[2][:, -1]
    a0 = v[:, 0] / (2 * sq[:, 0])
    ok &= np.abs(a0) >= 1e-9 / sq[:, 0]
    a0 = np.where(ok, a0, 1.0)
    centre = -v[:, 1:3] / (2 * a0[:, None]) + c
    r = np.sqrt(np.maximum(v[:, 1] ** 2 + v[:, 2] ** 2 + 4 * a0 * a0 * zm, 0.0)) / (2 * np.abs(a0))
    return centre, r, ok


def _starts(p, A):
    """Initial helices about the unit axes A (K, 3), all at once: the circle fit to the
    projection, then h linear in theta. (sum of squared residuals, a0, e1, e2, c0, x0) per
    axis whose projection is not straight, sorted by the sum."""
    e1, e2 = _frames(A)
    centre, r, ok = _circles2d(e1 @ p.T, e2 @ p.T)
    A, e1, e2, r, centre = A[ok], e1[ok], e2[ok], r[ok], centre[ok]
    C = centre[:, :1] * e1 + centre[:, 1:] * e2
    w = p[None] - C[:, None]                        # (K, N, 3)
    h = np.einsum("knj,kj->kn", w, A)
    x, y = np.einsum("knj,kj->kn", w, e1), np.einsum("knj,kj->kn", w, e2)
    th = _unwrap(np.arctan2(y, x))
    tc = th - th.mean(axis=1, keepdims=True)        # least-squares line h = h0 + slope theta
    num, den = (tc * h).sum(axis=1), (tc * tc).sum(axis=1)
    slope = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    h0 = h.mean(axis=1) - slope * th.mean(axis=1)
    cosg = np.where((r != 0) | (slope != 0), np.abs(r) / np.maximum(np.hypot(r, slope), 1e-300), 1.0)
    res_r = np.hypot(x, y) - r[:, None]
    res_h = (h - h0[:, None] - slope[:, None] * th) * cosg[:, None]
    cost = (res_r * res_r).sum(axis=1) + (res_h * res_h).sum(axis=1)
    X = np.zeros((len(A), 7))
    X[:, 4], X[:, 5], X[:, 6] = r, slope, h0
    order = np.argsort(cost, kind="stable")
    return [(float(cost[i]), A[i], e1[i], e2[i], C[i], X[i]) for i in order]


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


def _refine(model, x0):
    """Levenberg-Marquardt (MINPACK lmder, the analytic Jacobian) from x0: (cost, x). A fit
    that stalls (a flat valley: short or nearly straight centre lines, where radius and pitch
    are barely determined) ends at its best point."""
    from scipy.optimize import leastsq

    try:
        x, _, info, _, _ = leastsq(model.residuals, x0, Dfun=model.jacobian, full_output=True,
                                   xtol=1e-12, ftol=1e-12, gtol=1e-12, maxfev=800)
    except _Stalled:
        return model.best
    f = info["fvec"]
    return 0.5 * float(f @ f), x


def fit_helix(points) -> HelixFit:
    """Least-squares helix through an ordered 3D centre line ``points`` (N, 3) [mm], N >= 6.

    Minimises, over axis direction and position, radius, pitch and phase, the radial
    residuals |rho_i - r| and the axial residuals at the same angle times cos(gamma)
    (together ~ the distance of each point from the helix), by Levenberg-Marquardt from
    several axis starts (best-fit plane normal, normal of the principal normals and of the
    tangent cone of a smoothed copy, 64 directions over the half sphere), ranked by their
    initial cost; the best 5 are refined (MINPACK, analytic Jacobian) and the lowest minimum
    kept, so partial loops (n < 1) and noisy lines reach the global minimum. Conditioning
    degrades as n -> 0: with noise of 0.4 % of r, r and p come within ~1 % for n >= 1 and
    ~5 % for n = 0.5. Short, nearly straight noisy lines (n << 1) leave a valley along which
    the cost barely changes and r and p are undetermined: a refinement ends there when 50
    evaluations lower its cost by less than 1e-3 of the mean squared residual.
    Units: mm, rad (see HelixFit)."""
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

    def straight():   # a straight line: its direction, an infinite radius
        d = vt[0] if vt[0] @ (q[-1] - q[0]) >= 0 else -vt[0]
        return HelixFit(tuple(float(v) for v in d), tuple(float(v) for v in p[0]), math.inf, math.nan,
                        math.pi / 2, 0.0, 1, 0.0, arc)

    if sv[1] <= 1e-9 * sv[0]:
        return straight()
    starts = _starts(q, np.array(_candidate_axes(q)))
    best = None
    for cost0, a0, e1, e2, c0, x0 in starts[:_N_REFINED]:
        if best is not None and cost0 > 100.0 * best[0] + 1e-24:
            continue  # a start this far above the best minimum found is another basin
        cost, x = _refine(_Model(q, a0, e1, e2, c0), x0)
        if best is None or cost < best[0]:
            best = (cost, x, a0, e1, e2, c0)
    if best is None:  # every projection looked straight: a planar, nearly straight curve
        return straight()
    cost, x, a0, e1, e2, c0 = best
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
    rms = math.sqrt(2 * cost / len(q)) * scale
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
