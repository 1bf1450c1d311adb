"""Groove layout and the analytic volume, against hand-computed values and an independent
integration path (exact chords + adaptive quadrature vs polygon moments)."""
import math

import pytest
import shapely

from groovemorph.design import (AnnulusSector, Design, GrooveGroup, Polygon, Rectangle, Region, Sheet,
                                load)
from groovemorph.design.integrate import chord_integral, polygon_weighted_area
from groovemorph.design.layout import (_bands, analytic_volume, footprint, footprints, groove_volume, grooves, layout,
                                       sheet_volume)
from groovemorph.design.shapes import outline_area, outline_polygon
from groovemorph.examples import example_path
from groovemorph.materials import preset

PDMS = preset("pdms")


def strip(groups, L=25.5, W=5.0, H=2.0):
    return Design(material=PDMS, sheet=Sheet(Rectangle(L, W), H), grooves=tuple(groups))


def chord_volume(design, gr):
    """Independent path for polygonal outlines: the chord integral used for curved ones."""
    t_lo = gr.t_start if gr.closed_start else -math.inf
    t_hi = gr.t_end if gr.closed_end else math.inf
    return chord_integral(design.sheet.outline, gr.region, gr.origin, gr.direction,
                          (-gr.width / 2, gr.width / 2), weight=gr.depth_at, t_range=(t_lo, t_hi),
                          kinks=(-gr.bottom_width / 2, gr.bottom_width / 2))


def test_movie_s2_layout_and_volume_by_hand():
    d = load(example_path("movie_s2_strip"))
    gs = grooves(d)
    # (25.5 - 1.5) / 3 = 8 grooves, centres at 1.5 + 0.75 + 3k, each across the full width
    assert [g.origin[0] for g in gs] == pytest.approx([2.25 + 3 * k for k in range(8)], abs=1e-12)
    assert all(g.direction == (0.0, 1.0) and g.normal == (1.0, 0.0) for g in gs)
    assert all((g.t_start, g.t_end) == pytest.approx((0.0, 5.0), abs=1e-12) for g in gs)
    # 25.5 * 5 * 2 - 8 * 1.5 * 1 * 5 = 195 mm^3 (tolerance 1e-12 relative)
    assert analytic_volume(d) == pytest.approx(195.0, rel=1e-12)
    assert sheet_volume(d) == pytest.approx(255.0, rel=1e-12)


def test_tilted_walls_trapezoid_by_hand():
    tilt = math.radians(10)
    d = strip([GrooveGroup("parallel", "top", 1.5, 1.0, gap=1.5, wall_tilt=tilt)])
    b = 1.5 - 2 * 1.0 * math.tan(tilt)
    # each groove: trapezoid (w + b)/2 * d over the 5 mm width
    assert analytic_volume(d) == pytest.approx(255.0 - 8 * 0.5 * (1.5 + b) * 1.0 * 5.0, rel=1e-12)
    g = grooves(d)[0]
    assert g.bottom_width == pytest.approx(b, rel=1e-15)
    flat = [c for corner in g.section() for c in corner]
    assert flat == pytest.approx([-0.75, 0.0, 0.75, 0.0, b / 2, 1.0, -b / 2, 1.0], rel=1e-15)
    assert (g.depth_at(0.0), g.depth_at(0.75), g.depth_at(2.0)) == (1.0, 0.0, 0.0)
    assert g.depth_at((0.75 + b / 2) / 2) == pytest.approx(0.5, rel=1e-12)   # halfway up the wall
    assert (g.face_z(2.0), grooves(strip([GrooveGroup("parallel", "bottom", 1.5, 1.0, gap=1.5)]))[0].face_z(2.0)) \
        == (2.0, 0.0)


def test_inclined_tilted_grooves_crossing_the_strip():
    # Fig. 3-like: 80 x 5 x 1.5 mm, beta = 30 deg, 4 grooves in the middle, each a full parallelogram:
    # trapezoid area (w + b)/2 * d swept over 5 / sin(beta) = 10 mm
    beta, tilt = math.radians(30), math.radians(10)
    d = strip([GrooveGroup("parallel", "top", 1.0, 0.75, gap=1.5, angle=beta, wall_tilt=tilt, count=4)],
              L=80.0, W=5.0, H=1.5)
    b = 1.0 - 2 * 0.75 * math.tan(tilt)
    assert analytic_volume(d) == pytest.approx(80 * 5 * 1.5 - 4 * 0.5 * (1.0 + b) * 0.75 * 10.0, rel=1e-12)


def test_clipped_inclined_grooves_match_chord_integration():
    # helix strip: 28 grooves at 60 deg, the end ones clipped by the short edges into triangles and
    # trapezoids; polygon moments vs exact chords with adaptive quadrature agree to 1e-10
    d = load(example_path("helix_strip"))
    gs = grooves(d)
    assert len(gs) == math.floor((80.4 * math.sin(math.radians(60)) + 5 * 0.5 - 1.5) / 2.5)   # = 28
    for g in (gs[0], gs[1], gs[-1]):
        assert groove_volume(d, g) == pytest.approx(chord_volume(d, g), rel=1e-10)
    tilted = Design(material=PDMS, sheet=d.sheet,
                    grooves=(GrooveGroup("parallel", "top", 1.0, 0.75, gap=1.5, angle=math.radians(60),
                                         wall_tilt=math.radians(15)),))
    for g in grooves(tilted)[:3]:
        assert groove_volume(tilted, g) == pytest.approx(chord_volume(tilted, g), rel=1e-10)


def test_polygon_and_region_clipping_match_chord_integration():
    for name in ("frangipani", "wing"):
        d = load(example_path(name))
        for g in grooves(d)[:4]:
            assert groove_volume(d, g) == pytest.approx(chord_volume(d, g), rel=1e-10), name


def test_radial_groove_on_annulus_closed_form():
    # one straight-walled groove along +y on the uncut sector r 12..36: strip |s| <= a (a = w/2) inside
    # the annulus: int_{-a}^{a} sqrt(R^2 - s^2) - sqrt(r^2 - s^2) ds, F(rho) = a sqrt(rho^2 - a^2) + rho^2 asin(a/rho)
    d = Design(material=PDMS, sheet=Sheet(AnnulusSector(12.0, 36.0, math.pi), 1.5),
               grooves=(GrooveGroup("radial", "top", 1.0, 0.75, angular_period=math.radians(20), count=1),))
    (g,) = grooves(d)
    assert g.direction == pytest.approx((0.0, 1.0), abs=1e-15)
    a = 0.5
    F = lambda rho: a * math.sqrt(rho * rho - a * a) + rho * rho * math.asin(a / rho)
    assert groove_volume(d, g) == pytest.approx(0.75 * (F(36.0) - F(12.0)), rel=1e-11)
    assert analytic_volume(d) == pytest.approx(0.5 * math.pi * (36 ** 2 - 12 ** 2) * 1.5 - 0.75 * (F(36) - F(12)),
                                               rel=1e-12)


def test_radial_grooves_from_a_far_centre_integrate_cleanly():
    # reference: the groove's footprint polygon (arcs within 1e-6 mm: ~1e-7 of its area) times its depth (vertical
    # walls). A centre 3 km away makes nearly parallel grooves; the chord integral hit round-off
    # at its tight tolerance and scipy warned (IntegrationWarning) though its estimate was 1e-13
    import dataclasses
    import warnings

    base = load(example_path("cone_sector"))
    d = dataclasses.replace(base, grooves=(dataclasses.replace(base.grooves[0], center=(0.0, -3000.0)),))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gs = grooves(d)
        for g in gs[:3] + gs[-2:]:
            assert groove_volume(d, g) == pytest.approx(g.depth * footprint(d, g, tol=1e-6).area, rel=1e-6)   # the arcs as chords


def test_cone_sector_layout_fig4():
    d = load(example_path("cone_sector"))
    (lay,) = layout(d)
    # gap 1.5 mm at r1 = 12 mm, w = 1 mm: dtheta = 2.5/12; floor((pi - 1.5/12) / dtheta) = 14 grooves,
    # the gap at the outer radius 36 mm is 36 dtheta - 1 = 6.5 mm, the top of Fig. 4B's range
    assert lay.period == pytest.approx(2.5 / 12, rel=1e-15) and lay.inner_radius == 12.0
    assert len(lay.grooves) == 14
    assert 36 * lay.period - 1.0 == pytest.approx(6.5, rel=1e-12)
    angles = [math.atan2(g.direction[1], g.direction[0]) for g in lay.grooves]
    assert sum(angles) / 14 == pytest.approx(math.pi / 2, rel=1e-12)     # centred on the sector axis
    assert all(g.closed_start and g.t_start == 0.0 and not g.closed_end for g in lay.grooves)


def test_sector_areas():
    uncut = AnnulusSector(12.0, 36.0, math.pi)
    assert chord_integral(uncut, None, (0.0, 0.0), (0.0, 1.0), (-36.0, 36.0)) == \
        pytest.approx(0.5 * math.pi * (36 ** 2 - 12 ** 2), rel=1e-12)
    ring = AnnulusSector(15.0, 25.0, 2 * math.pi)
    assert chord_integral(ring, None, (0.0, 0.0), (0.0, 1.0), (-25.0, 25.0)) == \
        pytest.approx(math.pi * (25 ** 2 - 15 ** 2), rel=1e-12)
    wide = AnnulusSector(5.0, 20.0, math.radians(270))        # more than half a turn: union of half-planes
    assert chord_integral(wide, None, (0.0, 0.0), (0.0, 1.0), (-20.0, 20.0)) == \
        pytest.approx(0.75 * math.pi * (400 - 25), rel=1e-12)
    # Fig. 4E cut sector: circle centre (0, 10), radius 26; exact area vs a polygon with 1e-6 mm chords
    cut = AnnulusSector(12.0, 36.0, math.pi, ((0.0, 36.0), (24.0, 0.0), (-24.0, 0.0)))
    fine = outline_polygon(cut, 1e-6).area
    assert outline_area(cut) == pytest.approx(fine, rel=1e-7)
    # closed form: the disk of the circle above y = 0 (its chord y = 0 lies 10 mm below the centre,
    # so the disk minus the small segment rho^2 acos(10/rho) - 10 sqrt(rho^2 - 100)), minus the
    # inner half disk (inside the circle); the 36 mm arc lies outside the circle except at (0, 36)
    small = 26 ** 2 * math.acos(10 / 26) - 10 * math.sqrt(26 ** 2 - 10 ** 2)
    assert outline_area(cut) == pytest.approx(math.pi * 26 ** 2 - small - 0.5 * math.pi * 144, rel=1e-12)


def test_radial_with_inner_radius_and_full_circle():
    d = load(example_path("rose"))
    (lay,) = layout(d)
    # centre inside the flower: grooves all round, every 12 deg, the first at 90 + 6 deg, starting 10 mm out
    assert lay.full_circle and len(lay.grooves) == 30
    g0 = lay.grooves[0]
    assert math.degrees(math.atan2(g0.direction[1], g0.direction[0])) == pytest.approx(96.0, rel=1e-12)
    assert g0.origin == (50.0, 50.0) and g0.closed_start and g0.t_start == 10.0
    fp = footprint(d, g0)
    # the flat vertical cap at t = 10 mm is the nearest part to the centre
    assert fp.distance(shapely.Point(50, 50)) == pytest.approx(10.0, rel=1e-12)


def test_region_clips_footprints():
    d = load(example_path("wing"))
    prints = footprints(d)
    left = [fp for g, fp in prints if g.group == 0]
    right = [fp for g, fp in prints if g.group == 1]
    assert len(left) == len(right) == 7
    assert max(fp.bounds[2] for fp in left) == pytest.approx(28.0, abs=1e-12)
    assert min(fp.bounds[0] for fp in right) == pytest.approx(32.0, abs=1e-12)
    # mirror symmetric design: both halves remove the same volume
    assert sum(groove_volume(d, g) for g, _ in prints if g.group == 0) == \
        pytest.approx(sum(groove_volume(d, g) for g, _ in prints if g.group == 1), rel=1e-12)


def test_double_sided_volumes_add():
    # saddle: top and bottom grooves cross but never meet (0.8 + 0.8 < 2 mm): volume = sheet - both
    d = load(example_path("saddle"))
    tilt = math.radians(5)
    b = 0.5 - 2 * 0.8 * math.tan(tilt)
    one = 0.5 * (0.5 + b) * 0.8 * 30.0               # trapezoid across the 30 mm square
    assert analytic_volume(d) == pytest.approx(30 * 30 * 2 - 2 * 14 * one, rel=1e-12)


def test_polygon_outline_orientation_does_not_matter():
    pts = ((0.0, 0.0), (20.0, 0.0), (20.0, 5.0), (0.0, 5.0))
    groups = (GrooveGroup("parallel", "top", 1.0, 0.5, gap=1.0, angle=math.radians(70)),)
    ccw = Design(material=PDMS, sheet=Sheet(Polygon(pts), 1.0), grooves=groups)
    cw = Design(material=PDMS, sheet=Sheet(Polygon(pts[::-1]), 1.0), grooves=groups)
    rect = Design(material=PDMS, sheet=Sheet(Rectangle(20.0, 5.0), 1.0), grooves=groups)
    assert analytic_volume(ccw) == pytest.approx(analytic_volume(rect), rel=1e-12)
    assert analytic_volume(cw) == pytest.approx(analytic_volume(rect), rel=1e-12)


def test_region_box_with_chords():
    d = strip([GrooveGroup("parallel", "top", 1.0, 0.5, gap=1.0, angle=math.radians(45),
                           region=Region(xmin=5.0, xmax=15.0))])
    for g in grooves(d):
        assert groove_volume(d, g) == pytest.approx(chord_volume(d, g), rel=1e-10)


def test_parallel_grooves_on_a_ring_match_fine_polygon():
    # curved outline, parallel grooves: exact-arc quadrature vs the polygon path on a 1e-6 mm
    # polygonisation of the same ring (sagitta error ~1e-6 mm over 0.5 mm wide grooves)
    ring = AnnulusSector(15.0, 25.0, 2 * math.pi)
    groups = (GrooveGroup("parallel", "top", 0.5, 1.0, gap=1.5, angle=math.radians(20), wall_tilt=0.1),)
    d = Design(material=PDMS, sheet=Sheet(ring, 2.0), grooves=groups)
    poly = outline_polygon(ring, 1e-6)
    approx = Design(material=PDMS, sheet=Sheet(Polygon(tuple(poly.exterior.coords)[:-1]), 2.0), grooves=groups)
    hole = shapely.Polygon(poly.interiors[0])
    exact_total = sum(groove_volume(d, g) for g in grooves(d))
    # the polygon model has no hole: subtract the groove parts over the hole by hand
    over_hole = 0.0
    for g in grooves(approx):
        for lo, hi, a, b in _bands(g):
            piece = footprint(approx, g, half_lo=lo, half_hi=hi).intersection(hole)
            n = g.normal
            over_hole += polygon_weighted_area(piece, n, n[0] * g.origin[0] + n[1] * g.origin[1], a, b)
    approx_total = sum(groove_volume(approx, g) for g in grooves(approx)) - over_hole
    assert len(grooves(d)) == len(grooves(approx)) == 24      # floor((50 - 1.5) / 2)
    assert exact_total == pytest.approx(approx_total, rel=1e-6)
