"""Fig. 2A (disk swelling R/R0 vs t/tau, tau = H^2/D of Eq. 7) and Fig. 4B (kappa_b of PDMS
strips vs groove period, Eq. 2 kappa_b = A / (g + w))."""
from __future__ import annotations

import math

import numpy as np

from ..design.model import shorten
from . import plots
from .base import Case, CaseResult
from .cases_strips import _failed, _run_line, strip_3d_run, strip_design
from .runner import arrays
from .trends import inverse_period_fit, peak, trend_verdict, value_at

# -- Fig. 2A ------------------------------------------------------------------------------------

DISK_RADIUS = 5.0          # mm, chosen (Fig. 2A does not give it); R/H >= 2.5 for both disks
TAU_TOL = 1e-9


def run_fig2a(ctx) -> CaseResult:
    from ..analysis.swelling import PAPER_DISKS, diffusion_time
    from ..materials import preset
    from ..physics.gel import free_swelling

    span = 0.6 if ctx.quick else 1.5      # t / tau covered
    runs, nums, series = [], {}, []
    ok = True
    for name in ("pasta", "pdms"):
        mat = preset(name)
        H, tau_paper = PAPER_DISKS[name]["thickness"], PAPER_DISKS[name]["tau"]
        tau = diffusion_time(H, mat.diffusivity)
        run = ctx.disk(mat, DISK_RADIUS, H, span * tau, f"{name} disk H = {H:g} mm, 0-{span:g} tau")
        runs.append(run)
        if run["status"] != "ok":
            continue
        t, ratio = arrays(run, "times", "ratio")
        lam = free_swelling(mat).stretch
        x = t / tau
        mono = bool(np.all(np.diff(ratio) >= -1e-6))
        r_end = float(ratio[-1])
        frac = {f"{q:g}": (value_at(x, ratio, q) - 1) / (lam - 1) for q in (0.1, 0.25, 0.5, 1.0) if q <= span}
        nums[name] = {"H_mm": H, "D_mm2_per_s": mat.diffusivity, "tau_s": tau, "tau_paper_s": tau_paper,
                      "R_over_R0_end": r_end, "t_over_tau_end": float(x[-1]), "free_swelling_stretch": lam,
                      "fraction_of_equilibrium_swelling": frac, "monotone": mono}
        ok = ok and abs(tau - tau_paper) <= TAU_TOL * tau_paper and mono and 1.0 < r_end <= lam * (1 + 1e-3)
        series.append((f"{name} (H = {H:g} mm, tau = {tau:.0f} s)", x, ratio))
    bad = _failed("fig2a-disks", runs)
    if bad:
        return bad
    txt = "; ".join(f"{n}: tau = {v['tau_s']:.0f} s (paper {v['tau_paper_s']:.0f}), R/R0 = {v['R_over_R0_end']:.3f} "
                    f"at t/tau = {v['t_over_tau_end']:.2g} (free-swelling limit {v['free_swelling_stretch']:.3f}; "
                    + ", ".join(f"{100 * f:.0f} % at t/tau={q}" for q, f in v["fraction_of_equilibrium_swelling"].items())
                    + ")" for n, v in nums.items())
    why = ("tau = H^2/D reproduces 2000 s and 405 s from Table S1's D; R/R0 rises monotonically toward the "
           "free-swelling stretch" if ok else "tau or the swelling curve disagree (see numbers)")
    why += (". The measured curves of Fig. 2A are not in the text, so only their shape and time scale are "
            f"compared; disk radius {DISK_RADIUS:g} mm chosen")
    png = plots.histories(ctx.out, "fig2a_disks.png", series, xlabel=r"$t/\tau$", ylabel=r"$R/R_0$",
                          title="Fig. 2A: free disks, axisymmetric", zero_line=False,
                          hlines=[(v["free_swelling_stretch"], f"{n} free-swelling limit") for n, v in nums.items()])
    return CaseResult("fig2a-disks", "match" if ok else "differs", txt, why, numbers=nums,
                      runs=[{"label": r.get("label"), "mesh": r.get("mesh"), "status": r.get("status"),
                             "cpu_s": r.get("cpu_s"), "code": r.get("code")} for r in runs], plots=[png])


# -- Fig. 4B ------------------------------------------------------------------------------------

FIG4B = {"width": 1.0, "depth": 0.75, "thickness": 1.5}
GAPS = ((1.5, 6.5), (1.5, 2.5, 3.5, 4.5, 5.5, 6.5))
PERIODS = (4, 4)          # strip = this many whole periods (quick, full): L = N (g + w) = 10 ... 30 mm
FIG4B_END = (200.0, 250.0)
R2_MIN = 0.95
A_TIMES = (30.0, 56.0, 100.0, 150.0, 200.0)


def fig4b_runs(ctx, mesh_3d=None, end=None):
    """The Fig. 4B strips: PDMS, w = 1, d = 0.75, h = 1.5 mm, T = 5 mm, N whole periods
    (length N (g + w), half a gap at each end) so every strip is the same periodic array; 2D
    sections, or with ``mesh_3d`` = (bulk, groove size) [mm] 3D quarter strips (cases_strips.
    strip_3d_run), over 0-``end`` s (default FIG4B_END)."""
    q = 0 if ctx.quick else 1
    n = PERIODS[q]
    end = end or FIG4B_END[q]
    runs = []
    for g in GAPS[q]:
        d = shorten(strip_design("fig3_strip", gap=g, length=n * (g + FIG4B["width"]), count=n,
                                 name=f"fig4b_g{g:g}", **FIG4B), end)
        label = f"PDMS strip g = {g:g} mm, {n} periods"
        runs.append(ctx.strip(d, label) if mesh_3d is None else
                    strip_3d_run(ctx, d, f"3D {label}, 0-{end:g} s", *mesh_3d))
    return GAPS[q], runs


def a_series(gaps, runs, times=A_TIMES) -> dict:
    """A(t) of Eq. 2 fitted at fixed times from the strips' histories: {"time_s", "A", "r2"}."""
    out = {"time_s": [], "A": [], "r2": []}
    for t in times:
        ks = [value_at(*arrays(r, "times", "curvature"), t) for r in runs]
        if not all(math.isfinite(k) for k in ks):
            continue
        fit = inverse_period_fit(gaps, FIG4B["width"], ks)
        out["time_s"].append(t)
        out["A"].append(fit["A"])
        out["r2"].append(fit["r2"])
    return out


def run_fig4b(ctx) -> CaseResult:
    gaps, runs = fig4b_runs(ctx)
    bad = _failed("fig4b-period", runs)
    if bad:
        return bad
    peaks = [peak(*arrays(r, "times", "curvature"))["value"] for r in runs]
    fit = inverse_period_fit(gaps, FIG4B["width"], peaks)
    trend_status, got = trend_verdict(gaps, peaks, "decreasing")
    series = a_series(gaps, runs)
    if trend_status == "reversed":
        status, why = "reversed", "kappa_b grows with the gap: opposite to Fig. 4B"
    elif math.isfinite(fit["r2"]) and fit["r2"] >= R2_MIN:
        status, why = "match", f"kappa_b falls with g and follows A/(g+w) with R^2 >= {R2_MIN}"
    else:
        status, why = "differs", f"kappa_b falls with g ({got}) but A/(g+w) fits with R^2 = {fit['r2']:.3f} < {R2_MIN}"
    if len(gaps) < 3:
        why += "; two gaps only (--quick): R^2 is a weak test"
    ours = ("peak kappa_b " + ", ".join(f"g={g:g}: {k:.4f}" for g, k in zip(gaps, peaks)) +
            f" /mm; fit A = {fit['A']:.4f}, R^2 = {fit['r2']:.3f}"
            + (f" (with offset: R^2 = {fit['free']['r2']:.3f})" if "free" in fit else "")
            + "; A(t) at " + ", ".join(f"{t:.0f} s: {a:.4f}" for t, a in zip(series["time_s"], series["A"])))
    png = plots.inverse_period(ctx.out, "fig4b_kappa_vs_period.png", gaps, FIG4B["width"], peaks, fit["A"], fit["r2"],
                               title="Fig. 4B: PDMS strips w=1, d=0.75, h=1.5 mm, peak")
    hist = plots.histories(ctx.out, "fig4b_histories.png", [(f"g = {g:g} mm", r["times"], r["curvature"])
                                                            for g, r in zip(gaps, runs)],
                           title="Fig. 4B strips: curvature vs time")
    return CaseResult("fig4b-period", status, ours, why,
                      numbers={"gaps_mm": list(gaps), "width_mm": FIG4B["width"], "peak_curvature_per_mm": peaks,
                               "fit": fit, "A_of_t": series, "direction": got},
                      runs=[_run_line(r) for r in runs], plots=[png, hist])


CASES = [
    Case("fig2a-disks", "Fig. 2A, Eq. 7",
         "Disk swelling R/R0 vs t/tau for pasta (H = 2 mm, tau = 2000 s) and PDMS (H = 0.9 mm, tau = 405 s), "
         "tau = H^2/D", run_fig2a, order=15),
    Case("fig4b-period", "Fig. 4B, Eq. 2",
         "PDMS strips (w = 1, d = 0.75, h = 1.5 mm, T = 5 mm), g = 1.5 ... 6.5 mm: kappa_b is inversely "
         "proportional to the groove period, kappa_b = A(t)/(g + w) (the caption says pasta strips; the text "
         "PDMS, which we follow)", run_fig4b, order=50),
]
