#!/usr/bin/python3
"""DOLFINx peer of groovemorph's 2D plane-strain gel solver (benchmark yardstick, issue 7).

Runs under the SYSTEM python with Debian's python3-dolfinx (0.5.x); it cannot import
groovemorph and copies nothing from it: it re-implements the model of docs/model.md from the
equations, on a mesh and a list of step times written by benchmarks/run.py. Serially or under
``mpirun -n N`` (DOLFINx's way to use N cores: rank 0 reads the mesh, DOLFINx partitions it,
MUMPS factorizes in parallel, rank 0 gathers the outline and writes the result).

Model (reference configuration, plane strain F33 = 1; units mm, s, MPa):
  unknowns u (P2 vector), mu~ = (mu - mu0)/Omega (P1), w = ln(J^s - phi0) (P1)
  psi(F, J^s) = G/2 (I1 - 3 - 2 ln J) + K/2 ln(J/J^s)^2
              + (R theta/Omega)(J^s - phi0)[ln(1 - phi0/J^s) + chi phi0/J^s],  I1 = tr(F^T F) + 1
  mechanics     int P : grad v dx                                     P = dpsi/dF   (Eq. 2)
  balance       int D_t J^s q dx_vertex + int M grad mu~ . grad q dx                  (Eq. 4)
                D_t J^s = (c0 (J^s - J^s_n) - c2 (J^s_n - J^s_n-1)) / dt: backward Euler
                (c0 = 1, c2 = 0) or the variable-step BDF2, om = dt / dt_n-1,
                c0 = (1 + 2 om)/(1 + om), c2 = om^2/(1 + om), per entry as in our run
                M = D (J^s - phi0)/(R theta/Omega) C^-1,  C = F^T F (2x2)
  constitutive  int (mu~ - dpsi/dJ^s) r dx_vertex                                    (Eq. 5)
  mu~ = mu_b(t) (Eq. 6, values precomputed per step by run.py) on the facets tagged exposed;
  rigid motions: u_x = u_z = 0 at the left end vertex of the bottom edge, u_z = 0 at the
  right one (statically determinate, no reaction on a free body).
dx uses a degree-4 rule (what NGSolve picks for the P2/P1/P1 integrands: measured), dx_vertex
the vertex (lumped) rule. One step per entry of the given time list, of the order our run
took it (``orders`` in the case file: 1 backward Euler, 2 BDF2; halved steps: Euler), Newton
(DOLFINx NewtonSolver, exact UFL Jacobian, direct LU through PETSc: MUMPS by default).

Input (--case CASE.npz): points (n, 2), triangles (m, 3), exposed_edges (k, 2) [vertex ids
into points], times (s+1,) [s, times[0] = 0], mu_b (s+1,) [MPa] and a dense table bc_t, bc_mu
of Eq. 6 containing every time exactly, outline (p,) [vertex ids of the measured outline,
ordered] or outline_points (p, 2) [reference points of the P2 displacement to report: the
outline's vertices and edge midpoints, alternating, as groovemorph 0.4 measures], material
params G, K, phi0, chi, rt_over_omega, D, mu0. --times CURVATURE.csv takes
the step times from the time_s column of our run instead (run.py passes it).
Output (--out RESULT.npz): times, outline_xz (s+1, p, 2) deformed outline coordinates,
newton (s,) iterations per entry, substeps, and a JSON line on stdout with dofs, steps,
Newton iterations, wall times (setup, stepping), seconds in KSPSolve (the LU factorization
and solve), assembly seconds.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np


#: PETSc log events read after the run; the linear-solve time is the LU work: symbolic and
#: numeric factorization plus the triangular solves (KSPSolve and PCSetUp overlap and nest
#: differently with lazy set-up, so they are reported but not summed)
LINEAR_EVENTS = ("KSPSolve", "KSPSetUp", "PCSetUp", "PCApply", "MatLUFactorSym", "MatLUFactorNum", "MatSolve")
LINEAR_WORK = ("MatLUFactorSym", "MatLUFactorNum", "MatSolve")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", help="case .npz written by benchmarks/run.py")
    p.add_argument("--out", help="result .npz")
    p.add_argument("--times", help="curvature.csv of our run: one backward-Euler step per time_s entry "
                                   "(default: the times stored in the case file)")
    p.add_argument("--solver", default="mumps", help="PETSc LU package: mumps (default), petsc, superlu_dist")
    p.add_argument("--rtol", type=float, default=1e-8,
                   help="Newton residual reduction |F_k| / |F_0| (default 1e-8; ours: scaled increment or residual 1e-7)")
    p.add_argument("--atol", type=float, default=1e-12, help="Newton absolute residual")
    p.add_argument("--max-it", type=int, default=25)
    p.add_argument("--predictor", action="store_true",
                   help="start Newton from the linear extrapolation of the last two states (as ours); "
                        "default: from the last state (plain DOLFINx)")
    p.add_argument("--check", action="store_true", help="import and compile the forms on a tiny mesh, then exit")
    return p.parse_args(argv)


def build_mesh(points, triangles):
    """The DOLFINx mesh of ``points``/``triangles`` (rank 0's input, partitioned over the
    ranks of MPI.COMM_WORLD) and, per local vertex (ghosts included), its input vertex id."""
    import ufl
    from dolfinx import mesh as dmesh
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    cell = ufl.Cell("triangle", geometric_dimension=2)
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", cell, 1))
    if comm.rank != 0:   # rank 0 holds the whole input; create_mesh distributes it
        triangles, points = np.zeros((0, 3), dtype=np.int64), np.zeros((0, 2))
    msh = dmesh.create_mesh(comm, triangles.astype(np.int64), points, domain)
    tdim = msh.topology.dim
    msh.topology.create_connectivity(tdim, 0)
    c2v = msh.topology.connectivity(tdim, 0)
    geo = msh.geometry.dofmap
    inp = np.asarray(msh.geometry.input_global_indices, dtype=np.int64)
    vmap = msh.topology.index_map(0)
    v2input = np.full(vmap.size_local + vmap.num_ghosts, -1, dtype=np.int64)
    cmap = msh.topology.index_map(tdim)
    for c in range(cmap.size_local + cmap.num_ghosts):
        v2input[c2v.links(c)] = inp[geo.links(c)]
    return msh, v2input


def exposed_facets(msh, v2input, exposed_edges):
    """Local facets (owned) that are exposed edges of the input; all of them over the ranks."""
    msh.topology.create_connectivity(1, 0)
    f2v = msh.topology.connectivity(1, 0)
    nf = msh.topology.index_map(1).size_local
    wanted = {tuple(sorted(e)) for e in np.asarray(exposed_edges).tolist()}
    out = [f for f in range(nf) if tuple(sorted(v2input[f2v.links(f)].tolist())) in wanted]
    found = msh.comm.allreduce(len(out))
    if found != len(wanted):
        raise RuntimeError(f"found {found} of {len(wanted)} exposed edges in the DOLFINx mesh")
    return np.array(out, dtype=np.int32)


class Gel:
    """Spaces, forms and boundary conditions of one backward-Euler step."""

    def __init__(self, msh, v2input, exposed_edges, prm, points):
        import ufl
        from dolfinx import fem
        from petsc4py import PETSc

        self.msh = msh
        cell = msh.ufl_cell()
        el = ufl.MixedElement([ufl.VectorElement("Lagrange", cell, 2),
                               ufl.FiniteElement("Lagrange", cell, 1),
                               ufl.FiniteElement("Lagrange", cell, 1)])
        W = self.W = fem.FunctionSpace(msh, el)
        self.x, self.x_old, self.x_old2 = fem.Function(W), fem.Function(W), fem.Function(W)
        c = lambda v: fem.Constant(msh, PETSc.ScalarType(v))
        G, K, phi0, chi, rt, D = (c(prm[k]) for k in ("G", "K", "phi0", "chi", "rt_over_omega", "D"))
        self.dt, self.mu_b = c(1.0), c(0.0)
        self.c0, self.c2 = c(1.0), c(0.0)
        u, mu, w = ufl.split(self.x)
        _, _, w_old = ufl.split(self.x_old)
        _, _, w_old2 = ufl.split(self.x_old2)
        v, q, r = ufl.TestFunctions(W)
        F = ufl.variable(ufl.Identity(2) + ufl.grad(u))
        js = ufl.variable(phi0 + ufl.exp(w))
        I1 = ufl.tr(F.T * F) + 1.0
        J = ufl.det(F)
        phi = phi0 / js
        psi = (G / 2 * (I1 - 3 - 2 * ufl.ln(J)) + K / 2 * ufl.ln(J / js) ** 2
               + rt * (js - phi0) * (ufl.ln(1 - phi) + chi * phi))
        P = ufl.diff(psi, F)
        mu_state = ufl.diff(psi, js)
        Fu = ufl.Identity(2) + ufl.grad(u)
        M = D * (js - phi0) / rt * ufl.inv(Fu.T * Fu)
        js_old = phi0 + ufl.exp(w_old)
        js_old2 = phi0 + ufl.exp(w_old2)
        dxq = ufl.dx(metadata={"quadrature_degree": 4})
        dxl = ufl.dx(metadata={"quadrature_rule": "vertex", "quadrature_degree": 1})
        self.residual = (ufl.inner(P, ufl.grad(v)) * dxq
                         + (self.c0 * (js - js_old) - self.c2 * (js_old - js_old2)) / self.dt * q * dxl
                         + ufl.inner(M * ufl.grad(mu), ufl.grad(q)) * dxq
                         + (mu - mu_state) * r * dxl)
        # Dirichlet: mu~ on exposed facets, rigid-motion supports on the bottom edge
        bcs = []
        if exposed_edges is not None:
            facets = exposed_facets(msh, v2input, exposed_edges)
            dofs = fem.locate_dofs_topological(W.sub(1), 1, facets)
            bcs.append(fem.dirichletbc(self.mu_b, dofs, W.sub(1)))
        zmin = points[:, 1].min()
        tol = 1e-9 * max(1.0, float(np.ptp(points)))
        bottom = np.where(np.abs(points[:, 1] - zmin) < tol)[0]
        a = points[bottom[np.argmin(points[bottom, 0])]]
        b = points[bottom[np.argmax(points[bottom, 0])]]
        zero = c(0.0)
        for pt, comps in ((a, (0, 1)), (b, (1,))):
            at = lambda X, pt=pt: (np.abs(X[0] - pt[0]) < tol) & (np.abs(X[1] - pt[1]) < tol)
            for k in comps:
                Vk, _ = W.sub(0).sub(k).collapse()
                d = fem.locate_dofs_geometrical((W.sub(0).sub(k), Vk), at)
                if len(d[0]) > 1 or msh.comm.allreduce(len(d[0])) < 1:   # a shared vertex: on 2 ranks
                    raise RuntimeError(f"support at {pt}: {len(d[0])} dofs found")
                bcs.append(fem.dirichletbc(zero, d[0], W.sub(0).sub(k)))
        self.bcs = bcs
        self.prm = prm

    def initial(self, mu0):
        """As-made state: u = 0, mu~ = mu0 (as-made value), w = ln(1 - phi0)."""
        self.x.x.array[:] = 0.0
        for k, val in ((1, mu0), (2, np.log(1.0 - self.prm["phi0"]))):
            _, dofs = self.W.sub(k).collapse()
            self.x.x.array[dofs] = val
        self.x.x.scatter_forward()
        self.x_old.x.array[:] = self.x.x.array

    def outline_dofs(self, xy):
        """Where the P2 nodes at the points ``xy`` (vertices or edge midpoints, in the given
        order) are on this rank: (indices into xy, the W dofs of (u_x, u_z) there, (n, 2))."""
        key = np.round(xy, 10)
        cols = []
        for k in range(2):
            Vk, dofs = self.W.sub(0).sub(k).collapse()
            xyz = Vk.tabulate_dof_coordinates()[:, :2]
            lookup = {tuple(p): dofs[i] for i, p in enumerate(np.round(xyz, 10))}
            cols.append([lookup.get(tuple(p), -1) for p in key])
        d = np.array(cols, dtype=np.int64).T  # (p, 2); -1: not on this rank
        here = np.where((d >= 0).all(axis=1))[0]
        have = np.zeros(len(xy), dtype=np.int64)
        have[here] = 1
        missing = np.where(self.msh.comm.allreduce(have) == 0)[0]
        if len(missing):
            raise RuntimeError(f"no P2 displacement node at {tuple(xy[missing[0]])}")
        return here, d[here]

    def outline(self, ref, found):
        """The deformed outline (ref + u at its points) on rank 0 (None on the others)."""
        here, d = found
        parts = self.msh.comm.gather((here, self.x.x.array[d]), root=0)
        if parts is None:
            return None
        out = np.array(ref, dtype=float, copy=True)
        for idx, u in parts:
            out[idx] = ref[idx] + u
        return out


def make_solver(gel, args, timers):
    from dolfinx import fem, nls
    import dolfinx.fem.petsc  # noqa: F401
    import dolfinx.nls.petsc  # noqa: F401

    problem = fem.petsc.NonlinearProblem(gel.residual, gel.x, gel.bcs)
    F0, J0 = problem.F, problem.J

    def F(x, b):
        t0 = time.perf_counter()
        F0(x, b)
        timers["assemble_residual"] += time.perf_counter() - t0

    def J(x, A):
        t0 = time.perf_counter()
        J0(x, A)
        timers["assemble_jacobian"] += time.perf_counter() - t0

    problem.F, problem.J = F, J
    solver = nls.petsc.NewtonSolver(gel.msh.comm, problem)
    solver.convergence_criterion = "residual"
    solver.rtol, solver.atol, solver.max_it = args.rtol, args.atol, args.max_it
    solver.error_on_nonconvergence = False
    ksp = solver.krylov_solver
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    if args.solver != "petsc":
        pc.setFactorSolverType(args.solver)
    return solver


def tiny_case():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    prm = dict(G=1.0, K=100.0, phi0=0.99, chi=0.1, rt_over_omega=24.8, D=2e-3)
    return pts, tris, np.array([[2, 3]]), prm


def main(argv=None) -> int:
    args = parse_args(argv)
    wall0 = time.perf_counter()
    from petsc4py import PETSc

    PETSc.Log.begin()
    if args.check:
        pts, tris, exposed, prm = tiny_case()
        msh, v2i = build_mesh(pts, tris)
        gel = Gel(msh, v2i, exposed, prm, pts)
        make_solver(gel, args, {"assemble_residual": 0.0, "assemble_jacobian": 0.0})
        import dolfinx

        if msh.comm.rank == 0:   # one line, however many ranks
            print(json.dumps({"ok": True, "dolfinx": dolfinx.__version__, "petsc": PETSc.Sys.getVersion(),
                              "mumps": bool(PETSc.Sys.hasExternalPackage("mumps")), "ranks": msh.comm.size,
                              "seconds": time.perf_counter() - wall0}))
        return 0
    case = np.load(args.case)
    points, triangles = case["points"][:, :2].astype(float), case["triangles"]
    times, mu_b = case["times"].astype(float), case["mu_b"].astype(float)
    # the boundary potential between entries (for --times and halved steps): a dense table that
    # contains every time of our run exactly
    bc_t = case["bc_t"] if "bc_t" in case.files else times
    bc_mu = case["bc_mu"] if "bc_mu" in case.files else mu_b
    if args.times:
        times = np.atleast_1d(np.genfromtxt(args.times, delimiter=",", names=True)["time_s"]).astype(float)
        mu_b = np.interp(times, bc_t, bc_mu)
    prm = {k: float(case[k]) for k in ("G", "K", "phi0", "chi", "rt_over_omega", "D", "mu0")}
    ref = case["outline_points"] if "outline_points" in case.files else points[case["outline"]]
    msh, v2i = build_mesh(points, triangles)
    gel = Gel(msh, v2i, case["exposed_edges"], prm, points)
    timers = {"assemble_residual": 0.0, "assemble_jacobian": 0.0}
    solver = make_solver(gel, args, timers)
    gel.initial(prm["mu0"])
    found = gel.outline_dofs(ref)
    comm = msh.comm
    ndofs = gel.W.dofmap.index_map.size_global * gel.W.dofmap.index_map_bs
    setup = time.perf_counter() - wall0

    events = {name: PETSc.Log.Event(name) for name in LINEAR_EVENTS}
    t_loop = time.perf_counter()
    prev = None  # previous state, for the predictor
    outline_xz = np.empty((len(times), len(ref), 2))
    xz = gel.outline(ref, found)   # collective: every rank sends its part
    if comm.rank == 0:
        outline_xz[0] = xz
    newton_its = np.zeros(len(times) - 1, dtype=int)
    substeps = np.zeros(len(times) - 1, dtype=int)
    failed_at = None

    # the order of each entry's step in our run (the --times list is that run's, entry by entry)
    orders = case["orders"].astype(int) if "orders" in case.files else np.ones(len(times), dtype=int)
    if len(orders) != len(times):
        orders = np.ones(len(times), dtype=int)

    def step(t0, t1, mub1, depth, dt_prev, before=None):
        """One step t0 -> t1 with mu~ = mub1 on exposed facets: BDF2 when ``before`` (the level
        dt_prev before t0) is given, else backward Euler; halved recursively (by Euler) when
        Newton fails. Returns (iterations, substeps)."""
        nonlocal prev, solver
        dt = t1 - t0
        state = gel.x.x.array.copy()
        gel.x_old.x.array[:] = state
        gel.dt.value = dt
        if before is not None:
            om = dt / dt_prev
            gel.x_old2.x.array[:] = before
            gel.c0.value, gel.c2.value = (1 + 2 * om) / (1 + om), om * om / (1 + om)
        else:
            gel.c0.value, gel.c2.value = 1.0, 0.0
        gel.mu_b.value = mub1
        if args.predictor and prev is not None and dt_prev > 0:
            gel.x.x.array[:] = state + (dt / dt_prev) * (state - prev)
        gel.x.x.scatter_forward()
        try:
            n, ok = solver.solve(gel.x)
        except RuntimeError:
            n, ok = args.max_it, False
        if ok and comm.allreduce(int(not np.all(np.isfinite(gel.x.x.array)))) == 0:
            prev = state
            return n, 1
        if depth >= 6:
            raise RuntimeError(f"Newton failed from {t0:.6g} s to {t1:.6g} s after 6 halvings")
        gel.x.x.array[:] = state
        gel.x.x.scatter_forward()
        # a failed solve (a NaN residual, a failed LU) leaves PETSc's KSP/PC in an error state that
        # makes every later solve fail at once: a new Newton solver for the halves
        solver = make_solver(gel, args, timers)
        tm = 0.5 * (t0 + t1)
        i1, s1 = step(t0, tm, float(np.interp(tm, bc_t, bc_mu)), depth + 1, dt_prev)
        i2, s2 = step(tm, t1, mub1, depth + 1, tm - t0)
        return n + i1 + i2, s1 + s2

    levels = [None, gel.x.x.array.copy()]  # the states at times[k - 2], times[k - 1]
    for k in range(1, len(times)):
        dt_prev = times[k - 1] - times[k - 2] if k >= 2 else 0.0
        before = levels[0] if (orders[k] == 2 and k >= 2) else None
        try:
            newton_its[k - 1], substeps[k - 1] = step(times[k - 1], times[k], float(mu_b[k]), 0, dt_prev, before)
            levels = [levels[1], gel.x.x.array.copy()]
        except RuntimeError as exc:
            failed_at = (float(times[k - 1]), str(exc))
            outline_xz = outline_xz[:k]
            break
        xz = gel.outline(ref, found)
        if comm.rank == 0:
            outline_xz[k] = xz
    loop = time.perf_counter() - t_loop
    perf = {name: ev.getPerfInfo() for name, ev in events.items()}
    reached = len(outline_xz)
    if comm.rank != 0:
        return 0
    np.savez(args.out, times=times[:reached], outline_xz=outline_xz, newton=newton_its[:reached - 1],
             substeps=substeps[:reached - 1])
    import dolfinx

    print(json.dumps({
        "status": "ok" if failed_at is None else "failed", "error": failed_at and failed_at[1],
        "dofs": int(ndofs), "steps": int(substeps[:reached - 1].sum()), "entries": reached - 1,
        "newton_iterations": int(newton_its.sum()), "setup_s": setup, "stepping_s": loop,
        "wall_time_s": setup + loop, "linear_s": sum(float(perf[n]["time"]) for n in LINEAR_WORK),
        "events": {n: [float(v["time"]), int(v["count"])] for n, v in perf.items()}, "assemble_residual_s": timers["assemble_residual"],
        "assemble_jacobian_s": timers["assemble_jacobian"], "linear_solver": args.solver,
        "predictor": bool(args.predictor), "dolfinx": dolfinx.__version__}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
