"""The fast paths of fit_helix (analysis.helix): the analytic Jacobian against finite
differences, the cheap unwrap against numpy's, the batched start helices against a per-axis
reference, and the stall exit: it ends the flat-valley fits of nearly straight noisy lines and
leaves converging fits untouched."""
import math

import numpy as np
import pytest

import groovemorph.analysis.helix as H
from groovemorph.analysis.helix import fit_helix


def helix(r, p, n, N=100, noise=0.0, seed=0):
    """Points of a helix (radius r, pitch p, n loops) in a random pose, with Gaussian noise."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    th = np.linspace(0, 2 * math.pi * n, N)
    pts = np.column_stack([r * np.cos(th), r * np.sin(th), p * th / (2 * math.pi)])
    return pts @ q.T + rng.normal(size=3) * 10 + noise * rng.normal(size=pts.shape)


def normalised(p):
    q = p - p.mean(axis=0)
    return q / math.sqrt((q ** 2).sum(axis=1).mean())


@pytest.mark.parametrize("seed", range(6))
def test_analytic_jacobian_matches_finite_differences(seed):
    # Central differences (step 1e-6, truncation ~1e-12) at a random parameter point about a
    # random start axis, both frame branches (|a_x| < 0.9 and >= 0.9); max relative difference
    # per column < 1e-6.
    rng = np.random.default_rng(seed)
    q = normalised(helix(5.0, 8.0, 1.3, noise=0.05, seed=seed))
    a0 = np.array([0.95, 0.2, 0.1]) if seed % 2 else rng.normal(size=3)
    a0 /= np.linalg.norm(a0)
    e1, e2 = (v[0] for v in H._frames(a0[None]))
    c0 = 0.1 * rng.normal(size=3)
    prm = 0.05 * rng.normal(size=7)
    prm[4:6] = 1.0 + 0.2 * rng.random(), 0.5 * rng.normal()
    J = H._Model(q, a0, e1, e2, c0).jacobian(prm)
    for k in range(7):
        d = np.zeros(7)
        d[k] = 1e-6
        fd = (H._Model(q, a0, e1, e2, c0).residuals(prm + d) - H._Model(q, a0, e1, e2, c0).residuals(prm - d)) / 2e-6
        assert np.abs(J[:, k] - fd).max() < 1e-6 * np.abs(fd).max()


def test_unwrap_is_numpys():
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.normal(scale=2.0, size=(3, 200)), axis=1)
    raw = np.arctan2(np.sin(t), np.cos(t))
    assert np.allclose(H._unwrap(raw.copy()), np.unwrap(raw, axis=-1), rtol=0, atol=1e-12)


def _reference_start(q, a):
    """Per-axis start (the pre-batching code path): algebraic circle fit (Pratt-type SVD) to
    the projection, then least squares of h = h0 + slope theta; None for a straight one."""
    e1, e2 = (v[0] for v in H._frames(a[None]))
    uv = np.column_stack([q @ e1, q @ e2])
    c = uv.mean(axis=0)
    x, y = (uv - c).T
    z = x * x + y * y
    zm = z.mean()
    M = np.column_stack([(z - zm) / (2 * math.sqrt(zm)), x, y])
    v = np.linalg.svd(M, full_matrices=False)[2][-1]
    a0 = v[0] / (2 * math.sqrt(zm))
    if abs(a0) < 1e-9 / math.sqrt(zm):
        return None
    cu, cv = -v[1:3] / (2 * a0) + c
    r = math.sqrt(v[1] ** 2 + v[2] ** 2 + 4 * a0 * a0 * zm) / (2 * abs(a0))
    C = cu * e1 + cv * e2
    h, _, th = H._geometry(q, a, C)
    h0, slope = np.linalg.lstsq(np.column_stack([np.ones_like(th), th]), h, rcond=None)[0]
    x0 = np.array([0, 0, 0, 0, r, slope, h0])
    res = H._Model(q, a, e1, e2, C).residuals(x0)
    return float(res @ res), C, x0


@pytest.mark.parametrize("cloud", [helix(5.0, 10.0, 0.4, noise=0.02, seed=3),
                                   helix(8.0, 3.0, 2.5, noise=0.05, seed=4)])
def test_batched_starts_match_per_axis_starts(cloud):
    # Same axes kept, same costs, centres and parameters to round-off (1e-9 relative).
    q = normalised(cloud)
    axes = np.array(H._candidate_axes(q))
    batched = {tuple(a): (cost, C, x0) for cost, a, _, _, C, x0 in H._starts(q, axes)}
    ref = [(tuple(a), _reference_start(q, a)) for a in axes]
    ref = {a: s for a, s in ref if s is not None}
    assert batched.keys() == ref.keys()
    for a, (cost, C, x0) in batched.items():
        rc, rC, rx0 = ref[a]
        assert cost == pytest.approx(rc, rel=1e-9, abs=1e-20)
        assert np.allclose(C, rC, rtol=0, atol=1e-9) and np.allclose(x0, rx0, rtol=1e-9, atol=1e-9)


def _counting(monkeypatch):
    calls = {"n": 0}
    residuals = H._Model.residuals

    def counted(self, prm):
        calls["n"] += 1
        return residuals(self, prm)

    monkeypatch.setattr(H._Model, "residuals", counted)
    return calls


def test_stall_ends_the_flat_valley_of_a_nearly_straight_noisy_line(monkeypatch):
    # 100 mm of a helix of radius 100 m (1.6e-4 turns) with 0.1 mm noise, a straight strip's
    # centre line with mesh-scale scatter: without the stall exit each of the 5 refinements
    # runs to MINPACK's 800 evaluations, with it they end after a fraction, at an rms within
    # 1e-6 of the full runs' (their chi^2 differ by << 1).
    pts = helix(1e5, 1000.0, 100 / (2 * math.pi * 1e5), noise=0.1, seed=0)
    calls = _counting(monkeypatch)
    f = fit_helix(pts)
    stalled = calls["n"]
    monkeypatch.setattr(H, "_STALL_GAIN", 0.0)
    calls["n"] = 0
    full = fit_helix(pts)
    assert calls["n"] > 5 * 800 and stalled < calls["n"] / 4
    assert f.rms == pytest.approx(full.rms, rel=1e-6)
    assert f.rms == pytest.approx(math.sqrt(2) * 0.1, rel=0.2)


@pytest.mark.parametrize("cloud", [helix(5.0, 10.0, 0.3, noise=0.02, seed=7),
                                   helix(5.0, 3.0, 3.5, N=200, noise=0.02, seed=3),
                                   helix(40.0, 20.0, 0.35, noise=0.05, seed=5)])
def test_stall_leaves_converging_fits_unchanged(cloud, monkeypatch):
    # Noisy partial loop, several loops, a wide flat arc: identical with the exit disabled.
    f = fit_helix(cloud)
    monkeypatch.setattr(H, "_STALL_GAIN", 0.0)
    g = fit_helix(cloud)
    for key in ("radius", "pitch", "loops", "rms", "gamma"):
        assert getattr(f, key) == pytest.approx(getattr(g, key), rel=1e-12)
    assert f.axis == pytest.approx(g.axis, abs=1e-12)
