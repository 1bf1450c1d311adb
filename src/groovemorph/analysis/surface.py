"""Gaussian and mean curvature maps of a triangulated surface (Fig. 6), and the deformed
mid-surface of a thin sheet.

Default method ``"fit"``, two local least-squares fits per vertex (vectorised):

1. normal: a cubic height jet zeta(xi, eta) (linear + quadratic + cubic terms, through the
   vertex, Gaussian weights of width 1.5 x the mean distance to the 6 nearest neighbours)
   over the 2-ring in the frame of the area-weighted normal, done twice (second time in
   the frame of the fitted normal); the cubic terms keep it unbiased on one-sided
   (boundary) neighbourhoods;
2. shape operator: the symmetric 2x2 map G with (n_j - n_i)_t = G (x_j - x_i)_t over the
   2-ring (3-ring where the 2-ring has fewer than 9 vertices), in the tangent plane;
   K = det G, H = tr G / 2 (exact for spheres and cylinders whatever the neighbourhood).

Chosen over the discrete operators of Meyer et al. (2003; angle deficit for K, cotangent
Laplacian for H, available as ``method="meyer"``) and over a plain quadratic height fit
because it was the most accurate on coarse and irregular test meshes (sphere of 100
vertices: K within 2 % vs 7 % Meyer, 40 % quadratic; random 300-vertex sphere: 5 % vs 190 %
Meyer) and it works at boundary vertices, where Meyer's operators are undefined -- and a
sheet's mid-surface is mostly boundary on coarse meshes (tests/test_analysis_surface.py).

Sign of H: H = (k1 + k2)/2 = div(n)/2 with n the normal given by the triangle winding
(counter-clockwise seen from n): a sphere with outward normals has H = +1/R. K is
independent of the orientation. :func:`mid_surface` orients its triangles with n towards
the top face (+z of the as-made sheet), so H < 0 where the top face became concave.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SurfaceCurvature", "surface_curvatures", "meyer_curvatures", "vertex_normals",
           "boundary_vertices", "vertex_areas", "curvature_stats", "MidSurface", "mid_surface",
           "locate_in_tets"]


@dataclass(frozen=True)
class SurfaceCurvature:
    """Per-vertex curvatures [1/mm, 1/mm^2]: K Gaussian, H mean, k1 >= k2 principal
    (NaN where the neighbourhood could not be fitted), unit normals (N, 3)."""

    K: np.ndarray
    H: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    normals: np.ndarray


def _check(points, triangles):
    p = np.asarray(points, dtype=float)
    t = np.asarray(triangles, dtype=np.int64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points: expected (N, 3), got {p.shape}")
    if t.ndim != 2 or t.shape[1] != 3 or (t.size and (t.min() < 0 or t.max() >= len(p))):
        raise ValueError("triangles: expected (M, 3) indices into points")
    return p, t


def vertex_normals(points, triangles) -> np.ndarray:
    """Area-weighted unit vertex normals (N, 3), orientation from the triangle winding."""
    p, t = _check(points, triangles)
    fn = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])  # 2 x area x unit normal
    n = np.zeros_like(p)
    for k in range(3):
        np.add.at(n, t[:, k], fn)
    norm = np.linalg.norm(n, axis=1)
    return n / np.where(norm > 0, norm, 1.0)[:, None]


def vertex_areas(points, triangles) -> np.ndarray:
    """Barycentric area per vertex (a third of each incident triangle) [mm^2]."""
    p, t = _check(points, triangles)
    a = 0.5 * np.linalg.norm(np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]), axis=1)
    out = np.zeros(len(p))
    for k in range(3):
        np.add.at(out, t[:, k], a / 3.0)
    return out


def boundary_vertices(triangles, n: int) -> np.ndarray:
    """Boolean mask of the vertices on boundary edges (edges used by one triangle)."""
    t = np.asarray(triangles, dtype=np.int64)
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    uniq, cnt = np.unique(e, axis=0, return_counts=True)
    mask = np.zeros(n, dtype=bool)
    mask[uniq[cnt == 1].ravel()] = True
    return mask


def _rings(t, n, rings, min_count=9):
    from scipy import sparse

    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    A = sparse.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    A = ((A + A.T) > 0).astype(np.int8)
    B = A.copy()
    for _ in range(rings - 1):
        B = ((B + B @ A) > 0).astype(np.int8)
    few = np.diff(B.indptr) < min_count + 1  # rows include the vertex itself
    if np.any(few):
        B3 = ((B + B @ A) > 0).astype(np.int8)
        D = sparse.diags_array(few.astype(np.int8), dtype=np.int8)
        B = (((sparse.identity(n, dtype=np.int8) - D) @ B + D @ B3) > 0).astype(np.int8)
    B = B.tolil()
    B.setdiag(0)
    B = B.tocsr()
    B.eliminate_zeros()
    cnt = np.diff(B.indptr)
    kmax = int(cnt.max()) if n else 0
    idx = np.full((n, kmax), -1, dtype=np.int64)
    row = np.repeat(np.arange(n), cnt)
    col = np.arange(len(B.indices)) - np.repeat(B.indptr[:-1], cnt)
    idx[row, col] = B.indices
    return idx


def _tangent_frames(n):
    ref = np.where(np.abs(n[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    u = np.cross(n, ref)
    u /= np.linalg.norm(u, axis=1)[:, None]
    return u, np.cross(n, u)


_JET_RIDGE = np.diag([1e-12, 1e-12, 1e-8, 1e-8, 1e-8, 1e-3, 1e-3, 1e-3, 1e-3])


def _jet_normals(p, idx, n0):
    """Normals from weighted cubic height jets over the neighbourhoods ``idx`` (step 1)."""
    valid = idx >= 0
    d = p[np.where(valid, idx, 0)] - p[:, None, :]
    n = n0
    for _ in range(2):
        u, v = _tangent_frames(n)
        xi = np.einsum("nkc,nc->nk", d, u)
        eta = np.einsum("nkc,nc->nk", d, v)
        zeta = np.einsum("nkc,nc->nk", d, n)
        r2 = xi * xi + eta * eta
        dist = np.sort(np.where(valid, np.sqrt(r2), np.inf), axis=1)[:, :6]
        sig = 1.5 * np.where(np.isfinite(dist), dist, 0).sum(axis=1) / np.maximum(np.isfinite(dist).sum(axis=1), 1)
        sig = np.maximum(sig, 1e-300)[:, None]
        x, y = xi / sig, eta / sig                          # dimensionless for conditioning
        M = np.stack([x, y, x * x, x * y, y * y, x ** 3, x * x * y, x * y * y, y ** 3], axis=-1)
        w = np.sqrt(valid * np.exp(-0.5 * (x * x + y * y)))[..., None]
        Mw = M * w
        A = np.einsum("nki,nkj->nij", Mw, Mw)
        # ridge on the cubic (and, far weaker, quadratic) terms: on structured grids neighbours
        # are collinear in threes and x^3 ~ x there; the slope must not leak into them
        diag = np.trace(A, axis1=1, axis2=2)[:, None, None] / 9.0
        A = A + diag * _JET_RIDGE
        rhs = np.einsum("nki,nk->ni", Mw, (zeta / sig) * w[..., 0])
        g = np.linalg.solve(A, rhs[..., None])[:, :2, 0]    # slopes d zeta / d xi, d eta
        nn = n - g[:, [0]] * u - g[:, [1]] * v
        n = nn / np.linalg.norm(nn, axis=1)[:, None]
    return n


def _shape_operator(p, idx, n):
    """Least-squares symmetric G with (n_j - n_i)_t = G (x_j - x_i)_t (step 2): returns
    (g11, g12, g22) in the tangent frame of each vertex."""
    valid = idx >= 0
    j = np.where(valid, idx, 0)
    u, v = _tangent_frames(n)
    dx = p[j] - p[:, None, :]
    dn = n[j] - n[:, None, :]
    x1 = np.einsum("nkc,nc->nk", dx, u) * valid
    x2 = np.einsum("nkc,nc->nk", dx, v) * valid
    n1 = np.einsum("nkc,nc->nk", dn, u) * valid
    n2 = np.einsum("nkc,nc->nk", dn, v) * valid
    z = np.zeros_like(x1)
    A = np.concatenate([np.stack([x1, x2, z], -1), np.stack([z, x1, x2], -1)], axis=1)
    b = np.concatenate([n1, n2], axis=1)
    scale = np.maximum((x1 * x1 + x2 * x2).sum(axis=1), 1e-300)[:, None, None]
    M = np.einsum("nki,nkj->nij", A, A) / scale + 1e-12 * np.eye(3)
    r = np.einsum("nki,nk->ni", A, b) / scale[..., 0]
    g = np.linalg.solve(M, r[..., None])[..., 0]
    g[valid.sum(axis=1) < 3] = np.nan
    return g


def surface_curvatures(points, triangles, *, method: str = "fit") -> SurfaceCurvature:
    """Per-vertex Gaussian K [1/mm^2], mean H, principal k1 >= k2 [1/mm] of a triangulated
    surface ``points`` (N, 3) [mm], ``triangles`` (M, 3). method "fit" (default, module
    docstring) or "meyer" (interior vertices only, NaN on the boundary)."""
    p, t = _check(points, triangles)
    normals = vertex_normals(p, t)
    if method == "meyer":
        K, H = meyer_curvatures(p, t)
    elif method == "fit":
        idx = _rings(t, len(p), 2)
        normals = _jet_normals(p, idx, normals)
        g11, g12, g22 = _shape_operator(p, idx, normals).T
        K = g11 * g22 - g12 * g12
        H = 0.5 * (g11 + g22)
    else:
        raise ValueError(f"method must be 'fit' or 'meyer', got {method!r}")
    disc = np.sqrt(np.maximum(H * H - K, 0.0))
    return SurfaceCurvature(K, H, H + disc, H - disc, normals)


def meyer_curvatures(points, triangles) -> tuple[np.ndarray, np.ndarray]:
    """Discrete K (angle deficit / mixed area) and H (cotangent Laplacian . vertex normal)
    of Meyer, Desbrun, Schroeder, Barr (2003); NaN at boundary vertices."""
    p, t = _check(points, triangles)
    n = len(p)
    P = [p[t[:, k]] for k in range(3)]
    E = [P[(k + 2) % 3] - P[(k + 1) % 3] for k in range(3)]   # edge opposite corner k
    area = 0.5 * np.linalg.norm(np.cross(E[0], E[1]), axis=1)
    cot, ang = [], []
    for k in range(3):
        a, b = -E[(k + 2) % 3], E[(k + 1) % 3]                 # edges leaving corner k
        cr = np.linalg.norm(np.cross(a, b), axis=1)
        dt = np.einsum("ij,ij->i", a, b)
        cot.append(dt / np.maximum(cr, 1e-300))
        ang.append(np.arctan2(cr, dt))
    amix = np.zeros(n)
    lap = np.zeros((n, 3))
    angle_sum = np.zeros(n)
    obtuse = np.stack(ang, axis=1) > 0.5 * np.pi
    for k in range(3):
        i, j, l = t[:, k], t[:, (k + 1) % 3], t[:, (k + 2) % 3]
        # Voronoi area of corner k: (|e_kj|^2 cot(l) + |e_kl|^2 cot(j)) / 8
        ekj = np.einsum("ij,ij->i", P[(k + 1) % 3] - P[k], P[(k + 1) % 3] - P[k])
        ekl = np.einsum("ij,ij->i", P[(k + 2) % 3] - P[k], P[(k + 2) % 3] - P[k])
        vor = (ekj * cot[(k + 2) % 3] + ekl * cot[(k + 1) % 3]) / 8.0
        mixed = np.where(obtuse.any(axis=1), np.where(obtuse[:, k], area / 2, area / 4), vor)
        np.add.at(amix, i, mixed)
        np.add.at(angle_sum, i, ang[k])
        # cot weights of edge (i, j) from the angle at l, and of edge (i, l) from the angle at j
        np.add.at(lap, i, cot[(k + 2) % 3][:, None] * (P[k] - P[(k + 1) % 3])
                  + cot[(k + 1) % 3][:, None] * (P[k] - P[(k + 2) % 3]))
        del j, l
    amix = np.where(amix > 0, amix, np.nan)
    K = (2 * np.pi - angle_sum) / amix
    Hn = lap / (4 * amix[:, None])
    H = np.einsum("ij,ij->i", Hn, vertex_normals(p, t))
    bnd = boundary_vertices(t, n)
    K[bnd] = np.nan
    H[bnd] = np.nan
    return K, H


def curvature_stats(values, weights=None, mask=None) -> dict:
    """Summary of a per-vertex curvature field: area-weighted mean, median, 5/95 % points,
    min/max and the area fraction of negative values (NaN entries ignored)."""
    v = np.asarray(values, dtype=float)
    w = np.ones_like(v) if weights is None else np.asarray(weights, dtype=float)
    ok = np.isfinite(v) & (w > 0)
    if mask is not None:
        ok &= mask
    if not np.any(ok):
        return {"count": 0}
    v, w = v[ok], w[ok]
    return {"count": int(ok.sum()), "mean": float(np.average(v, weights=w)),
            "median": float(np.median(v)), "p05": float(np.percentile(v, 5)),
            "p95": float(np.percentile(v, 95)), "min": float(v.min()), "max": float(v.max()),
            "negative_fraction": float(w[v < 0].sum() / w.sum())}


# ---------------------------------------------------------------- mid-surface of a sheet

def locate_in_tets(points_ref, tetra, query, k: int = 24):
    """Tetrahedron containing each query point and its barycentric coordinates.

    Returns (cell (Q,), bary (Q, 4), inside (Q,) bool). Points outside the mesh get the
    candidate cell with the least negative barycentric coordinate (clamped extrapolation)."""
    from scipy.spatial import cKDTree

    p = np.asarray(points_ref, dtype=float)
    tet = np.asarray(tetra, dtype=np.int64)
    q = np.asarray(query, dtype=float)
    k = min(k, len(tet))
    cent = p[tet].mean(axis=1)
    cand = cKDTree(cent).query(q, k=k)[1].reshape(len(q), k)
    v0 = p[tet[cand, 0]]                                    # (Q, k, 3)
    T = np.stack([p[tet[cand, j]] - v0 for j in (1, 2, 3)], axis=-1)  # (Q, k, 3, 3)
    det = np.linalg.det(T)
    good = np.abs(det) > 1e-300
    T[~good] = np.eye(3)
    lam = np.linalg.solve(T, (q[:, None, :] - v0)[..., None])[..., 0]
    bary = np.concatenate([1 - lam.sum(axis=-1, keepdims=True), lam], axis=-1)
    worst = np.where(good, bary.min(axis=-1), -np.inf)
    best = np.argmax(worst, axis=1)
    rows = np.arange(len(q))
    inside = worst[rows, best] >= -1e-9
    b = np.clip(bary[rows, best], 0.0, None)
    b /= b.sum(axis=1)[:, None]
    return cand[rows, best], b, inside


@dataclass(frozen=True)
class MidSurface:
    """Deformed mid-surface: ``points`` (M, 3) [mm] deformed, ``triangles`` (T, 3) with
    normals towards the top face, ``reference`` (M, 3) the as-made points (at z = z_mid),
    ``vertices`` the source mesh nodes of the footprint face, ``z_mid`` [mm], ``face``."""

    points: np.ndarray
    triangles: np.ndarray
    reference: np.ndarray
    vertices: np.ndarray
    z_mid: float
    face: str


def _plane_faces(p, tet, level, tol):
    f = np.concatenate([tet[:, [0, 1, 2]], tet[:, [0, 1, 3]], tet[:, [0, 2, 3]], tet[:, [1, 2, 3]]])
    on = np.all(np.abs(p[f, 2] - level) <= tol, axis=1)
    f = f[on]
    key = np.sort(f, axis=1)
    _, first, cnt = np.unique(key, axis=0, return_index=True, return_counts=True)
    f = f[first[cnt == 1]]
    a = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])[:, 2]
    f[a < 0] = f[a < 0][:, [0, 2, 1]]                      # counter-clockwise seen from +z
    return f, 0.5 * np.abs(a).sum()


def mid_surface(points_ref, displacement, tetra, *, z_mid=None, face: str = "auto") -> MidSurface:
    """Deformed mid-surface of a thin sheet meshed with tetrahedra (reference (x, y, z) with
    0 <= z <= thickness, docs/results.md).

    Topology: the boundary triangles of one flat face (z = min or z = max of the reference;
    ``face="auto"`` takes the one of larger area, i.e. the ungrooved face for one-sided
    grooves; double-sided grooves leave holes at the groove openings). Geometry: each of its
    vertices is moved to height ``z_mid`` of the as-made sheet and placed by interpolating
    the displacement in the tetrahedron that contains it (linear, as the P1 field). Default
    ``z_mid``: the highest level between the face and mid-thickness (fractions 0.5, 0.4 ...
    0.05 of the thickness from the chosen face) at which every vertex lies inside the
    material -- the middle of the continuous base layer under grooves deeper than half the
    thickness is found this way only approximately; pass z_mid for the exact base middle.
    ``z_mid="face"`` uses the face itself (an offset surface, half a thickness away)."""
    p = np.asarray(points_ref, dtype=float)
    u = np.asarray(displacement, dtype=float)[:, :3]
    tet = np.asarray(tetra, dtype=np.int64)
    tol = 1e-6 * float(np.ptp(p, axis=0).max()) + 1e-12
    zmin, zmax = float(p[:, 2].min()), float(p[:, 2].max())
    fb, ab = _plane_faces(p, tet, zmin, tol)
    ft, at = _plane_faces(p, tet, zmax, tol)
    if face == "auto":
        face = "bottom" if ab >= at else "top"
    if face not in ("bottom", "top"):
        raise ValueError(f"face must be 'auto', 'bottom' or 'top', got {face!r}")
    faces, level = (fb, zmin) if face == "bottom" else (ft, zmax)
    if len(faces) == 0:
        raise ValueError(f"no boundary triangles on the {face} face z = {level:g}")
    verts, tri = np.unique(faces, return_inverse=True)
    tri = tri.reshape(-1, 3)
    ref_face = p[verts]
    T = zmax - zmin
    if isinstance(z_mid, str) and z_mid == "face":
        return MidSurface(ref_face + u[verts], tri, ref_face, verts, level, face)
    sgn = 1.0 if face == "bottom" else -1.0
    levels = [z_mid] if z_mid is not None else [level + sgn * f * T for f in (0.5, 0.4, 0.3, 0.2, 0.1, 0.05)]
    for z in levels:
        q = ref_face.copy()
        q[:, 2] = z
        cell, bary, inside = locate_in_tets(p, tet, q)
        if np.all(inside) or z_mid is not None:
            disp = np.einsum("qk,qkc->qc", bary, u[tet[cell]])
            return MidSurface(q + disp, tri, q, verts, float(z), face)
    return MidSurface(ref_face + u[verts], tri, ref_face, verts, level, face)
