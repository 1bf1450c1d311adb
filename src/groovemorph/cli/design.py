"""``groovemorph design KIND ...``: inverse design, a wanted shape -> a groove design TOML.

    groovemorph design curvature --target 0.05/mm --time "8 min" --material pasta --out strip.toml
    groovemorph design helix --loops 1 --pitch 20mm --length 80mm --material pdms --out helix.toml
    groovemorph design cone --angle 20deg --inner-radius 12mm --outer-radius 36mm --material pdms --out cone.toml
    groovemorph design law --material pdms [--gaps 1.5mm,3mm,6.5mm]      (build/show the strip law)

Every design reads (and if needed fills, with coarse 2D strip simulations) the strip-law
cache (--cache, default $GROOVEMORPH_CACHE or ~/.cache/groovemorph/strip_law). ``--verify``
runs the design (2D for a curvature, 3D for a helix or a cone) and writes target vs achieved
to <out stem>.verify.json; ``--correct [N]`` adds up to N correction steps (default 1) while
off by > 10 %. Finished verification runs in <out stem>_verify/iter_K are reused when the
design and settings are the same (an interrupted loop resumes).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import GroovemorphError
from ._common import add_kinds, nonnegative_length, optional_length as _length, parse_positive, run_kind
from ..units import parse

NAME = "design"
HELP = "inverse design: helix / cone / curvature target -> groove design TOML (optionally verified)"


def add_args(parser):
    add_kinds(parser, "design_kind", KINDS, extra=lambda p, kind: _add_common(p, design=kind != "law"))


def run(args) -> int:
    try:
        return run_kind(args, "design_kind", KINDS)
    except KeyboardInterrupt as exc:
        # simulate's "--resume continues it" is for the simulate command: here the same
        # command continues a verification run from its checkpoint, and strip-law runs start again
        text = str(exc).split("; ")[0] or "stopped"
        raise KeyboardInterrupt(f"{text}; the same command goes on from here: finished strip-law and "
                                "verification runs are reused, an interrupted verification run continues "
                                "from its checkpoint, an interrupted strip-law run starts again") from None


# --- options shared by every kind ------------------------------------------------------------

def _add_common(p, design=True):
    p.add_argument("--material", default="pasta", help="preset (pasta, pdms) or a material TOML (default pasta)")
    p.add_argument("--thickness", help="sheet thickness h (default: pasta 2 mm, pdms 1.5 mm)")
    p.add_argument("--cache", metavar="DIR", help="strip-law cache folder")
    p.add_argument("--widths", help="strip-law grid: groove widths, e.g. '0.5mm,1.5mm' (default per material)")
    p.add_argument("--gaps", help="strip-law grid: gaps, e.g. '1.5mm,3mm,6.5mm'")
    p.add_argument("--depths", help="strip-law grid: depths, e.g. '1mm,1.5mm'")
    p.add_argument("--law-end", help="end of the strip runs' swell stage (default: pasta 12 min, pdms 5 min)")
    p.add_argument("--law-size", default="0.5 mm", help="strip runs: bulk element size (default 0.5 mm)")
    p.add_argument("--law-min-size", default="0.015625 mm", help="strip runs: first layer at exposed faces (default 1/64 mm)")
    p.add_argument("--corner-radius", help="strip runs: groove-bottom corner radius of the 2D section, e.g. 0mm "
                                           "(sharp, as 3D meshes); default: the mesher's")
    p.add_argument("--max-runs", type=int, default=12, help="at most this many new strip simulations (default 12)")
    p.add_argument("--json", action="store_true", help="print JSON")
    if not design:
        p.add_argument("--a-table", metavar="JSON", help="also fit Eq. 2's A(t) per (w, d) and save it to this store")
        return
    p.add_argument("--out", required=True, metavar="DESIGN.toml", help="design file to write")
    p.add_argument("--time", help="time of the target shape, e.g. '8 min' or 'peak' (default: peak bending)")
    p.add_argument("--min-width", default="0.5 mm", help="fabrication limit: narrowest groove (default 0.5 mm)")
    p.add_argument("--min-gap", default="0.5 mm", help="fabrication limit: thinnest wall between grooves (default 0.5 mm)")
    p.add_argument("--max-depth-fraction", default="0.8", help="fabrication limit: largest depth / thickness (default 0.8)")
    p.add_argument("--length-step", default="0.001 mm", help="the solved length (gap, depth or width) is rounded to "
                   "this, and predicted as rounded (default 0.001 mm; 0mm: not rounded)")
    p.add_argument("--angle-step", default="0.01 deg", help="beta and a cone's angular period are rounded to this "
                   "(default 0.01 deg; 0deg: not rounded)")
    p.add_argument("--time-step", default="0.1 s", help="a peak time is rounded to this (default 0.1 s; 0s: not rounded)")
    p.add_argument("--width", help="hold the groove width at this value")
    p.add_argument("--gap", help="hold the gap at this value (curvature/helix)")
    p.add_argument("--depth", help="hold the groove depth at this value")
    p.add_argument("--name", help="design name (default: the --out stem)")
    p.add_argument("--verify", action="store_true", help="simulate the design and report target vs achieved")
    p.add_argument("--correct", nargs="?", type=int, const=1, default=0, metavar="N",
                   help="with --verify: up to N correction steps (default 1) while off by > 10 %%")
    p.add_argument("--verify-size", help="verification mesh bulk size (2D default: --law-size; 3D default 1 mm)")
    p.add_argument("--verify-groove-size", help="3D verification mesh size in and around the grooves "
                                                "(default 0.375 mm, as the validation's 3D runs)")
    from ._common import add_run_options

    add_run_options(p, default_threads=None)  # of the verification runs


def _lengths(text, flag):
    if text is None:
        return None
    vals = [parse_positive(v.strip(), "length", flag) for v in str(text).split(",") if v.strip()]
    if not vals:
        raise GroovemorphError(f"{flag}: give one or more lengths separated by commas, e.g. '1mm,2mm'")
    return vals


def _material(name):
    from .. import materials

    return materials.load(name) if Path(name).suffix == ".toml" else materials.preset(name)


def _time(text, flag="--time"):
    if text is None or str(text).strip().lower() == "peak":
        return None
    return parse_positive(text, "time", flag)


def _law(args):
    from ..inverse.strip_law import (DEFAULT_END, StripCache, StripSpec, build_strip_law, default_grid,
                                     default_solver_settings)
    from ..solve.settings import SolverSettings

    if args.max_runs < 0:
        raise GroovemorphError(f"--max-runs {args.max_runs}: must be >= 0")
    from ..materials import closest_preset

    m = _material(args.material)
    kind = closest_preset(m)   # the defaults below are a PDMS's or a pasta's
    defaults = [flag for flag, v in (("--thickness", args.thickness), ("--law-end", args.law_end), ("--widths", args.widths),
                                     ("--gaps", args.gaps), ("--depths", args.depths)) if v is None]
    if kind != m.name.lower() and defaults and not getattr(args, "quiet", False):
        print(f"note: material {m.name!r} is no preset; {', '.join(defaults)} default to those of the nearest "
              f"preset, {kind}", file=sys.stderr)
    h = _length(args.thickness, "--thickness") or {"pdms": 1.5}.get(kind, 2.0)
    end = _time(args.law_end, "--law-end") if args.law_end is not None else DEFAULT_END.get(kind, 720.0)
    if end is None:
        raise GroovemorphError("--law-end: give a time, e.g. '12 min'")
    w0, g0, d0 = default_grid(kind, h)
    widths = _lengths(args.widths, "--widths") or w0
    gaps = _lengths(args.gaps, "--gaps") or g0
    depths = _lengths(args.depths, "--depths") or d0
    base = default_solver_settings()
    settings = SolverSettings(dim=2, size=parse_positive(args.law_size, "length", "--law-size"),
                              min_size=parse_positive(args.law_min_size, "length", "--law-min-size"),
                              frames=base.frames, checkpoint_every=0)
    cache = StripCache(args.cache)
    spec = StripSpec(material=m, thickness=h, end_time=end,
                     corner_radius=nonnegative_length(args.corner_radius, "--corner-radius", "0 mm = sharp"))
    law = build_strip_law(spec, widths, gaps, depths, settings, cache, max_runs=args.max_runs)
    return law, cache, settings


def _limits(args):
    from ..inverse.limits import FabricationLimits

    return FabricationLimits(min_width=parse(args.min_width, "length", "--min-width"),
                             min_gap=parse(args.min_gap, "length", "--min-gap"),
                             max_depth_fraction=parse(args.max_depth_fraction, "dimensionless", "--max-depth-fraction"),
                             length_step=parse(args.length_step, "length", "--length-step"),
                             angle_step=parse(args.angle_step, "angle", "--angle-step"),
                             time_step=parse(args.time_step, "time", "--time-step"))


def _fixed(args, keys=("width", "gap", "depth")):
    return {k: _length(getattr(args, k), f"--{k}") for k in keys if getattr(args, k) is not None}


def _out(args):
    out = Path(args.out)
    if out.suffix != ".toml":
        raise GroovemorphError(f"--out {args.out}: the design file must end in .toml")
    try:   # made now, as mould and mesh make theirs: a long --verify must not end unable to write
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise GroovemorphError(f"--out {args.out}: cannot make folder {out.parent} ({exc.strerror or exc})") from None
    return out, args.name or out.stem


def _verify_settings(args, law_settings, dim):
    import dataclasses

    from ..solve.settings import SolverSettings

    if args.correct < 0:
        raise GroovemorphError(f"--correct {args.correct}: the number of correction steps must be >= 0")
    if not args.verify:
        if args.correct:
            raise GroovemorphError("--correct needs --verify")
        return None
    from ..solve.problem import Discretization
    from ._common import run_options

    # threads, linear solver and factorization reuse change results by round-off or the GMRES
    # tolerance only (solve.settings.ROUNDOFF_ONLY): runs that differ in them are reused
    disc = Discretization(**run_options(args))
    if dim == 2:
        size = _length(args.verify_size, "--verify-size") or law_settings.size
        return dataclasses.replace(law_settings, size=size, frames=60, discretization=disc)
    return SolverSettings(dim=3, size=_length(args.verify_size, "--verify-size") or 1.0, frames=12, checkpoint_every=0,
                          discretization=disc)


#: 3D verification: element size in and around the grooves [mm] (validation.cases_3d.GROOVE_SIZE_3D)
VERIFY_GROOVE_SIZE = 0.375


def _verify_mesh(args):
    """MeshSettings of 3D verification runs (written into the design file too, so that
    ``groovemorph simulate DESIGN.toml --dim 3`` repeats the verification's mesh)."""
    from ..design.model import MeshSettings

    if not args.verify:
        return None
    size = _length(args.verify_groove_size, "--verify-groove-size") or VERIFY_GROOVE_SIZE
    if not size > 0:
        raise GroovemorphError(f"--verify-groove-size {args.verify_groove_size}: must be > 0")
    return MeshSettings(groove_size=size)


#: a cone design whose gaps overlap the strip law's less than this says so (docs/inverse.md)
LOW_OVERLAP = 0.5


def _write(args, out, design, report) -> int:
    from ..design import io, load
    from ..inverse.verify import write_report

    io.save(design, out)
    load(out)   # the written file must read back (and validate)
    report["design_file"] = str(out)
    write_report(out.with_suffix(".design.json"), report)
    files = [str(out), str(out.with_suffix(".design.json"))]
    if "final" in report:
        summary = {k: report[k] for k in ("kind", "target", "final", "within_tolerance", "tolerance", "chosen_iteration",
                                          "note") if k in report}
        summary["iterations"] = [{**{k: it.get(k) for k in ("design", "achieved", "comparison", "run")},
                                  **{k: it[k] for k in ("developed_length_mm", "secant") if k in it}}
                                 for it in report["iterations"]]
        write_report(out.with_suffix(".verify.json"), summary)
        files.append(str(out.with_suffix(".verify.json")))
    report["files"] = files
    if args.json:
        from ..analysis.report import json_safe

        print(json.dumps(json_safe(report), indent=2))
        return 0
    it = report["iterations"][report["chosen_iteration"]]
    d = it["design"]
    print(f"{report['kind']} design -> {out}")
    print(f"  grooves  w = {d['width_mm']:.4g} mm, " + (f"g = {d['gap_mm']:.4g} mm, " if "gap_mm" in d else "")
          + f"d = {d['depth_mm']:.4g} mm" + (f", beta = {d['groove_angle_deg']:.4g} deg" if "groove_angle_deg" in d else "")
          + (f", Delta theta = {d['angle_period_deg']:.4g} deg (gap {d['gap_inner_mm']:.3g}-{d['gap_outer_mm']:.3g} mm"
             + (f", {d['grooves']} grooves" if "grooves" in d else "") + ")" if "angle_period_deg" in d else "")
          + f", swell {d['time_s']:.4g} s" + (" (predicted peak)" if d.get("at_peak") else ""))
    if "kappa_b_law_per_mm" in d:
        asked = report["target"].get("kappa_b_per_mm")
        corrected = asked is not None and abs(it.get("kappa_scale", 1.0) - 1.0) > 1e-12
        whose = "Eq. 1's" if report["kind"] == "helix" else "the target's"
        print(f"  strip law kappa_b = {d['kappa_b_law_per_mm']:.4g} 1/mm (target {d['kappa_b_target_per_mm']:.4g} 1/mm"
              + (f"; {whose} {asked:.4g} 1/mm corrected by the runs" if corrected else "") + ")")
    for k, i in enumerate(report["iterations"]):
        if i.get("clamped"):
            print(f"  run {k} clamped: {i['clamped']}")
    if "A" in d:
        print(f"  A(t) = {d['A']:.4g} (Eq. 2), predicted cone angle {d['prediction']['cone_angle_deg']:.4g} deg, "
              f"height {d['prediction']['height_mm']:.4g} mm (Eq. 6)")
        if d.get("gap_overlap_with_law", 1.0) < LOW_OVERLAP:
            lo, hi = d["law_gaps_mm"]
            print(f"  note: {100 * d['gap_overlap_with_law']:.0f} % of the grooves' gap range lies within the "
                  f"simulated gaps ({lo:g}-{hi:g} mm); beyond them A(t) is Eq. 2's extrapolation")
    for k, i in enumerate(report["iterations"]):
        if "comparison" not in i:
            continue
        parts = [f"{n} {c['achieved']:.4g} vs {c['target']:.4g} ({100 * c['rel_error']:+.1f} %)"
                 for n, c in i["comparison"].items() if c["achieved"] is not None and c["rel_error"] is not None]
        r, di = i["run"], i["design"]
        knob = (f"Delta theta {di['angle_period_deg']:.4g} deg" if "angle_period_deg" in di else
                f"g {di['gap_mm']:.4g} mm" + (f", beta {di['groove_angle_deg']:.4g} deg" if "groove_angle_deg" in di else ""))
        print(f"  verified (run {k}: {knob}; {r['dim']}D, {r['dofs']} dofs, {r['wall_time_s']:.0f} s"
              + (", reused" if r.get("reused") else "") + "): " + ", ".join(parts))
        if (i.get("achieved") or {}).get("outer_rim"):
            print(f"    signed cone angle {i['achieved']['cone_angle_fit_signed_deg']:+.4g} deg: outer rim "
                  f"{i['achieved']['outer_rim']} (fit rms {i['achieved']['fit_rms_mm']:.3g} mm)")
    if "final" in report:
        print(f"  within {100 * report['tolerance']:g} %: {'yes' if report['within_tolerance'] else 'NO'}"
              f" (run {report['chosen_iteration']} kept)")
    if report.get("note"):
        print(f"  note: {report['note']}")
    print("  wrote " + ", ".join(files))
    return 0


# --- kinds -------------------------------------------------------------------------------------

def _add_curvature(p):
    p.add_argument("--target", required=True, help="bending curvature kappa_b, e.g. 0.05/mm")
    p.add_argument("--full", action="store_true", help="verify with the full strip (default: half model, as the law)")


def _run_curvature(args) -> int:
    from ..inverse.loop import curvature_loop

    target = parse(args.target, "curvature", "--target")
    out, name = _out(args)
    law, cache, settings = _law(args)
    vs = _verify_settings(args, settings, 2)
    design, report = curvature_loop(law, target, _time(args.time), _limits(args), _fixed(args), vs,
                                    out.parent / f"{out.stem}_verify", name, args.correct, half=not args.full,
                                    cache=cache.path)
    return _write(args, out, design, report)


def _add_helix(p):
    p.add_argument("--loops", required=True, type=float, help="number of helix loops n")
    p.add_argument("--pitch", required=True, help="helix pitch p, e.g. 20mm")
    p.add_argument("--length", required=True, help="strip length L, e.g. 80mm")
    p.add_argument("--strip-width", default="5 mm", help="strip width T (default 5 mm, Fig. 3)")


def _run_helix(args) -> int:
    from ..inverse.helix import helix_target
    from ..inverse.loop import helix_loop

    target = helix_target(args.loops, parse(args.pitch, "length", "--pitch"), parse(args.length, "length", "--length"))
    out, name = _out(args)
    law, cache, settings = _law(args)
    design, report = helix_loop(law, target, _time(args.time), _limits(args), _fixed(args),
                                parse_positive(args.strip_width, "length", "--strip-width"), _verify_settings(args, settings, 3),
                                out.parent / f"{out.stem}_verify", name, args.correct, cache=cache.path,
                                mesh=_verify_mesh(args))
    return _write(args, out, design, report)


def _add_cone(p):
    t = p.add_mutually_exclusive_group(required=True)
    t.add_argument("--cone-angle", "--angle", dest="angle", help="cone angle alpha (Eq. 5), e.g. 20deg (--angle: "
                   "the same, its name before 0.8.6; `model cone` calls it --cone-angle too)")
    t.add_argument("--height", help="frustum height h (Eq. 6), e.g. 6mm")
    p.add_argument("--inner-radius", required=True, help="inner radius s1, e.g. 12mm")
    p.add_argument("--outer-radius", required=True, help="outer radius s2, e.g. 36mm")
    p.add_argument("--sector-angle", default="180 deg", help="angle theta_a of the flat sector (default 180 deg)")
    p.add_argument("--a-table", metavar="JSON", help="A(t) store to save the fitted tables in (default: CACHE/A_tables.json)")


def _run_cone(args) -> int:
    from ..inverse.cone import cone_target
    from ..inverse.loop import cone_loop

    if args.gap is not None:
        raise GroovemorphError("--gap: a cone's gap grows with the radius (g = s Delta theta - w); hold --width/--depth only")
    target = cone_target(parse(args.inner_radius, "length", "--inner-radius"),
                         parse(args.outer_radius, "length", "--outer-radius"),
                         angle=None if args.angle is None else parse(args.angle, "angle", "--cone-angle"),
                         height=None if args.height is None else parse(args.height, "length", "--height"),
                         sector_angle=parse(args.sector_angle, "angle", "--sector-angle"))
    out, name = _out(args)
    law, cache, settings = _law(args)
    store = Path(args.a_table) if args.a_table else cache.path / "A_tables.json"
    design, report = cone_loop(law, target, _time(args.time), _limits(args), _fixed(args, ("width", "depth")),
                               _verify_settings(args, settings, 3), out.parent / f"{out.stem}_verify", name,
                               args.correct, cache=cache.path, a_store=store, mesh=_verify_mesh(args))
    return _write(args, out, design, report)


def _add_law(p):
    pass


def _run_law(args) -> int:
    from ..models import save_A_table

    law, cache, _ = _law(args)
    rows = law.rows()
    tables = []
    if args.a_table and len(law.gaps) > 1:
        for w in law.widths:
            for d in law.depths:
                t = law.a_table(w, d)
                save_A_table(t, args.a_table)
                tp, Ap = t.peak()
                tables.append({"key": t.key, "peak_A": Ap, "time_of_peak_s": tp,
                               "r2_at_peak": t.r2[t.times.index(tp)]})
    if args.json:
        print(json.dumps({"cache": str(cache.path), "t_max_s": law.t_max, "samples": rows, "A_tables": tables},
                         indent=2))
        return 0
    print(f"strip law ({law.spec.material.name}, h = {law.spec.thickness:g} mm, to {law.t_max:g} s), cache {cache.path}:")
    print("  w [mm]  g [mm]  d [mm]  peak kappa_b [1/mm]  at t [s]")
    for r in rows:
        print(f"  {r['width_mm']:6.3g}  {r['gap_mm']:6.3g}  {r['depth_mm']:6.3g}  {r['peak_curvature_per_mm']:19.4g}"
              f"  {r['time_of_peak_s']:8.4g}")
    for t in tables:
        print(f"  A(t) {t['key']}: peak {t['peak_A']:.4g} at {t['time_of_peak_s']:.4g} s (R^2 {t['r2_at_peak']:.3f})"
              f" -> {args.a_table}")
    return 0


#: design kinds: name -> (help, add_args, run)
KINDS = {
    "curvature": ("a strip with bending curvature kappa_b at a time (strip law, Fig. 2B/3B)",
                  _add_curvature, _run_curvature),
    "helix": ("a strip that coils into n loops of pitch p (Eq. 1 + strip law)", _add_helix, _run_helix),
    "cone": ("an annulus sector that morphs into a frustum of cone angle alpha (Eqs. 2-6 + strip law)",
             _add_cone, _run_cone),
    "law": ("build or show the strip-law cache (and fit A(t), Eq. 2)", _add_law, _run_law),
}
