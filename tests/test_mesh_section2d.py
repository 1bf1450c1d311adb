"""2D plane-strain section meshes: exact area, complete boundary names, outward normals,
grading down to min_size at every exposed edge, corner quality, clear errors."""
import math

import numpy as np
import ngsolve as ng
import pytest

from groovemorph.design import (AnnulusSector, Design, GrooveGroup, MeshSettings, Rectangle, Region, Sheet,
                                Symmetry, analytic_volume)
from groovemorph.errors import DesignError
from groovemorph.materials import preset
from groovemorph.mesh import dof_count, layer_heights, mesh_2d, section_area

L, W, T = 25.5, 5.0, 2.0


def strip(*groups, half=False, name="strip", corner_radius=0.0, corner_segments=None):
    """(sharp groove corners unless asked: the hand-computed areas below are for sharp ones)"""
    return Design(material=preset("pdms"), sheet=Sheet(Rectangle(L, W), T), grooves=tuple(groups),
                  symmetry=Symmetry(x=half), name=name,
                  mesh=MeshSettings(corner_radius=corner_radius, corner_segments=corner_segments))


def movie_s2(half=False, tilt=0.0, corner_radius=0.0, corner_segments=None):
    return strip(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, wall_tilt=tilt), half=half,
                 corner_radius=corner_radius, corner_segments=corner_segments)


@pytest.mark.parametrize("tilt_deg, segments", [(0.0, None), (15.0, None), (0.0, 3), (15.0, 12)])
@pytest.mark.parametrize("half", [False, True])
def test_rounded_corners_add_the_fillet_area(tilt_deg, segments, half):
    """Reference: the sharp section's exact area plus, per groove-bottom corner of interior
    angle theta (90 + tilt deg), the area between the corner and the polyline arc of radius r
    with s segments per 90 deg (mesh.corner_segments, default 6): n = ceil(s sweep / 90 deg)
    segments, r t - n r^2 sin(sweep / n) / 2 with t = r / tan(theta / 2), sweep = 180 deg - theta.
    Tolerance 1e-9 (the polyline is meshed exactly)."""
    r = 0.1
    sharp = movie_s2(half=half, tilt=math.radians(tilt_deg))
    rounded = movie_s2(half=half, tilt=math.radians(tilt_deg), corner_radius=r, corner_segments=segments)
    theta = math.radians(90 + tilt_deg)
    sweep = math.pi - theta
    n = max(2, math.ceil(sweep / (math.pi / 2) * (segments or 6) - 1e-9))
    one = r * r / math.tan(theta / 2) - n * r * r * math.sin(sweep / n) / 2
    corners = 16 if not half else 8
    assert section_area(rounded) == pytest.approx(section_area(sharp) + corners * one, rel=1e-12)
    mesh = mesh_2d(rounded, size=0.5, min_size=1 / 64)
    assert ng.Integrate(ng.CoefficientFunction(1.0), mesh) == pytest.approx(section_area(rounded), rel=1e-9)
    # each corner's polyline: n segments, so n - 1 vertices strictly inside its arc
    centre = (1.5 + r, 1.0 + r) if tilt_deg == 0 else None
    if centre is not None:
        pts = np.array([v.point for v in mesh.vertices])
        on_arc = np.abs(np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) - r) < 1e-9
        inside = on_arc & (pts[:, 0] < centre[0] - 1e-9) & (pts[:, 1] < centre[1] - 1e-9)
        assert int(inside.sum()) == n - 1


def bnd_length(mesh, name=None):
    kw = {} if name is None else {"definedon": mesh.Boundaries(name)}
    return ng.Integrate(ng.CoefficientFunction(1.0), mesh, ng.BND, **kw)


def exposed_heights(mesh):
    """Height normal to the exposed edge of every triangle that has one [mm]."""
    pts = np.array([v.point for v in mesh.vertices])
    seg = {frozenset(v.nr for v in el.vertices) for el in mesh.Elements(ng.BND) if el.mat == "exposed"}
    out = []
    for el in mesh.Elements(ng.VOL):
        vs = [v.nr for v in el.vertices]
        p = pts[vs]
        area2 = abs((p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[1, 1] - p[0, 1]) * (p[2, 0] - p[0, 0]))
        for i in range(3):
            a, b = vs[i], vs[(i + 1) % 3]
            if frozenset((a, b)) in seg:
                out.append(area2 / np.linalg.norm(pts[a] - pts[b]))
    return np.array(out)


def angles(mesh):
    pts = np.array([v.point for v in mesh.vertices])
    tri = np.array([[v.nr for v in el.vertices] for el in mesh.Elements(ng.VOL)])
    p = pts[tri]
    out = []
    for i in range(3):
        u, v = p[:, (i + 1) % 3] - p[:, i], p[:, (i + 2) % 3] - p[:, i]
        c = np.einsum("ij,ij->i", u, v) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
        out.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.array(out).T


@pytest.mark.parametrize("tilt_deg", [0.0, 15.0])
def test_area_equals_analytic_and_boundaries_cover_outline(tilt_deg):
    d = movie_s2(tilt=math.radians(tilt_deg))
    mesh = mesh_2d(d, size=0.5, min_size=1 / 64)
    area = ng.Integrate(ng.CoefficientFunction(1.0), mesh)
    # reference 1: the design helper's exact 3D volume / width; reference 2: by hand,
    # L*T minus 8 trapezoids (w + b)/2 * d, b = w - 2 d tan(tilt)
    b = 1.5 - 2 * math.tan(math.radians(tilt_deg))
    hand = L * T - 8 * (1.5 + b) / 2 * 1.0
    assert area == pytest.approx(analytic_volume(d) / W, rel=1e-9)
    assert area == pytest.approx(hand, rel=1e-9)
    assert section_area(d) == pytest.approx(hand, rel=1e-12)
    # every boundary edge is named "exposed": perimeter 2L + 2T + 8 (bottom - opening + 2 walls)
    assert set(mesh.GetBoundaries()) == {"exposed"}
    wall = 1.0 / math.cos(math.radians(tilt_deg))
    perimeter = 2 * L + 2 * T + 8 * (b - 1.5 + 2 * wall)
    assert bnd_length(mesh) == pytest.approx(perimeter, rel=1e-9)
    assert bnd_length(mesh, "exposed") == pytest.approx(perimeter, rel=1e-9)


@pytest.mark.parametrize("quads", [False, True])
def test_outward_normals_divergence_theorem(quads):
    # int_boundary x n_x ds = area (divergence theorem): normals point outward everywhere
    mesh = mesh_2d(movie_s2(half=True), size=0.5, min_size=1 / 32, quads=quads)
    n = ng.specialcf.normal(2)
    area = ng.Integrate(ng.CoefficientFunction(1.0), mesh)
    assert ng.Integrate(ng.x * n[0], mesh, ng.BND) == pytest.approx(area, rel=1e-9)
    assert ng.Integrate(ng.y * n[1], mesh, ng.BND) == pytest.approx(area, rel=1e-9)


def test_half_model_has_symmetry_edge_of_full_thickness():
    d = movie_s2(half=True)
    mesh = mesh_2d(d, size=0.5, min_size=1 / 64)
    assert set(mesh.GetBoundaries()) == {"exposed", "symmetry_x"}
    # x = L/2 = 12.75 lies in the middle of a wall: the cut is the full thickness T
    assert bnd_length(mesh, "symmetry_x") == pytest.approx(T, rel=1e-9)
    assert bnd_length(mesh) == pytest.approx(bnd_length(mesh, "exposed") + T, rel=1e-12)
    assert ng.Integrate(ng.CoefficientFunction(1.0), mesh) == pytest.approx((L * T - 8 * 1.5) / 2, rel=1e-9)
    pts = np.array([v.point for v in mesh.vertices])
    assert pts[:, 0].max() == pytest.approx(L / 2, abs=1e-12)


@pytest.mark.parametrize("min_size", [1 / 64, 1 / 256])
def test_graded_toward_every_exposed_edge(min_size):
    mesh = mesh_2d(movie_s2(), size=0.25, min_size=min_size)
    h = exposed_heights(mesh)
    # every triangle on an exposed edge is at most min_size high (layer 0), nowhere coarser
    assert len(h) > 0
    assert h.max() <= min_size * (1 + 1e-6), h.max()
    # layers grow geometrically (1.35) toward the bulk: far fewer DOFs than uniform min_size
    assert dof_count(mesh) < 60000
    # corners stay well shaped: no angle beyond 140 deg (mitred layer corners give <= 135)
    a = angles(mesh)
    assert a.max() < 140.0


def test_uniform_when_min_size_not_below_size():
    mesh = mesh_2d(movie_s2(), size=0.5, min_size=0.5)
    h = exposed_heights(mesh)
    assert h.min() > 0.2  # no thin layers: isotropic triangles of ~0.5 mm
    assert layer_heights(0.5, 0.5) == []


def test_layer_heights_are_geometric():
    hs = layer_heights(1 / 128, 0.25, 1.35)
    assert hs[0] == 1 / 128
    assert all(b / a == pytest.approx(1.35) for a, b in zip(hs, hs[1:]))
    assert hs[-1] < 0.25 <= hs[-1] * 1.35
    capped = layer_heights(1 / 128, 0.25, 1.35, max_total=0.2)
    assert sum(capped) <= 0.2 < sum(capped) + capped[-1] * 1.35


def test_double_sided_and_quads():
    d = strip(GrooveGroup("parallel", "top", 1.5, 0.6, gap=1.5),
              GrooveGroup("parallel", "bottom", 1.0, 0.5, gap=2.0, wall_tilt=math.radians(10)))
    tri = mesh_2d(d, size=0.5, min_size=1 / 32)
    quad = mesh_2d(d, size=0.5, min_size=1 / 32, quads=True)
    ref = analytic_volume(d) / W  # exact reference of the design helper
    for m in (tri, quad):
        assert ng.Integrate(ng.CoefficientFunction(1.0), m) == pytest.approx(ref, rel=1e-9)
    assert {str(e.type) for e in tri.Elements(ng.VOL)} == {"ET.TRIG"}
    assert "ET.QUAD" in {str(e.type) for e in quad.Elements(ng.VOL)}


def test_region_limited_in_x_is_a_clipped_notch():
    d = strip(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, region=Region(xmin=5.0, xmax=2.0e1)))
    mesh = mesh_2d(d, size=0.5, min_size=1 / 32)
    assert ng.Integrate(ng.CoefficientFunction(1.0), mesh) == pytest.approx(analytic_volume(d) / W, rel=1e-9)


def test_section_needs_beta_90_and_a_rectangle():
    inclined = strip(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, angle=math.radians(60)))
    with pytest.raises(DesignError, match="90 deg"):
        mesh_2d(inclined)
    sector = Design(material=preset("pdms"), sheet=Sheet(AnnulusSector(5, 10, 1.0), 1.0))
    with pytest.raises(DesignError, match="rectangle"):
        mesh_2d(sector)
    partial = strip(GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, region=Region(ymin=1.0)))
    with pytest.raises(DesignError, match="full width"):
        mesh_2d(partial)


@pytest.mark.parametrize("key, mesh", [("corner_radius", MeshSettings(corner_radius=0.1)),
                                       ("corner_segments", MeshSettings(corner_segments=12))])
def test_rounded_corner_settings_are_refused_in_3d(key, mesh):
    """3D meshes keep sharp corners: an explicit radius or segment count is an error there, not
    silently ignored."""
    import dataclasses

    from groovemorph.solve.simulate import SolverSettings, build_mesh

    from groovemorph.mesh import mesh_3d

    design = dataclasses.replace(movie_s2(), mesh=mesh)
    with pytest.raises(DesignError, match=f"mesh.{key}: rounded groove corners are built in 2D sections only"):
        build_mesh(design, SolverSettings(dim=3))
    with pytest.raises(DesignError, match=f"mesh.{key}: rounded groove corners are built in 2D sections only"):
        mesh_3d(design)   # `groovemorph mesh --dim 3` meshed it with sharp corners without a word


def test_rounded_corner_centres_and_the_fold_hint():
    """Reference: the Movie S2 grooves (w = g = 1.5 mm, depth 1 mm from the top of the 2 mm
    sheet, the first groove from x = 1.5 to 3 mm) put the r = 0.1 mm arcs' centres at
    (x0 + r, 1 + r) and (x0 + 1.5 - r, 1 + r): 16 corners, 8 in the half model. A failure on
    such an arc gets the hint, one on the smooth face or with sharp corners none."""
    from groovemorph.mesh.section2d import corner_fold_hint, rounded_corner_centres

    r = 0.1
    full, half = movie_s2(corner_radius=r), movie_s2(half=True, corner_radius=r)
    centres = rounded_corner_centres(full)
    assert len(centres) == 16 and len(rounded_corner_centres(half)) == 8
    assert min(centres) == pytest.approx((1.5 + r, 1.0 + r), abs=1e-12)
    assert (3.0 - r, 1.0 + r) == pytest.approx(sorted(centres)[1], abs=1e-12)
    on_arc = (1.6 - r * math.cos(math.radians(37.5)), 1.1 - r * math.sin(math.radians(37.5)))
    hint = corner_fold_hint(half, on_arc)
    assert hint is not None and "rounded groove corner (radius 0.1 mm, 6 segments per 90 deg)" in hint
    # at the default 6 segments the hint does not offer the default as the cure (it is what ran)
    assert "finer boundary layers at the faces (a smaller min_size: --min-size, or [run] min_size in a sweep)" in hint
    assert "the default 6 ran" not in hint
    # the fold is a possibility, not a finding: an early failure of a stiff material lies there too
    assert "if the groove was closing there" in hint
    finer = corner_fold_hint(movie_s2(half=True, corner_radius=r, corner_segments=12), on_arc)
    assert "fewer mesh.corner_segments (the default 6 ran through there on the default mesh)" in finer
    assert corner_fold_hint(half, (6.0, 0.0)) is None                 # the smooth bottom face
    assert corner_fold_hint(movie_s2(half=True), on_arc) is None      # sharp corners
    assert corner_fold_hint(half, None) is None
