"""Verify a proposed design by simulation: run it (2D section for a curvature target, 3D
for a helix or a cone), measure the result with :mod:`groovemorph.analysis` exactly as
``groovemorph analyze`` does, and report target vs achieved with relative errors.

Correction steps (``correct=N``, taken while an error exceeds ``tolerance``, 10 % by
default, the issue's bar): each run gives a pair (m, y) of the model's unscaled prediction
m of the bending measure (kappa_b for a strip or a helix, tan(alpha) for a cone, Eq. 5) and
the achieved y. The next design is re-solved for the m at which y = target
(:func:`correction_scale`): after one run by the secant through the origin (y = c m, exact
for a proportional bias; for Eq. 2 and the gap, kappa ~ 1/(g + w)), after two or more by
the secant in log-log through the last two runs (y = a m^b, exact for a power law). For a
helix, loops and pitch are corrected in the swollen frame, the helix angle by its own secant
(Fig. 3C: the simulated gamma is not pi/2 - beta; :func:`.loop.helix_correction`).

A finished run in the results folder whose stored design and solver settings equal the ones
asked for is reused, not recomputed (an interrupted design loop resumes).
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from ..errors import GroovemorphError, ResumeMismatch

TOLERANCE = 0.10


def rel_error(achieved, target):
    if achieved is None or target is None or not math.isfinite(achieved):
        return None
    return (achieved - target) / target if target else None


def finished_run(design, settings, out) -> dict | None:
    """summary.json of a finished (status ok) run of ``design`` with ``settings`` in ``out``,
    or None: same design (as stored in summary.json), same solver settings up to the
    round-off-only ones (threads, linear solver), same package version."""
    from .. import __version__
    from ..io.results import _clean, summary_if_readable
    from ..solve.settings import key_settings_dict, without_roundoff
    from ..solve.simulate import _design_dict

    s = summary_if_readable(out)
    if s is None:
        return None
    design_json = json.loads(json.dumps(_clean(_design_dict(design))))   # tuples -> lists, as stored
    same = (s.get("status") == "ok" and s.get("version") == __version__ and s.get("design") == design_json
            and without_roundoff(s.get("solver") or {}) == key_settings_dict(settings))
    return s if same else None


def _interrupted_here(out) -> bool:
    """True if ``out`` holds a run of this package version that was interrupted: a verification
    stopped part way continues from its checkpoint when the same command is given again
    (simulate checks that the checkpoint is of the same design and settings). A finished or
    failed run, or another version's, starts afresh."""
    from .. import __version__
    from ..io.checkpoint import FILE
    from ..io.results import summary_if_readable

    s = summary_if_readable(out) or {}
    return (Path(out) / FILE).exists() and s.get("status") == "interrupted" and s.get("version") == __version__


def _simulate(design, settings, out):
    """Run ``design`` into ``out`` (or reuse a finished identical run there) and analyse it:
    (summary, per-step curvature history [1/mm], analysis report, run info)."""
    from ..analysis.report import analyze_results
    from ..analysis.results import open_results
    from ..io.results import read_curvature
    from ..solve.simulate import simulate

    s = finished_run(design, settings, out)
    reused = s is not None
    if reused:
        k = read_curvature(out)[1]
    else:
        try:
            result = simulate(design, settings, out=out, resume=_interrupted_here(out))
        except ResumeMismatch:   # a checkpoint of another design or settings: start afresh
            result = simulate(design, settings, out=out)
        s, k = result.summary, result.curvature
    run = {"results": str(out), "status": s["status"], "error": s["error"], "dim": s["dim"], "dofs": s["dofs"],
           "steps": s["steps"], "reached_time_s": s["reached_time_s"], "wall_time_s": s["wall_time_s"],
           "solver": s["solver"], "reused": reused}
    if s["status"] != "ok":
        raise GroovemorphError(f"verification run failed ({out}): {s['error']}")
    rep = analyze_results(open_results(out), time=design.protocol.end_time)
    (Path(out) / "analysis.json").write_text(json.dumps(rep, indent=2))
    return s, np.atleast_1d(k), rep, run


def measure_curvature(design, settings, out, time=None, half=True):
    """2D run of the strip ``design`` (a half model if ``half``); the end-tangent bending
    curvature [1/mm] at ``time`` [s] (the protocol's end) or, if None, its peak over the run
    (measured on the frames by the analysis; also the per-step value of summary.json)."""
    from ..design.model import Symmetry

    run_design = dataclasses.replace(design, symmetry=Symmetry(x=bool(half)))
    summary, history, rep, run = _simulate(run_design, dataclasses.replace(settings, dim=2), out)
    sc = rep["measures"]["strip_curvature"]
    if time is None:
        kappa, t = sc["peak_curvature_per_mm"], sc["time_of_peak_s"]
        per_step = summary["peak_curvature_per_mm"]
    else:
        t, kappa = sc["time_s"][-1], sc["curvature_per_mm"][-1]
        per_step = float(history[-1])
    return {"kappa_b_per_mm": kappa, "time_s": t, "kappa_b_per_step_per_mm": per_step,
            "half_model": bool(half)}, run


def _measure_3d(design, settings, out, kind):
    """3D run of ``design``; the analysis's ``kind`` block ("helix", "cone") and the run."""
    _, _, rep, run = _simulate(design, dataclasses.replace(settings, dim=3), out)
    block = rep["measures"].get(kind)
    if not block:
        raise GroovemorphError(f"verification: the analysis found no {kind} in {out}")
    return block, run


def measure_helix(design, settings, out):
    """3D run of a helix strip; the analysis's screw measure at the protocol's end (sections
    whole groove periods apart, analysis.screw; the centre-line fit's pitch jumps between ~50
    and ~200 mm below half a turn, docs/inverse.md), with the fit's values next to it."""
    hx, run = _measure_3d(design, settings, out, "helix")
    f, sc = hx["fit"], hx.get("screw") or hx["fit"]
    deg = lambda a: None if a is None else math.degrees(a)  # noqa: E731
    return {"time_s": hx["time_s"], "pitch_mm": sc["pitch"], "loops": sc["loops"], "radius_mm": sc["radius"],
            "helix_angle_deg": deg(sc["gamma"]), "kappa_b_per_mm": sc["kappa_b"], "handedness": sc["handedness"],
            "measure": "screw" if hx.get("screw") else "fit", "section_misfit_mm": sc.get("misfit"),
            "fit_pitch_mm": f["pitch"], "fit_loops": f["loops"], "fit_helix_angle_deg": deg(f["gamma"]),
            "fit_rms_mm": f["rms"]}, run


def measure_cone(design, settings, out):
    """3D run of an annulus sector; the analysis's cone fit and Eq. 6 heights at the end."""
    cn, run = _measure_3d(design, settings, out, "cone")
    m = cn["measures"]
    fit = m.get("cone") or {}
    deg = lambda a: None if a is None else abs(math.degrees(a))  # noqa: E731
    a = fit.get("alpha")
    # the target is an angle magnitude; the sign says which way the sector went (analysis.cone:
    # > 0 when the outer rim rises towards the grooved top face)
    return {"time_s": cn["time_s"], "cone_angle_fit_deg": deg(a),
            "cone_angle_fit_signed_deg": None if a is None else math.degrees(a),
            "outer_rim": None if not a else ("towards the grooved face" if a > 0 else "away from the grooved face"),
            "cone_angle_centre_deg": deg(m.get("alpha_centre")), "cone_angle_edge_deg": deg(m.get("alpha_edge")),
            "height_centre_mm": None if m.get("height_centre") is None else abs(m["height_centre"]),
            "height_edge_mm": None if m.get("height_edge") is None else abs(m["height_edge"]),
            "fit_rms_mm": fit.get("rms")}, run


def correction_scale(points, target: float) -> float:
    """The factor s by which the next design's model must be scaled (the design is re-solved
    for a model value target / s) so that the achieved measure hits ``target``, from
    ``points`` = [(m, y), ...]: unscaled model prediction and achieved value of every run so
    far (all > 0; module docstring). One point: s = y / m. Two or more: y = a m^b through the
    last two, m* = (target / a)^(1/b), s = target / m*. A slope b outside [0.2, 5] (a measure
    that saturates, or responds against the model) falls back to the through-origin secant
    of the last run, s = y_last / m_last: it moves the design on in the model's direction and
    never repeats a design already run (unless that run hit the target)."""
    pts = [(float(m), float(y)) for m, y in points]
    if not pts or any(not (m > 0 and y > 0 and math.isfinite(m) and math.isfinite(y)) for m, y in pts):
        raise GroovemorphError(f"correction: model and achieved values must be positive and finite, got {pts}")
    if len(pts) >= 2:
        (m0, y0), (m1, y1) = pts[-2], pts[-1]
        if m0 != m1:
            b = math.log(y1 / y0) / math.log(m1 / m0)
            if 0.2 <= b <= 5.0:
                m_star = m1 * (target / y1) ** (1.0 / b)
                return target / m_star
    return pts[-1][1] / pts[-1][0]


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
    """The report as JSON, with the version, source and command line that made it (``made_by``)."""
    from ..analysis.report import json_safe
    from ..provenance import made_by

    report = {**report, "made_by": made_by()}
    Path(path).write_text(json.dumps(json_safe(report), indent=2), encoding="utf-8")
