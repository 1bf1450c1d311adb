"""Verify a proposed design by simulation: run it (2D section for a curvature target, 3D
for a helix or a cone), measure the result with :mod:`groovemorph.analysis` exactly as
``groovemorph analyze`` does, and report target vs achieved with relative errors.

One correction step (``correct=True``, taken when an error exceeds ``tolerance``, 10 % by
default, the issue's bar): the first run gives the ratio c of achieved to predicted
bending; assuming achieved = c x model near the design (a secant through the origin: for
Eq. 2 and the gap, kappa ~ 1/(g + w)), the design is re-solved for target / c and run
again. For a helix the helix angle gets its own offset (Fig. 3C: the simulated gamma is
not pi/2 - beta): beta_1 = beta_0 + (gamma_0 - gamma_target). For a cone c = tan(alpha_0) /
tan(alpha_model) rescales A(t) (Eq. 5).
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from ..errors import GroovemorphError

TOLERANCE = 0.10


def rel_error(achieved, target):
    if achieved is None or target is None or not math.isfinite(achieved):
        return None
    return (achieved - target) / target if target else None


def _simulate(design, settings, out):
    from ..analysis.report import analyze_results
    from ..analysis.results import open_results
    from ..solve.simulate import simulate

    result = simulate(design, settings, out=out)
    s = result.summary
    rep = analyze_results(open_results(out), time=design.protocol.end_time)
    run = {"results": str(out), "status": s["status"], "error": s["error"], "dim": s["dim"], "dofs": s["dofs"],
           "steps": s["steps"], "reached_time_s": s["reached_time_s"], "wall_time_s": s["wall_time_s"],
           "solver": s["solver"]}
    if s["status"] != "ok":
        raise GroovemorphError(f"verification run failed ({out}): {s['error']}")
    (Path(out) / "analysis.json").write_text(json.dumps(rep, indent=2))
    return result, rep, run


def measure_curvature(design, settings, out, time=None, half=True):
    """2D run of the strip ``design`` (a half model if ``half``); the end-tangent bending
    curvature [1/mm] at ``time`` [s] (the protocol's end) or, if None, its peak over the run
    (measured on the frames by the analysis; also the per-step value of summary.json)."""
    from ..design.model import Symmetry

    run_design = dataclasses.replace(design, symmetry=Symmetry(x=bool(half)))
    result, rep, run = _simulate(run_design, dataclasses.replace(settings, dim=2), out)
    sc = rep["measures"]["strip_curvature"]
    if time is None:
        kappa, t = sc["peak_curvature_per_mm"], sc["time_of_peak_s"]
        per_step = result.summary["peak_curvature_per_mm"]
    else:
        t, kappa = sc["time_s"][-1], sc["curvature_per_mm"][-1]
        per_step = float(result.curvature[-1])
    return {"kappa_b_per_mm": kappa, "time_s": t, "kappa_b_per_step_per_mm": per_step,
            "half_model": bool(half)}, run


def _measure_3d(design, settings, out, kind):
    """3D run of ``design``; the analysis's ``kind`` block ("helix", "cone") and the run."""
    _, rep, run = _simulate(design, dataclasses.replace(settings, dim=3), out)
    block = rep["measures"].get(kind)
    if not block:
        raise GroovemorphError(f"verification: the analysis found no {kind} in {out}")
    return block, run


def measure_helix(design, settings, out):
    """3D run of a helix strip; the analysis's helix fit at the protocol's end."""
    hx, run = _measure_3d(design, settings, out, "helix")
    f = hx["fit"]
    gamma = f["gamma"]
    return {"time_s": hx["time_s"], "pitch_mm": f["pitch"], "loops": f["loops"], "radius_mm": f["radius"],
            "helix_angle_deg": None if gamma is None else math.degrees(gamma), "kappa_b_per_mm": f["kappa_b"],
            "fit_rms_mm": f["rms"], "handedness": f["handedness"]}, run


def measure_cone(design, settings, out):
    """3D run of an annulus sector; the analysis's cone fit and Eq. 6 heights at the end."""
    cn, run = _measure_3d(design, settings, out, "cone")
    m = cn["measures"]
    fit = m.get("cone") or {}
    deg = lambda a: None if a is None else abs(math.degrees(a))  # noqa: E731
    return {"time_s": cn["time_s"], "cone_angle_fit_deg": deg(fit.get("alpha")),
            "cone_angle_centre_deg": deg(m.get("alpha_centre")), "cone_angle_edge_deg": deg(m.get("alpha_edge")),
            "height_centre_mm": None if m.get("height_centre") is None else abs(m["height_centre"]),
            "height_edge_mm": None if m.get("height_edge") is None else abs(m["height_edge"]),
            "fit_rms_mm": fit.get("rms")}, run


def compare(target: dict, achieved: dict, pairs) -> dict:
    """{name: {target, achieved, rel_error}} for (name, target key, achieved key) in pairs."""
    out = {}
    for name, tk, ak in pairs:
        t, a = target.get(tk), achieved.get(ak)
        out[name] = {"target": t, "achieved": a, "rel_error": rel_error(a, t)}
    return out


def within(comparison: dict, names, tolerance=TOLERANCE) -> bool:
    errs = [comparison[n]["rel_error"] for n in names]
    return all(e is not None and abs(e) <= tolerance for e in errs)


def write_report(path, report: dict) -> None:
    from ..analysis.report import json_safe

    Path(path).write_text(json.dumps(json_safe(report), indent=2), encoding="utf-8")
