"""Pure checks behind the validation verdicts: trend directions, the Eq. 2 fit, peaks,
relative agreement. Numbers in, verdicts out; no solver here (unit-tested on synthetic data)."""
from __future__ import annotations

import math

import numpy as np

#: relative change below which two neighbouring values count as equal (a flat trend)
FLAT_TOL = 1e-3


def trend(params, values, flat_tol: float = FLAT_TOL) -> str:
    """Direction of ``values`` as ``params`` grow: "increasing", "decreasing", "flat" (every
    step changes by less than ``flat_tol`` relative to the largest |value|) or "mixed"
    (non-monotone). Needs >= 2 points; NaN anywhere -> "mixed"."""
    p = np.asarray(params, dtype=float)
    v = np.asarray(values, dtype=float)
    if p.shape != v.shape or p.size < 2:
        raise ValueError(f"trend: need >= 2 (param, value) pairs of equal length, got {p.size} and {v.size}")
    if not np.all(np.isfinite(v)):
        return "mixed"
    v = v[np.argsort(p, kind="stable")]
    scale = float(np.max(np.abs(v))) or 1.0
    steps = np.diff(v) / scale
    sig = steps[np.abs(steps) > flat_tol]
    if sig.size == 0:
        return "flat"
    if np.all(sig > 0):
        return "increasing"
    if np.all(sig < 0):
        return "decreasing"
    return "mixed"


def trend_verdict(params, values, expect: str, flat_tol: float = FLAT_TOL) -> tuple[str, str]:
    """(status, observed direction) for a trend the paper states: ``expect`` is
    "increasing" or "decreasing" (of values with params). The opposite monotone direction is
    "reversed" (a failure of the suite); flat or non-monotone is "differs"."""
    if expect not in ("increasing", "decreasing"):
        raise ValueError(f"expect must be 'increasing' or 'decreasing', got {expect!r}")
    got = trend(params, values, flat_tol)
    if got == expect:
        return "match", got
    if got in ("increasing", "decreasing"):
        return "reversed", got
    return "differs", got


def inverse_period_fit(gaps, width, kappas) -> dict:
    """Eq. 2, kappa_b = A / (g + w), fitted through the origin (models.cone.fit_A): {"A": [-],
    "r2": R^2 about the mean of kappa, "free": the two-parameter fit kappa = a + b / (g + w)
    (a [1/mm], b [-], its R^2) to show whether an offset is needed}. gaps, width [mm]."""
    from ..models.cone import fit_A

    g = np.asarray(gaps, dtype=float)
    k = np.asarray(kappas, dtype=float)
    A, r2 = fit_A(g, width, k)
    x = 1.0 / (g + width)
    out = {"A": A, "r2": r2}
    if np.ptp(x) > 0 and g.size >= 3:
        b, a = np.polyfit(x, k, 1)
        res = k - (a + b * x)
        tot = float(np.sum((k - k.mean()) ** 2))
        out["free"] = {"a_per_mm": float(a), "b": float(b),
                       "r2": 1.0 - float(res @ res) / tot if tot > 0 else math.nan}
    return out


def peak(times, values) -> dict:
    """Largest value (signed, the maximum) of a history: {"value", "time_s", "interior": True
    if it lies strictly inside the run, i.e. the history rises and then falls}."""
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.size == 0:
        return {"value": math.nan, "time_s": math.nan, "interior": False}
    i = int(np.nanargmax(v))
    return {"value": float(v[i]), "time_s": float(t[i]), "interior": bool(0 < i < t.size - 1 and v[-1] < v[i])}


def value_at(times, values, t: float) -> float:
    """Linear interpolation of a history at time ``t`` [s]; NaN outside the run."""
    tt = np.asarray(times, dtype=float)
    if tt.size == 0 or t < tt[0] or t > tt[-1]:
        return math.nan
    return float(np.interp(t, tt, np.asarray(values, dtype=float)))


def first_crossing(times, values, level: float) -> float:
    """First time [s] a history reaches ``level`` (linear interpolation); NaN if never."""
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    above = np.flatnonzero(v >= level)
    if above.size == 0:
        return math.nan
    i = int(above[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - v[i - 1]) * (t[i] - t[i - 1]) / (v[i] - v[i - 1]))


def relative_difference(ours: float, paper: float) -> float:
    """(ours - paper) / |paper|."""
    return (ours - paper) / abs(paper)


def agreement(ours: float, paper: float, rel_tol: float) -> str:
    """"match" if |ours - paper| <= rel_tol |paper|, else "differs" (NaN -> "differs")."""
    if not (math.isfinite(ours) and math.isfinite(paper)):
        return "differs"
    return "match" if abs(ours - paper) <= rel_tol * abs(paper) else "differs"


def rises_returns_reverses(times, values, switch_time: float, return_fraction: float = 0.5) -> dict:
    """Fig. 1A/1D: a swell-then-deswell history bends one way (positive peak before the
    switch), comes back (after the switch it drops below ``return_fraction`` of that peak)
    and reverses (a negative minimum after the switch). Returns the numbers and the three
    booleans."""
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    before, after = t <= switch_time, t > switch_time
    out = {"peak_per_mm": math.nan, "time_of_peak_s": math.nan, "min_after_switch_per_mm": math.nan,
           "time_of_min_s": math.nan, "rises": False, "returns": False, "reverses": False}
    if not np.any(before):
        return out
    i = int(np.argmax(np.where(before, v, -np.inf)))
    out.update(peak_per_mm=float(v[i]), time_of_peak_s=float(t[i]), rises=bool(v[i] > 0))
    if np.any(after):
        j = int(np.argmin(np.where(after, v, np.inf)))
        out.update(min_after_switch_per_mm=float(v[j]), time_of_min_s=float(t[j]),
                   returns=bool(v[j] < return_fraction * v[i]), reverses=bool(v[j] < 0))
    return out
