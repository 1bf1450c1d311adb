"""2D strip claims: Fig. 1A/1D (swell -> deswell), Fig. 2B / S3 (four groove sweeps of
pasta strips), the pasta's time of peak (Applications), Fig. 2C / S2B (frustum vs cuboid
grooves) and Fig. 3B (kappa_b of the beta = 90 deg PDMS strip at 56 s).

All strips are 2D plane-strain sections (beta = 90 deg grooves across the strip: the
section is the reduced model, the 2D-vs-3D cross-check in tests/test_solve_plane_strain_3d.py),
as half models about x = L/2; Fig. 3B also runs the section with a free width and, in the full
mode, the 3D quarter strip (strip_3d_run), which the 3D rows use for their strip curvatures. Curvature: the paper's end-tangent measure (Supplementary Text)
of the smooth face, positive when the grooved face becomes concave.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..design.model import Rectangle, Sheet, shorten
from . import plots
from .base import Case, CaseResult
from .runner import arrays
from .trends import first_crossing, peak, rises_returns_reverses, trend_verdict, value_at

# -- designs ---------------------------------------------------------------------------------


def _example(name):
    from ..design import load
    from ..examples import example_path

    return load(example_path(name))


def strip_design(base: str, *, width=None, gap=None, depth=None, thickness=None, length=None, wall_tilt=None,
                 count=None, name=None):
    """A built-in strip example with its (single) groove group and sheet changed [mm, rad]."""
    d = _example(base)
    g = d.grooves[0]
    g = dataclasses.replace(g, **{k: v for k, v in (("width", width), ("gap", gap), ("depth", depth),
                                                     ("wall_tilt", wall_tilt), ("count", count)) if v is not None})
    o = d.sheet.outline
    sheet = Sheet(Rectangle(length if length is not None else o.length, o.width),
                  thickness if thickness is not None else d.sheet.thickness)
    return dataclasses.replace(d, sheet=sheet, grooves=(g,), name=name or d.name)


def _fmt(x, digits=3):
    return "nan" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def _run_line(run, label=None):
    return {"label": label or run.get("label"), "mesh": run.get("mesh"), "status": run.get("status"),
            "cpu_s": run.get("cpu_s"), "error": run.get("error"), "code": run.get("code")}


def _failed(case_id, runs):
    bad = [r for r in runs if r.get("status") != "ok"]
    if not bad:
        return None
    return CaseResult(case_id, "failed", f"{len(bad)} run(s) failed: " + "; ".join(
        f"{r.get('label')}: {r.get('error')}" for r in bad), why="solver failure", runs=[_run_line(r) for r in runs])


# -- Fig. 1A/1D ---------------------------------------------------------------------------------

def run_fig1(ctx) -> CaseResult:
    d = _example("movie_s2_strip")
    switch = d.protocol.stages[0].duration
    end = 750.0 if ctx.quick else d.protocol.end_time
    d = shorten(d, end)
    run = ctx.strip(d, f"Movie S2 PDMS strip 0-{end:.0f} s")
    bad = _failed("fig1-swell-deswell", [run])
    if bad:
        return bad
    t, k = arrays(run, "times", "curvature")
    m = rises_returns_reverses(t, k, switch)
    ok = m["rises"] and m["returns"] and m["reverses"]
    ours = (f"peak {_fmt(m['peak_per_mm'])} /mm at {_fmt(m['time_of_peak_s'])} s (swelling, toward the grooves); "
            f"after the switch to air at {switch:.0f} s it reverses to {_fmt(m['min_after_switch_per_mm'])} /mm at "
            f"{_fmt(m['time_of_min_s'])} s")
    why = ("rises, returns and reverses as in Fig. 1A/1D" if ok else
           "missing: " + ", ".join(s for s in ("rises", "returns", "reverses") if not m[s]))
    after = m["time_of_min_s"] - switch
    neg = np.flatnonzero((t > switch) & (k < 0))
    m["time_of_zero_crossing_s"] = float(t[neg[0]]) if neg.size else math.nan
    at_end = math.isfinite(m["time_of_min_s"]) and m["time_of_min_s"] >= t[-1] - 1e-9
    why += (f". Timing differs: the experiment peaks after about 6 min and, out of the solvent, is flat again after "
            f"2-3 min and most reversed 1-2 min later (Supplementary Text, 'Triggering setup and conditions'); ours peaks at {_fmt(m['time_of_peak_s'] / 60, 2)} min, "
            f"crosses zero {_fmt((m['time_of_zero_crossing_s'] - switch) / 60, 2)} min after the switch and is most reversed "
            + (f"at the end of the run ({_fmt(after / 60, 2)} min after the switch)" if at_end else
               f"{_fmt(after / 60, 2)} min after it")
            + ". Not investigated; candidates: the unconverged bulk mesh (docs/convergence.md) and the surface time "
            "t_d = 16 s of Table S1, which the paper fitted \"to match the morphing of the structures\"")
    png = plots.histories(ctx.out, "fig1_swell_deswell.png", [("end-tangent (paper's method)", t, k),
                          ("circle fit", t, run["curvature_fit"])], vlines=[(switch, "solvent -> air")],
                          title="Fig. 1A/1D: Movie S2 PDMS strip, swell then deswell")
    return CaseResult("fig1-swell-deswell", "match" if ok else "reversed", ours, why, numbers=m,
                      runs=[_run_line(run)], plots=[png])


# -- Fig. 2B / S3 sweeps --------------------------------------------------------------------------

PASTA_BASE = {"width": 1.5, "gap": 1.5, "depth": 1.0, "thickness": 2.0}
# quick: two values far apart (the coarse quick mesh resolves a 0.5 mm change of width, not a
# 1.0 vs 1.5 mm one) and, for the gap, the 1.5-2.5 mm range where the paper's dough and
# simulations agree (Fig. 2B text); full adds the third value (g = 1 mm: below the range)
SWEEPS = {   # parameter -> (quick values, full values) [mm]; the base value is in both
    "width": ((0.5, 1.5), (0.5, 1.0, 1.5)),
    "gap": ((1.5, 2.5), (1.0, 1.5, 2.5)),
    "depth": ((0.6, 1.0), (0.6, 0.8, 1.0)),
    "thickness": ((1.6, 2.0), (1.6, 2.0, 2.4)),
}
SWEEP_FIG = {"width": "Fig. 2B, S3A", "gap": "Fig. S3B", "depth": "Fig. S3C", "thickness": "Fig. S3D"}
SWEEP_LABEL = {"width": "groove width w", "gap": "groove gap g", "depth": "groove depth d",
               "thickness": "total height h (base h - d)"}


def pasta_strip_run(ctx, **over):
    p = {**PASTA_BASE, **over}
    d = strip_design("pasta_strip", **p, name="pasta_strip_" + "_".join(f"{k}{v:g}" for k, v in p.items()))
    label = "pasta strip " + ", ".join(f"{k[0]} = {v:g}" for k, v in p.items()) + " mm"
    return ctx.strip(d, label)


def _sweep_case(param):
    case_id = f"fig2b-{param}"

    def run(ctx) -> CaseResult:
        values = SWEEPS[param][0 if ctx.quick else 1]
        runs = [pasta_strip_run(ctx, **{param: v}) for v in values]
        bad = _failed(case_id, runs)
        if bad:
            return bad
        peaks = [peak(*arrays(r, "times", "curvature")) for r in runs]
        kp = [p["value"] for p in peaks]
        status, got = trend_verdict(values, kp, "decreasing")
        pairs = ", ".join(f"{v:g} mm: {k:.4f}" for v, k in zip(values, kp))
        ours = f"peak kappa_b {pairs} /mm ({got} with {SWEEP_LABEL[param]})"
        if status == "match":
            why = f"curvature grows as {SWEEP_LABEL[param]} decreases"
        elif status == "reversed":
            why = (f"our peak curvature grows with {SWEEP_LABEL[param]}: the opposite of the paper's statement")
            if param == "depth":
                why += ("; a deeper groove leaves a thinner base under the swelling protrusions, and our gel "
                        "model (no contact, Table S1) bends more for it; why the paper's strips behave "
                        "otherwise is not known to us")
        else:
            i = int(np.argmax(kp))
            why = (f"no monotone trend ({got}): the peak curvature is largest at {param} = {values[i]:g} mm and falls "
                   "on both sides")
            if param == "gap":
                why += (". The paper sees a stop at small gaps from colliding grooves, which our solver (no contact) "
                        "cannot produce; the drop we find at small gaps comes from the diffusion-deformation model itself "
                        "(possibly narrower protrusions swelling through sooner, leaving less mismatch with the base; "
                        "not investigated)")
        png = plots.trend(ctx.out, f"fig2b_{param}.png", values, kp, xlabel=f"{SWEEP_LABEL[param]} [mm]",
                          title=f"{SWEEP_FIG[param]}: pasta strips, peak curvature")
        hist = plots.histories(ctx.out, f"fig2b_{param}_histories.png",
                               [(f"{param} = {v:g} mm", r["times"], r["curvature"]) for v, r in zip(values, runs)],
                               title=f"{SWEEP_FIG[param]}: pasta strips, curvature vs time")
        return CaseResult(case_id, status, ours, why,
                          numbers={"parameter": param, "values_mm": list(values), "peak_curvature_per_mm": kp,
                                   "time_of_peak_s": [p["time_s"] for p in peaks], "direction": got},
                          runs=[_run_line(r) for r in runs], plots=[png, hist])

    return Case(case_id, SWEEP_FIG[param],
                f"Pasta strips: the maximum bending curvature increases as the {SWEEP_LABEL[param]} decreases "
                f"(Table S1 pasta; the paper states no pasta-strip geometry: ours is the Movie S2 strip, 25.5 x 5 x 2 mm, w = g = 1.5 mm, d = 1 mm)", run,
                order=20 + list(SWEEPS).index(param))


# -- pasta time of peak -----------------------------------------------------------------------------

def run_pasta_peak(ctx) -> CaseResult:
    runs = [pasta_strip_run(ctx)]
    for param, (qv, fv) in SWEEPS.items():
        for v in (qv if ctx.quick else fv):
            if v != PASTA_BASE[param]:
                runs.append(pasta_strip_run(ctx, **{param: v}))
    bad = _failed("pasta-peak-time", runs)
    if bad:
        return bad
    peaks = [peak(*arrays(r, "times", "curvature")) for r in runs]
    tmin = [p["time_s"] / 60 for p in peaks]
    interior = [p["interior"] for p in peaks]
    base = tmin[0]
    inside = [7.0 <= t <= 12.0 and i for t, i in zip(tmin, interior)]
    status = "match" if all(inside) else "differs"
    ours = (f"base strip peaks at {base:.1f} min; all {len(runs)} pasta strips: {min(tmin):.1f}-{max(tmin):.1f} min"
            + ("" if all(interior) else " (some histories still rise at 12 min)"))
    why = ("every peak inside 7-12 min" if all(inside) else
           f"{sum(not x for x in inside)} of {len(runs)} peaks outside 7-12 min (or not a peak within the 12 min run)")
    return CaseResult("pasta-peak-time", status, ours, why,
                      numbers={"time_of_peak_min": tmin, "interior_peak": interior, "labels": [r["label"] for r in runs]},
                      runs=[_run_line(r) for r in runs])


# -- Fig. 2C / S2B frustum vs cuboid -------------------------------------------------------------------

FRUSTUM_TILT_DEG = 10.0   # chosen: the paper gives no angle; 0.5 mm opening -> 0.147 mm bottom at d = 1 mm


def groove_openings(raw, design) -> dict:
    """Smallest signed opening [mm] between the top corners of each groove, per VTU frame of a
    2D results folder (negative = the walls pass through each other, i.e. they would collide:
    the solver has no contact). Opening = (R - L) . t with t the direction from the left
    wall's mid-height to the right wall's."""
    from ..analysis.results import open_results

    res = open_results(raw)
    f0 = res.frame(0)
    x, z = f0.points[:, 0], f0.points[:, 1]
    h = design.sheet.thickness
    g = design.grooves[0]
    tol = 1e-6 * max(h, 1.0)
    top = np.flatnonzero(np.abs(z - h) < tol)
    top = top[np.argsort(x[top])]
    jumps = np.flatnonzero(np.diff(x[top]) > 0.9 * g.width)
    bot = np.flatnonzero(np.abs(z - (h - g.depth)) < tol)
    pairs = []
    for j in jumps:
        iL, iR = top[j], top[j + 1]
        sel = bot[(x[bot] > x[iL] - tol) & (x[bot] < x[iR] + tol)]
        if sel.size < 2:
            continue
        pairs.append((iL, iR, sel[np.argmin(x[sel])], sel[np.argmax(x[sel])]))
    times, opening = [], []
    for i in range(len(res.frames)):
        fr = res.frame(i)
        p = fr.points[:, :2] + fr.displacement[:, :2]
        vals = []
        for iL, iR, bL, bR in pairs:
            t = 0.5 * (p[iR] + p[bR]) - 0.5 * (p[iL] + p[bL])
            t = t / (np.linalg.norm(t) or 1.0)
            vals.append(float((p[iR] - p[iL]) @ t))
        times.append(fr.time)
        opening.append(min(vals) if vals else math.nan)
    return {"time_s": times, "min_opening_mm": opening, "grooves": len(pairs)}


def run_fig2c(ctx) -> CaseResult:
    end = 250.0
    common = dict(width=0.5, gap=1.5, depth=1.0, thickness=2.0)
    cub = shorten(strip_design("movie_s2_strip", **common, wall_tilt=0.0, name="pdms_cuboid_w0.5"), end)
    fru = shorten(strip_design("movie_s2_strip", **common, wall_tilt=math.radians(FRUSTUM_TILT_DEG),
                               name="pdms_frustum_w0.5"), end)
    rc = ctx.strip(cub, "PDMS strip, cuboid grooves w = 0.5 mm", extract=groove_openings, frames=40)
    rf = ctx.strip(fru, f"PDMS strip, frustum grooves w = 0.5 mm, walls {FRUSTUM_TILT_DEG:g} deg", extract=groove_openings,
                   frames=40)
    bad = _failed("fig2c-frustum", [rc, rf])
    if bad:
        return bad
    pc, pf = peak(*arrays(rc, "times", "curvature")), peak(*arrays(rf, "times", "curvature"))
    oc = rc.get("extra", {})
    min_open = min((v for v in oc.get("min_opening_mm", []) if v is not None and math.isfinite(v)), default=math.nan)
    collide = math.isfinite(min_open) and min_open < 0
    ours = (f"peak kappa_b cuboid {pc['value']:.4f} /mm, frustum ({FRUSTUM_TILT_DEG:g} deg walls) {pf['value']:.4f} /mm; "
            f"smallest cuboid groove opening {_fmt(min_open)} mm")
    if pf["value"] > pc["value"]:
        status, why = "match", "frustum grooves bend more"
        if collide:
            why += (" (our solver has no contact: the cuboid walls pass through each other, negative opening, where "
                    "the real ones collide and stop bending, so the real difference is larger)")
    elif collide:
        status, why = "differs", ("cuboid bends more here because our solver has no contact: its groove walls pass "
                                  "through each other (negative opening) where the paper's collide and stop the bending; "
                                  "the frustum removes less material, so without contact it bends less")
    else:
        status, why = "differs", ("cuboid bends at least as much although its walls do not meet in our run: the "
                                  "paper's advantage of frustum grooves comes from avoiding collisions, which do not "
                                  "occur here; the frustum removes less material")
    png = plots.histories(ctx.out, "fig2c_frustum_vs_cuboid.png",
                          [("cuboid w = 0.5 mm", rc["times"], rc["curvature"]),
                           (f"frustum w = 0.5 mm, {FRUSTUM_TILT_DEG:g} deg walls", rf["times"], rf["curvature"])],
                          title="Fig. 2C / S2B: PDMS strips 25.5 x 5 x 2 mm, g = 1.5, d = 1 mm")
    return CaseResult("fig2c-frustum", status, ours, why,
                      numbers={"peak_cuboid_per_mm": pc["value"], "peak_frustum_per_mm": pf["value"],
                               "min_opening_cuboid_mm": min_open,
                               "min_opening_frustum_mm": min((v for v in rf.get("extra", {}).get("min_opening_mm", [])
                                                              if v is not None), default=None),
                               "wall_tilt_deg": FRUSTUM_TILT_DEG},
                      runs=[_run_line(rc), _run_line(rf)], plots=[png])


# -- Fig. 3B -----------------------------------------------------------------------------------------

PAPER_KAPPA_56 = 2 * math.pi / 80.4     # 0.078 /mm: one loop of the L = 80.4 mm strip (Eq. 1)
FIG3B_TOL = 0.2                           # relative agreement counted as a match
#: the 3D quarter strip of the full mode [mm] (bulk, grooves): kappa_b(56 s) on tetrahedra of
#: 1.0/0.375, 0.5/0.25, 0.35/0.175, 0.25/0.125 mm: 0.0472, 0.0716, 0.0764, 0.0740 /mm (12.9k,
#: 26.0k, 62.8k, 135k dofs; docs/convergence.md, "Session 18"): within 3 % from 63k dofs; the
#: coarse 3D meshes of the other 3D rows (1.0/0.375) are ~40 % stiff on this 1.5 mm sheet
FIG3B_3D_MESH = (0.35, 0.175)


def _fig3b_design(ctx):
    end = 150.0 if ctx.quick else 250.0
    return shorten(_example("fig3_strip"), end), end


def fig3b_run(ctx):
    design, end = _fig3b_design(ctx)
    return ctx.strip(design, f"Fig. 3B PDMS strip (beta = 90 deg) 0-{end:.0f} s")


def strip_3d_run(ctx, design, label: str, size: float, groove_size: float, frames: int = 2):
    """3D run of a strip with beta = 90 deg grooves on tetrahedra (bulk ``size``, ``groove_size``
    at the grooves, sharp groove corners), as a quarter model (mirrors x = L/2 and y = T/2) when
    the grooves allow it; ``frames`` VTU frames for ``analyze`` (the curvature history is the
    solver's own measure either way)."""
    from ..design.model import MeshSettings, Symmetry
    from ..design.validate import validate
    from ..solve.settings import SolverSettings

    design = dataclasses.replace(design, mesh=MeshSettings(size=size, groove_size=groove_size))
    for sym in (Symmetry(x=True, y=True), Symmetry(x=True), Symmetry()):
        if not validate(dataclasses.replace(design, symmetry=sym)):
            design = dataclasses.replace(design, symmetry=sym)
            break
    return ctx.simulate3d(design, SolverSettings(dim=3, frames=frames, checkpoint_every=0), label)


def _kappa56(run) -> dict:
    t, k = arrays(run, "times", "curvature")
    pk = peak(t, k)
    return {"kappa_56s_per_mm": value_at(t, k, 56.0), "peak_per_mm": pk["value"], "time_of_peak_s": pk["time_s"],
            "time_reaching_paper_value_s": first_crossing(t, k, PAPER_KAPPA_56)}


def run_fig3b(ctx) -> CaseResult:
    """kappa_b(56 s) of the beta = 90 deg strip three ways: the 2D section in plane strain (F33 =
    1), with a free width (generalized plane strain) and, in the full mode, the 3D quarter strip
    (T = 5 mm, exposed side faces: what the paper simulated). The verdict is the most faithful
    model's: the 3D strip, or the free-width section in the quick mode."""
    from .trends import agreement, relative_difference

    design, end = _fig3b_design(ctx)
    named = [("2D plane strain", fig3b_run(ctx)),
             ("2D free width", ctx.strip(design, f"Fig. 3B PDMS strip (beta = 90 deg) 0-{end:.0f} s, free width",
                                         width="free"))]
    if not ctx.quick:
        size, gs = FIG3B_3D_MESH
        named.append(("3D", strip_3d_run(ctx, shorten(_example("fig3_strip"), 150.0),
                                         "Fig. 3B PDMS strip (beta = 90 deg) 0-150 s, 3D", size, gs)))
    runs = [r for _, r in named]
    bad = _failed("fig3b-kappa56", runs)
    if bad:
        return bad
    nums = {name: _kappa56(r) for name, r in named}
    verdict_by, best = named[-1][0], nums[named[-1][0]]
    k56 = best["kappa_56s_per_mm"]
    status = agreement(k56, PAPER_KAPPA_56, FIG3B_TOL)

    def line(name):
        v = nums[name]
        reach = v["time_reaching_paper_value_s"]
        return (f"{name}: {v['kappa_56s_per_mm']:.4f} /mm "
                f"({100 * relative_difference(v['kappa_56s_per_mm'], PAPER_KAPPA_56):+.0f} %), peak "
                f"{v['peak_per_mm']:.4f} /mm at {v['time_of_peak_s']:.0f} s, 0.078 /mm "
                + (f"reached at {reach:.0f} s" if math.isfinite(reach) else "never reached"))

    ours = "kappa_b(56 s) -- " + "; ".join(line(n) for n, _ in named)
    why = (f"{verdict_by} within {FIG3B_TOL:.0%} of the paper's 0.078 /mm" if status == "match" else
           f"{verdict_by} {'lower' if k56 < PAPER_KAPPA_56 else 'higher'} than the paper's 0.078 /mm by more than "
           f"{FIG3B_TOL:.0%}")
    why += (". The 2D sections bend less than the 3D strip: plane strain holds the width (F33 = 1), the free "
            "width lets it swell and bend across, and only 3D lets the solvent in through the side faces "
            "(docs/model.md, 'Balance laws and boundary conditions'). The 3D mesh keeps sharp groove corners; "
            "kappa_b(56 s) is 0.072-0.076 /mm from 26k to 135k dofs (docs/convergence.md, 'Session 18'; by measure 3, "
            "~0.95 of that by 0.8's), 0.047 on the other 3D rows' coarse 1.0/0.375 mm mesh. The paper's 0.078 /mm "
            "is what Eq. 1 needs for one loop of the 3D L = 80.4 mm strip, read off its Fig. 3B curve (a FEniCS "
            "run), not a measurement. The caption gives w, d and h but no gap: g = 1.5 mm (Fig. 4B's smallest) is "
            "our assumption, and by Eq. 2's geometry the curvature scales about as 1/(w + g). Not tuned: Table S1 "
            "as given")
    png = plots.histories(ctx.out, "fig3b_kappa.png",
                          [(f"{name} (end tangents)", r["times"], r["curvature"]) for name, r in named],
                          hlines=[(PAPER_KAPPA_56, "paper: 0.078 /mm at 56 s")],
                          vlines=[(56.0, "t = 56 s")], title="Fig. 3B: PDMS strip beta = 90 deg, L = 21.5 mm")
    return CaseResult("fig3b-kappa56", status, ours, why,
                      numbers={"paper_per_mm": PAPER_KAPPA_56, "verdict_by": verdict_by, **best, "models": nums},
                      runs=[_run_line(r) for r in runs], plots=[png])


CASES = [
    Case("fig1-swell-deswell", "Fig. 1A/1D",
         "PDMS strip (Movie S2: 25.5 x 5 x 2 mm, w = g = 1.5 mm, d = 1 mm) bends toward its grooves while "
         "swelling, returns and bends the other way when deswelling in air", run_fig1, order=10),
    *[_sweep_case(p) for p in SWEEPS],
    Case("pasta-peak-time", "Applications",
         "Pasta reaches its maximum bending curvature within 7 to 12 min", run_pasta_peak, order=25),
    Case("fig2c-frustum", "Fig. 2C / S2B",
         "Frustum-shaped grooves bend more than cuboid grooves of the same width (0.5 mm, PDMS strips "
         "25.5 x 5 x 2 mm, g = 1.5 mm), as they avoid wall collision", run_fig2c, order=30),
    Case("fig3b-kappa56", "Fig. 3B",
         "PDMS strip beta = 90 deg (L = 21.5, T = 5, w = 1.0, d = 0.75, h = 1.5 mm; g = 1.5 mm assumed): kappa_b = 2 pi / L = "
         "0.078 /mm at t = 56 s (one loop of the L = 80.4 mm strip, Eq. 1)", run_fig3b, order=40),
]
