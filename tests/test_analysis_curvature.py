"""Strip bending curvature (Supplementary Text measurement method) on synthetic outlines with
known curvature: circular arcs (both signs, partial, > pi, > 2 pi, noisy, uneven spacing),
a clothoid (paper's angle / length), straight lines, 3D outlines, outline selection."""
import math

import numpy as np
import pytest

from groovemorph.analysis.curvature import (bottom_outline, bottom_outline_indices, circle_fit_curvature, mirrored_outline,
                                            end_tangent_curvature, end_tangent_measure, strip_curvatures)


def mean_k(points, **kw):
    """The end-tangent measure's mean curvature between the window lines' tangent points
    (exact on circular arcs; the paper's angle / length reads (1 - end_fraction) of it there)."""
    return end_tangent_measure(points, **kw).mean_curvature


def arc(kappa, span, n=400, start=(0.0, 0.0), theta=None):
    """Points (x, z) of a circular arc of signed curvature kappa starting at ``start`` with
    tangent +x and turning angle ``span`` (counter-clockwise if kappa > 0)."""
    R = 1.0 / abs(kappa)
    th = np.linspace(0.0, span, n) if theta is None else theta
    x = R * np.sin(th)
    z = math.copysign(1.0, kappa) * R * (1.0 - np.cos(th))
    return np.column_stack([x + start[0], z + start[1]])


@pytest.mark.parametrize("kappa", [0.2, -0.2])
@pytest.mark.parametrize("span", [0.5, 3.0, 4.5, 8.0])   # partial, < pi, > pi, > 2 pi
def test_circular_arcs_both_measures(kappa, span):
    # Reference: exact circle of curvature kappa, 400 points. End tangents: the mean curvature
    # between the window lines' tangent points is kappa, rel 1e-5 (lengths from 64 chords with
    # the circular-arc correction; a plain polyline would be short by (d theta)^2 / 24); the
    # paper's angle / length is the turning between the end windows' lines over the length
    # their tangent points span at their nominal places, 0.95 kappa (the lines are the tangents
    # at the windows' centres), rel 1e-5; circle fit: rel 1e-9.
    p = arc(kappa, span)
    m = end_tangent_measure(p)
    assert m.mean_curvature == pytest.approx(kappa, rel=1e-5)
    assert m.length == pytest.approx(span / abs(kappa), rel=1e-5)
    assert m.curvature == pytest.approx(0.95 * kappa, rel=1e-5)
    assert m.window_distance / m.length == pytest.approx(0.95, abs=2.0 / len(p))
    assert end_tangent_curvature(p) == m.curvature
    assert circle_fit_curvature(p) == pytest.approx(kappa, rel=1e-9)
    # the unwrapped bending angle is the turning between the windows (> pi and > 2 pi included)
    assert m.bending_angle == pytest.approx(kappa * m.window_distance, rel=1e-5)


@pytest.mark.parametrize("kappa", [0.2, -0.2])
def test_side_flips_sign_so_positive_means_grooved_face_concave(kappa):
    # side=+1 (top grooves): ends rising (kappa > 0) = top face concave -> positive.
    # side=-1 (bottom grooves): the same shape has its grooved (bottom) face convex -> negative.
    p = arc(kappa, 2.0)
    assert end_tangent_curvature(p, side=-1) == pytest.approx(-end_tangent_curvature(p, side=+1), rel=1e-12)
    assert circle_fit_curvature(p, side=-1) == pytest.approx(-circle_fit_curvature(p, side=+1), rel=1e-12)
    assert np.sign(end_tangent_curvature(p, side=+1)) == np.sign(kappa)


def test_sign_is_intrinsic_to_the_walking_direction_not_to_position():
    # rotating/translating an arc in its plane does not change the curvature (rigid motion)
    p = arc(0.15, 2.5)
    a = 1.1
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    q = p @ rot.T + [3.0, -7.0]
    assert mean_k(q) == pytest.approx(0.15, rel=1e-4)
    assert circle_fit_curvature(q) == pytest.approx(0.15, rel=1e-9)
    # walking the other way (reversed order) turns the other way: sign flips
    assert mean_k(p[::-1]) == pytest.approx(-0.15, rel=1e-4)


def test_end_tangent_is_exact_for_a_circle_whatever_the_end_window():
    # LS tangent of a symmetric window is the tangent at the window centre: the mean curvature
    # is exact for circles whatever the window, the paper's angle / length (1 - f) of it (1e-4)
    p = arc(0.3, 2.0, n=600)
    for f in (0.02, 0.05, 0.2):
        assert mean_k(p, end_fraction=f) == pytest.approx(0.3, rel=1e-4)
        assert end_tangent_curvature(p, end_fraction=f) == pytest.approx(0.3 * (1 - f), rel=1e-4)


def test_noisy_arc():
    # kappa = 0.2 /mm over 10 mm (2 rad), Gaussian noise sigma = 5 um (0.1 % of R), 500 points.
    # Tolerances: end tangents (the mean curvature between the window lines) 2 % (end windows
    # of 0.5 mm, ~25 points; the noise would inflate a fine polyline's length by ~5 %, the
    # coarse chords by < 0.1 %), circle fit 0.5 %.
    for seed in range(4):
        rng = np.random.default_rng(seed)
        p = arc(0.2, 2.0, n=500) + rng.normal(scale=0.005, size=(500, 2))
        assert mean_k(p) == pytest.approx(0.2, rel=0.02)
        assert circle_fit_curvature(p) == pytest.approx(0.2, rel=0.005)


def test_uneven_spacing():
    # random arc-length sampling (as on an unstructured mesh): exact circle; end tangents rel
    # 2e-4 (window tangent point mean(s) + mu3 / 2 var), circle fit 1e-9
    rng = np.random.default_rng(3)
    th = np.sort(np.concatenate([[0, 2.2], rng.uniform(0, 2.2, 150)]))
    p = arc(-0.25, 2.2, theta=th)
    assert mean_k(p) == pytest.approx(-0.25, rel=2e-4)
    assert circle_fit_curvature(p) == pytest.approx(-0.25, rel=1e-9)


def test_clothoid_mean_curvature():
    # A clothoid with kappa(s) = a + b s on [0, L]: the turning between the window lines'
    # tangent points over their distance is the mean curvature there, a + b L / 2 by symmetry,
    # = the whole turning / L (rel 1e-4, polyline resolution).
    a, b, L, n = 0.05, 0.02, 12.0, 4001
    s = np.linspace(0, L, n)
    ang = a * s + 0.5 * b * s * s
    ds = s[1]
    # midpoint rule integration of the unit tangent
    mid = a * (s[:-1] + ds / 2) + 0.5 * b * (s[:-1] + ds / 2) ** 2
    p = np.vstack([[0, 0], np.cumsum(np.column_stack([np.cos(mid), np.sin(mid)]) * ds, axis=0)])
    expected = ang[-1] / L
    assert mean_k(p) == pytest.approx(expected, rel=1e-4)


def test_coarse_outline_of_almost_a_full_loop():
    # 12 nodes over 0.9 of a loop (a coarse mesh): both measures exact to 1e-9 for a circle
    p = arc(0.3, 2 * math.pi * 0.9, n=12)
    assert mean_k(p) == pytest.approx(0.3, rel=1e-9)
    assert circle_fit_curvature(p) == pytest.approx(0.3, rel=1e-9)


def test_straight_lines_give_zero_without_division_by_zero():
    x = np.linspace(0, 20, 50)
    p = np.column_stack([x, 0.3 * x + 1])
    assert end_tangent_curvature(p) == pytest.approx(0.0, abs=1e-12)
    assert circle_fit_curvature(p) == pytest.approx(0.0, abs=1e-12)
    rng = np.random.default_rng(1)
    noisy = p + rng.normal(scale=1e-3, size=p.shape)
    # noise-level curvature: sigma / L^2 scale ~ 1e-5 /mm; bound 1e-3 /mm
    assert abs(circle_fit_curvature(noisy)) < 1e-3
    assert abs(end_tangent_curvature(noisy)) < 1e-2
    # degenerate inputs
    assert end_tangent_curvature([[0, 0], [1, 0]]) == 0.0
    assert circle_fit_curvature([[0, 0], [1, 0]]) == 0.0
    assert end_tangent_curvature([[0, 0], [0, 0], [1, 0], [1, 0], [2, 0]]) == 0.0  # duplicate points


def test_3d_outlines_plane_fit_and_xz():
    # an arc in the x-z plane at y = 2: both planes give the 2D answer (rel 1e-4 / 1e-9)
    p2 = arc(0.2, 2.0)
    p3 = np.column_stack([p2[:, 0], np.full(len(p2), 2.0), p2[:, 1]])
    for plane in ("fit", "xz"):
        assert mean_k(p3, plane=plane) == pytest.approx(0.2, rel=1e-4)
        assert circle_fit_curvature(p3, plane=plane) == pytest.approx(0.2, rel=1e-9)
    # bending plane tilted 30 deg about x: "fit" still measures the curvature, same sign
    a = math.radians(30)
    rot = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    q = p3 @ rot.T
    assert mean_k(q) == pytest.approx(0.2, rel=1e-4)
    assert circle_fit_curvature(q) == pytest.approx(0.2, rel=1e-9)


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValueError, match="side"):
        end_tangent_curvature(arc(0.1, 1.0), side=0)
    with pytest.raises(ValueError, match="NaN"):
        end_tangent_curvature([[0, 0], [1, math.nan], [2, 0]])
    with pytest.raises(ValueError, match="end_fraction"):
        end_tangent_curvature(arc(0.1, 1.0), end_fraction=0.7)


def _section_mesh(L=20.0, T=2.0, nx=41, nz=5):
    x, z = np.meshgrid(np.linspace(0, L, nx), np.linspace(0, T, nz), indexing="ij")
    return np.column_stack([x.ravel(), z.ravel(), np.zeros(x.size)])


def _bend(points, kappa, L):
    """Exact bending of a section (x, z[, 0]) into arcs: bottom line z = 0 -> arc of
    curvature kappa (centre above for kappa > 0), arc length preserved."""
    x, z = points[:, 0], points[:, 1]
    phi = (x - L / 2) * kappa
    R = 1.0 / kappa
    X = L / 2 + (R - z) * np.sin(phi)
    Z = R - (R - z) * np.cos(phi)
    return np.column_stack([X - x, Z - z, np.zeros(len(x))])


def test_bottom_outline_of_a_bent_section():
    # section nodes shuffled; the outline is the z = 0 row sorted by x; bent exactly to
    # kappa = 0.1: end tangents rel 1e-6 (41 evenly spaced nodes: the mean curvature between the
    # windows' 3-node lines; the paper's angle / length 0.95 of it, the lines' tangent points
    # taken at their nominal places), circle fit 1e-9
    rng = np.random.default_rng(0)
    pts = _section_mesh()
    perm = rng.permutation(len(pts))
    pts = pts[perm]
    u = _bend(pts, 0.1, 20.0)
    idx = bottom_outline_indices(pts)
    assert len(idx) == 41 and np.all(np.diff(pts[idx, 0]) > 0) and np.all(pts[idx, 1] == 0)
    line = bottom_outline(pts, u)
    assert line.shape == (41, 2)
    k_end, k_fit = strip_curvatures(line, side=+1)
    assert mean_k(line) == pytest.approx(0.1, rel=1e-6)
    assert k_end == pytest.approx(0.1 * 0.95, rel=1e-6)
    assert k_fit == pytest.approx(0.1, rel=1e-9)
    # the top face (the flat face of a bottom-grooved strip) is an arc of curvature 1/(R - T)
    top = bottom_outline(pts, u, face="top")
    assert circle_fit_curvature(top) == pytest.approx(1.0 / (10.0 - 2.0), rel=1e-9)


def test_bottom_outline_in_3d_takes_a_face_line():
    sec = _section_mesh(nx=21, nz=3)
    pts = np.vstack([np.column_stack([sec[:, 0], np.full(len(sec), y), sec[:, 1]]) for y in (0.0, 2.5, 5.0)])
    u2 = _bend(np.column_stack([pts[:, 0], pts[:, 2]]), -0.08, 20.0)
    u = np.column_stack([u2[:, 0], np.zeros(len(pts)), u2[:, 1]])
    line = bottom_outline(pts, u)              # default: the edge y = min
    assert line.shape == (21, 3) and np.allclose(line[:, 1], 0.0)
    assert circle_fit_curvature(line) == pytest.approx(-0.08, rel=1e-9)
    mid = bottom_outline(pts, u, line_y=2.5)
    assert np.allclose(mid[:, 1], 2.5)
    with pytest.raises(ValueError, match="outline node"):
        bottom_outline_indices(pts, line_y=1.0)


def _bent_strip(n=403, length=25.5, straight=1.5, kappa=0.06):
    """A symmetric outline like a grooved strip's: straight ends of length ``straight``, a
    uniform arc of curvature ``kappa`` between them (arc-length parametrized, x from 0). n - 1
    = 402 chords: the 5 % end windows' edges fall between points (20.1 chords), so round-off
    cannot move a point in or out of a window."""
    s = np.linspace(0.0, length, n)
    k = np.where((s > straight) & (s < length - straight), kappa, 0.0)
    theta = np.concatenate([[0.0], np.cumsum(0.5 * (k[1:] + k[:-1]) * np.diff(s))])
    theta -= theta[n // 2]                      # horizontal at the middle: symmetric about x = L/2
    x = np.concatenate([[0.0], np.cumsum(np.cos(0.5 * (theta[1:] + theta[:-1])) * np.diff(s))])
    z = np.concatenate([[0.0], np.cumsum(np.sin(0.5 * (theta[1:] + theta[:-1])) * np.diff(s))])
    return np.column_stack([x, z])


def test_half_outline_mirrored_measures_the_whole_strip():
    """Reference: the whole strip's outline (straight ends, an arc between). The half from a
    free end to the symmetry plane, mirrored (mirrored_outline), gives the same end-tangent
    and circle-fit curvatures to 1e-9 relative, from either end and in either order; the
    half measured as it is (groovemorph before 0.3) reads the ends' straight part into its
    windows and is more than 1 % off on this strip."""
    full = _bent_strip()
    mid = len(full) // 2
    plane = full[mid, 0]
    k_full = end_tangent_curvature(full)
    fit_full = circle_fit_curvature(full)
    left = full[:mid + 1]
    right = full[mid:].copy()
    right[:, 0] = 2 * plane - right[:, 0]   # the other half seen as a model on [0, L/2] too
    for half in (left, left[::-1], right[::-1]):
        whole = mirrored_outline(half, plane)
        assert len(whole) == len(full)
        assert abs(end_tangent_curvature(whole) - k_full) <= 1e-9 * abs(k_full)
        assert abs(circle_fit_curvature(whole) - fit_full) <= 1e-9 * abs(fit_full)
    assert abs(end_tangent_curvature(left) / k_full - 1) > 0.01


@pytest.mark.parametrize("straight", [1.5, 3.0])
def test_straight_ends_and_an_arc_give_the_paper_angle_over_length(straight):
    """Reference: the paper's measure (Supplementary Text), the angle between the tangents at
    the two ends over the deformed length, on an outline like a grooved strip's: straight ends
    of length ``straight`` (the ungrooved gaps, longer than the 5 % end windows, 1.275 mm) and
    a uniform arc of curvature 0.06 /mm between them; the exact angle is the outline's own
    turning (its construction's trapezoidal sum of the curvature), ~0.06 (L - 2 straight);
    the angle rel 1e-5, the curvature rel 1e-3 (the lines' tangent points taken at their
    nominal places, 2.5 % of the length from each end: here they are within a point spacing,
    1/402 of the length, of it). Until 0.7 the turning was divided by the distance of the
    windows' tangent points, 0.95 L (``mean_curvature``), and read 1/0.95 = 5.3 % high."""
    length, kappa = 25.5, 0.06
    p = _bent_strip(length=length, straight=straight, kappa=kappa)
    s = np.linspace(0.0, length, len(p))        # _bent_strip's turning: the trapezoidal sum
    k = np.where((s > straight) & (s < length - straight), kappa, 0.0)
    exact = float((0.5 * (k[1:] + k[:-1]) * np.diff(s)).sum())
    m = end_tangent_measure(p)
    assert m.length == pytest.approx(length, rel=1e-6)
    assert m.bending_angle == pytest.approx(exact, rel=1e-5)
    assert m.curvature == pytest.approx(exact / length, rel=1e-3)
    assert m.mean_curvature == pytest.approx(exact / m.window_distance, rel=1e-5)


@pytest.mark.parametrize("n", [12, 28, 61, 81, 1025])
def test_the_measure_does_not_jump_with_the_points_in_a_window(n):
    """Reference: 0.95 kappa on a uniform arc whatever the number of evenly spaced points and
    the walking direction (rel 1e-6): the end lines' tangent points are put at their nominal
    places. Divided by the length itself, the paper's angle read 0.909 (12 points) to 0.967
    (61) of kappa, and an 81-point arc 0.9500 one way and 0.9563 the other (a node exactly at
    s = 0.05 L, in or out of the window by round-off)."""
    p = arc(0.2, 1.5, n=n)
    assert end_tangent_curvature(p) == pytest.approx(0.95 * 0.2, rel=1e-6)
    assert end_tangent_curvature(p[::-1]) == pytest.approx(-0.95 * 0.2, rel=1e-6)
