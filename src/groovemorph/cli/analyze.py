"""``groovemorph analyze RESULTS_DIR [--time T] [--json]``: measure a result as the lab does."""
from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path

NAME = "analyze"
ALIASES = ("analyse",)
HELP = "measure a results folder (curvature, helix, cone, curvature maps, regions, disk swelling)"
DESCRIPTION = ("Compute the shape measures that apply to the design of a results folder written by "
               "'groovemorph simulate', print them, and save DIR/analysis.json and PNG plots.")


def add_args(parser):
    parser.add_argument("results", metavar="RESULTS_DIR", help="folder written by 'groovemorph simulate'")
    parser.add_argument("--time", default=None,
                        help="time of the frame at which the per-frame measures are reported (helix, cone, surface, "
                             "regions, disk, curvature), e.g. '56 s' or '2 min' (with its unit): "
                             "the nearest frame (said so when between frames); outside the run's frames an "
                             "error; default: the last frame")
    parser.add_argument("--json", action="store_true", help="print the analysis as JSON")
    parser.add_argument("--no-plots", action="store_true", help="do not write PNG plots")


def _time(value):
    if value is None:
        return None
    from ..units import parse

    return parse(value, "time", "--time")   # with its unit, finite, as every other time option ("50": an error)


def _fmt(x, unit="", digits=4):
    return "n/a" if x is None else f"{x:.{digits}g}{(' ' + unit) if unit else ''}"


def _at(series, i):
    """Value of a per-frame series at frame i (None if absent)."""
    return series[i] if series is not None and i is not None and -len(series) <= i < len(series) else None


def _warnings(rep):
    """Lines the reader must not miss (also printed to stderr with --json)."""
    sc = rep["measures"].get("strip_curvature") or {}
    return [sc["csv_warning"]] if sc.get("csv_warning") else []


def _print_text(rep):
    print(f"{rep['results']}: {rep['dim']}D, {rep['frames']} frames, outline {rep['design']['outline']}, "
          f"{rep['design']['grooves']} groove group(s)")
    m = rep["measures"]
    i = rep.get("selected_frame")
    at = f"t = {_fmt(rep['selected_time_s'], 's')}"
    chosen = rep.get("requested_time_s") is not None
    if chosen:
        print(f"  selected frame: {at} (frame {i})" + (f"; {rep['selection_note']}" if rep.get("selection_note") else ""))
    sc = m.get("strip_curvature")
    if sc:
        here = (f"at {at} {_fmt(_at(sc['curvature_per_mm'], i), '1/mm')} (circle fit "
                f"{_fmt(_at(sc['curvature_fit_per_mm'], i), '1/mm')}); ") if chosen else ""
        print(f"  bending curvature (end tangents, > 0 = grooved face concave): {here}peak over the frames "
              f"{_fmt(sc['peak_curvature_per_mm'], '1/mm')} at {_fmt(sc['time_of_peak_s'], 's')}, min "
              f"{_fmt(sc['min_curvature_per_mm'], '1/mm')} at {_fmt(sc['time_of_min_s'], 's')}, final "
              f"{_fmt(sc['final_curvature_per_mm'], '1/mm')}; circle-fit peak {_fmt(sc['peak_curvature_fit_per_mm'], '1/mm')}")
        if "peak_curvature_csv_per_mm" in sc:
            print(f"  every step (curvature.csv): peak {_fmt(sc['peak_curvature_csv_per_mm'], '1/mm')} at "
                  f"{_fmt(sc['time_of_peak_csv_s'], 's')}, min {_fmt(sc['min_curvature_csv_per_mm'], '1/mm')} at "
                  f"{_fmt(sc['time_of_min_csv_s'], 's')}")
        if "max_abs_diff_vs_curvature_csv_per_mm" in sc:
            ok = "agrees" if sc.get("agrees_with_curvature_csv") else "DISAGREES"
            print(f"  vs curvature.csv: {ok}, max |difference| {_fmt(sc['max_abs_diff_vs_curvature_csv_per_mm'], '1/mm')} "
                  f"over {sc.get('frames_compared_with_curvature_csv')} frames (tolerance "
                  f"{_fmt(sc.get('curvature_csv_tolerance_per_mm'), '1/mm')})")
    for w in _warnings(rep):
        print(f"  WARNING: {w}")
    hx = m.get("helix")
    if hx:
        f = hx["fit"]
        print(f"  helix at t = {_fmt(hx['time_s'], 's')}: radius {_fmt(f['radius'], 'mm')}, pitch {_fmt(f['pitch'], 'mm')}, "
              f"gamma {_fmt(None if f['gamma'] is None else math.degrees(f['gamma']), 'deg')}, loops {_fmt(f['loops'])}, "
              f"kappa_b {_fmt(f['kappa_b'], '1/mm')}, rms {_fmt(f['rms'], 'mm')} (centre-line fit)")
        sw = hx.get("screw")
        if sw:
            print(f"  helix from the screw motion of its cross-sections: radius {_fmt(sw['radius'], 'mm')}, pitch "
                  f"{_fmt(sw['pitch'], 'mm')}, gamma {_fmt(math.degrees(sw['gamma']), 'deg')}, loops {_fmt(sw['loops'])}, "
                  f"kappa_b {_fmt(sw['kappa_b'], '1/mm')}, section misfit {_fmt(sw['misfit'], 'mm')}")
            hint = _which_helix(f, sw)
            if hint:
                print(f"  {hint}")
        if "eq1" in hx:
            e = hx["eq1"]
            print(f"  Eq. 1: gamma_bar {_fmt(math.degrees(e['gamma_bar_rad']), 'deg')}, pitch with gamma_bar "
                  f"{_fmt(e['pitch_eq1_gamma_bar_mm'], 'mm')}, loops L kappa_b / 2 pi {_fmt(e['loops_eq1'])}")
    cn = m.get("cone")
    if cn:
        c = cn["measures"]
        print(f"  cone at t = {_fmt(cn['time_s'], 's')}: height centre {_fmt(c['height_centre'], 'mm')}, edge "
              f"{_fmt(c['height_edge'], 'mm')}, cone angle (fit) "
              f"{_fmt(None if not c['cone'] else math.degrees(c['cone']['alpha']), 'deg')}")
    dk = m.get("disk_swelling")
    if dk:
        print(f"  disk: R/R0 at {at} {_fmt(_at(dk['R_over_R0'], i))}"
              + (f" (t/tau {_fmt(_at(dk['t_over_tau'], i))}), tau = H^2/D = {_fmt(dk['tau_s'], 's')}" if "tau_s" in dk else ""))
    rg = m.get("regions")
    if rg and "polymer_fraction" in rg:
        vals = {k: _at(v, i) for k, v in rg["polymer_fraction"].items()}
        print(f"  polymer fraction at {at}: " + ", ".join(f"{k} {_fmt(v)}" for k, v in vals.items())
              + (" (top and bottom: the exposed faces, which follow the bath's potential, Eq. 6; the protrusion "
                 "centre lags: Fig. 1B/E)" if {"top", "bottom"} <= set(vals) else ""))
    sf = m.get("surface")
    if sf:
        K, H = sf["gaussian_curvature_per_mm2"], sf["mean_curvature_per_mm"]
        print(f"  mid-surface (z = {_fmt(sf['z_mid_mm'], 'mm')}) at t = {_fmt(sf['time_s'], 's')}: K mean "
              f"{_fmt(K.get('mean'), '1/mm^2')} [p05 {_fmt(K.get('p05'))}, p95 {_fmt(K.get('p95'))}], "
              f"K < 0 on {_fmt(K.get('negative_fraction'))} of the area; H mean {_fmt(H.get('mean'), '1/mm')}")
    for n in rep.get("notes", []):
        print(f"  note: {n}")
    if rep.get("files"):
        print("  wrote " + ", ".join(rep["files"]))


def run(args) -> int:
    from ..analysis.report import PLOT_FILES, analyze_results, write_plots
    from ..analysis.results import open_results

    outdir = Path(args.results)
    res = open_results(outdir)
    unwritable = None if os.access(outdir, os.W_OK) else PermissionError(13, "Permission denied", str(outdir))
    try:
        for name in PLOT_FILES if unwritable is None else ():   # an earlier analysis's plots go
            (outdir / name).unlink(missing_ok=True)
    except OSError as exc:        # a read-only mount: analyse it all the same, write nothing
        unwritable = exc
    rep = analyze_results(res, time=_time(args.time), outdir=None if unwritable else outdir)
    surface_error = rep["measures"].get("surface", {}).get("file_error")
    if unwritable is None and surface_error:   # the 3D surface file did not fit (the report notes it)
        unwritable = OSError(surface_error)
    files = []
    if unwritable is None:
        try:
            files = ["analysis.json"] + ([rep["measures"]["surface"]["file"]]
                                         if "file" in rep["measures"].get("surface", {}) else [])
            if not args.no_plots:
                files += write_plots(rep, outdir)
            rep["files"] = files
            (outdir / "analysis.json").write_text(json.dumps(rep, indent=2))
        except OSError as exc:
            unwritable = exc
            files = [f for f in files if (outdir / f).exists()]
    if unwritable is not None:
        rep["files"] = files
        rep.setdefault("notes", []).append(
            f"{'not all' if files else 'nothing'} written: {outdir} does not take files "
            f"({unwritable.strerror or unwritable}); the analysis is printed" + (" in full" if files else " only"))
    if args.json:
        print(json.dumps(rep, indent=2))
        for w in _warnings(rep):
            print(f"warning: {w}", file=sys.stderr)
    else:
        _print_text(rep)
    return 0


def _which_helix(fit: dict, screw: dict) -> str | None:
    """Which of the two helix measures to read when they differ (docs/results.md: the screw
    below a full turn, where a centre line barely fixes a helix's axis)."""
    loops = fit.get("loops")
    if loops is not None and loops >= 1.0:
        return None

    def apart(a, b):
        return a is None or b is None or abs(a - b) > 0.2 * max(abs(a), abs(b))

    if loops is None or apart(fit.get("pitch"), screw.get("pitch")) or apart(fit.get("radius"), screw.get("radius")):
        return (f"below a full turn ({_fmt(loops)} loops) the centre line fixes a helix poorly: read the screw "
                "motion's (docs/results.md)")
    return None

