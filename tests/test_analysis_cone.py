"""Conical frustum measures (Fig. 4D, Eqs. 4-6) on annulus sectors wrapped exactly onto cones
of known angle: h = (s2 - s1) sin(alpha) at the centre line and the edges."""
import math

import numpy as np
import pytest

from groovemorph.analysis.cone import fit_cone, frustum_measures, sector_polar

S1, S2, THETA_A = 10.0, 30.0, 2 * math.pi / 3


def sector_points(ns=12, nt=25):
    s, t = np.meshgrid(np.linspace(S1, S2, ns), np.linspace(0, THETA_A, nt))
    s, t = s.ravel(), t.ravel()
    psi = math.pi / 2 - THETA_A / 2 + t           # design convention: symmetric about +y
    return np.column_stack([s * np.cos(psi), s * np.sin(psi)])


def wrap_on_cone(ref_xy, alpha, scale=1.0, tilt=0.3, shift=(1.0, 2.0, 3.0)):
    """Isometric map of the sector onto a cone of angle alpha (generator vs the base plane),
    apex = image of the origin, then scaled (uniform swelling) and rigidly moved."""
    s, t = sector_polar(ref_xy, THETA_A)
    phi = (t - THETA_A / 2) / math.cos(alpha)     # developed angle / sin(half apex angle)
    rho, h = s * math.cos(alpha), s * math.sin(alpha)
    p = scale * np.column_stack([rho * np.sin(phi), rho * np.cos(phi), h])
    rot = np.array([[1, 0, 0], [0, math.cos(tilt), -math.sin(tilt)], [0, math.sin(tilt), math.cos(tilt)]])
    return p @ rot.T + np.array(shift)


def test_sector_polar_convention():
    # theta = 0 at the edge with x > 0, theta_a / 2 on the +y axis (design: symmetric about +y)
    s, t = sector_polar(np.array([[0.0, 20.0], [20 * math.cos(math.pi / 6), 20 * math.sin(math.pi / 6)]]), THETA_A)
    assert s == pytest.approx([20.0, 20.0])
    assert t == pytest.approx([THETA_A / 2, 0.0], abs=1e-12)


@pytest.mark.parametrize("alpha", [0.3, -0.3, 0.05, 0.8])
def test_exact_cones(alpha):
    # Reference: Eq. 6, h = (s2 - s1) sin(alpha) at every theta for an exact cone; fitted cone
    # angle = alpha; tolerances 1e-9 (relative / absolute in mm and rad).
    ref = sector_points()
    s, t = sector_polar(ref, THETA_A)
    m = frustum_measures(wrap_on_cone(ref, alpha), s, t, THETA_A)
    h = (S2 - S1) * math.sin(alpha)
    assert m.height_centre == pytest.approx(h, rel=1e-9)
    assert m.height_edge == pytest.approx(h, rel=1e-9)
    assert m.height_edge_0 == pytest.approx(h, rel=1e-9) and m.height_edge_a == pytest.approx(h, rel=1e-9)
    assert m.alpha_centre == pytest.approx(alpha, rel=1e-9)
    assert m.cone.alpha == pytest.approx(alpha, rel=1e-9)
    assert m.cone.rms < 1e-9
    assert (m.s_inner, m.s_outer) == pytest.approx((S1, S2))


def test_uniform_swelling_scales_heights_not_the_angle():
    # a uniformly swollen cone (stretch 1.3) keeps its angle; heights scale by 1.3 (rel 1e-9)
    ref = sector_points()
    s, t = sector_polar(ref, THETA_A)
    m = frustum_measures(wrap_on_cone(ref, 0.4, scale=1.3), s, t, THETA_A)
    assert m.height_centre == pytest.approx(1.3 * (S2 - S1) * math.sin(0.4), rel=1e-9)
    assert m.cone.alpha == pytest.approx(0.4, rel=1e-9)


def test_flat_sector_and_z_direction():
    # flat sheet: zero heights along the fitted normal; without tilt, direction "z" agrees
    ref = sector_points()
    s, t = sector_polar(ref, THETA_A)
    flat = np.column_stack([ref, np.full(len(ref), 0.5)])
    m = frustum_measures(flat, s, t, THETA_A)
    assert abs(m.height_centre) < 1e-9 and abs(m.cone.alpha) < 1e-9
    cone = wrap_on_cone(ref, 0.3, tilt=0.0)
    mz = frustum_measures(cone, s, t, THETA_A, direction="z")
    assert mz.height_centre == pytest.approx((S2 - S1) * math.sin(0.3), rel=1e-9)


def test_noisy_cone():
    # noise sigma = 0.05 mm on 300 points: heights within 0.1 mm (band means of ~3 points),
    # fitted alpha within 0.01 rad
    ref = sector_points()
    s, t = sector_polar(ref, THETA_A)
    rng = np.random.default_rng(5)
    p = wrap_on_cone(ref, 0.3) + rng.normal(scale=0.05, size=(len(ref), 3))
    m = frustum_measures(p, s, t, THETA_A)
    h = (S2 - S1) * math.sin(0.3)
    assert m.height_centre == pytest.approx(h, abs=0.1) and m.height_edge == pytest.approx(h, abs=0.1)
    assert fit_cone(p, s, t).alpha == pytest.approx(0.3, abs=0.01)


def test_scattered_nodes_find_the_rims():
    # unstructured-like sampling: random points (no node exactly on the centre line); the theta
    # band widens until both rims have points. Exact cone: heights rel 1e-9 (linear along s).
    rng = np.random.default_rng(2)
    n = 400
    s = np.concatenate([rng.uniform(S1, S2, n), np.full(20, S1), np.full(20, S2)])
    t = np.concatenate([rng.uniform(0, THETA_A, n), rng.uniform(0, THETA_A, 40)])
    psi = math.pi / 2 - THETA_A / 2 + t
    ref = np.column_stack([s * np.cos(psi), s * np.sin(psi)])
    m = frustum_measures(wrap_on_cone(ref, 0.25), s, t, THETA_A)
    assert m.height_centre == pytest.approx((m.s_outer - m.s_inner) * math.sin(0.25), rel=1e-9)
    assert m.cone.alpha == pytest.approx(0.25, rel=1e-9)


def test_cut_sector_edges_by_their_own_radii():
    # Fig. 4E's cut sector: 180 deg, inner radius 12 mm, the outer rim the circle through
    # (0, 36), (24, 0), (-24, 0) (centre (0, 10), radius 26), so the edge lines span 12 mm and
    # the centre line 24 mm. Reference: Eq. 6 on each line of an exact cone: alpha_centre =
    # alpha_edge = alpha (rel 1e-9); dividing the edges' height by the centre's span read 14.9
    # instead of 30 deg.
    theta_a, alpha = math.pi, math.radians(30)
    rows = []
    for t in np.linspace(0, theta_a, 41):
        psi = math.pi / 2 - theta_a / 2 + t
        s_out = 10 * math.sin(psi) + math.sqrt(100 * math.sin(psi) ** 2 + 26 ** 2 - 100)
        rows += [(s * math.cos(psi), s * math.sin(psi)) for s in np.linspace(12, s_out, 15)]
    ref = np.array(rows)
    s, t = sector_polar(ref, theta_a)
    sp, tp = sector_polar(ref, THETA_A)   # wrap_on_cone's own convention (THETA_A) for the map
    phi = (tp - THETA_A / 2) / math.cos(alpha)
    p = np.column_stack([sp * math.cos(alpha) * np.sin(phi), sp * math.cos(alpha) * np.cos(phi),
                         sp * math.sin(alpha)])
    m = frustum_measures(p, s, t, theta_a)
    assert (m.s_inner, m.s_outer) == pytest.approx((12.0, 36.0))
    assert m.height_edge == pytest.approx(12 * math.sin(alpha), rel=1e-9)
    assert m.alpha_centre == pytest.approx(alpha, rel=1e-9)
    assert m.alpha_edge == pytest.approx(alpha, rel=1e-9)
