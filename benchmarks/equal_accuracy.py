#!/usr/bin/env python
"""groovemorph vs the DOLFINx peer at EQUAL ACCURACY (issue 7's 2D target): each code solves
the Movie S2 strip its own way, and each run is judged by its peak bending curvature against
the converged value (within 2 %).

- **ours**: the half model (symmetry plane x = L/2, allowed by the issue) on a coarse graded
  mesh (MESHES below: the demo's layers, a coarser bulk; within 1 % for both materials), error-controlled
  variable-step BDF2 at its default tolerances (docs/model.md, "Time stepping");
- **the peer, straightforward**: the whole strip on meshes graded geometrically toward the
  exposed faces, growth 1.35 (MESHES: ours, two other coarse ones and the issue's yardstick,
  1/128 mm and bulk 0.125 mm), backward Euler with equal steps, plain Newton with MUMPS. It has no
  error control, so it runs a ladder of step counts on every mesh; its cost at 2 % is its
  cheapest run within 2 % of the reference (hindsight in its favour).
- **reference**: the best estimate of the converged peak, from our finest run (REFERENCE
  below, how it was made; ``--reference`` recomputes it in this invocation, ~5 min).

Both codes measure the P2 displacement sampled densely along the face (groovemorph 0.4), by the
paper's angle over the whole length (0.8; the references below were remade with it).

Both codes run in this invocation on this machine (the ratio holds on a noisy machine).
Run with the venv python:

    /work/venv/bin/python benchmarks/equal_accuracy.py [--material pdms|pasta] [--steps 25,50,100]
        [--ours-threads 1|2] [--peer-threads 1|2] [--peer-ranks 1|2] [--ours-mesh 0.5:1/64] [--peer-meshes 0.5:1/128,0.125:1/128]
        [--reference] [--quick] [--out DIR]

Columns: benchmarks/README.md, "Equal accuracy".
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import run as bench  # noqa: E402  (benchmarks/run.py: cases, child runs, the peer's spawner)

#: end of the swell [s] (PDMS peaks at ~130 s, pasta at ~480 s) and the best estimate of the
#: converged peak [1/mm] with how it was obtained: rounded groove corners (r = 0.1 mm, the
#: default), half model, the P2 field sampled densely along the face (groovemorph 0.4), the
#: finest of docs/convergence.md's "Session 11" meshes, BDF2 at reduced tolerances. PDMS: the
#: layer and bulk series put the limit within about 0.3 % of it (0.0673-0.0675); pasta's
#: peaks scatter by +-0.6 % around it on the finer meshes.
REFERENCE = {
    "pdms": dict(end=200.0, peak=0.063995, mesh=(0.0625, 1 / 512), tol_factor=0.5,
                 how="h 0.0625 / 1/512 mm half model, BDF2 at 1/2 of its tolerances, 112,644 DOFs, 0-200 s "
                     "(2026-12-24, groovemorph 0.8's curvature measure; 0.067452 by measure 3, 2026-12-18)"),
    "pasta": dict(end=600.0, peak=0.053593, mesh=(0.0625, 1 / 512), tol_factor=0.5,
                  how="h 0.0625 / 1/512 mm half model, BDF2 at 1/2 of its tolerances, 112,644 DOFs, 0-600 s "
                      "(2026-12-24, groovemorph 0.8's curvature measure; 0.056494 by measure 3, 2026-12-18)"),
}
#: (bulk size, size at the exposed faces) [mm] of our half model and of the peer's whole
#: strip(s): ours bulk 0.75 mm with the demo's 1/64 mm layers (15,794 DOFs; PDMS -0.4 %, pasta
#: +0.6 % of REFERENCE; cheaper than the demo's 0.5 mm bulk, 16,224 DOFs, because Newton meets
#: fewer local events there: pasta 169 instead of 290 iterations, docs/convergence.md
#: "Session 12"); the peer's the same mesh (whole strip), two others and the issue's yardstick
#: (graded to 1/128 mm, growth 1.35: bulk 0.125 mm, 79k DOFs; ``--peer-meshes``)
PEER_MESHES = [(0.75, 1 / 64), (0.5, 1 / 64), (0.5, 1 / 128), (0.125, 1 / 128)]
MESHES = {"pdms": dict(ours=(0.75, 1 / 64), peer=PEER_MESHES),
          "pasta": dict(ours=(0.75, 1 / 64), peer=PEER_MESHES)}
TOLERANCE = 0.02


def _ours(material, end, work, env, threads, mesh, label, tol_factor=None):
    case = bench.Case(f"{material}-2d-half-{label}-bdf2", material, 2, end, mesh[0], mesh[1], symmetry="half")
    args = SimpleNamespace(ours_threads=threads, time_scheme="bdf2", ours_compile="auto", peer_predictor=False,
                           tol_factor=tol_factor)
    return bench.run_case(case, work / case.name, env, False, args)[0]


def _label(mesh):
    """'h0.5-f64': bulk 0.5 mm, 1/64 mm at the exposed faces ('default': the mesher's)."""
    if mesh[0] is None:
        return "default"
    return f"h{mesh[0]:g}" + (f"-f{1 / mesh[1]:.3g}" if mesh[1] else "")


def _peer_case(material, end, steps, work, mesh):
    """The case file of a straightforward peer run: the whole strip on a graded mesh of ours
    (bulk, exposed-face size), ``steps`` equal backward-Euler steps over 0-end."""
    import numpy as np

    from groovemorph.solve.problem import GelProblem

    case = bench.Case(f"{material}-2d-{_label(mesh)}-euler-{steps}steps", material, 2, end, mesh[0], mesh[1], peer=True)
    design = bench._design(case)
    mesh = bench._mesh(case, design)
    times = np.linspace(0.0, end, steps + 1)
    fake = SimpleNamespace(times=times, orders=np.ones(len(times), dtype=int), curvature=np.zeros(len(times)),
                           problem=GelProblem(mesh, design.material))
    folder = work / case.name
    folder.mkdir(parents=True, exist_ok=True)
    bench._export_case(folder / "case.npz", case, design, mesh, fake)
    return case, folder, fake.problem.X.ndof


def _peer(material, end, steps, work, env, mesh, ranks=1):
    case, folder, dofs = _peer_case(material, end, steps, work, mesh)
    cmd = bench.peer_command(ranks, "--case", folder / "case.npz", "--out", folder / "peer.npz")
    row, p, _ = bench.run_peer(f"dolfinx {case.name}", folder, cmd, env)
    if p is None:
        row["dofs"] = dofs
    elif p["status"] != "ok":
        row["peak_curvature"] = None  # a run that stopped early has no peak to judge
    return row


def _mesh_arg(text):
    """'BULK:FACE' [mm] -> (bulk, face), e.g. '0.5:1/64' -> (0.5, 0.015625)."""
    from fractions import Fraction

    try:
        bulk, face = (float(Fraction(v)) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"mesh {text!r}: expected BULK:FACE in mm, e.g. 0.5:1/64") from None
    return bulk, face


def _judge(rows, reference):
    """Error of each row's peak against the reference, in the note; True where within 2 %."""
    ok = []
    for r in rows:
        good = r["peak_curvature"] is not None and abs(r["peak_curvature"] / reference - 1) <= TOLERANCE
        if r["peak_curvature"] is not None:
            r["note"] = (f"peak {100 * (r['peak_curvature'] / reference - 1):+.2f} % vs reference "
                         f"({'within' if good else 'NOT within'} 2 %); " + r["note"])
        ok.append(good)
    return ok


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="groovemorph vs DOLFINx at equal accuracy (2D Movie S2 strip)")
    ap.add_argument("--material", choices=("pdms", "pasta"), default="pdms")
    ap.add_argument("--steps", default="25,50,100", help="the peer's ladder of equal-step counts (default 25,50,100)")
    ap.add_argument("--ours-threads", type=int, default=1, help="NGSolve threads of our run (default 1, like the peer)")
    ap.add_argument("--threads", type=int, default=1, help="OMP/MKL threads per process (default 1)")
    ap.add_argument("--peer-threads", type=int,
                    help="OMP/OpenBLAS threads of the peer's processes (default: --threads)")
    ap.add_argument("--peer-ranks", type=int, default=1,
                    help="MPI ranks of the peer (default 1; --ours-threads 2 --peer-ranks 2: both codes on both "
                         "cores, each its own way)")
    ap.add_argument("--reference", action="store_true", help="recompute the converged peak in this invocation")
    ap.add_argument("--no-peer", action="store_true", help="ours (and the reference) only")
    ap.add_argument("--ours-mesh", type=_mesh_arg, help="our half model's mesh 'BULK:FACE' in mm, e.g. 0.5:1/64 "
                    "(default: MESHES)")
    ap.add_argument("--peer-meshes", type=lambda v: [_mesh_arg(m) for m in v.split(",")],
                    help="the peer's meshes, comma-separated 'BULK:FACE' in mm, each run with every step count "
                         "(default: MESHES)")
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run: 0-30 s on coarse meshes, the reference recomputed, steps 5,10")
    ap.add_argument("--out", help="folder for table.txt, table.md and the per-case files")
    args = ap.parse_args(argv)
    env = bench._env(args.threads)
    peer_threads = args.peer_threads or args.threads
    peer_env = bench._env(peer_threads)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="groovemorph-equal-"))
    out.mkdir(parents=True, exist_ok=True)
    ref = dict(REFERENCE[args.material])
    meshes = dict(MESHES[args.material])
    if args.quick:
        ref.update(end=30.0, peak=None, mesh=(0.25, 1 / 64), tol_factor=0.5)
        meshes = dict(ours=(0.5, 1 / 16), peer=[(0.5, 1 / 16)])
        args.steps = "5,10" if args.steps == ap.get_default("steps") else args.steps
    meshes["ours"] = args.ours_mesh or meshes["ours"]
    meshes["peer"] = args.peer_meshes or meshes["peer"]
    machine = bench.machine_line(args.threads, args.ours_threads, "auto", "bdf2 (ours), euler (peer)",
                                 peer_ranks=args.peer_ranks)
    if peer_threads != args.threads:
        machine += f"; the peer's processes {peer_threads} OMP/BLAS threads"
    print(f"machine: {machine}", flush=True)
    peer_ok, peer_msg = (False, "--no-peer") if args.no_peer else bench.peer_available(peer_env, args.peer_ranks)
    print(f"peer: {peer_msg}" if peer_ok else f"peer skipped: {peer_msg}", flush=True)
    rows = []
    if args.reference or ref["peak"] is None:
        print("run the reference ...", flush=True)
        r = _ours(args.material, ref["end"], out, env, args.ours_threads, ref["mesh"], "reference",
                  tol_factor=ref["tol_factor"])
        if r["peak_curvature"] is None:
            print(f"reference failed: {r['note']}")
            return 1
        ref.update(peak=r["peak_curvature"], how=f"this invocation: {r['problem']} ({r['dofs']:,} DOFs), "
                                                 f"BDF2 at {ref['tol_factor']:g} x its tolerances")
        r["problem"] += " (reference)"
        rows.append(r)
    print(f"reference peak {ref['peak']:.6f} /mm: {ref['how']}", flush=True)
    t0 = time.perf_counter()
    ours = _ours(args.material, ref["end"], out, env, args.ours_threads, meshes["ours"], _label(meshes["ours"]))
    print(f"  ours done in {time.perf_counter() - t0:.0f} s: wall {bench._fmt(ours['wall_s'], 's')} s, "
          f"kappa {bench._fmt(ours['peak_curvature'], 'k')}", flush=True)
    peers = []
    if peer_ok:
        for mesh, n in ((m, n) for m in meshes["peer"] for n in sorted(int(s) for s in args.steps.split(","))):
            t0 = time.perf_counter()
            peers.append(_peer(args.material, ref["end"], n, out, peer_env, mesh, args.peer_ranks))
            print(f"  peer {n} steps done in {time.perf_counter() - t0:.0f} s: wall "
                  f"{bench._fmt(peers[-1]['wall_s'], 's')} s, kappa {bench._fmt(peers[-1]['peak_curvature'], 'k')}",
                  flush=True)
    rows += [ours] + peers
    ok = _judge([ours] + peers, ref["peak"])
    peer_ok_rows = [p for p, good in zip(peers, ok[1:]) if good and p["wall_s"]]
    summary = [f"reference peak {ref['peak']:.6f} /mm ({ref['how']}); 0-{ref['end']:g} s"]
    if peer_ok_rows and ok[0]:
        best = min(peer_ok_rows, key=lambda r: r["wall_s"])
        ours["ratio_to_peer"] = ours["wall_s"] / best["wall_s"]
        best["ratio_to_peer"] = 1.0
        summary.append(f"at equal accuracy (both within 2 %): ours {ours['wall_s']:.1f} s / the peer's cheapest "
                       f"rung {best['wall_s']:.1f} s ({best['problem']}) = {ours['ratio_to_peer']:.2f} "
                       "(target <= 0.1, and <= 5 s)")
    elif peers:
        summary.append("no ratio: " + ("ours is not within 2 %" if not ok[0] else "no peer rung within 2 %"))
    text = bench.table_text(rows) + "\n\n" + "\n".join(summary)
    print()
    print(text)
    (out / "table.txt").write_text(f"machine: {machine}\n\n{text}\n")
    (out / "table.md").write_text(bench.table_markdown(rows) + "\n\n" + "\n".join(summary) + "\n")
    if not args.out:
        print(f"\n(case files in {out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
