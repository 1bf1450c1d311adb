"""Structured tetrahedral meshes for tests (6 Kuhn tetrahedra per hexahedral cell)."""
import numpy as np

PERMS = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]


def grid_tets(nx, ny, nz):
    """Index grid (i, j, k) of (nx+1)(ny+1)(nz+1) nodes and its Kuhn tetrahedra."""
    nid = lambda i, j, k: (i * (ny + 1) + j) * (nz + 1) + k  # noqa: E731
    tets = []
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                for perm in PERMS:
                    c = [0, 0, 0]
                    tet = [nid(i, j, k)]
                    for a in perm:
                        c[a] += 1
                        tet.append(nid(i + c[0], j + c[1], k + c[2]))
                    tets.append(tet)
    ijk = np.stack(np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), np.arange(nz + 1), indexing="ij"), -1)
    return ijk.reshape(-1, 3), np.array(tets)


def box_tets(L, W, T, nx, ny, nz):
    """Points and Kuhn tetrahedra of the box [0,L]x[0,W]x[0,T]."""
    ijk, tets = grid_tets(nx, ny, nz)
    return ijk * np.array([L / nx, W / ny, T / nz]), tets
