"""Groove-wall opening measure of the Fig. 2C case (validation.cases_strips.groove_openings)
on a synthetic 2D results folder: a section with one groove whose right wall is tilted by a
known displacement, so the signed top opening is known exactly."""
from types import SimpleNamespace

import meshio
import numpy as np
import pytest

from groovemorph.validation.cases_strips import groove_openings

H, D, W = 2.0, 1.0, 0.5      # thickness, groove depth, groove width [mm]; groove at 1.0 <= x <= 1.5


def _section():
    xs = np.round(np.arange(0.0, 2.5 + 1e-9, 0.25), 6)
    zs = np.round(np.arange(0.0, H + 1e-9, 0.25), 6)
    pts = [(x, z) for x in xs for z in zs if not (1.0 < x < 1.5 and z > H - D)]
    pts = np.array(pts)
    from scipy.spatial import Delaunay

    tri = Delaunay(pts).simplices
    return pts, tri


def _write(d, pts, tri, frames):
    d.mkdir()
    entries = []
    for n, (t, u) in enumerate(frames):
        name = f"fields_{n:05d}.vtu"
        p3 = np.column_stack([pts, np.zeros(len(pts))])
        meshio.write(d / name, meshio.Mesh(p3, [("triangle", tri)], point_data={"displacement": u}))
        entries.append(f'<DataSet timestep="{t!r}" part="0" file="{name}"/>')
    (d / "fields.pvd").write_text('<?xml version="1.0"?><VTKFile type="Collection"><Collection>'
                                  + "".join(entries) + "</Collection></VTKFile>")


@pytest.mark.parametrize("shift", [0.2, 0.6])
def test_signed_opening_of_a_tilted_wall(tmp_path, shift):
    pts, tri = _section()
    x, z = pts[:, 0], pts[:, 1]
    u = np.zeros((len(pts), 3))
    right = (x >= 1.5 - 1e-9) & (z >= H - D - 1e-9)
    u[right, 0] = -shift * (z[right] - (H - D)) / D   # tilt the right protrusion about its groove-bottom corner
    _write(tmp_path / "r", pts, tri, [(0.0, np.zeros_like(u)), (10.0, u)])
    design = SimpleNamespace(sheet=SimpleNamespace(thickness=H), grooves=[SimpleNamespace(width=W, depth=D)])
    out = groove_openings(tmp_path / "r", design)
    assert out["grooves"] == 1
    assert out["time_s"] == [0.0, 10.0]
    assert out["min_opening_mm"][0] == pytest.approx(W, abs=1e-12), "as made: the opening is the width"
    # top corners at x = 1.0 and 1.5 - shift, both at z = H; the wall-midpoint direction stays +x
    assert out["min_opening_mm"][1] == pytest.approx(W - shift, abs=1e-12), "signed: negative once walls cross"
