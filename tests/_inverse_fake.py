"""A synthetic strip law for the inverse-design tests: samples that follow Eq. 2 exactly,
kappa_b = A(w, d, t) / (g + w) with A = A0 (d / h) / (1 + w / mm) f(t), f(t) = (t / tau)
exp(1 - t / tau) (peak 1 at t = tau), so interpolated values have known answers."""
import math

import numpy as np

from groovemorph.inverse.strip_law import (StripCache, StripLaw, StripSample, StripSpec, _clean,
                                           default_solver_settings, sample_key)
from groovemorph.materials import preset

A0 = 0.3
TAU = 300.0
TIMES = tuple(float(t) for t in np.linspace(0.0, 720.0, 145))


def f(t):
    t = np.asarray(t, float)
    return (t / TAU) * np.exp(1.0 - t / TAU)


def A_true(w, d, h, t):
    return A0 * (d / h) / (1.0 + w) * f(t)


def kappa_true(w, g, d, h, t):
    return A_true(w, d, h, t) / (g + w)


def spec(material="pasta", thickness=2.0, end=720.0):
    return StripSpec(material=preset(material), thickness=thickness, end_time=end)


def fake_law(sp=None, widths=(0.5, 1.5), gaps=(1.5, 3.0, 6.0), depths=(1.0, 1.5), settings=None, cache_dir=None):
    """The StripLaw of the synthetic samples; with ``cache_dir`` they are also written to a
    cache under the keys the CLI computes (default solver settings), so the CLI finds them."""
    sp = sp or spec()
    settings = settings or default_solver_settings()
    cache = StripCache(cache_dir) if cache_dir is not None else None
    samples = {}
    for w in widths:
        for g in gaps:
            for d in depths:
                key = sample_key(sp, w, g, d, settings)
                k = tuple(float(v) for v in kappa_true(w, g, d, sp.thickness, TIMES))
                s = StripSample(key, _clean(w), _clean(g), _clean(d), TIMES, k)
                samples[(_clean(w), _clean(g), _clean(d))] = s
                if cache is not None:
                    inputs = {**sp.key_data(), "width_mm": _clean(w), "gap_mm": _clean(g), "depth_mm": _clean(d),
                              "solver": {}}
                    tp, kp = s.peak
                    cache.put(s, inputs, {"peak_curvature_per_mm": kp, "time_of_peak_s": tp, "synthetic": True})
    ax = lambda v: tuple(sorted({_clean(x) for x in v}))  # noqa: E731
    return StripLaw(sp, ax(widths), ax(gaps), ax(depths), samples)


def isclose(a, b, rel=1e-12):
    return math.isclose(a, b, rel_tol=rel, abs_tol=0.0)
