"""Curvature maps (Fig. 6) on surfaces of known curvature: sphere (K = 1/R^2, H = 1/R),
cylinder (K = 0, H = 1/2R), saddle z = (x^2 - y^2)/2R (K = -1/R^2 at the origin), plane;
and the mid-surface of a bent tetrahedral sheet."""
import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from _meshes import box_tets
from groovemorph.analysis.surface import (boundary_vertices, curvature_stats, meyer_curvatures, mid_surface,
                                          surface_curvatures, vertex_areas)

R = 5.0


def fibonacci_sphere(n):
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = math.pi * (1 + 5 ** 0.5) * k
    r = np.sqrt(1 - z * z)
    return R * np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def hull_mesh(pts):
    tri = ConvexHull(pts).simplices.copy()
    c = pts[tri].mean(axis=1)
    n = np.cross(pts[tri[:, 1]] - pts[tri[:, 0]], pts[tri[:, 2]] - pts[tri[:, 0]])
    flip = (n * c).sum(axis=1) < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]           # outward normals
    return tri


def grid(nx, ny, jitter, seed):
    """Jittered structured triangulation of [-1, 1]^2 (boundary nodes kept on the boundary),
    counter-clockwise triangles, no slivers."""
    rng = np.random.default_rng(seed)
    X, Y = np.meshgrid(np.linspace(-1, 1, nx), np.linspace(-1, 1, ny), indexing="ij")
    xy = np.column_stack([X.ravel(), Y.ravel()])
    inner = (np.abs(xy[:, 0]) < 1) & (np.abs(xy[:, 1]) < 1)
    xy[inner] += rng.uniform(-jitter, jitter, (inner.sum(), 2)) * 2 / (nx - 1)
    nid = lambda i, j: i * ny + j  # noqa: E731
    tri = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)
            tri += [[a, b, c], [a, c, d]] if (i + j) % 2 else [[a, b, d], [b, c, d]]
    return xy, np.array(tri)


@pytest.mark.parametrize("n, tol_k", [(100, 0.03), (300, 0.01)])
def test_sphere(n, tol_k):
    # Reference K = 1/R^2, H = +1/R (outward normals). Coarse meshes: 100 vertices (edge ~0.35 R)
    # K within 3 %, H within 1.5 %; 300 vertices: 1 % / 0.5 %. Every vertex.
    pts = fibonacci_sphere(n)
    c = surface_curvatures(pts, hull_mesh(pts))
    assert np.max(np.abs(c.K * R * R - 1)) < tol_k
    assert np.max(np.abs(c.H * R - 1)) < tol_k / 2
    assert np.allclose(c.k1, 1 / R, rtol=tol_k) and np.allclose(c.k2, 1 / R, rtol=tol_k)


def test_irregular_sphere_and_why_not_meyer():
    # random points on a sphere (irregular triangles): the local fit stays within 6 % (K) and
    # 3 % (H) everywhere; Meyer's angle deficit / cotangent operators err by > 50 % at some
    # vertices of the same mesh -- the reason "fit" is the default.
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(300, 3))
    pts = R * pts / np.linalg.norm(pts, axis=1)[:, None]
    tri = hull_mesh(pts)
    c = surface_curvatures(pts, tri)
    assert np.max(np.abs(c.K * R * R - 1)) < 0.06
    assert np.max(np.abs(c.H * R - 1)) < 0.03
    Km, Hm = meyer_curvatures(pts, tri)
    assert np.max(np.abs(Km * R * R - 1)) > 0.5


def test_cylinder_strip_mostly_boundary():
    # a narrow strip of a cylinder (radius R, 13 x 4 nodes: half the vertices on the boundary),
    # as a sheet's mid-surface: K = 0 within 0.05 / R^2, H = 1/(2R) within 5 % at every vertex
    # (boundary included, where Meyer's operators are undefined)
    xy, tri = grid(13, 4, 0.25, seed=3)
    th, yy = xy[:, 0] * 0.6, xy[:, 1] * 1.5
    pts = np.column_stack([R * np.sin(th), yy, R * np.cos(th)])   # normals outwards (+z at th = 0)
    c = surface_curvatures(pts, tri)
    assert np.max(np.abs(c.K)) * R * R < 0.05
    assert np.max(np.abs(c.H * 2 * R - 1)) < 0.05
    assert boundary_vertices(tri, len(pts)).sum() == 30
    Km, _ = meyer_curvatures(pts, tri)
    assert np.all(np.isnan(Km[boundary_vertices(tri, len(pts))]))


@pytest.mark.parametrize("n, tol0, tol_in, tol_bnd", [(11, 0.05, 0.15, 0.35), (21, 0.015, 0.10, 0.20)])
def test_saddle(n, tol0, tol_in, tol_bnd):
    # z = (x^2 - y^2) / 2R on a jittered n x n grid over [-R/2, R/2]^2. Exact graph formulas:
    # K = -1/(R^2 q^2), H = div(n)/2 = (x^2 - y^2) / (2 R^3 q^1.5), q = 1 + (x^2 + y^2)/R^2.
    # The 2-ring fit has an O((ring radius / R)^2) bias: origin K within 5 % on the coarse mesh
    # (edge R/10), 1.5 % on the finer one (edge R/20); interior / boundary maxima as
    # parametrised; K < 0 at every vertex (the Fig. 6 saddle claim); H within 0.05 / R.
    xy, tri = grid(n, n, 0.25, seed=4)
    xy = xy * R / 2
    x, y = xy[:, 0], xy[:, 1]
    pts = np.column_stack([x, y, (x * x - y * y) / (2 * R)])
    c = surface_curvatures(pts, tri)
    q = 1 + (x * x + y * y) / R ** 2
    K = -1 / (R * R * q * q)
    H = (x * x - y * y) / (2 * R ** 3 * q ** 1.5)
    bnd = boundary_vertices(tri, len(pts))
    i0 = int(np.argmin(x * x + y * y))
    assert c.K[i0] == pytest.approx(-1 / R ** 2, rel=tol0)
    assert np.max(np.abs(c.K[~bnd] / K[~bnd] - 1)) < tol_in
    assert np.max(np.abs(c.K[bnd] / K[bnd] - 1)) < tol_bnd
    assert np.all(c.K < 0)
    assert np.max(np.abs(c.H - H)) * R < 0.05


def test_plane_and_orientation():
    xy, tri = grid(9, 9, 0.3, seed=5)
    pts = np.column_stack([xy, np.zeros(len(xy))])
    c = surface_curvatures(pts, tri)
    assert np.max(np.abs(c.K)) < 1e-12 and np.max(np.abs(c.H)) < 1e-12
    # reversing the winding flips H (and the normals), not K
    sph = fibonacci_sphere(200)
    t = hull_mesh(sph)
    a, b = surface_curvatures(sph, t), surface_curvatures(sph, t[:, [0, 2, 1]])
    assert np.allclose(b.H, -a.H, rtol=1e-9) and np.allclose(b.K, a.K, rtol=1e-9)


def test_curvature_stats():
    v = np.array([-1.0, 1.0, 2.0, np.nan])
    w = np.array([1.0, 1.0, 2.0, 1.0])
    st = curvature_stats(v, w)
    assert st["count"] == 3 and st["mean"] == pytest.approx(1.0) and st["negative_fraction"] == pytest.approx(0.25)


def test_mid_surface_of_a_bent_sheet():
    # Sheet 20 x 6 x 1 mm bent about y so the top face is concave: bottom on radius Rb = 10,
    # level z at radius Rb - z. The mid-surface at z = 0.5 (a node layer: interpolation exact)
    # lies on radius 9.5: K = 0 within 5e-3 / r^2, H = -1/(2 r) within 3 % (normals towards the
    # top face, which is concave), area = 20 x 6 x 9.5/10 (rel 1e-3, chords).
    L, W, T, Rb = 20.0, 6.0, 1.0, 10.0
    pts, tets = box_tets(L, W, T, 20, 6, 2)
    phi = (pts[:, 0] - L / 2) / Rb
    rho = Rb - pts[:, 2]
    deformed = np.column_stack([L / 2 + rho * np.sin(phi), pts[:, 1], Rb - rho * np.cos(phi)])
    ms = mid_surface(pts, deformed - pts, tets, z_mid=0.5)
    assert ms.face == "bottom" and ms.z_mid == 0.5 and len(ms.points) == 21 * 7
    r = np.hypot(ms.points[:, 0] - L / 2, ms.points[:, 2] - Rb)
    assert np.allclose(r, 9.5, rtol=1e-12)
    c = surface_curvatures(ms.points, ms.triangles)
    assert np.max(np.abs(c.K)) * 9.5 ** 2 < 5e-3
    assert np.max(np.abs(c.H * 2 * 9.5 + 1)) < 0.03
    assert vertex_areas(ms.points, ms.triangles).sum() == pytest.approx(L * W * 9.5 / 10, rel=1e-3)
    # default z_mid: mid-thickness (all vertices inside the material)
    assert mid_surface(pts, deformed - pts, tets).z_mid == pytest.approx(0.5)
    # "face": the bottom face itself, radius 10
    face = mid_surface(pts, deformed - pts, tets, z_mid="face")
    assert np.allclose(np.hypot(face.points[:, 0] - L / 2, face.points[:, 2] - Rb), 10.0)


def test_mid_surface_interpolates_inside_tets():
    # a linear displacement field is interpolated exactly at any level (P1), 1e-12
    pts, tets = box_tets(4.0, 2.0, 1.0, 4, 2, 1)
    A = np.array([[0.01, 0.02, 0.0], [0.0, -0.03, 0.01], [0.02, 0.0, 0.05]])
    u = pts @ A.T + [0.1, 0.2, 0.3]
    ms = mid_surface(pts, u, tets, z_mid=0.37)
    assert np.allclose(ms.points, ms.reference + ms.reference @ A.T + [0.1, 0.2, 0.3], atol=1e-12)
