"""Mesh and time-step refinement study of the Movie S2 strip's peak bending curvature (2D).

    python validation/convergence.py [--material pdms|pasta] [--end 250] [--out DIR] [--quick]
    python validation/convergence.py --corners --half [--material pdms|pasta] --tag _corners

Runs the swell stage of src/groovemorph/examples/movie_s2_strip.toml (or its pasta twin) on a
sequence of meshes graded toward the exposed faces (bulk size h, first layer h_min, growth
1.35) and time tolerances, and writes DIR/convergence.csv, DIR/convergence.md and a PNG of
the curvature histories. The finest run is the reference for the relative differences.
``--corners``: the resolution of the rounded groove corners instead (mesh.corner_segments 4 to
24 per 90 deg on the equal-accuracy mesh of benchmarks/equal_accuracy.py, BDF2; the reference
is the default 6; docs/convergence.md, "Session 16").
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from groovemorph.design.model import shorten
from groovemorph.design import load
from groovemorph.examples import example_path
from groovemorph.materials import preset
from groovemorph.solve.problem import Discretization
from groovemorph.solve.simulate import SolverSettings, simulate
from groovemorph.solve.stepping import StepSettings

#: (label, bulk size, first-layer size, time-tolerance factor, options); options:
#: "radius" = mesh.corner_radius [mm] (default: automatic, 0.1 mm), "mixed" = Discretization.mixed
PDMS_CASES = [
    ("h0.5 /64", 0.5, 1 / 64, 1.0, {}),
    ("h0.25 /128 (default)", 0.25, 1 / 128, 1.0, {}),
    ("h0.125 /128", 0.125, 1 / 128, 1.0, {}),
    ("h0.25 /256", 0.25, 1 / 256, 1.0, {}),
    ("h0.25 /128 dt/4", 0.25, 1 / 128, 0.25, {}),
    ("h0.0625 /256", 0.0625, 1 / 256, 1.0, {}),
    ("h0.25 /128 no pressure field", 0.25, 1 / 128, 1.0, {"mixed": False}),
    ("h0.25 /128 r 0.05", 0.25, 1 / 128, 1.0, {"radius": 0.05}),
    ("h0.25 /128 r 0.2", 0.25, 1 / 128, 1.0, {"radius": 0.2}),
    ("h0.25 /128 sharp", 0.25, 1 / 128, 1.0, {"radius": 0.0}),
    ("h0.125 /128 sharp", 0.125, 1 / 128, 1.0, {"radius": 0.0}),
]
PASTA_CASES = [
    ("h0.5 /64", 0.5, 1 / 64, 1.0, {}),
    ("h0.25 /128 (default)", 0.25, 1 / 128, 1.0, {}),
    ("h0.125 /128", 0.125, 1 / 128, 1.0, {}),
    ("h0.25 /128 dt/4", 0.25, 1 / 128, 0.25, {}),
]
QUICK = [("h0.5 /16", 0.5, 1 / 16, 1.0, {}), ("h0.25 /32", 0.25, 1 / 32, 1.0, {})]
#: the corners' own resolution (``--corners``): segments per 90 deg of the r = 0.1 mm fillets on
#: the equal-accuracy mesh (bulk 0.75 mm, 1/64 mm at the faces), BDF2; "reference" marks the row
#: the others are compared with (the default 6 segments)
CORNER_CASES = [(f"h0.75 /64 {n} segments" + (" (default)" if n == 6 else ""), 0.75, 1 / 64, 1.0,
                 {"segments": n, "scheme": "bdf2", **({"reference": True} if n == 6 else {})})
                for n in (4, 5, 6, 7, 8, 12, 24)]
#: cases that are not refinements of the default problem (other geometry or formulation)
_VARIANTS = ("radius", "mixed", "segments")


def run_case(design, size, min_size, dt_factor, options):
    mesh = design.mesh
    if "radius" in options:
        mesh = dataclasses.replace(mesh, corner_radius=options["radius"])
    if "segments" in options:
        mesh = dataclasses.replace(mesh, corner_segments=options["segments"])
    design = dataclasses.replace(design, mesh=mesh)
    base = StepSettings(scheme=options.get("scheme", "auto")).resolved(2)
    u_tol, js_tol = base.tolerances(design.sheet.thickness)
    step = dataclasses.replace(base, u_tol=u_tol * dt_factor, js_tol=js_tol * dt_factor)
    disc = dataclasses.replace(Discretization(), **({"mixed": options["mixed"]} if "mixed" in options else {}))
    settings = SolverSettings(dim=2, size=size, min_size=min_size, stepping=step, discretization=disc, frames=0,
                              checkpoint_every=0)
    t0 = time.perf_counter()
    r = simulate(design, settings)
    s = r.summary
    return {"dofs": s["dofs"], "steps": s["steps"], "newton": s["newton_iterations"], "wall_s": time.perf_counter() - t0,
            "status": s["status"], "reached_s": s["reached_time_s"],
            "peak": s["peak_curvature_per_mm"], "t_peak": s["time_of_peak_s"],
            "peak_fit": s["peak_curvature_fit_per_mm"], "times": r.times.tolist(), "kappa": r.curvature.tolist()}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--material", default="pdms", choices=("pdms", "pasta"))
    p.add_argument("--end", type=float, default=None, help="end of the swell stage [s]")
    p.add_argument("--out", default="docs/convergence")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--corners", action="store_true", help="the rounded corners' resolution (CORNER_CASES)")
    p.add_argument("--half", action="store_true", help="half model (symmetry plane x = L/2)")
    p.add_argument("--only", help="comma-separated case labels to run")
    p.add_argument("--tag", default="", help="suffix of the output files")
    a = p.parse_args(argv)
    design = load(example_path("movie_s2_strip"))
    if a.material == "pasta":
        design = dataclasses.replace(design, material=preset("pasta"))
    end = a.end or (250.0 if a.material == "pdms" else 700.0)
    design = shorten(design, end)
    cases = QUICK if a.quick else CORNER_CASES if a.corners else (PDMS_CASES if a.material == "pdms" else PASTA_CASES)
    if a.only:
        wanted = [w.strip() for w in a.only.split(",")]
        cases = [c for c in cases if c[0] in wanted]
    if a.half:
        from groovemorph.design.model import Symmetry

        design = dataclasses.replace(design, symmetry=Symmetry(x=True))
    material_tag = a.material + a.tag
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for label, size, min_size, f, opts in cases:
        row = {"case": label, "size_mm": size, "min_size_mm": min_size, "dt_factor": f, "options": opts,
               **run_case(design, size, min_size, f, opts)}
        rows.append(row)
        print(f"{label:18s} dofs {row['dofs']:7d} steps {row['steps']:4d} newton {row['newton']:5d} "
              f"wall {row['wall_s']:7.1f} s  peak {row['peak']:.5f} /mm at {row['t_peak']:.1f} s  fit {row['peak_fit']:.5f}",
              flush=True)
        (out / f"convergence_{material_tag}.json").write_text(json.dumps(rows))
    write_report(rows, out, material_tag, end)


def write_report(rows, out, material, end):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    marked = [r for r in rows if r.get("options", {}).get("reference")]
    refinements = [r for r in rows if r["dt_factor"] == 1.0 and not any(k in r.get("options", {}) for k in _VARIANTS)]
    ref = marked[0] if marked else max(refinements or rows, key=lambda r: r["dofs"])
    lines = [f"# Convergence of the peak bending curvature: Movie S2 strip, {material}, 2D, swell 0-{end:g} s", "",
             f"Reference: {'the marked case' if marked else 'the finest mesh at the default time tolerance'} "
             f"({ref['case']}, {ref['dofs']} dofs). A run that gave up (status) has the largest curvature it reached and no difference.", "",
             "| case | dofs | steps | Newton its | wall (s) | status | peak κ (1/mm) | t_peak (s) | peak κ circle fit | Δpeak vs ref |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ok = r.get("status", "ok") == "ok"
        status = "ok" if ok else f"gave up at {r.get('reached_s', float('nan')):.1f} s"
        rel = f"{(r['peak'] / ref['peak'] - 1) * 100:+.2f} %" if ok else "-"   # no peak to compare before it
        lines.append(f"| {r['case']} | {r['dofs']} | {r['steps']} | {r['newton']} | {r['wall_s']:.1f} | {status} | {r['peak']:.5f} | "
                     f"{r['t_peak']:.1f} | {r['peak_fit']:.5f} | {rel} |")
    (out / f"convergence_{material}.md").write_text("\n".join(lines) + "\n")
    import csv

    with open(out / f"convergence_{material}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "size_mm", "min_size_mm", "dt_factor", "dofs", "steps", "newton", "wall_s", "peak", "t_peak", "peak_fit"])
        for r in rows:
            w.writerow([r[k] for k in ("case", "size_mm", "min_size_mm", "dt_factor", "dofs", "steps", "newton", "wall_s",
                                       "peak", "t_peak", "peak_fit")])
    fig, ax = plt.subplots(figsize=(6.4, 3.8), dpi=120)
    for r in rows:
        ax.plot(r["times"], r["kappa"], lw=1.2, label=f"{r['case']} ({r['dofs']} dofs)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("κ_b [1/mm]")
    ax.set_title(f"Movie S2 strip, {material}: mesh / time-step refinement")
    ax.legend(fontsize=6, frameon=False)
    fig.tight_layout()
    fig.savefig(out / f"convergence_{material}.png")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
