"""Disk swelling (Fig. 2A, Eq. 7) and region averages (Fig. 1E) on synthetic fields."""
import math

import numpy as np
import pytest

from groovemorph.analysis.regions import Box, nodal_measure, protrusion_tops, region_averages, strip_regions
from groovemorph.analysis.swelling import (diffusion_time, disk_radii, normalised_time, paper_disk_time_scales,
                                           radial_swelling_ratio)


def test_paper_time_scales():
    # Methods after Eq. 7: tau_pasta = 2000 s (H = 2 mm), tau_PDMS = 405 s (H = 0.9 mm), with the
    # Table S1 diffusivity D = 2e-9 m^2/s = 2e-3 mm^2/s of both presets; exact to 1e-12
    tau = paper_disk_time_scales()
    assert tau["pasta"] == pytest.approx(2000.0, rel=1e-12)
    assert tau["pdms"] == pytest.approx(405.0, rel=1e-12)
    assert diffusion_time(2.0, 2e-3) == pytest.approx(2000.0)
    assert normalised_time(1000.0, 2.0, 2e-3) == pytest.approx(0.5)
    assert np.allclose(normalised_time([0, 405, 810], 0.9, 2e-3), [0, 1, 2])
    with pytest.raises(ValueError):
        diffusion_time(0.0, 1.0)


def _disk(R0=9.47, H=2.0, nr=6, nt=24, nz=3):
    r, t, z = np.meshgrid(np.linspace(0, R0, nr), np.linspace(0, 2 * math.pi, nt, endpoint=False),
                          np.linspace(0, H, nz), indexing="ij")
    return np.column_stack([(r * np.cos(t)).ravel(), (r * np.sin(t)).ravel(), z.ravel()])


def test_uniformly_swollen_disk():
    # uniform swelling lambda = 1.3 about the centre plus a rigid translation: R/R0 = 1.3 (1e-12)
    p = _disk()
    u = 0.3 * p + [0.5, -0.2, 1.0]
    assert radial_swelling_ratio(p, u) == pytest.approx(1.3, rel=1e-12)
    R0, R = disk_radii(p, u)
    assert R0 == pytest.approx(9.47) and R == pytest.approx(1.3 * 9.47)


def test_rim_bulge_counts_like_a_top_view():
    # the rim bulges at mid-thickness (faster swelling at the edge): the top-view radius is the
    # largest one, R = R0 (1.1 + 0.05) at z = H/2 (exact)
    p = _disk()
    r = np.hypot(p[:, 0], p[:, 1])
    bulge = 0.1 + 0.05 * np.sin(math.pi * p[:, 2] / 2.0) * (r / r.max()) ** 4
    u = np.column_stack([p[:, 0] * bulge, p[:, 1] * bulge, np.zeros(len(p))])
    assert radial_swelling_ratio(p, u) == pytest.approx(1.15, rel=1e-12)


def test_quarter_disk_model():
    # a quarter model (x, y >= 0) with its centre at the origin: same ratio (1e-12)
    p = _disk()
    q = p[(p[:, 0] >= -1e-12) & (p[:, 1] >= -1e-12)]
    assert radial_swelling_ratio(q, 0.25 * q) == pytest.approx(1.25, rel=1e-12)


def grooved_section(L=12.0, T=2.0, w=1.0, g=1.0, d=1.0, h=0.25):
    """Triangulated 2D section (x, z, 0) of a strip with cuboid top grooves of width w, gap g,
    depth d: a structured grid of spacing h with the groove cells removed; grooves where
    x mod (w + g) > g, i.e. at (1, 2), (3, 4), ..., (11, 12) for the defaults."""
    nx, nz = int(round(L / h)), int(round(T / h))
    X, Z = np.meshgrid(np.linspace(0, L, nx + 1), np.linspace(0, T, nz + 1), indexing="ij")
    pts = np.column_stack([X.ravel(), Z.ravel(), np.zeros(X.size)])
    nid = lambda i, k: i * (nz + 1) + k  # noqa: E731
    tri = []
    for i in range(nx):
        for k in range(nz):
            xc, zc = (i + 0.5) * h, (k + 0.5) * h
            in_groove = zc > T - d and (xc % (w + g)) > g
            if not in_groove:
                a, b, c, e = nid(i, k), nid(i + 1, k), nid(i + 1, k + 1), nid(i, k + 1)
                tri += [[a, b, c], [a, c, e]]
    tri = np.array(tri)
    used = np.unique(tri)
    remap = -np.ones(len(pts), dtype=int)
    remap[used] = np.arange(len(used))
    return pts[used], remap[tri]


def test_protrusion_tops_and_nodal_measure():
    # grooves at x in (1,2), (3,4), ... (11,12): tops [0,1], [2,3], ..., [10,11]; the section area
    # is L T - 6 w d = 24 - 6 = 18 mm^2 (exact)
    pts, tri = grooved_section()
    tops = protrusion_tops(pts, tri)
    assert tops == [(0.0, 1.0), (2.0, 3.0), (4.0, 5.0), (6.0, 7.0), (8.0, 9.0), (10.0, 11.0)]
    assert nodal_measure(pts, tri).sum() == pytest.approx(12 * 2 - 6 * 1 * 1, rel=1e-12)


def test_region_averages_of_linear_fields():
    # phi = 0.5 + 0.1 z: top surface average 0.7, bottom 0.5 (exact); the protrusion centre
    # (middle protrusion nearest x = 6: [6, 7], centre x = 6.5, z = T - d/2 = 1.5): 0.65 (1e-12,
    # symmetric box on a symmetric grid)
    pts, tri = grooved_section()
    phi = 0.5 + 0.1 * pts[:, 1]
    regions = strip_regions(pts, tri, groove_depth=1.0)
    assert regions["protrusion_centre"] == Box(xmin=6.25, xmax=6.75, zmin=1.25, zmax=1.75)
    avg = region_averages(pts, phi, regions, cells=tri)
    assert avg["top"] == pytest.approx(0.7, rel=1e-12)
    assert avg["bottom"] == pytest.approx(0.5, rel=1e-12)
    assert avg["protrusion_centre"] == pytest.approx(0.65, rel=1e-12)
    # a callable region and an empty region
    avg = region_averages(pts, phi, {"left_half": lambda xyz: xyz[:, 0] <= 6.0})
    assert 0.5 < avg["left_half"] < 0.7
    with pytest.raises(ValueError, match="nowhere: no vertex"):
        region_averages(pts, phi, {"nowhere": Box(xmin=100.0)})


def test_a_half_model_takes_the_whole_strip_s_middle_protrusion():
    # reference: the Movie S2 geometry -- 9 protrusions 1.5 mm wide between 8 grooves, the middle
    # one at x = 12 .. 13.5 mm, cut in two by the half model's symmetry plane x = 12.75 mm: the
    # box is centred on it, half-width a quarter of the protrusion (0.375 mm), at the grooves'
    # mid-depth (z = 2 - 0.5 mm, half-height 0.25 mm), for the whole strip and the half model alike
    # (until 0.8.3 the half model took the protrusion in the middle of its own half, x ~ 6.4 mm)
    import dataclasses

    from groovemorph.design import Symmetry, load_design
    from groovemorph.mesh import mesh_2d, to_meshio

    d = load_design("movie_s2_strip")
    for half in (False, True):
        m = to_meshio(mesh_2d(dataclasses.replace(d, symmetry=Symmetry(x=half)), size=0.5, min_size=0.5))
        cells = m.cells_dict["triangle6"][:, :3] if "triangle6" in m.cells_dict else m.cells_dict["triangle"]
        regions = strip_regions(m.points[:, :2], cells, groove_depth=1.0, symmetry_x=12.75 if half else None)
        box = regions["protrusion_centre"]
        assert (box.xmin, box.xmax) == pytest.approx((12.375, 13.125), abs=1e-9)
        assert (box.zmin, box.zmax) == pytest.approx((1.25, 1.75), abs=1e-9)
