#!/usr/bin/env python
"""groovemorph speed benchmark (issue 7): one table of problem, DOFs, time steps, Newton
iterations, wall time, share in linear solves, peak RSS, peak curvature, ratio to the peer.

Problems: the Movie S2 strip (25.5 x 2 mm section, w = g = 1.5 mm, d = 1 mm) in 2D plane
strain, PDMS and pasta, 0-600 s swelling, at the default mesh and refined ones; the same
strip in 3D (quarter model by symmetry), 0-360 s, at increasing resolution; and the DOLFINx
peer (benchmarks/peers/dolfinx_strip.py, system python) on the SAME 2D mesh with the SAME
step times as our run of that problem. Every case runs in its own subprocess (peak RSS per
case from os.wait4). Run with the venv python:

    /work/venv/bin/python benchmarks/run.py [--quick] [--no-peer] [--3d-max-dofs N] [--out DIR]

See benchmarks/README.md for the columns and the latest figures.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
PEER = HERE / "peers" / "dolfinx_strip.py"
SYSTEM_PYTHON = "/usr/bin/python3"
DESIGN = "movie_s2_strip"


@dataclass
class Case:
    name: str
    material: str              #: "pdms" | "pasta"
    dim: int
    end: float                 #: s
    size: float | None = None  #: bulk element size [mm]; None = mesher default
    min_size: float | None = None  #: 2D: element height at exposed edges [mm]
    symmetry: str = "none"     #: "none" | "half" (x; 2D: the plane x = L/2) | "quarter" (3D: x and y)
    peer: bool = False         #: also run the DOLFINx peer on this case's mesh and steps
    dofs: int | None = None    #: filled in before running (DOF count checked against the limits)


# ------------------------------------------------------------------ the case list

def case_list(args) -> list[Case]:
    peer = not args.no_peer
    if args.quick:
        two_d = [("coarse", 0.5, 1 / 16)]
        end2, end3 = 60.0, 30.0
        sizes3 = [1.0]
    else:
        # DOFs (P2/P1/P1, full strip) with the default 0.1 mm corner fillets: coarse 32k (within
        # ~1.2 % of the refined peak, docs/convergence.md), default 48k (the mesher's 0.25 mm,
        # 1/128 mm), then the refinements
        two_d = [("coarse", 0.5, 1 / 64), ("default", None, None), ("layers256", 0.25, 1 / 256),
                 ("fine", 0.125, 1 / 256), ("finer", 0.0625, 1 / 512)]
        end2, end3 = 600.0, 360.0
        # quarter model DOFs: 6k, 24k, 45k, then larger (groove size = min(size / 1.5, 0.5 mm))
        sizes3 = [1.0, 0.5, 0.35, 0.25, 0.19, 0.14]
    out = []
    for mat in ("pdms", "pasta"):
        for label, size, min_size in two_d:
            out.append(Case(f"{mat}-2d-{label}", mat, 2, end2, size, min_size, peer=peer))
    for s in sizes3:
        out.append(Case(f"pdms-3d-{args.symmetry_3d}-h{s:g}", "pdms", 3, end3, s, symmetry=args.symmetry_3d))
    if args.only:
        out = [c for c in out if any(pat in c.name for pat in args.only.split(","))]
    return out


# ------------------------------------------------------------------ child: one groovemorph run

class _Timer:
    def __init__(self):
        self.factor_s = 0.0
        self.solve_s = 0.0
        self.factorizations = 0
        self.solves = 0
        self.linearize_s = 0.0   #: BilinearForm.AssembleLinearization (Jacobian assembly)
        self.apply_s = 0.0       #: BilinearForm.Apply (residual evaluations)
        self.applies = 0


def _instrument_linear_solves():
    """Time every NGSolve matrix Inverse (factorization) and every application of an inverse
    (forward/back substitution) by wrapping BaseMatrix.Inverse: the returned inverse is a
    Python BaseMatrix that times its Mult and its Update (refactorization); and the factor and
    solve of groovemorph's own single-precision Pardiso (solve/pardiso.py). Also times
    BilinearForm.AssembleLinearization (Jacobian assembly) and BilinearForm.Apply (residuals),
    and the same two of solve/assembly.py's KernelForm (numba)."""
    import ngsolve as ngs

    timer = _Timer()
    base = ngs.la.BaseMatrix

    def timed(method, seconds: str, count: str | None = None):
        """``method`` wrapped to add its wall time to ``timer.<seconds>`` (and 1 to ``timer.<count>``)."""
        def wrapper(self, *a, **k):
            t0 = time.perf_counter()
            out = method(self, *a, **k)
            setattr(timer, seconds, getattr(timer, seconds) + time.perf_counter() - t0)
            if count:
                setattr(timer, count, getattr(timer, count) + 1)
            return out
        return wrapper

    class TimedInverse(base):
        def __init__(self, inv):
            super().__init__()
            self.inv = inv

        def Height(self):
            return self.inv.height

        def Width(self):
            return self.inv.width

        def IsComplex(self):
            return self.inv.is_complex

        def CreateRowVector(self):
            return self.inv.CreateRowVector()

        def CreateColVector(self):
            return self.inv.CreateColVector()

        # numeric refactorization (GelProblem.factorize) and forward/back substitution
        Update = timed(lambda self: self.inv.Update(), "factor_s", "factorizations")
        Mult = timed(lambda self, x, y: self.inv.Mult(x, y), "solve_s", "solves")

    classes = [c for c in vars(ngs.la).values() if isinstance(c, type) and issubclass(c, base)
               and "Inverse" in c.__dict__]
    for cls in classes:
        factorize = timed(cls.__dict__["Inverse"], "factor_s", "factorizations")
        setattr(cls, "Inverse", lambda self, *a, _factorize=factorize, **k: TimedInverse(_factorize(self, *a, **k)))

    from groovemorph.solve import pardiso   # single-precision factorizations (3D default since 0.6)

    lu = pardiso.PardisoLU
    lu.factor = timed(lu.factor, "factor_s", "factorizations")
    lu.solve = timed(lu.solve, "solve_s", "solves")
    bf = ngs.comp.BilinearForm
    bf.AssembleLinearization = timed(bf.AssembleLinearization, "linearize_s")
    bf.Apply = timed(bf.Apply, "apply_s", "applies")
    from groovemorph.solve import assembly   # the numba assembly (since 0.7)

    kf = assembly.KernelForm
    kf.AssembleLinearization = timed(kf.AssembleLinearization, "linearize_s")
    kf.Apply = timed(kf.Apply, "apply_s", "applies")
    return timer


def _design(case: Case):
    import dataclasses

    from groovemorph.cli.run_design import shorten
    from groovemorph.design import load
    from groovemorph.design.model import Symmetry
    from groovemorph.examples import example_path
    from groovemorph.materials import preset

    d = load(example_path(DESIGN))
    d = dataclasses.replace(d, material=preset(case.material), name=f"{DESIGN}_{case.material}")
    if case.symmetry != "none":
        d = dataclasses.replace(d, symmetry=Symmetry(x=True, y=case.dim == 3 and case.symmetry == "quarter"))
    return shorten(d, case.end)


def _mesh(case: Case, design):
    from groovemorph import mesh as meshing

    if case.dim == 2:
        return meshing.mesh_2d(design, size=case.size, min_size=case.min_size)
    return meshing.mesh_3d(design, size=case.size)


def _export_case(path: Path, case: Case, design, mesh, result) -> None:
    """What the peer needs: the mesh (points, triangles, exposed edges, via meshio's arrays of
    groovemorph.mesh.to_meshio), our accepted step times, the boundary potential at them
    (Eq. 6) and on a dense table, the material, and the measured outline's vertex ids."""
    import numpy as np

    from groovemorph.mesh import to_meshio, write_vtu
    from groovemorph.mesh.export import REGION_TAGS
    from groovemorph.physics.gel import as_made_potential
    from groovemorph.physics.protocol import boundary_potential
    from groovemorph.solve.measure import MeasureLine
    from groovemorph.solve.simulate import grooved_side

    m = to_meshio(mesh)
    tris = np.concatenate([c.data for c in m.cells if c.type == "triangle"])
    lines, tags = [], []
    for c, reg in zip(m.cells, m.cell_data["region"]):
        if c.type == "line":
            lines.append(c.data)
            tags.append(reg)
    lines, tags = np.concatenate(lines), np.concatenate(tags)
    exposed = lines[tags == REGION_TAGS["exposed"]]
    write_vtu(mesh, path.with_suffix(".vtu"))
    bc = boundary_potential(design.material, design.protocol)
    times = np.asarray(result.times, dtype=float)
    bc_t = np.union1d(np.linspace(0.0, design.protocol.end_time, 20001), times)
    line = MeasureLine(result.problem, design.sheet.thickness, grooved_side(design))
    mat = design.material
    np.savez(path, points=m.points[:, :2], triangles=tris, exposed_edges=exposed, times=times,
             orders=np.asarray(result.orders, dtype=int),
             mu_b=np.array([bc(t) for t in times]), bc_t=bc_t, bc_mu=np.array([bc(t) for t in bc_t]),
             outline=line.vertices, outline_points=line.nodes[:, :2], dense=line.dense, side=grooved_side(design),
             G=mat.shear_modulus, K=mat.bulk_modulus, phi0=mat.phi0, chi=mat.chi,
             rt_over_omega=mat.rt_over_omega, D=mat.diffusivity, mu0=as_made_potential(mat),
             ours_curvature=np.asarray(result.curvature, dtype=float))


def child(spec_path: str, out_path: str) -> int:
    import numpy as np

    spec = json.loads(Path(spec_path).read_text())
    case = Case(**spec["case"])
    work = Path(spec["work"])
    timer = _instrument_linear_solves()
    from groovemorph.solve.simulate import SolverSettings, simulate

    design = _design(case)
    t0 = time.perf_counter()
    mesh = _mesh(case, design)
    mesh_s = time.perf_counter() - t0
    from groovemorph.solve.problem import Discretization

    from groovemorph.solve.stepping import StepSettings

    disc = Discretization(threads=spec.get("ours_threads", 1), compile=spec.get("ours_compile", True),
                          precision=spec.get("precision", "auto"), assembly=spec.get("ours_assembly", "auto"))
    stepping = StepSettings(scheme=spec.get("time_scheme", StepSettings().scheme)).resolved(case.dim)
    if spec.get("tol_factor"):  # tighter (or looser) time-error tolerances, e.g. for a reference run
        u_tol, js_tol = stepping.tolerances(design.sheet.thickness)
        stepping = StepSettings(scheme=stepping.scheme, u_tol=u_tol * spec["tol_factor"], js_tol=js_tol * spec["tol_factor"])
    result = simulate(design, SolverSettings(dim=case.dim, size=case.size, min_size=case.min_size,
                                             discretization=disc, stepping=stepping), mesh=mesh)
    s = result.summary
    with open(work / "curvature.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "curvature_per_mm", "curvature_fit_per_mm"])
        for row in zip(result.times, result.curvature, result.curvature_fit):
            w.writerow([f"{v:.12g}" for v in row])
    if case.dim == 2 and case.peer:
        _export_case(work / "case.npz", case, design, mesh, result)
    out = {k: s.get(k) for k in ("status", "error", "dofs", "steps", "newton_iterations", "chord_iterations", "rejected_steps",
                                 "wall_time_s", "peak_curvature_per_mm", "time_of_peak_s", "reached_time_s",
                                 "vertices", "elements", "krylov_iterations", "precision_fallbacks")}
    out["precision"] = s["solver"]["precision_used"]
    out["assembly"] = s["solver"]["assembly_used"]
    out.update(mesh_s=mesh_s, linear_s=timer.factor_s + timer.solve_s, factor_s=timer.factor_s,
               solve_s=timer.solve_s, factorizations=timer.factorizations, solves=timer.solves,
               linearize_s=timer.linearize_s, apply_s=timer.apply_s, applies=timer.applies,
               curvature_history=[float(k) for k in np.asarray(result.curvature)])
    Path(out_path).write_text(json.dumps(out))
    return 0


# ------------------------------------------------------------------ parent

def _spawn(cmd, log_path: Path, env) -> tuple[int, float, float]:
    """Run ``cmd`` with stdout+stderr to ``log_path``; returns (exit code, peak RSS MiB, CPU s of
    the whole process: user + system, imports included; less sensitive to a loaded machine
    than wall time)."""
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, ru.ru_maxrss / 1024.0, ru.ru_utime + ru.ru_stime


def _env(threads: int):
    env = dict(os.environ)
    if threads:
        for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            env[k] = str(threads)
    venv_bin = str(Path(sys.executable).parent)
    env["PATH"] = venv_bin + os.pathsep + env.get("PATH", "")  # NGSolve's compiler wrapper lives there
    # Open MPI (the peer under mpirun, --peer-ranks) refuses root without these; no effect otherwise
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def peer_command(ranks: int, *args) -> list[str]:
    """The peer's command line: the system python on PEER with ``args``, under ``mpirun -n
    ranks`` when ranks > 1 (DOLFINx's way to use several cores)."""
    cmd = [SYSTEM_PYTHON, str(PEER), *map(str, args)]
    return ["mpirun", "-n", str(ranks), *cmd] if ranks > 1 else cmd


def peer_available(env, ranks: int = 1) -> tuple[bool, str]:
    if not Path(SYSTEM_PYTHON).exists():
        return False, f"{SYSTEM_PYTHON} not found"
    if ranks > 1 and shutil.which("mpirun") is None:
        return False, "mpirun not found (--peer-ranks > 1): apt-get install openmpi-bin"
    try:
        out = subprocess.run(peer_command(ranks, "--check"), capture_output=True, text=True, timeout=600,
                             env=env)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, str(exc)
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["?"])[-1]
        return False, f"{SYSTEM_PYTHON} cannot run the DOLFINx peer ({last}); apt-get install python3-dolfinx"
    try:
        info = json.loads([ln for ln in out.stdout.splitlines() if ln.startswith("{")][-1])
    except (IndexError, ValueError):
        return False, f"the DOLFINx peer's check printed no result: {out.stdout.strip()[-120:]!r}"
    ranks = f", {info['ranks']} MPI ranks" if info.get("ranks", 1) > 1 else ""
    return True, f"DOLFINx {info['dolfinx']}, PETSc {'.'.join(map(str, info['petsc']))}, MUMPS {info['mumps']}{ranks}"


def _row(problem, **kw):
    r = dict(problem=problem, dofs=None, steps=None, newton=None, wall_s=None, linear_share=None,
             rss_mib=None, peak_curvature=None, ratio_to_peer=None, note="")
    r.update(kw)
    return r


def run_case(case: Case, work: Path, env, peer_ok: bool, args) -> list[dict]:
    work.mkdir(parents=True, exist_ok=True)
    spec = work / "spec.json"
    spec.write_text(json.dumps({"case": asdict(case), "work": str(work), "ours_threads": args.ours_threads,
                                "time_scheme": args.time_scheme, "tol_factor": getattr(args, "tol_factor", None),
                                "precision": getattr(args, "precision", "auto"),
                                "ours_assembly": getattr(args, "ours_assembly", "auto"),
                                "ours_compile": {"true": True}.get(args.ours_compile, args.ours_compile)}))
    res_path = work / "ours.json"
    rc, rss, cpu = _spawn([sys.executable, str(Path(__file__).resolve()), "--child", str(spec), str(res_path)],
                        work / "ours.log", env)
    label = f"groovemorph {case.name}"
    if rc != 0 or not res_path.exists():
        tail = (work / "ours.log").read_text().strip().splitlines()[-1:] or ["?"]
        return [_row(label, rss_mib=rss, note=f"FAILED (exit {rc}): {tail[0][:120]}")]
    o = json.loads(res_path.read_text())
    note = [] if o["status"] == "ok" else [f"failed at {o['reached_time_s']:.1f} s: {o['error'][:80]}"]
    note.append(f"{o.get('assembly', 'ngsolve')} assembly")
    if o.get("precision") == "single":
        note.append(f"single-precision factorizations ({o.get('precision_fallbacks') or 0} redone in double), "
                    f"{o.get('krylov_iterations') or 0} GMRES its")
    note.append(f"{o['rejected_steps']} rejected; {o.get('chord_iterations') or 0} chord steps; process CPU {cpu:.0f} s; "
                f"per Newton it.: {_per_it(o)}; mesh {o['mesh_s']:.1f} s")
    ours = _row(label, dofs=o["dofs"], steps=o["steps"], newton=o["newton_iterations"], wall_s=o["wall_time_s"],
                linear_share=o["linear_s"] / o["wall_time_s"] if o["wall_time_s"] else None, rss_mib=rss,
                peak_curvature=o["peak_curvature_per_mm"], note="; ".join(note))
    rows = [ours]
    if not (case.dim == 2 and case.peer and peer_ok and (work / "case.npz").exists()):
        return rows
    peer_cmd = peer_command(getattr(args, "peer_ranks", 1), "--case", work / "case.npz", "--times",
                            work / "curvature.csv", "--out", work / "peer.npz")
    if args.peer_predictor:
        peer_cmd.append("--predictor")
    prow, p, dk = run_peer(f"dolfinx {case.name}", work, peer_cmd, env)
    rows.append(prow)
    if p is None:
        return rows
    prow["ratio_to_peer"] = 1.0
    if prow["peak_curvature"] is not None and ours["peak_curvature"]:
        prow["note"] = (f"peak kappa {100 * (prow['peak_curvature'] / ours['peak_curvature'] - 1):+.2f} % vs ours, "
                        f"max |dkappa| {dk:.2g} /mm; " + prow["note"])
    if ours["wall_s"] and p["status"] == "ok":
        ours["ratio_to_peer"] = ours["wall_s"] / p["wall_time_s"]
    return rows


def run_peer(label: str, work: Path, cmd, env):
    """Run the peer command ``cmd`` (its log and peer.npz in ``work``, next to case.npz): its
    table row, its JSON summary (None if it crashed) and the largest |dkappa| against the
    history stored in case.npz (ours, or zeros)."""
    rc, rss, cpu = _spawn(cmd, work / "peer.log", env)
    lines = [ln for ln in (work / "peer.log").read_text().splitlines() if ln.startswith("{")]
    if rc != 0 or not lines:
        tail = (work / "peer.log").read_text().strip().splitlines()[-1:] or ["?"]
        return _row(label, rss_mib=rss, note=f"FAILED (exit {rc}): {tail[0][:120]}"), None, math.nan
    p = json.loads(lines[-1])
    k, dk = peer_curvatures(work / "peer.npz", work / "case.npz")
    note = [] if p["status"] == "ok" else [f"failed: {p['error'][:80]}"]
    if p["steps"] != p["entries"]:
        note.append(f"{p['steps'] - p['entries']} extra halved steps")
    note.append(f"process CPU {cpu:.0f} s; per Newton it.: {_per_it_peer(p)}; setup {p['setup_s']:.1f} s")
    row = _row(label, dofs=p["dofs"], steps=p["steps"], newton=p["newton_iterations"], wall_s=p["wall_time_s"],
               linear_share=p["linear_s"] / p["wall_time_s"], rss_mib=rss,
               peak_curvature=max(k) if len(k) else None, note="; ".join(note))
    return row, p, dk


def _per_it(o) -> str:
    n = max(o["newton_iterations"], 1)
    return (f"LU {1e3 * o['factor_s'] / n:.0f} + solve {1e3 * o['solve_s'] / n:.0f} + Jacobian "
            f"{1e3 * o['linearize_s'] / n:.0f} + residuals {1e3 * o['apply_s'] / n:.0f} ms "
            f"({o['applies'] / n:.1f}/it)")


def _per_it_peer(p) -> str:
    n = max(p["newton_iterations"], 1)
    ev = p["events"]
    lu = ev["MatLUFactorSym"][0] + ev["MatLUFactorNum"][0]
    return (f"LU {1e3 * lu / n:.0f} + solve {1e3 * ev['MatSolve'][0] / n:.0f} + Jacobian "
            f"{1e3 * p['assemble_jacobian_s'] / n:.0f} + residuals {1e3 * p['assemble_residual_s'] / n:.0f} ms")


def peer_curvatures(peer_npz: Path, case_npz: Path):
    """End-tangent curvature of the peer's deformed outline at each of its times, measured by
    groovemorph.analysis (the same measure as ours: its P2 displacement at the outline's
    vertices and edge midpoints, sampled densely), and the largest difference to our history
    at the same times [1/mm]. The peer runs whole strips: nothing to mirror."""
    import numpy as np

    from groovemorph.analysis.curvature import end_tangent_curvature
    from groovemorph.analysis.outline import measured_outline

    pr, cs = np.load(peer_npz), np.load(case_npz)
    side = int(cs["side"])
    dense = "dense" in cs.files and bool(cs["dense"])
    ref = cs["outline_points"] if dense else None
    k = np.array([end_tangent_curvature(measured_outline(ref, p) if dense else p, side=side) for p in pr["outline_xz"]])
    ours = cs["ours_curvature"][:len(k)]
    return k, float(np.max(np.abs(k - ours))) if len(k) else math.nan


def _fmt(v, kind):
    if v is None:
        return "-"
    fmt = {"int": "{:,}", "s": "{:.1f}", "pct": "{:.0%}", "mib": "{:.0f}", "k": "{:.5f}", "ratio": "{:.2f}",
           "str": "{}"}[kind]
    return fmt.format(v)


COLUMNS = [("problem", "problem", "str"), ("DOFs", "dofs", "int"), ("steps", "steps", "int"),
           ("Newton its", "newton", "int"), ("wall [s]", "wall_s", "s"), ("linear solves", "linear_share", "pct"),
           ("peak RSS [MiB]", "rss_mib", "mib"), ("peak kappa [1/mm]", "peak_curvature", "k"),
           ("ratio to peer", "ratio_to_peer", "ratio"), ("note", "note", "str")]


def table_text(rows) -> str:
    cells = [[h for h, _, _ in COLUMNS]] + [[_fmt(r[k], f) for _, k, f in COLUMNS] for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(COLUMNS))]
    lines = []
    for j, c in enumerate(cells):
        lines.append("  ".join(x.ljust(w) if i in (0, len(COLUMNS) - 1) else x.rjust(w)
                               for i, (x, w) in enumerate(zip(c, widths))))
        if j == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def table_markdown(rows) -> str:
    out = ["| " + " | ".join(h for h, _, _ in COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    out += ["| " + " | ".join(_fmt(r[k], f).replace("|", "\\|") for _, k, f in COLUMNS) + " |" for r in rows]
    return "\n".join(out)


def machine_line(threads, ours_threads=1, ours_compile="auto", time_scheme="auto", precision="auto",
                 assembly="auto", peer_ranks=1) -> str:
    import ngsolve

    peer = f", the peer on {peer_ranks} MPI ranks" if peer_ranks > 1 else ""
    return (f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores (shared), "
            f"python {platform.python_version()}, NGSolve {ngsolve.__version__}, "
            f"threads per process {threads or 'default'} (ours: task manager {ours_threads}, compile {ours_compile}, "
            f"time scheme {time_scheme}, precision {precision}, assembly {assembly}){peer}, "
            f"load average {os.getloadavg()[0]:.2f} at start")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="groovemorph benchmark (issue 7): one table, ours vs DOLFINx")
    ap.add_argument("--quick", action="store_true", help="tiny meshes and short end times (a smoke run)")
    ap.add_argument("--no-peer", action="store_true", help="skip the DOLFINx peer")
    ap.add_argument("--2d-max-dofs", dest="max_dofs_2d", type=int, default=60000,
                    help="run 2D meshes up to this many DOFs (default 60000: with the rounded groove corners "
                         "the coarse 32k and the default 48k mesh; larger values add the refinements)")
    ap.add_argument("--3d-max-dofs", dest="max_dofs_3d", type=int, default=30000,
                    help="run 3D resolutions up to this many DOFs (default 30000; ~250000 is the issue's target)")
    ap.add_argument("--symmetry-3d", default="quarter", choices=("none", "half", "quarter"),
                    help="3D model: full, half (x) or quarter (x and y) strip (default quarter)")
    ap.add_argument("--only", help="comma-separated substrings of case names to run (e.g. pdms-2d-default)")
    ap.add_argument("--threads", type=int, default=1,
                    help="OMP/OpenBLAS/MKL threads per process (default 1: the machine is shared; 0 = leave unset)")
    ap.add_argument("--ours-threads", type=int, default=1,
                    help="NGSolve task-manager threads of our runs (default 1, like the single-process peer; "
                         "2 = ours on both cores of the issue's 2-core machine)")
    ap.add_argument("--peer-ranks", type=int, default=1,
                    help="MPI ranks of the peer (default 1; 2 = the peer on both cores, under mpirun)")
    ap.add_argument("--ours-compile", choices=("auto", "true", "real", "background"), default="auto",
                    help="our coefficient-function compilation: the package's default 'auto' (C++ compiled in the "
                         "background from 10k dofs when a compiler is found), NGSolve Compile ('true'), C++ "
                         "before the run ('real', ~4-12 s) or C++ in the background ('background')")
    ap.add_argument("--time-scheme", choices=("auto", "bdf2", "euler"), default="auto",
                    help="our time scheme (default auto, the package's since 0.5: euler in 2D, bdf2 in 3D; "
                         "euler everywhere in the figures of sessions 1-13 unless they say otherwise; the peer "
                         "takes each step by the scheme our run took it with)")
    ap.add_argument("--precision", choices=("auto", "single", "double"), default="auto",
                    help="precision of our factorizations (default auto, the package's since 0.6: single in 3D, "
                         "where they precondition GMRES on the double Jacobian; double in 2D)")
    ap.add_argument("--ours-assembly", choices=("auto", "numba", "ngsolve"), default="auto",
                    help="who assembles our residuals and Jacobians (default auto, the package's since 0.7: the "
                         "compiled element loop of solve/assembly.py where it applies, else NGSolve's forms)")
    ap.add_argument("--peer-predictor", action="store_true",
                    help="the peer starts Newton from the linear extrapolation, as ours (default: last state)")
    ap.add_argument("--out", help="folder for table.csv, table.md, table.txt and the per-case files")
    ap.add_argument("--child", nargs=2, metavar=("SPEC", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        return child(*args.child)

    env = _env(args.threads)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="groovemorph-bench-"))
    out.mkdir(parents=True, exist_ok=True)
    machine = machine_line(args.threads, args.ours_threads, args.ours_compile, args.time_scheme, args.precision,
                           args.ours_assembly, args.peer_ranks)
    print(f"machine: {machine}", flush=True)
    peer_ok, peer_msg = (False, "--no-peer") if args.no_peer else peer_available(env, args.peer_ranks)
    print(f"peer: {peer_msg}" if peer_ok else f"peer skipped: {peer_msg}", flush=True)
    rows = []
    from groovemorph.mesh import dof_count

    over_3d = None  # the 3D sizes are in decreasing order: once one is over the limit, skip finer ones unmeshed
    for case in case_list(args):
        if case.dim == 3 and over_3d:
            print(f"skip {case.name}: finer than {over_3d}, already over --3d-max-dofs", flush=True)
            continue
        limit, flag = (args.max_dofs_2d, "--2d-max-dofs") if case.dim == 2 else (args.max_dofs_3d, "--3d-max-dofs")
        try:
            case.dofs = dof_count(_mesh(case, _design(case)))
        except Exception as exc:  # a mesher failure is a row, not a crash
            rows.append(_row(f"groovemorph {case.name}", note=f"meshing failed: {exc}"))
            continue
        if case.dofs > limit:
            print(f"skip {case.name}: {case.dofs:,} DOFs > {flag} {limit:,}", flush=True)
            if case.dim == 3:
                over_3d = case.name
            continue
        print(f"run {case.name} ...", flush=True)
        t0 = time.perf_counter()
        new = run_case(case, out / case.name, env, peer_ok, args)
        rows += new
        print(f"  done in {time.perf_counter() - t0:.0f} s: " + "; ".join(
            f"{r['problem']} wall {_fmt(r['wall_s'], 's')} s, kappa {_fmt(r['peak_curvature'], 'k')}" for r in new),
            flush=True)
    text = table_text(rows)
    print()
    print(text)
    (out / "table.txt").write_text(f"machine: {machine}\n\n{text}\n")
    (out / "table.md").write_text(table_markdown(rows) + "\n")
    with open(out / "table.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=[k for _, k, _ in COLUMNS])
        w.writeheader()
        w.writerows(rows)
    if not args.out:
        print(f"\n(case files in {out})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
