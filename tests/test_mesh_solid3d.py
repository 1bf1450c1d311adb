"""3D meshes of grooved solids: exact volume (sheet minus grooves, tilted walls, all outline
kinds), boundary names covering the whole surface, symmetry planes, groove refinement."""
import math

import numpy as np
import ngsolve as ng
import pytest

from groovemorph.design import (AnnulusSector, Design, GrooveGroup, Polygon, Rectangle, Sheet,
                                Symmetry, analytic_volume, validate)
from groovemorph.materials import preset
from groovemorph.mesh import boundary_measures, dof_count, mesh_3d, mesh_volume

L, W, T = 25.5, 5.0, 2.0
ONE = ng.CoefficientFunction(1.0)


def movie_s2(tilt=0.0, **sym):
    return Design(material=preset("pdms"), sheet=Sheet(Rectangle(L, W), T),
                  grooves=(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, wall_tilt=tilt),),
                  symmetry=Symmetry(**sym), name="movie_s2_strip")


def surface_total(mesh):
    return ng.Integrate(ONE, mesh, ng.BND)


def test_movie_s2_strip_default_mesh():
    d = movie_s2()
    mesh = mesh_3d(d)
    print(f"Movie S2 strip 3D default: {mesh.ne} tets, {mesh.nv} vertices, {dof_count(mesh)} P2/P1/P1 DOFs")
    # volume: 25.5*5*2 - 8 grooves * 1.5*1*5 = 195 mm^3 (by hand and by the design helper)
    assert mesh_volume(mesh) == pytest.approx(195.0, rel=1e-9)
    assert mesh_volume(mesh) == pytest.approx(analytic_volume(d), rel=1e-9)
    # the whole surface is "exposed": top 67.5 + groove bottoms 60 + bottom 127.5
    # + sides 2*39 + ends 2*10 + walls 16*5 = 433 mm^2
    assert set(mesh.GetBoundaries()) == {"exposed"}
    assert surface_total(mesh) == pytest.approx(433.0, rel=1e-9)
    assert boundary_measures(mesh)["exposed"] == pytest.approx(433.0, rel=1e-9)
    assert set(mesh.GetMaterials()) == {"sheet"}


def test_tilted_walls_volume():
    tilt = math.radians(20)
    d = movie_s2(tilt=tilt)
    mesh = mesh_3d(d, size=1.0, groove_size=0.5)
    b = 1.5 - 2 * 1.0 * math.tan(tilt)  # frustum bottom width (Fig. 2C)
    hand = L * W * T - 8 * W * (1.5 + b) / 2 * 1.0
    assert mesh_volume(mesh) == pytest.approx(hand, rel=1e-9)
    assert mesh_volume(mesh) == pytest.approx(analytic_volume(d), rel=1e-9)


@pytest.mark.parametrize("quarter", [False, True])
def test_symmetry_planes(quarter):
    d = movie_s2(x=True, y=quarter)
    mesh = mesh_3d(d, size=1.0, groove_size=0.5)
    areas = boundary_measures(mesh)
    assert set(areas) == ({"exposed", "symmetry_x", "symmetry_y"} if quarter else {"exposed", "symmetry_x"})
    # x = L/2 cuts the wall between grooves 4 and 5: full rectangle W' x T
    assert areas["symmetry_x"] == pytest.approx((W / 2 if quarter else W) * T, rel=1e-9)
    if quarter:  # y = W/2 cuts the section: (L T - 8 w d) / 2
        assert areas["symmetry_y"] == pytest.approx((L * T - 8 * 1.5) / 2, rel=1e-9)
    assert sum(areas.values()) == pytest.approx(surface_total(mesh), rel=1e-12)
    assert mesh_volume(mesh) == pytest.approx(195.0 / (4 if quarter else 2), rel=1e-9)


def test_cut_annulus_sector_with_tilted_radial_grooves():
    sector = AnnulusSector(6.0, 12.0, math.radians(90), outer_circle=((0.0, 11.5), (7.0, 6.0), (-7.0, 6.0)))
    d = Design(material=preset("pdms"), sheet=Sheet(sector, 1.0),
               grooves=(GrooveGroup("radial", "top", 0.8, 0.4, gap=1.2, wall_tilt=math.radians(10)),),
               name="sector")
    assert validate(d) == []
    mesh = mesh_3d(d, size=1.0, groove_size=0.5, order=2)  # curved arcs: order 2
    # reference: the design helper's exact volume (true arcs, adaptive quadrature)
    assert mesh_volume(mesh) == pytest.approx(analytic_volume(d), rel=1e-6)
    assert set(mesh.GetBoundaries()) == {"exposed"}


def test_polygon_double_sided_inclined():
    pts = ((0.0, 0.0), (14.0, 0.0), (16.0, 6.0), (7.0, 10.0), (-1.0, 6.0))
    d = Design(material=preset("pasta"), sheet=Sheet(Polygon(pts), 2.0),
               grooves=(GrooveGroup("parallel", "top", 0.8, 0.8, gap=1.6, angle=math.radians(30)),
                        GrooveGroup("parallel", "bottom", 0.8, 0.8, gap=1.6, angle=math.radians(120),
                                    wall_tilt=math.radians(5))),
               name="polygon")
    assert validate(d) == []
    mesh = mesh_3d(d, size=1.0, groove_size=0.4)
    assert mesh_volume(mesh) == pytest.approx(analytic_volume(d), rel=1e-6)
    assert set(mesh.GetBoundaries()) == {"exposed"}


def _boundary_edge_lengths(mesh, select):
    pts = np.array([v.point for v in mesh.vertices])
    out = []
    for el in mesh.Elements(ng.BND):
        p = pts[[v.nr for v in el.vertices]]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        n /= np.linalg.norm(n)
        if select(p.mean(axis=0), n):
            out += [np.linalg.norm(p[i] - p[(i + 1) % 3]) for i in range(3)]
    return np.array(out)


def test_refined_in_and_around_grooves():
    mesh = mesh_3d(movie_s2(), size=1.0, groove_size=0.25)
    walls = _boundary_edge_lengths(mesh, lambda c, n: abs(n[0]) > 0.99 and 0.1 < c[0] < L - 0.1)
    bottom = _boundary_edge_lengths(mesh, lambda c, n: abs(n[2]) > 0.99 and c[2] < 1e-9)
    # groove walls carry groove_size (0.25); the bottom face, far from the grooves, is coarser
    assert np.median(walls) <= 1.3 * 0.25
    assert np.median(walls) < 0.6 * np.median(bottom)


def test_prism_layers_split_to_tets():
    d = movie_s2()
    mesh = mesh_3d(d, size=1.0, groove_size=0.5, min_size=0.1)
    assert {str(e.type) for e in mesh.Elements(ng.VOL)} == {"ET.TET"}
    assert set(mesh.GetBoundaries()) == {"exposed"}  # the layer/bulk interface is dropped
    assert mesh_volume(mesh) == pytest.approx(195.0, rel=1e-9)
    assert surface_total(mesh) == pytest.approx(433.0, rel=1e-9)
    # outward normals after the rebuild: int x n_x dS = V (divergence theorem)
    n = ng.specialcf.normal(3)
    assert ng.Integrate(ng.x * n[0], mesh, ng.BND) == pytest.approx(195.0, rel=1e-9)
    assert ng.Integrate(ng.z * n[2], mesh, ng.BND) == pytest.approx(195.0, rel=1e-9)
