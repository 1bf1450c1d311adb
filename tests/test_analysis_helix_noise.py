"""Helix fit on noisy steep helices (helix angle 60-75 deg, pitch 1.7-3.7 circumferences):
statistical references.

Points X(theta_i) on an exact helix (radius R = 5 mm, pitch p = 2 pi R tan(gamma), n loops,
N = 200 points evenly spaced in theta, random pose) plus isotropic Gaussian noise of standard
deviation sigma = 0.05 mm (1 % of R) in 3D, fixed seeds 0-9.

* What the fit minimises (analysis/helix.py ``_Model.residuals``): per point the radial residual
  rho - r and the axial residual at the same angle times cos(gamma), cos(gamma) = r / hypot(r,
  p / 2 pi). On the cylinder unrolled the helix is a line at angle gamma, so the second term is
  the in-surface distance perpendicular to it: together the two are, to first order in
  sigma / r, the two components of the point's offset in the normal plane of the curve (radial
  = principal normal, and binormal). ``rms`` = sqrt(sum of squares / N).
* Reference for rms: the noise projected on the normal plane is 2D isotropic with variance
  sigma^2 per component, and a least-squares fit of 7 parameters (axis 2, centre 2, r, p,
  phase) to 2N residuals leaves E[sum res^2] = (2N - 7) sigma^2, so
  rms ~ sqrt(2) sigma sqrt(1 - 7 / 2N) = 0.9912 sqrt(2) sigma, relative scatter
  1 / sqrt(2 (2N - 7)) = 3.6 %.
* Reference for r and p: the linearised least-squares covariance sigma^2 (J^T J)^-1, J the
  derivatives of the normal-plane offsets (radial and binormal) with respect to the 7 parameters
  at the true helix (computed here, independently of the fit). Closed form for whole loops:
  SE(r) ~ sigma / sqrt(N), SE(p) ~ sqrt(12) sigma / (n cos(gamma) sqrt(N)) (the binormal offset
  of a pitch change is cos(gamma) theta dp / 2 pi). The expected radius bias sigma^2 / 2R =
  0.00025 mm = 0.07 SE(r) is negligible. Monte Carlo over 400 seeds (n = 2) agrees with the
  linearised SE: gamma = 60 deg: sd(r) 0.00371 (SE 0.00370), sd(p) 0.0128 (0.0128) mm;
  gamma = 75 deg: sd(r) 0.00367 (0.00368), sd(p) 0.0255 (0.0248) mm; mean errors within
  0.8 SE / sqrt(400) of zero; rms / (sqrt(2) sigma) 0.990 +- 0.035 at both angles (theory
  0.991 +- 0.036). One loop at 75 deg (200 seeds): sd(r) 0.00577 (SE 0.00583), sd(p) 0.104
  (0.109) mm, there the closed form for p (0.047) fails: pitch couples with the axis tilt.
"""
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from groovemorph.analysis.helix import fit_helix

R, N, SIGMA = 5.0, 200, 0.05
SEEDS = range(10)
N_PARAMS = 7


def rotation(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q if np.linalg.det(q) > 0 else -q


def pitch_of(gamma_deg):
    return 2 * math.pi * R * math.tan(math.radians(gamma_deg))


def noisy_helix(p, n, hand, seed):
    """Points of the helix (R, p, n loops, hand) in a random pose plus noise SIGMA; returns
    (points, Q, t) with points = helix_local @ Q.T + t + noise."""
    th = np.linspace(0, 2 * math.pi * n, N)
    pts = np.column_stack([R * np.cos(th), hand * R * np.sin(th), p * th / (2 * math.pi)])
    Q = rotation(seed)
    rng = np.random.default_rng(seed + 1000)
    t = rng.normal(size=3) * 10
    return pts @ Q.T + t + SIGMA * rng.normal(size=pts.shape), Q, t


def linearised_se(p, n):
    """Standard errors of (r, p) of the orthogonal-distance least-squares fit, from the
    Jacobian of the normal-plane offsets (radial u, binormal b) w.r.t. (tilt about x, tilt
    about y, centre x, centre y, r, slope = p / 2 pi, axial shift) at the true helix."""
    th = np.linspace(0, 2 * math.pi * n, N)
    s = p / (2 * math.pi)
    X = np.column_stack([R * np.cos(th), R * np.sin(th), s * th])
    z, o = np.zeros(N), np.ones(N)
    u = np.column_stack([np.cos(th), np.sin(th), z])
    tan = np.column_stack([-R * np.sin(th), R * np.cos(th), s * o])
    tan /= np.linalg.norm(tan, axis=1)[:, None]
    b = np.cross(tan, u)
    dX = [np.column_stack([z, -X[:, 2], X[:, 1]]), np.column_stack([X[:, 2], z, -X[:, 0]]),
          np.column_stack([o, z, z]), np.column_stack([z, o, z]), u,
          np.column_stack([z, z, th]), np.column_stack([z, z, o])]
    J = np.vstack([np.column_stack([(e * d).sum(axis=1) for d in dX]) for e in (u, b)])
    cov = SIGMA ** 2 * np.linalg.inv(J.T @ J)
    return math.sqrt(cov[4, 4]), 2 * math.pi * math.sqrt(cov[5, 5])


def distance_to_helix(local, r, s):
    """Exact closest-point offsets of points ``local`` (M, 3) from the right-handed helix
    (r cos th, r sin th, s th): Newton on (X - P) . X' = 0 from the point's own turn. Returns
    (distance, radial component, binormal component)."""
    x, y, zz = local.T
    phi = np.arctan2(y, x)
    th = phi + 2 * math.pi * np.round((zz / s - phi) / (2 * math.pi))
    for _ in range(30):
        f = r * x * np.sin(th) - r * y * np.cos(th) + s * s * th - s * zz
        th = th - f / (r * x * np.cos(th) + r * y * np.sin(th) + s * s)
    X = np.column_stack([r * np.cos(th), r * np.sin(th), s * th])
    d = local - X
    u = np.column_stack([np.cos(th), np.sin(th), np.zeros_like(th)])
    tan = np.column_stack([-r * np.sin(th), r * np.cos(th), np.full_like(th, s)])
    tan /= np.linalg.norm(tan, axis=1)[:, None]
    b = np.cross(tan, u)
    return np.linalg.norm(d, axis=1), (d * u).sum(axis=1), (d * b).sum(axis=1)


def offsets_from_fitted_helix(pts, f):
    """Exact offsets of ``pts`` from the helix ``f`` describes (axis, centre level with the
    first point, radius, pitch, hand); its phase (the one number HelixFit does not report) is
    chosen to minimise the sum of squared distances."""
    a = np.array(f.axis)
    w = pts - np.array(f.centre)
    w0 = w[0] - (w[0] @ a) * a
    e1 = w0 / np.linalg.norm(w0)
    e2 = np.cross(a, e1)
    s = f.pitch / (2 * math.pi)
    local = np.column_stack([w @ e1, f.handedness * (w @ e2), w @ a])

    def cost(phi0):
        return float((distance_to_helix(local + [0.0, 0.0, s * phi0], f.radius, s)[0] ** 2).sum())

    phi0 = minimize_scalar(cost, bounds=(-0.2, 0.2), method="bounded",
                           options={"xatol": 1e-10}).x
    return distance_to_helix(local + [0.0, 0.0, s * phi0], f.radius, s)


CASES = [  # gamma [deg], loops, hand
    (60.0, 2.0, 1),
    (67.5, 2.0, -1),
    (75.0, 2.0, 1),
    (75.0, 1.0, 1),    # one loop: pitch couples with the axis tilt, SE(p) 2.3x the closed form
]


@pytest.mark.parametrize("gamma_deg, n, hand", CASES)
def test_steep_noisy_helix_radius_and_pitch_within_standard_errors(gamma_deg, n, hand):
    """Reference: the true R, p and the linearised least-squares standard errors (module doc):
    SE(r) = 0.00370 / 0.00369 / 0.00368 / 0.00583 mm and SE(p) = 0.0128 / 0.0167 / 0.0248 /
    0.109 mm for the 4 cases. Tolerances: every seed within 4 SE; the mean over the 10 seeds
    within 4 SE / sqrt(10); the seed scatter sd / SE in [0.5, 1.6] (chi with 9 dof: 0.5-1.6 is
    beyond its 0.1 % and 99.9 % points), i.e. the fit is unbiased and as efficient as the
    least-squares theory. Measured (seeds 0-9), per case: max |r - R| / SE 2.74 / 1.95 / 2.76
    / 2.86, max |p - p_true| / SE 1.32 / 1.05 / 1.26 / 2.33; mean error / (SE / sqrt 10) r:
    -2.75 / -1.95 / -2.84 / -0.44, p: -0.45 / -0.92 / -0.57 / -1.68 (the cases share the noise
    draws, hence the common sign; over 400 seeds the r mean is +0.3 / -0.1 SE / sqrt(400));
    sd / SE r: 0.90 / 0.95 / 0.89 / 1.27, p: 0.89 / 0.57 / 0.82 / 1.22. Handedness is
    recovered in every case."""
    p = pitch_of(gamma_deg)
    se_r, se_p = linearised_se(p, n)
    er, ep = [], []
    for seed in SEEDS:
        pts, _, _ = noisy_helix(p, n, hand, seed)
        f = fit_helix(pts)
        assert f.handedness == hand
        er.append(f.radius - R)
        ep.append(f.pitch - p)
    er, ep = np.array(er), np.array(ep)
    k = len(SEEDS)
    assert np.all(np.abs(er) < 4 * se_r), er / se_r
    assert np.all(np.abs(ep) < 4 * se_p), ep / se_p
    assert abs(er.mean()) < 4 * se_r / math.sqrt(k)
    assert abs(ep.mean()) < 4 * se_p / math.sqrt(k)
    assert 0.5 < er.std(ddof=1) / se_r < 1.6
    assert 0.5 < ep.std(ddof=1) / se_p < 1.6


@pytest.mark.parametrize("gamma_deg, n, hand", CASES)
def test_steep_noisy_helix_rms_is_sqrt2_sigma(gamma_deg, n, hand):
    """Reference: rms = sqrt(2) sigma sqrt(1 - 7 / 2N) = 0.9912 sqrt(2) sigma (distance to a
    curve: 2 normal-plane components of the isotropic noise, 7 fitted parameters; module doc).
    Tolerances: ratio rms / that = 1 +- 0.15 for every seed (4 x its 3.6 % scatter), mean over
    the 10 seeds 1 +- 0.04 (3.5 x 3.6 % / sqrt 10). A residual without the cos(gamma) weight
    (axial offset at the same angle) would give sqrt((1 + 1 / cos^2 gamma) / 2) = 1.58 / 1.98 /
    2.82 at gamma = 60 / 67.5 / 75 deg. Measured ratio (seeds 0-9), per case: 0.928-1.035 /
    0.950-1.031 / 0.931-1.037 / 0.934-1.037, means 0.990 / 0.994 / 0.991 / 0.992."""
    p = pitch_of(gamma_deg)
    expected = math.sqrt(2) * SIGMA * math.sqrt(1 - N_PARAMS / (2 * N))
    ratios = np.array([fit_helix(noisy_helix(p, n, hand, seed)[0]).rms / expected
                       for seed in SEEDS])
    assert np.all(np.abs(ratios - 1) < 0.15), ratios
    assert abs(ratios.mean() - 1) < 0.04


@pytest.mark.parametrize("gamma_deg, n, hand", CASES)
def test_reported_rms_is_the_orthogonal_distance_to_the_fitted_helix(gamma_deg, n, hand):
    """Reference: the exact closest-point distances of the points from the helix the fit
    reports (computed here by Newton on the curve parameter, phase re-optimised) and from the
    true helix. Tolerances: reported rms = rms of the exact distances to the fitted helix within
    1 % (the fit's residual is their first-order form; the difference is O(sigma / R)); the
    reported rms <= the exact rms about the true helix + 1 % (the fit is a minimum); about the
    true helix the radial and the binormal components each have rms sigma (isotropic noise in
    the normal plane) within 20 % (4 x their scatter 1 / sqrt(2N) = 5 %). Seed 0; measured per case:
    reported / exact-to-fit 1.0002 / 1.0001 / 1.0001 / 0.9997, reported / exact-to-true
    0.993 / 0.994 / 0.993 / 0.996, radial / sigma 0.995 / 0.972 / 0.995 / 0.924, binormal /
    sigma 0.963 / 0.927 / 0.956 / 1.015."""
    p = pitch_of(gamma_deg)
    pts, Q, t = noisy_helix(p, n, hand, 0)
    f = fit_helix(pts)
    dist, _, _ = offsets_from_fitted_helix(pts, f)
    rms_fit = math.sqrt((dist ** 2).mean())
    assert f.rms == pytest.approx(rms_fit, rel=0.01)
    local = (pts - t) @ Q
    local[:, 1] *= hand
    dist, rad, bin_ = distance_to_helix(local, R, p / (2 * math.pi))
    assert f.rms <= math.sqrt((dist ** 2).mean()) * 1.01
    assert math.sqrt((rad ** 2).mean()) == pytest.approx(SIGMA, rel=0.2)
    assert math.sqrt((bin_ ** 2).mean()) == pytest.approx(SIGMA, rel=0.2)
