"""Helix fit (Fig. 3C/D) on exact helices of known radius, pitch, angle and loops (partial and
several loops, both hands, rings, steep helices, noise), the Eq. 1 identities, and the
centre line of a strip wrapped helically around a cylinder."""
import math

import numpy as np
import pytest

from _meshes import box_tets as _box_tets
from groovemorph.analysis.helix import fit_helix, strip_centreline


def rotation(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q if np.linalg.det(q) > 0 else -q


def helix(r, p, n, N=200, hand=1, noise=0.0, seed=0):
    """Points of a helix (radius r, pitch p, n loops) in a random pose; returns (points, axis)."""
    th = np.linspace(0, 2 * math.pi * n, N)
    pts = np.column_stack([r * np.cos(th), hand * r * np.sin(th), p * th / (2 * math.pi)])
    Q = rotation(seed)
    rng = np.random.default_rng(seed + 100)
    return pts @ Q.T + rng.normal(size=3) * 10 + noise * rng.normal(size=pts.shape), Q[:, 2]


@pytest.mark.parametrize("r, p, n, hand", [
    (5.0, 10.0, 1.0, 1),     # one loop
    (5.0, 10.0, 0.3, 1),     # partial loop
    (5.0, 3.0, 3.5, -1),     # several loops, left-handed
    (3.0, 30.0, 0.5, 1),     # steep (gamma = 58 deg)
    (8.0, 0.0, 0.8, 1),      # ring (beta = 90 deg strip): pitch 0, gamma 0
])
def test_exact_helices(r, p, n, hand):
    # Reference: the generating parameters; tan(gamma) = p / (2 pi r). Tolerances 1e-6 relative
    # (1e-6 mm absolute for zero pitch), axis parallel to 1e-8.
    pts, axis = helix(r, p, n, hand=hand)
    f = fit_helix(pts)
    assert f.radius == pytest.approx(r, rel=1e-6)
    assert f.pitch == pytest.approx(p, rel=1e-6, abs=1e-6)
    assert f.loops == pytest.approx(n, rel=1e-6)
    assert f.gamma == pytest.approx(math.atan2(p, 2 * math.pi * r), rel=1e-6, abs=1e-8)
    assert abs(np.dot(f.axis, axis)) == pytest.approx(1.0, abs=1e-8)
    assert f.rms < 1e-8
    if p > 0:
        assert f.handedness == hand
        # the axis is oriented along the advance from the first to the last point
        assert np.dot(np.array(f.axis), pts[-1] - pts[0]) > 0
    # the centre lies on the axis, level with the first point
    w = pts[0] - np.array(f.centre)
    assert abs(np.dot(w, f.axis)) < 1e-6 and np.linalg.norm(w) == pytest.approx(r, rel=1e-6)


def test_eq1_identities_for_a_helix_built_from_eq1():
    # Eq. 1 (beta = 30 deg, kappa_b = 0.078 /mm, L = 80 mm): gamma_bar = 60 deg, n = L kappa/2pi,
    # p = (2 pi / kappa) sin(gamma), radius cos(gamma) / kappa; unit-speed centre line.
    beta, kappa, L = math.radians(30), 0.078, 80.0
    g = math.pi / 2 - beta
    r, p = math.cos(g) / kappa, 2 * math.pi / kappa * math.sin(g)
    s = np.linspace(0, L, 801)
    th = kappa * s                          # turning rate about the axis = kappa_b (|Darboux|)
    pts = np.column_stack([r * np.cos(th), r * np.sin(th), p * th / (2 * math.pi)])
    f = fit_helix(pts)
    assert f.gamma == pytest.approx(g, rel=1e-6)
    assert f.kappa_b == pytest.approx(kappa, rel=1e-6)
    assert f.loops == pytest.approx(L * kappa / (2 * math.pi), rel=1e-6)
    assert f.pitch == pytest.approx(2 * math.pi / f.kappa_b * math.sin(f.gamma), rel=1e-9)
    assert f.arc_length == pytest.approx(L, rel=1e-5)   # polyline of 800 chords


def test_noisy_helices():
    # Gaussian noise sigma = 0.02 mm (0.4 % of r = 5 mm) on 200 points, 4 seeds. Tolerances from
    # the spread of the least-squares estimate: 1 loop and more: r, p within 1 %; a partial
    # loop (n = 0.5) is worse conditioned: r within 3 %, p within 5 %. rms ~ sqrt(2) sigma.
    for seed in range(4):
        f = fit_helix(helix(5.0, 10.0, 1.0, noise=0.02, seed=seed)[0])
        assert f.radius == pytest.approx(5.0, rel=0.01) and f.pitch == pytest.approx(10.0, rel=0.01)
        assert f.rms == pytest.approx(math.sqrt(2) * 0.02, rel=0.15)
        f = fit_helix(helix(5.0, 3.0, 3.5, hand=-1, noise=0.02, seed=seed)[0])
        assert f.radius == pytest.approx(5.0, rel=0.01) and f.pitch == pytest.approx(3.0, rel=0.01)
        assert f.loops == pytest.approx(3.5, rel=0.01) and f.handedness == -1
        f = fit_helix(helix(5.0, 10.0, 0.5, noise=0.02, seed=seed)[0])
        assert f.radius == pytest.approx(5.0, rel=0.03) and f.pitch == pytest.approx(10.0, rel=0.05)


def test_straight_line_is_reported_not_fitted():
    pts = np.column_stack([np.linspace(0, 10, 20), np.zeros(20), np.zeros(20)])
    f = fit_helix(pts)
    assert f.radius == math.inf and f.loops == 0.0 and f.gamma == pytest.approx(math.pi / 2)
    with pytest.raises(ValueError, match="N >= 6"):
        fit_helix(pts[:4])


def wrap_helically(pts, beta, R):
    """Isometric wrap of the sheet (bottom face) onto a cylinder of radius R whose axis runs
    along the in-plane direction at angle beta to x; z goes inwards (radius R - z)."""
    a = pts[:, 0] * math.cos(beta) + pts[:, 1] * math.sin(beta)
    b = -pts[:, 0] * math.sin(beta) + pts[:, 1] * math.cos(beta)
    rho = R - pts[:, 2]
    phi = b / R
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), a])


def test_centreline_of_a_helically_wrapped_strip():
    # A strip wrapped isometrically with generators at beta = 60 deg to its length: every bin of
    # reference x maps to the next by one screw motion, so the bin-mean centre line is an exact
    # helix with pitch 2 pi R cot(beta) and L sin(beta) / (2 pi R) loops (rel 1e-6). On the
    # bottom face (the developed surface, radius R) its angle is Eq. 1's ideal gamma_bar =
    # pi/2 - beta up to the chord effect of averaging the 3 nodes across the width, at angles
    # 0, +-dphi = W cos(beta) / 2R about the axis: radius R (1 + 2 cos dphi) / 3 (rel 1e-6).
    L, W, T, R, beta = 40.0, 4.0, 1.0, 8.0, math.radians(60)
    pts, _ = _box_tets(L, W, T, 40, 2, 1)
    u = wrap_helically(pts, beta, R) - pts
    line = strip_centreline(pts, u)
    assert line.shape == (41, 3)
    f = fit_helix(line)
    assert f.pitch == pytest.approx(2 * math.pi * R / math.tan(beta), rel=1e-6)
    assert f.loops == pytest.approx(L * math.sin(beta) / (2 * math.pi * R), rel=1e-6)
    assert math.tan(f.gamma) == pytest.approx(f.pitch / (2 * math.pi * f.radius), rel=1e-12)
    assert f.rms < 1e-8
    bottom = fit_helix(strip_centreline(pts, u, mask=pts[:, 2] == 0))
    dphi = W * math.cos(beta) / (2 * R)
    assert bottom.radius == pytest.approx(R * (1 + 2 * math.cos(dphi)) / 3, rel=1e-6)
    assert bottom.gamma == pytest.approx(math.pi / 2 - beta, rel=0.01)
