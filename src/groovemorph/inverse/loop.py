"""The design loops behind ``groovemorph design``: target -> design (geometric model + strip
law) -> optional verification by simulation -> optional correction steps (``correct``: how
many; see :mod:`.verify`). Each returns (final design, JSON-ready report)."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from ..design.model import Protocol, Stage
from ..errors import GroovemorphError
from .cone import ConeTarget, design_cone
from .curvature import OutOfReach, solve_curvature
from .helix import HelixTarget, design_helix
from .limits import FabricationLimits
from .secant import HelixRun, next_knobs
from .strip_law import StripLaw, strip_design
from .verify import TOLERANCE, compare, correction_scale, measure_cone, measure_curvature, measure_helix, within


def _law_info(law: StripLaw, cache) -> dict:
    return {"material": law.spec.material.name, "thickness_mm": law.spec.thickness, "end_time_s": law.spec.end_time,
            "n_grooves": law.spec.n_grooves, "half_model": law.spec.half, "widths_mm": law.widths,
            "gaps_mm": law.gaps, "depths_mm": law.depths, "samples": law.rows(),
            "cache": None if cache is None else str(cache)}


def _best(iterations, names):
    def err(it):
        c = it.get("comparison")
        if not c:
            return math.inf
        return max(abs(c[n]["rel_error"]) if c[n]["rel_error"] is not None else math.inf for n in names)
    return min(range(len(iterations)), key=lambda i: err(iterations[i]))


def _steps(correct) -> int:
    """Number of runs: 1 + the correction steps (``correct``: bool or int >= 0)."""
    n = int(correct)
    if n < 0:
        raise GroovemorphError(f"correction steps: {correct!r} must be >= 0")
    return 1 + n


def curvature_loop(law: StripLaw, target: float, time: float | None, limits: FabricationLimits, fixed: dict,
                   verify_settings=None, results_dir=None, name: str = "curvature_design", correct: int = 0,
                   half: bool = True, tolerance: float = TOLERANCE, cache=None):
    """A strip whose bending curvature is ``target`` [1/mm] at ``time`` [s] (None: at its
    peak). With ``verify_settings`` the design is run in 2D into ``results_dir``/iter_N."""
    report = {"kind": "curvature", "target": {"kappa_b_per_mm": target, "time_s": time, "at_peak": time is None},
              "limits": limits.to_dict(), "law": _law_info(law, cache), "iterations": []}
    scale, designs, points, runs = 1.0, [], [], _steps(correct)
    for it in range(runs):
        sol = _corrected(it, report, lambda: solve_curvature(law, target / scale, time, limits, **fixed))
        if sol is None:
            break
        design = strip_design(law.spec, sol.width, sol.gap, sol.depth, name=name, end_time=sol.time, half=False)
        entry = {"design": {**sol.to_dict(), "length_mm": design.sheet.outline.length}, "kappa_scale": scale}
        designs.append(design)
        report["iterations"].append(entry)
        if verify_settings is None:
            break
        run_design = design if time is not None else dataclasses.replace(
            design, protocol=Protocol((Stage("swell", law.t_max),)))
        achieved, run = measure_curvature(run_design, verify_settings, Path(results_dir) / f"iter_{it}",
                                          time=time, half=half)
        entry.update(achieved=achieved, run=run,
                     comparison=compare({"kappa": target}, achieved, [("kappa_b", "kappa", "kappa_b_per_mm")]))
        if within(entry["comparison"], ["kappa_b"], tolerance) or it == runs - 1:
            break
        if not achieved["kappa_b_per_mm"] > 0:
            report["note"] = "no correction: the verified curvature has the wrong sign"
            break
        points.append((sol.kappa, achieved["kappa_b_per_mm"]))   # (law, achieved) kappa_b
        scale = correction_scale(points, target)
    return _finish(report, designs, ["kappa_b"], tolerance)


def _corrected(it, report, make):
    """``make()`` for iteration ``it``; a correction (it > 0) that is out of reach ends the loop
    with a note instead of an error, so the verified first design and its report are kept."""
    try:
        return make()
    except GroovemorphError as exc:
        if it == 0:
            raise
        report["note"] = f"correction step out of reach: {exc}"
        return None


def _with_mesh(design, mesh):
    return design if mesh is None else dataclasses.replace(design, mesh=mesh)


def _finish(report, designs, names, tolerance):
    its = report["iterations"]
    if "comparison" in its[-1] or any("comparison" in i for i in its):
        k = _best([i for i in its], names)
        report["chosen_iteration"] = k
        report["final"] = its[k]["comparison"]
        report["within_tolerance"] = within(its[k]["comparison"], names, tolerance)
        report["tolerance"] = tolerance
        return designs[k], report
    report["chosen_iteration"] = len(its) - 1
    return designs[-1], report


def helix_loop(law: StripLaw, target: HelixTarget, time: float | None, limits: FabricationLimits, fixed: dict,
               strip_width: float = 5.0, verify_settings=None, results_dir=None, name: str = "helix_design",
               correct: int = 0, tolerance: float = TOLERANCE, cache=None, mesh=None):
    """A strip of ``target.length`` that coils into ``target.loops`` turns of ``target.pitch``
    at ``time`` [s] (None: the predicted peak of its bending). Verification: 3D, with the
    design's mesh settings replaced by ``mesh`` (a MeshSettings) if given. Corrections: after
    the first run :func:`helix_correction` (one ratio per knob), from two runs on the 2 x 2
    secant model of :mod:`.secant` over all runs (gap and beta together; its fit and trust
    region are in the report's ``secant`` entries)."""
    report = {"kind": "helix", "target": target.to_dict(), "limits": limits.to_dict(),
              "law": _law_info(law, cache), "iterations": []}
    scale, offset, designs, runs = 1.0, 0.0, [], _steps(correct)
    kappa_points, gamma_points, runs_so_far = [], [], []
    pairs = [("pitch", "pitch_mm", "pitch_mm"), ("loops", "loops", "loops")]
    for it in range(runs):
        made = _corrected(it, report, lambda: _reachable_helix(target, law, limits, time, strip_width, name, scale,
                                                               offset, fixed, it))
        if made is None:
            break
        design, sol, pred, clamped = made
        design = _with_mesh(design, mesh)
        beta = design.grooves[0].angle
        entry = {"design": {**sol.to_dict(), "groove_angle_deg": math.degrees(beta), "strip_width_mm": strip_width},
                 "prediction_eq1": pred, "kappa_scale": scale, "gamma_offset_deg": math.degrees(offset)}
        if clamped:
            entry["clamped"] = clamped
        designs.append(design)
        report["iterations"].append(entry)
        if verify_settings is None:
            break
        achieved, run = measure_helix(design, verify_settings, Path(results_dir) / f"iter_{it}")
        entry.update(achieved=achieved, run=run, comparison=compare(target.to_dict(), achieved, pairs))
        developed = developed_length(achieved)
        if developed is not None:
            entry["developed_length_mm"] = developed
        if within(entry["comparison"], ["pitch", "loops"], tolerance) or it == runs - 1:
            break
        try:
            scale, offset = helix_correction(target, achieved, sol.kappa, beta, kappa_points, gamma_points)
        except GroovemorphError as exc:
            report["note"] = f"no correction: {exc}"
            break
        if target.pitch > 0 and (achieved.get("pitch_mm") or 0) > 0:
            runs_so_far.append(HelixRun(sol.kappa, math.degrees(beta), achieved["loops"], achieved["pitch_mm"],
                                        achieved["helix_angle_deg"], developed))
        if len(runs_so_far) >= 2:
            try:
                kappa_next, beta_next, info = next_knobs(runs_so_far, target.loops, target.pitch)
            except ValueError as exc:
                entry["secant"] = {"fallback": str(exc)}
            else:
                scale, offset = target.kappa_b / kappa_next, math.radians(beta_next) - target.groove_angle
                entry["secant"] = {**info, "next_kappa_law_per_mm": kappa_next, "next_beta_deg": beta_next}
    return _finish(report, designs, ["pitch", "loops"], tolerance)


def _reachable_helix(target, law, limits, time, strip_width, name, scale, offset, fixed, it):
    """design_helix's (design, solution, prediction) and a note (None: as asked): a correction
    (it > 0) whose law curvature is out of the law's reach is made at the nearest reachable
    one instead, so the loop goes on along beta at the fabrication limit rather than stopping
    (the full-turn helix of docs/inverse.md asked for 0.101 /mm of a law reaching 0.073 /mm
    after its first run)."""
    try:
        return (*design_helix(target, law, limits, time, strip_width, name, scale, offset, **fixed), None)
    except OutOfReach as exc:
        if it == 0 or exc.reach is None:
            raise
        asked = target.kappa_b / scale
        lo, hi = exc.reach
        kappa = min(max(asked, lo * (1 + 1e-6)), hi * (1 - 1e-6))
        note = f"law curvature {asked:.4g} 1/mm out of reach ({lo:.4g} to {hi:.4g}): made at {kappa:.4g}"
        return (*design_helix(target, law, limits, time, strip_width, name, target.kappa_b / kappa, offset, **fixed),
                note)


#: two helix runs count as "the same beta" / "the same gap" for a secant between them (helix_correction)
SAME_BETA_DEG = 1.0
SAME_KAPPA = 0.1


def _comparable(points, same) -> list:
    """(model, achieved) pairs for correction_scale from (model, achieved, other knob) triples:
    the last two when ``same(other_last, other_before)``, else the last one alone."""
    if len(points) >= 2 and same(points[-1][2], points[-2][2]):
        return [p[:2] for p in points[-2:]]
    return [points[-1][:2]]


def developed_length(achieved: dict) -> float | None:
    """lambda L = 2 pi n / kappa_b [mm]: the developed length of a measured helix (the swollen
    strip), None without positive loops and kappa_b."""
    n_a, k_a = achieved.get("loops"), achieved.get("kappa_b_per_mm")
    return 2.0 * math.pi * n_a / k_a if (n_a and n_a > 0 and k_a and k_a > 0) else None


def helix_correction(target: HelixTarget, achieved: dict, kappa_law: float, beta: float, kappa_points: list,
                     gamma_points: list) -> tuple[float, float]:
    """(kappa_scale, gamma_offset [rad]) for the next helix design from a verification run
    (``achieved``: loops n_a, pitch, helix angle gamma_a [deg], fitted kappa_b) of a design
    with law curvature ``kappa_law`` and grooves at ``beta``; appends this run to the
    (model, achieved) point lists. In the swollen frame: the helix's developed length is
    lambda L = 2 pi n_a / kappa_b (the sheet swells: lambda ~ 1.25 on the 60 mm PDMS strips of
    docs/inverse.md at their peak), so

    * loops: n = L kappa_eff / 2 pi with kappa_eff = 2 pi n_a / L, the as-made-length
      curvature the run delivered; the law curvature is corrected by :func:`correction_scale`
      on (kappa_law, kappa_eff) towards Eq. 1's kappa_b = 2 pi n / L;
    * pitch: the axial length n p = lambda L sin(gamma) asks for sin(gamma_t) = n p / (lambda L);
      the helix angle the grooves give is corrected on (ideal gamma_bar = pi/2 - beta, gamma_a)
      towards gamma_t, again by :func:`correction_scale`: through the origin after one run
      (gamma = 0 at beta = 90 deg by symmetry), then a power law through the last two.

    A power law through two runs is used only when they differ mainly in the knob being
    corrected (the curvature's: beta within SAME_BETA_DEG; the helix angle's: the law
    curvature, i.e. the gap, within SAME_KAPPA): the loops depend on beta as well as on the
    gap, so a secant between runs that moved both reads the beta effect as the gap's (a loop of
    docs/inverse.md, session 7: 0.21 -> 0.22 loops while g and beta both moved sent the gap
    from 4.6 to 1.6 mm). Otherwise the last run's ratio (through the origin) is used.
    Raises GroovemorphError when the run gives no usable fit or the pitch is out of reach."""
    n_a, g_a = achieved.get("loops"), achieved.get("helix_angle_deg")
    developed = developed_length(achieved)                       # lambda L [mm]
    if developed is None or g_a is None or g_a < 0:
        raise GroovemorphError("the verification gave no usable helix measure")
    kappa_points.append((kappa_law, 2.0 * math.pi * n_a / target.length, beta))
    scale = correction_scale(_comparable(kappa_points, lambda a, b: abs(a - b) <= math.radians(SAME_BETA_DEG)),
                             target.kappa_b)
    sin_t = target.loops * target.pitch / developed
    if sin_t >= 1.0:
        raise GroovemorphError(f"pitch out of reach: {target.loops:g} loops of {target.pitch:g} mm need an axial "
                               f"length of {target.loops * target.pitch:.4g} mm, the swollen strip is {developed:.4g} mm")
    gamma_bar = 0.5 * math.pi - beta
    if target.pitch == 0.0 or gamma_bar <= 0.0 or g_a <= 0.0:
        return scale, beta - target.groove_angle   # a ring (or beta = 90 deg): keep beta
    gamma_points.append((gamma_bar, math.radians(g_a), kappa_law))
    same_gap = _comparable(gamma_points, lambda a, b: abs(a / b - 1.0) <= SAME_KAPPA)
    gamma_bar_next = math.asin(sin_t) / correction_scale(same_gap, math.asin(sin_t))
    if not 0.0 < gamma_bar_next < 0.5 * math.pi:
        raise GroovemorphError(f"pitch out of reach: the grooves would need an ideal helix angle of "
                               f"{math.degrees(gamma_bar_next):.3g} deg (beta outside (0, 90) deg)")
    return scale, (0.5 * math.pi - gamma_bar_next) - target.groove_angle


#: a cone fit this close to 90 deg is a cylinder (apex at infinity): nothing to scale A(t) by
DEGENERATE_CONE_DEG = 85.0


def cone_loop(law: StripLaw, target: ConeTarget, time: float | None, limits: FabricationLimits, fixed: dict,
              verify_settings=None, results_dir=None, name: str = "cone_design", correct: int = 0,
              tolerance: float = TOLERANCE, cache=None, a_store=None, mesh=None):
    """An annulus sector that morphs into a frustum of ``target.cone_angle`` at ``time`` [s]
    (None: the time of the largest A(t)). Verification: 3D, cone fit of the analysis, with
    the design's mesh settings replaced by ``mesh`` (a MeshSettings) if given."""
    report = {"kind": "cone", "target": target.to_dict(), "limits": limits.to_dict(),
              "law": _law_info(law, cache), "A_store": None if a_store is None else str(a_store), "iterations": []}
    scale, designs, points, runs = 1.0, [], [], _steps(correct)
    tan_target = math.tan(target.cone_angle)
    pairs = [("cone_angle", "cone_angle_deg", "cone_angle_fit_deg"), ("height_centre", "height_mm", "height_centre_mm"),
             ("height_edge", "height_mm", "height_edge_mm")]
    judged = ["height_centre", "height_edge"] if target.given == "height" else ["cone_angle"]   # what was asked for
    span = target.outer_radius - target.inner_radius
    for it in range(runs):
        made = _corrected(it, report, lambda: design_cone(target, law, limits, time, name, scale, a_store=a_store,
                                                          **fixed))
        if made is None:
            break
        design, info = made
        design = _with_mesh(design, mesh)
        designs.append(design)
        entry = {"design": info}
        report["iterations"].append(entry)
        if verify_settings is None:
            break
        achieved, run = measure_cone(design, verify_settings, Path(results_dir) / f"iter_{it}")
        entry.update(achieved=achieved, run=run, comparison=compare(target.to_dict(), achieved, pairs))
        if within(entry["comparison"], judged, tolerance) or it == runs - 1:
            break
        a = achieved["cone_angle_fit_deg"]
        if target.given == "height":   # corrected by the angle the heights make (Eq. 6), not the fit's
            hs = [achieved.get(k) for k in ("height_centre_mm", "height_edge_mm")]
            a = math.degrees(math.asin(min(1.0, 0.5 * sum(hs) / span))) if all(h and h > 0 for h in hs) else None
        if not a:
            report["note"] = "no correction: the verification gave no cone fit"
            break
        if a >= DEGENERATE_CONE_DEG:
            report["note"] = (f"no correction: the verified sector is no cone (fit alpha = {a:.1f} deg, the limit of a "
                              "cylinder: it curls about an axis in its plane)")
            break
        points.append((tan_target / scale, math.tan(math.radians(a))))   # (law A / Delta theta, achieved) tan(alpha)
        scale = correction_scale(points, tan_target)
    designs_and_report = _finish(report, designs, judged, tolerance)
    _note_disagreeing_measures(report, judged, tolerance)
    return designs_and_report


def _note_disagreeing_measures(report, judged, tolerance) -> None:
    """A note when the verdict's measure met the target but the cone's other measures (the fit's
    angle, the Eq. 6 heights) miss it by more than the tolerance: the sector did not morph into a
    clean frustum, and the verdict holds for the measure asked for only."""
    final = report.get("final")
    if not final or not report.get("within_tolerance"):
        return
    off = [f"{n} {100 * c['rel_error']:+.0f} %" for n, c in final.items()
           if n not in judged and c.get("rel_error") is not None and abs(c["rel_error"]) > tolerance]
    if off:
        note = (f"the {'heights' if judged != ['cone_angle'] else 'cone fit'} met the target, the other measures "
                f"not ({', '.join(off)}): Eq. 6 takes the as-made radii of a sheet that swells, and the sector is "
                "no clean frustum; the verdict holds for the measure asked for (docs/inverse.md, Verification)")
        report["note"] = note if not report.get("note") else f"{report['note']}; {note}"

