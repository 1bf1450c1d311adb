#!/usr/bin/env python
"""Issue 7's lever "prism layers" measured: the 3D quarter strip of Movie S2 on tetrahedra
(the package's 3D meshes, mesh/mesh3d.py) and on prisms (the 2D section, with its boundary
layers graded toward the exposed faces, extruded across the width with layers graded toward
the exposed side face: mesh/extrude.py), same model, same stepping (the 3D default, BDF2).

Each row is one run, 0-END s (default 130 s: the 2D strip's peak is at ~130 s), and reports
the measured curvature (the side view of the smooth face, solve/measure.py, as every 3D run)
and the end-tangent curvature of two lines of the deformed bottom face at END: its edge
y = 0 (the measurement line, vertex polyline) and its centre line y = W/2; and how far the
edge sinks below the centre across the width at x = L/2 (the transverse bending the plane
section cannot show). Prism rows also run the 2D plane-strain section they were extruded from,
on the same section mesh and the same time scheme, in plane strain ("2D peak") and with a free
width (generalized plane strain, Discretization.width = "free"): 3D against 2D, like with like.

    /work/venv/bin/python benchmarks/prisms_3d.py [--end 130] [--only tet-h0.5,prism-0.5]
        [--corners sharp|rounded] [--sides exposed|sealed] [--json out.jsonl]

Cases: ``tet-hH`` (mesh_3d size H mm, groove size min(H/1.5, 0.5 mm)); ``prism-B-F-Y``
(section bulk B mm, F mm at the exposed faces, growth 1.35, width layers from F up to Y mm).
Sharp groove corners by default (what the tetrahedra have); ``--corners rounded`` rounds the
section's groove-bottom corners as 2D does (0.1 mm, 6 segments per 90 deg). ``--sides sealed``
names the prisms' side face y = 0 "sealed" (free to move, no solvent flux): the 3D strip
without the solvent that enters through its sides.
Results: benchmarks/README.md, "Session 17".
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np

#: (name, kind, sizes): tetrahedra at the benchmark's 3D sizes up to 122k DOFs, prisms from
#: coarse to ~110k DOFs
CASES = [("tet-h1", "tet", (1.0,)), ("tet-h0.5", "tet", (0.5,)), ("tet-h0.35", "tet", (0.35,)),
         ("tet-h0.25", "tet", (0.25,)),
         ("prism-1-1/4-1", "prism", (1.0, 0.25, 1.0)), ("prism-1-1/8-1", "prism", (1.0, 0.125, 1.0)),
         ("prism-0.5-1/8-0.5", "prism", (0.5, 0.125, 0.5)), ("prism-0.35-1/8-0.5", "prism", (0.35, 0.125, 0.5)),
         ("prism-0.25-1/8-0.5", "prism", (0.25, 0.125, 0.5))]


def quarter_strip(end: float, rounded: bool):
    from groovemorph.design import load
    from groovemorph.design.model import Symmetry, shorten
    from groovemorph.examples import example_path

    d = shorten(load(example_path("movie_s2_strip")), end)
    if not rounded:
        d = dataclasses.replace(d, mesh=dataclasses.replace(d.mesh, corner_radius=0.0))
    return dataclasses.replace(d, symmetry=Symmetry(x=True, y=True))


def section_of(design):
    """The 2D half-model design the prisms are extruded from (no mirror plane in y)."""
    return dataclasses.replace(design, symmetry=dataclasses.replace(design.symmetry, y=False))


def build(design, kind: str, sizes, sides: str = "exposed"):
    """(3D mesh, the 2D section mesh it was extruded from or None)."""
    from groovemorph.mesh import mesh_2d, mesh_3d
    from groovemorph.mesh.extrude import extrude_section, width_layers

    if kind == "tet":   # mesh_3d builds sharp corners whatever mesh.corner_radius says
        return mesh_3d(design, size=sizes[0]), None
    bulk, face, ysize = sizes
    mesh2 = mesh_2d(section_of(design), size=bulk, min_size=face)
    ys = width_layers(design.sheet.outline.width / 2, face, ysize, graded=(sides == "exposed", False))
    return extrude_section(mesh2, ys, (sides, "symmetry_y")), mesh2


def line_curvature(p, u, y, half_length):
    """End-tangent curvature [1/mm] of the deformed bottom-face line at reference y, mirrored
    about x = L/2 (vertex polyline)."""
    from groovemorph.analysis.curvature import bottom_outline, end_tangent_curvature, mirrored_outline

    q = bottom_outline(p, u, line_y=y)
    return end_tangent_curvature(mirrored_outline(q[:, [0, 2]], half_length), +1)


def run_case(name, kind, sizes, end, rounded, sides="exposed"):
    from groovemorph.mesh import dof_count
    from groovemorph.solve.simulate import SolverSettings, simulate
    from groovemorph.solve.stepping import StepSettings

    d = quarter_strip(end, rounded)
    mesh, mesh2 = build(d, kind, sizes, sides)
    scheme = StepSettings().resolved(3)          # the 3D default, for the 2D section too
    t0 = time.perf_counter()
    r = simulate(d, SolverSettings(dim=3, stepping=scheme), mesh=mesh)
    wall = time.perf_counter() - t0
    s = r.summary
    row = dict(case=name + ("" if sides == "exposed" else f" ({sides} sides)"), dofs=dof_count(mesh),
               steps=s["steps"], newton=s["newton_iterations"], wall_s=wall,
               peak=float(np.max(r.curvature)), ok=r.ok, error=s.get("error"))
    if mesh2 is not None:
        from groovemorph.solve.problem import Discretization

        for key, width in (("peak_2d", "plane_strain"), ("peak_2d_free", "free")):
            r2 = simulate(section_of(d), SolverSettings(dim=2, stepping=scheme, discretization=Discretization(width=width)),
                          mesh=mesh2)
            row[key] = float(np.max(r2.curvature))
    if r.final_state is not None:
        p = r.problem.vertex_points()
        u = r.problem.split(r.final_state.x)[0]
        L2, W2 = d.sheet.outline.length / 2, d.sheet.outline.width / 2
        row["edge_line"] = line_curvature(p, u, 0.0, L2)
        row["centre_line"] = line_curvature(p, u, W2, L2)
        mid = np.flatnonzero((np.abs(p[:, 2]) < 1e-6) & (np.abs(p[:, 0] - L2) < 1e-6))
        z = p[mid, 2] + u[mid, 2]
        row["edge_drop_mm"] = float(z[np.argmax(p[mid, 1])] - z[np.argmin(p[mid, 1])])
        row["t_end"] = float(r.times[-1])
    return row


def table(rows) -> str:
    head = ["case", "DOFs", "steps", "Newton its", "wall [s]", "peak kappa [1/mm]", "2D peak", "2D free width", "edge line",
            "centre line", "edge drop [mm]", "note"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        note = "ok" if r["ok"] else f"gave up at {r.get('t_end', float('nan')):.1f} s"
        out.append(f"| {r['case']} | {r['dofs']:,} | {r['steps']} | {r['newton']} | {r['wall_s']:.1f} | "
                   f"{r['peak']:.4f} | {r.get('peak_2d', float('nan')):.4f} | {r.get('peak_2d_free', float('nan')):.4f} | {r.get('edge_line', float('nan')):.4f} | {r.get('centre_line', float('nan')):.4f} | "
                   f"{r.get('edge_drop_mm', float('nan')):.3f} | {note} |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--end", type=float, default=130.0, help="end of the swell [s] (default 130)")
    ap.add_argument("--only", help="comma-separated substrings of case names")
    ap.add_argument("--corners", choices=("sharp", "rounded"), default="sharp",
                    help="groove-bottom corners of the prism sections (tetrahedra are always sharp)")
    ap.add_argument("--sides", choices=("exposed", "sealed"), default="exposed",
                    help="the prisms' side face y = 0: exposed to the solvent (default) or sealed")
    ap.add_argument("--json", help="append each row to this JSON-lines file")
    args = ap.parse_args(argv)
    cases = [c for c in CASES if not args.only or any(p in c[0] for p in args.only.split(","))]
    rows = []
    for name, kind, sizes in cases:
        row = run_case(name, kind, sizes, args.end, args.corners == "rounded", args.sides)
        rows.append(row)
        print(json.dumps(row), flush=True)
        if args.json:
            with open(args.json, "a") as f:
                f.write(json.dumps(row) + "\n")
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
