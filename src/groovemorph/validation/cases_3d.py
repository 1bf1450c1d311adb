"""3D claims (skipped by --quick): Fig. 3D helix pitch vs Eq. 1, Fig. 4C/D frustum heights vs
Eq. 6, Fig. 6 saddle with K < 0. Sizes are reduced to what a 2-core machine runs in minutes:
coarse tetrahedral meshes (bulk 1 mm, 0.375/0.25 mm at grooves), short strips/sectors and
short end times; each row says what it ran. The measures are ``groovemorph analyze``'s."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..design.model import MeshSettings, Rectangle, Sheet, Symmetry, shorten
from . import plots
from .base import Case, CaseResult
from .cases_strips import FIG3B_3D_MESH, _example, _failed, _fmt, _run_line, strip_3d_run
from .runner import arrays

SIZE_3D, GROOVE_SIZE_3D = 1.0, 0.375


def _settings(frames=10):
    from ..solve.settings import SolverSettings

    return SolverSettings(dim=3, frames=frames, checkpoint_every=0)


# -- Fig. 3D helix -------------------------------------------------------------------------------

HELIX_BETAS_DEG = (60.0, 45.0)
HELIX_LENGTH, HELIX_END = 30.0, 120.0
PITCH_TOL = 0.25


def helix_design(beta_deg):
    d = _example("helix_strip")
    g = dataclasses.replace(d.grooves[0], angle=math.radians(beta_deg))
    d = dataclasses.replace(d, sheet=Sheet(Rectangle(HELIX_LENGTH, d.sheet.outline.width), d.sheet.thickness),
                            grooves=(g,), mesh=MeshSettings(size=SIZE_3D, groove_size=GROOVE_SIZE_3D),
                            name=f"helix_beta{beta_deg:g}")
    return shorten(d, HELIX_END)


def run_fig3d(ctx) -> CaseResult:
    from ..models.helix import predict_helix

    # kappa_b(t) of Eq. 1: the beta = 90 deg strip of Fig. 3B in 3D on the helices' mesh sizes, so
    # that Eq. 1 is tested on one discretization (these coarse tetrahedra are ~40 % stiff: Fig. 3B)
    ref = strip_3d_run(ctx, shorten(_example("fig3_strip"), HELIX_END),
                       f"3D beta = 90 deg strip (Fig. 3B) 0-{HELIX_END:g} s, helix mesh", SIZE_3D, GROOVE_SIZE_3D)
    runs = [ctx.simulate3d(helix_design(b), _settings(12), f"3D helix strip beta = {b:g} deg, L = {HELIX_LENGTH:g} mm")
            for b in HELIX_BETAS_DEG]
    bad = _failed("fig3d-helix", [ref] + runs)
    if bad:
        return bad
    tk, kk = arrays(ref, "times", "curvature")
    sim, model, nums, errs = [], [], {}, []
    for b, r in zip(HELIX_BETAS_DEG, runs):
        hx = r.get("analysis", {}).get("measures", {}).get("helix")
        if not hx:
            nums[f"{b:g}"] = {"error": r.get("analysis", {}).get("error", "no helix measures")}
            continue
        s = hx["series"]
        t = np.asarray(s["time_s"], float)
        p_sim = np.asarray([v if v is not None else np.nan for v in s["pitch_mm"]], float)
        gam = np.asarray([v if v is not None else np.nan for v in s["gamma_rad"]], float)
        keep = (t > 0) & np.isfinite(p_sim) & np.isfinite(gam)
        kb = np.interp(t, tk, kk)
        p_eq1 = np.array([predict_helix(HELIX_LENGTH, math.radians(b), k, g).pitch if k > 0 and keep[i] else np.nan
                          for i, (k, g) in enumerate(zip(kb, np.nan_to_num(gam)))])
        rel = np.abs(p_sim - p_eq1) / np.abs(p_eq1)
        e = float(np.nanmedian(rel[keep])) if np.any(keep) else math.nan
        errs.append(e)
        nums[f"{b:g}"] = {"time_s": t.tolist(), "pitch_sim_mm": p_sim.tolist(), "pitch_eq1_mm": p_eq1.tolist(),
                          "gamma_sim_deg": np.degrees(gam).tolist(), "gamma_bar_deg": 90 - b,
                          "median_rel_diff": e}
        sim.append((f"beta = {b:g} deg (3D)", t[keep], np.abs(p_sim[keep])))
        model.append((f"Eq. 1, beta = {b:g} deg", t[keep], np.abs(p_eq1[keep])))
    if not errs:
        return CaseResult("fig3d-helix", "failed", "no helix measured in the 3D runs", why=str(nums),
                          runs=[_run_line(r) for r in [ref] + runs])
    ok = all(math.isfinite(e) and e <= PITCH_TOL for e in errs)
    ours = "; ".join(f"beta {b}: median |p_sim - p_Eq1|/p_Eq1 = {100 * v['median_rel_diff']:.0f} %, gamma_sim "
                     f"{_fmt(np.nanmedian(v['gamma_sim_deg']))} deg vs gamma_bar {v['gamma_bar_deg']:g} deg"
                     for b, v in nums.items() if "median_rel_diff" in v)
    why = (f"pitch within {PITCH_TOL:.0%} of Eq. 1 with the simulated gamma" if ok else
           f"pitch differs from Eq. 1 by more than {PITCH_TOL:.0%} (kappa_b from the 3D beta = 90 deg strip on the "
           "helices' coarse mesh): the L = 30 mm strips make less than one loop, where the helix fit is poorly "
           "conditioned, and their gamma departs from the grooves' (Eq. 1 takes it from the simulation)")
    png = plots.points_vs_model(ctx.out, "fig3d_pitch.png", sim, model, ylabel="helix pitch p [mm]",
                                title=f"Fig. 3D: PDMS strips L = {HELIX_LENGTH:g} mm, 3D coarse vs Eq. 1", logy=True)
    return CaseResult("fig3d-helix", "match" if ok else "differs", ours, why, numbers=nums,
                      runs=[_run_line(r) for r in [ref] + runs], plots=[png])


# -- Fig. 4C/D cone ------------------------------------------------------------------------------

CONE_RADII, CONE_ANGLE_DEG, CONE_END = (12.0, 24.0), 90.0, 150.0
HEIGHT_TOL = 0.3


def cone_design():
    from ..design.model import AnnulusSector

    d = _example("cone_sector")
    s1, s2 = CONE_RADII
    d = dataclasses.replace(d, sheet=Sheet(AnnulusSector(s1, s2, math.radians(CONE_ANGLE_DEG)), d.sheet.thickness),
                            mesh=MeshSettings(size=SIZE_3D, groove_size=GROOVE_SIZE_3D), name="cone_sector_small")
    return shorten(d, CONE_END)


def run_fig4cd(ctx) -> CaseResult:
    from ..models.cone import predict_cone
    from .cases_disk_period import a_series, fig4b_runs

    # A(t) of Eq. 6 from the Fig. 4B strips in 3D on Fig. 3B's mesh (within ~3 % there). Not on
    # the sector's 1.0/0.375 mm: those 4-period quarter strips (4-7k dofs) bent erratically, four
    # of six the wrong way by 150 s (measured, session 18), A(t) < 0
    gaps, strips = fig4b_runs(ctx, mesh_3d=FIG3B_3D_MESH, end=CONE_END)
    design = cone_design()
    run = ctx.simulate3d(design, _settings(10), f"3D annulus sector {CONE_RADII[0]:g}-{CONE_RADII[1]:g} mm, "
                                                f"{CONE_ANGLE_DEG:g} deg")
    bad = _failed("fig4cd-cone", strips + [run])
    if bad:
        return bad
    cn = run.get("analysis", {}).get("measures", {}).get("cone")
    if not cn:
        return CaseResult("fig4cd-cone", "failed", "no cone measured", why=str(run.get("analysis", {}).get("error")),
                          runs=[_run_line(run)])
    g = design.grooves[0]
    dtheta = (g.gap + g.width) / CONE_RADII[0]       # angular period: gap at the inner radius (Eq. 3)
    A = a_series(gaps, strips, times=tuple(t for t in cn["series"]["time_s"] if t > 0))
    t = np.asarray(cn["series"]["time_s"], float)
    hc = np.asarray([v if v is not None else np.nan for v in cn["series"]["height_centre_mm"]], float)
    he = np.asarray([v if v is not None else np.nan for v in cn["series"]["height_edge_mm"]], float)
    h6 = np.full_like(t, np.nan)
    for ti, a in zip(A["time_s"], A["A"]):
        i = int(np.argmin(np.abs(t - ti)))
        h6[i] = predict_cone(max(a, 0.0), dtheta, *CONE_RADII).height
    keep = np.isfinite(h6) & (t > 0)
    rel_c = float(np.nanmedian(np.abs(np.abs(hc[keep]) - h6[keep]) / h6[keep])) if np.any(keep) else math.nan
    edge_larger = bool(np.nanmedian(np.abs(he[keep]) - np.abs(hc[keep])) > 0) if np.any(keep) else False
    ok = math.isfinite(rel_c) and rel_c <= HEIGHT_TOL
    i_end = int(np.flatnonzero(keep)[-1]) if np.any(keep) else -1
    ours = (f"at {t[i_end]:.0f} s: height centre {abs(hc[i_end]):.2f} mm, edge {abs(he[i_end]):.2f} mm, Eq. 6 "
            f"{h6[i_end]:.2f} mm (median |centre - Eq. 6| = {100 * rel_c:.0f} %); edge higher than centre: "
            f"{'yes' if edge_larger else 'no'}")
    fit = cn.get("measures", {}).get("cone") or {}
    if "alpha" in fit and np.any(keep):
        a6 = math.degrees(math.asin(min(1.0, h6[i_end] / (CONE_RADII[1] - CONE_RADII[0]))))
        ours += (f"; cone fit at {cn.get('time_s', t[i_end]):.0f} s: alpha = {abs(math.degrees(fit['alpha'])):.0f} deg "
                 f"(rms {fit.get('rms', math.nan):.2f} mm) vs Eq. 5 {a6:.0f} deg")
    more = bool(np.nanmedian(np.abs(hc[keep]) - h6[keep]) > 0) if np.any(keep) else False
    why = (f"centre height within {HEIGHT_TOL:.0%} of Eq. 6 (A(t) from the Fig. 4B strips)" if ok else
           f"the 3D sector bends {'more' if more else 'less'} than Eq. 6 with A(t) of the Fig. 4B strips (3D "
           f"quarter strips, bulk {FIG3B_3D_MESH[0]:g} / grooves {FIG3B_3D_MESH[1]:g} mm, the Fig. 3B row's mesh). "
           f"The sector runs on the coarse {SIZE_3D:g} / {GROOVE_SIZE_3D:g} mm mesh, ~40 % stiff on the Fig. 3B strip "
           "(docs/convergence.md, 'Session 18'); Eq. 6 takes the as-made radii, while the swelling sheet grows")
    why += f"; sector reduced to {CONE_RADII[0]:g}-{CONE_RADII[1]:g} mm over {CONE_ANGLE_DEG:g} deg (ours: the paper gives only Fig. 4E's cut outline, the circle through (0, 36), (24, 0), (-24, 0); cone_sector.toml's 12-36 mm over 180 deg is our reading of it)"
    png = plots.points_vs_model(ctx.out, "fig4d_cone_heights.png",
                                [("centre (3D)", t[keep], np.abs(hc[keep])), ("edge (3D)", t[keep], np.abs(he[keep]))],
                                [("Eq. 6 with A(t) of Fig. 4B", t[keep], h6[keep])], ylabel="frustum height [mm]",
                                title="Fig. 4D: PDMS annulus sector, 3D coarse vs Eq. 6")
    return CaseResult("fig4cd-cone", "match" if ok else "differs", ours, why,
                      numbers={"time_s": t.tolist(), "height_centre_mm": hc.tolist(), "height_edge_mm": he.tolist(),
                               "height_eq6_mm": h6.tolist(), "angle_period_rad": dtheta, "A_of_t": A,
                               "median_rel_diff_centre": rel_c, "edge_higher": edge_larger},
                      runs=[_run_line(r) for r in strips + [run]], plots=[png])


# -- Fig. 6 saddle -------------------------------------------------------------------------------

SADDLE_SIDE, SADDLE_END, SADDLE_GROOVE_SIZE = 10.0, 240.0, 0.35


def saddle_design():
    d = _example("saddle")
    return shorten(dataclasses.replace(d, sheet=Sheet(Rectangle(SADDLE_SIDE, SADDLE_SIDE), d.sheet.thickness),
                                       symmetry=Symmetry(x=True, y=True),
                                       mesh=MeshSettings(size=SIZE_3D, groove_size=SADDLE_GROOVE_SIZE), name="saddle_small"), SADDLE_END)


def saddle_picture(raw, design) -> dict:
    """Mid-surface Gaussian curvature map of the last frame -> PNG data (points, triangles, K)."""
    from ..analysis.results import open_results
    from ..analysis.surface import mid_surface, surface_curvatures

    fr = open_results(raw).frame()
    ms = mid_surface(fr.points, fr.displacement, fr.cells["tetra"])
    c = surface_curvatures(ms.points, ms.triangles)
    return {"points": ms.points, "triangles": ms.triangles, "K": c.K, "time_s": fr.time}


def saddle_quadric(points, centre) -> dict:
    """Least-squares z = z0 + p x + q y + a x^2 + b x y + c y^2 of deformed points (N, 3) [mm]
    with x, y measured from ``centre``: the overall shape's Hessian [[2a, b], [b, 2c]], its
    eigenvalues k1 >= k2 [1/mm] and K = k1 k2 = 4ac - b^2 [1/mm^2] (small slopes)."""
    p = np.asarray(points, dtype=float)
    x, y, z = p[:, 0] - centre[0], p[:, 1] - centre[1], p[:, 2]
    A = np.column_stack([np.ones_like(x), x, y, x * x, x * y, y * y])
    c = np.linalg.lstsq(A, z, rcond=None)[0]
    k = np.linalg.eigvalsh(np.array([[2 * c[3], c[4]], [c[4], 2 * c[5]]]))
    return {"a": float(c[3]), "b": float(c[4]), "c": float(c[5]), "k1_per_mm": float(k[1]), "k2_per_mm": float(k[0]),
            "K_per_mm2": float(k[0] * k[1])}


def run_fig6(ctx) -> CaseResult:
    design = saddle_design()
    run = ctx.simulate3d(design, _settings(6), f"3D saddle {SADDLE_SIDE:g} x {SADDLE_SIDE:g} mm quarter model",
                         extract=saddle_picture)
    bad = _failed("fig6-saddle", [run])
    if bad:
        return bad
    surf = run.get("analysis", {}).get("measures", {}).get("surface", {})
    kstats = surf.get("gaussian_curvature_per_mm2", {})
    kmean = kstats.get("mean")
    ex = run.get("extra", {})
    quad = saddle_quadric(ex.get("points"), (SADDLE_SIDE / 2, SADDLE_SIDE / 2)) if "points" in ex else None
    if quad is None:
        return CaseResult("fig6-saddle", "failed", "no mid-surface to measure", why=str(ex.get("error")),
                          runs=[_run_line(run)])
    ok = quad["K_per_mm2"] < 0
    ours = (f"mid-surface at {ex.get('time_s', float('nan')):.0f} s fitted by z = a x^2 + b xy + c y^2 about the centre: "
            f"principal curvatures {quad['k1_per_mm']:+.4f} and {quad['k2_per_mm']:+.4f} /mm, K = {quad['K_per_mm2']:.2e} "
            f"/mm^2; pointwise K (noisy on the coarse mesh with groove holes): area mean {_fmt(kmean)} /mm^2, "
            f"{100 * kstats.get('negative_fraction', float('nan')):.0f} % of the area negative")
    why = "K < 0: a saddle (curvatures of opposite sign along x and y)" if ok else "K is not negative: no saddle in our run"
    why += (f"; reduced to a {SADDLE_SIDE:g} mm square (quarter model; paper 30 mm), 0-{SADDLE_END:.0f} s; the other "
            "Fig. 6 shapes: rows fig6ab-developable and fig6c-twist")
    pngs = []
    if "K" in ex:
        pngs.append(plots.surface_map(ctx.out, "fig6_saddle_K.png", ex["points"], ex["triangles"], ex["K"],
                                      label=r"Gaussian curvature K [1/mm$^2$]",
                                      title=f"Fig. 6C saddle (quarter), t = {ex['time_s']:.0f} s"))
    return CaseResult("fig6-saddle", "match" if ok else "differs", ours, why,
                      numbers={"quadric_fit": quad, "gaussian_curvature_per_mm2": kstats,
                               "mean_curvature_per_mm": surf.get("mean_curvature_per_mm")},
                      runs=[_run_line(run)], plots=pngs)


CASES = [
    Case("fig3d-helix", "Fig. 3D, Eq. 1",
         "Helix pitch vs time for several beta: the geometric model p = 2 pi sin(gamma)/kappa_b (Eq. 1, kappa_b "
         "of the beta = 90 deg strip, gamma from the simulation) agrees with the 3D simulation", run_fig3d,
         three_d=True, order=45),
    Case("fig4cd-cone", "Fig. 4C/D, Eq. 6",
         "Annulus sectors with radial grooves form conical frustums; heights at the centre and edge agree with "
         "h = (s2 - s1) sin(alpha), tan(alpha) = A(t)/dtheta; the edge is higher than the centre", run_fig4cd,
         three_d=True, order=55),
    Case("fig6-saddle", "Fig. 6C",
         "Pasta with orthogonal grooves on opposite faces forms a saddle (non-zero, negative Gaussian curvature)",
         run_fig6, three_d=True, order=60),
]
