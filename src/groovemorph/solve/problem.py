"""Set-up of one gel problem on a mesh: spaces, boundary conditions, rigid-motion removal.

The reference configuration is the flat as-made sheet (phi = phi0, stress free); exposed faces
(boundary name "exposed") get the prescribed boundary potential (Eq. 6); symmetry planes
("symmetry_x", "symmetry_y") get zero normal displacement; the remaining rigid motions are
removed by fixing single vertex displacement components where the exact solution has no
reaction (a free body), so the deformed shape is unaffected.
"""
from __future__ import annotations

import functools

import ngsolve as ngs
from pyngcore import Flags
import numpy as np

from ..errors import GroovemorphError
from ..materials import Material
from ..physics.gel import as_made_potential
from .discretization import (WIDTHS, Discretization, resolve_assembly, resolve_compile, resolve_linear_solver,
                             resolve_precision, resolve_products, resolve_reuse)
from .forms import bdf2_coefficients, gel_forms, vertex_masses


#: GMRES stops at this residual reduction (preconditioned); 1e-6 changed the 252k-dof state by
#: 6e-9 relative and kept Newton's iteration count
REUSE_RTOL = 1e-6
#: more GMRES iterations than this: the next Newton iteration refactorizes; by size, since
#: the factorization's cost grows faster than a solve's. Measured on the 3D quarter strip's
#: first steps (benchmarks/README.md, "Session 7"): 6k dofs 6 / 12: 8.1 / 8.5 s, 24k 28.9 /
#: 31.8 s; 73k 108.7 / 104.7 s, 252k 380.6 / 339.9 s (24: 346.5 s, a single factorization)
REUSE_REFRESH = 6
REUSE_REFRESH_LARGE = 12
REUSE_LARGE_DOFS = 50_000
#: MKL Pardiso options (NGSolve's ``Inverse(flags=...)``), measured on Jacobians of the Movie
#: S2 strip, one thread (benchmarks/README.md, "Session 7"). NGSolve asks for up to 16 steps of
#: iterative refinement per solve; on our Jacobians they do not lower the residual (relative
#: 4e-10 / 1e-10 / 1e-10 with and without: 2D 16k, 3D 45k and 252k dofs) but Pardiso took 3-7
#: of them, so a triangular solve cost 9.4 instead of 2.7 ms, 284 instead of 31 ms and 1.45
#: instead of 0.34 s.
PARDISO_FLAGS = {"refinement": 0}
#: fill-reducing ordering: METIS. 3D (session 7): 252k dofs refactorization 32.5 -> 26.0 s,
#: factors 506M -> 410M nonzeros; 45k: 0.87 -> 0.77 s. 2D since session 13 (NGSolve's
#: minimum degree before; Jacobians of the Movie S2 strip, NGSolve's Update timed in one
#: process, alternating): 48k dofs 169-185 instead of 200-241 ms, factors 8.7M instead of 9.0M
#: nonzeros; 16k 44-48 instead of 47-51 ms (benchmarks/README.md, "Session 13")
PARDISO_ORDERING = "metis"


#: relative size of the forward-difference step of Jacobian products, in Newton's dof scales.
#: Measured on the demo strip (a deformed, partly swollen state; error of J v against the
#: assembled Jacobian): 1e-7: 3.1e-6 (truncation, ~linear in the step), 1e-8: 4.4e-7, 1e-9:
#: 2.9e-6 (round-off); GMRES stops at 1e-6
DIFFERENCE_STEP = 1e-8


class GelProblem:
    """NGSolve objects for a gel problem. ``vec`` methods move numpy copies in and out."""

    def __init__(self, mesh: ngs.Mesh, material: Material, disc: Discretization = Discretization(),
                 axisymmetric: bool = False):
        """``axisymmetric``: ``mesh`` is the (r, z) half-section of a body of revolution, its
        axis r = 0 named "axis" (u_r = 0 there, no flux)."""
        self.mesh, self.material, self.disc = mesh, material, disc
        self.linear_solver = resolve_linear_solver(disc.linear_solver)  #: the one actually used
        self.dim = mesh.dim
        self.axisymmetric = axisymmetric
        if axisymmetric and self.dim != 2:
            raise ValueError("an axisymmetric problem needs a 2D (r, z) mesh")
        bnds = set(mesh.GetBoundaries())
        self.has_exposed = "exposed" in bnds
        sym = [name for name in ("symmetry_x", "symmetry_y") if name in bnds]
        if axisymmetric:
            sym = ["symmetry_x"]  # the axis plays the part of a symmetry plane: u_r = 0
        U = ngs.VectorH1(mesh, order=disc.order,
                         dirichletx="axis" if axisymmetric else ("symmetry_x" if "symmetry_x" in sym else ""),
                         dirichlety="symmetry_y" if "symmetry_y" in sym and self.dim == 3 else "")
        M = ngs.H1(mesh, order=1, dirichlet="exposed")
        W = ngs.H1(mesh, order=1)
        spaces = [U, M, W]
        self.free_width = self._free_width(disc, axisymmetric)
        if disc.mixed:
            spaces.append(ngs.H1(mesh, order=1))  # pressure p = K ln J^e [MPa]
        if self.free_width:  # F33 = 1 + e + k (z - z_c): e and k, one global dof each
            spaces += [ngs.NumberSpace(mesh), ngs.NumberSpace(mesh)]
        self.X = ngs.FESpace(spaces)
        self.gf = ngs.GridFunction(self.X)
        self.gf_old = ngs.GridFunction(self.X)
        self.gf_old2 = ngs.GridFunction(self.X)   #: the level before gf_old (BDF2)
        self.dt = ngs.Parameter(1.0)
        self.rate_c0, self.rate_c2 = ngs.Parameter(1.0), ngs.Parameter(0.0)  #: forms.bdf2_coefficients
        self.damping_value = self._damping(disc.stabilization)
        self.damping = ngs.Parameter(self.damping_value)  #: the damped form's coefficient
        #: what assembles the plain step equations: "numba" (assembly.py) or "ngsolve"
        self.assembly = resolve_assembly(disc, axisymmetric)

        def forms(compile_cf, damping=None):
            return gel_forms(self.X, material, self.gf_old, self.dt, self.dim, compile_cf=compile_cf,
                             axisymmetric=axisymmetric, lumped_coupling=disc.lumped_coupling,
                             mixed=disc.mixed, damping=damping, quadrature_degree=disc.quadrature_degree,
                             free_width=self.free_width,
                             history=(self.gf_old2, self.rate_c0, self.rate_c2))
        self._forms = forms
        self.freedofs = self._freedofs(sym)
        self.free_mask = np.array(self.freedofs, dtype=bool)  #: freedofs as a numpy mask
        self.masses = vertex_masses(self.X, axisymmetric)
        kernel = self._kernel_form(disc) if self.assembly == "numba" else None   # may fall back to "ngsolve"
        #: what compile resolved to (with numba assembly NGSolve's forms serve only the retries'
        #: damped steps: no C++ compilation for them unless asked)
        self.compile = (True if self.assembly == "numba" and disc.compile == "auto"
                        else resolve_compile(disc.compile, self.X.ndof, self.dim))
        self.form = kernel if kernel is not None else self._ngsolve_form(disc)
        #: the step equations without and with the viscous stabilization (``stabilize``): two
        #: forms, so that ordinary steps do not assemble a damping term multiplied by zero (it
        #: cost 5 of 43 ms of a Jacobian and 8 of 14.5 ms of a residual on the 16k-dof half
        #: strip: benchmarks/README.md, "Session 12"); the damped one is built on first use
        self._plain_form, self._damped_form = self.form, None
        self.nv = mesh.nv
        self.range_u, self.range_mu, self.range_w = (self.X.Range(i) for i in range(3))
        self.range_p = self.X.Range(3) if disc.mixed else None
        #: the width strain e and its gradient k across the thickness [1/mm] (width = "free")
        self.range_width = range(self.X.Range(3).start, self.X.Range(4).stop) if self.free_width else None
        self.exposed_vertices = self._boundary_vertices("exposed")
        self._inverse = None
        self.reuse = resolve_reuse(disc.reuse_factorization, self.X.ndof, self.dim)  #: lagged factorizations on?
        self.products = resolve_products(disc.jacobian_products)  #: how the lagged GMRES applies J
        #: precision of the factorizations ("single": solve/pardiso.py; "double": NGSolve's solver)
        self.precision = resolve_precision(disc.precision, self.dim, self.reuse, self.linear_solver)
        self._single = self._double = None   # the kept factorizations (by precision)
        self.fallbacks = 0    #: single-precision factorizations replaced by double ones
        self._stale = True  # the kept factorization must be refreshed before it is reused
        self._exact = False  # the kept factorization is of the Jacobian at the last Newton iterate
        self.refresh = REUSE_REFRESH_LARGE if self.X.ndof >= REUSE_LARGE_DOFS else REUSE_REFRESH
        self.factorizations = 0     #: numeric factorizations so far
        self.krylov_iterations = 0  #: GMRES iterations so far (with reuse)
        self.assemblies = 0         #: Jacobian assemblies so far

    def _ngsolve_form(self, disc: Discretization):
        """The plain step equations as NGSolve's BilinearForm (forms.py), compiled as resolved."""
        try:
            return self._forms(self.compile)
        except Exception:
            if not (disc.compile == "auto" and self.compile == "background"):
                raise
            # "auto" chose C++ but setting it up failed: NGSolve's Compile instead (a compiler
            # that fails later, in the background, leaves NGSolve's Compile in place by itself)
            self.compile = True
            return self._forms(True)

    def _kernel_form(self, disc: Discretization):
        """The plain step equations by assembly.py; None, with ``assembly`` set to "ngsolve",
        where the mesh does not fit it (a quadrilateral, a degenerate element) and
        Discretization.assembly is "auto"."""
        from .assembly import AssemblyError, KernelForm

        try:
            return KernelForm(self)
        except AssemblyError as exc:
            if disc.assembly == "numba":
                raise GroovemorphError(f'discretization.assembly = "numba": {exc}; use "auto" or "ngsolve"') from None
            self.assembly = "ngsolve"
            return None

    def _free_width(self, disc: Discretization, axisymmetric: bool) -> bool:
        """True for Discretization.width = "free"; GroovemorphError where it does not apply."""
        if disc.width not in WIDTHS:
            raise GroovemorphError(f"discretization.width = {disc.width!r}: expected one of {', '.join(WIDTHS)}")
        free = disc.width == "free"
        if free and (self.dim != 2 or axisymmetric or disc.mixed):
            raise GroovemorphError('discretization.width = "free" is for 2D plane sections without the mixed '
                                   "pressure (3D meshes have their width; axisymmetric sections their hoop)")
        return free

    def newton_increment(self, x: np.ndarray, rhs, scales: np.ndarray) -> np.ndarray:
        """J(x)^-1 rhs (a numpy array) for the residual ``rhs`` = R(x) (an NGSolve vector) at
        the state ``x``; ``scales``: a typical magnitude per dof. Without reuse by a fresh
        assembly and factorization; with reuse (Discretization.reuse_factorization) by GMRES
        preconditioned with the kept factorization of an earlier Jacobian, on the assembled
        Jacobian or on differenced residuals (Discretization.jacobian_products); the
        factorization is refreshed when GMRES needs more than ``refresh`` iterations (on the
        next call) or does not converge (at once). A fresh factorization in single precision
        (Discretization.precision) only preconditions GMRES on the just-assembled Jacobian;
        where that fails, the iteration is factorized again in double. Leaves ``gf.vec`` = x.
        Raises what the linear solver raises."""
        gvec = self.gf.vec
        gvec.FV().NumPy()[:] = x
        assembled = False
        if self.reuse and self._inverse is not None and not self._stale:
            if self.products == "differenced":
                dx = self._lagged_gmres(rhs, _DifferencedJacobian(self, x, rhs, scales))
                gvec.FV().NumPy()[:] = x
            else:
                self._assemble()
                assembled = True
                dx = self._lagged_gmres(rhs, self.form.mat)
            if dx is not None:
                self._exact = False
                return dx
        if not assembled:
            self._assemble()
        self._exact = False
        if self.precision == "single":
            dx = self._single_increment(rhs)
            if dx is not None:
                return dx
            self.fallbacks += 1
            inv = self.factorize("double")
        else:
            inv = self.factorize()
        self._stale, self._exact = False, True
        return (inv * rhs).Evaluate().FV().NumPy().copy()

    def _single_increment(self, rhs) -> np.ndarray | None:
        """J^-1 rhs by GMRES on the just-assembled Jacobian, preconditioned with its fresh
        single-precision factorization (refined to REUSE_RTOL: double-precision accuracy), or
        None where that factorization breaks down or GMRES does not converge."""
        from .pardiso import PardisoError

        try:
            self.factorize()
        except PardisoError:
            return None
        self._stale, self._exact = False, True
        return self._lagged_gmres(rhs, self.form.mat)

    def simplified_increment(self, rhs) -> np.ndarray | None:
        """J(x_k)^-1 rhs by the factorization the last Newton increment was made with, when
        that was the Jacobian at that iterate x_k (a fresh factorization); after a lagged GMRES
        increment, P^-1 rhs by the kept factorization P of an older Jacobian, an estimate
        (``simplified_exact`` False; None where GMRES found P stale). With rhs = R(x_k+1) this
        is the simplified Newton correction (Deuflhard, Newton Methods for Nonlinear Problems,
        2004, Sec. 2.1): one triangular solve that estimates the next Newton increment without
        assembling and factorizing the Jacobian at x_k+1."""
        if self._inverse is None or (self._stale and not self._exact):
            return None
        return (self._inverse * rhs).Evaluate().FV().NumPy().copy()

    @property
    def simplified_exact(self) -> bool:
        """True when ``simplified_increment`` solves with J(x_k) itself, False when it
        estimates with a lagged factorization (NewtonSettings.lagged_check_margin)."""
        return self._exact

    def _assemble(self):
        """The Jacobian at ``gf.vec`` into ``form.mat``."""
        self.form.AssembleLinearization(self.gf.vec)
        self.assemblies += 1

    def _lagged_gmres(self, rhs, operator):
        """GMRES on ``operator`` (J) preconditioned with the kept factorization: the increment,
        or None when GMRES breaks down or does not reach REUSE_RTOL (judged on the
        preconditioned residual it reports, not on its iteration count). Marks the
        factorization stale when GMRES needed more than ``refresh`` iterations."""
        from ngsolve.krylovspace import GMResSolver

        sol = rhs.CreateVector()
        sol[:] = 0.0
        try:
            gmres = GMResSolver(mat=operator, pre=self._inverse, tol=REUSE_RTOL, maxiter=3 * self.refresh,
                                printrates=False)
            gmres.Solve(rhs=rhs, sol=sol)
        except Exception:   # a breakdown: the caller factorizes afresh
            return None
        self.krylov_iterations += gmres.iterations
        r = gmres.residuals
        dx = sol.FV().NumPy().copy()
        if not (len(r) > 1 and r[-1] <= REUSE_RTOL * r[0] * (1 + 1e-9) and np.all(np.isfinite(dx))):
            return None
        self._stale = gmres.iterations > self.refresh
        return dx

    def factorize(self, precision: str | None = None):
        """The factorized Jacobian ``form.mat`` as assembled last, in ``precision`` (default
        ``self.precision``; "double" by NGSolve's direct solver, "single" by solve/pardiso.py).
        The sparsity pattern never changes, so the first call analyses it and later calls only
        refactorize numerically (NGSolve ``Update``: UMFPACK 0.082 instead of 0.104 s on the
        demo's 13.9k dofs, MKL Pardiso 0.031 instead of 0.125 s). Raises what the linear
        solver raises."""
        self.factorizations += 1
        precision = precision or self.precision
        slot = "_single" if precision == "single" else "_double"
        inv = getattr(self, slot)
        self._inverse = None
        setattr(self, slot, None)   # a breakdown leaves it unusable: analyse afresh next time
        if inv is not None:
            inv.Update()
        elif precision == "single":
            from .pardiso import PardisoInverse

            inv = PardisoInverse(self.form.mat, self.free_mask, "single")
        else:
            flags = None
            if self.linear_solver == "pardiso":
                flags = Flags({**PARDISO_FLAGS, "ordering": PARDISO_ORDERING})
            inv = self.form.mat.Inverse(self.freedofs, inverse=self.linear_solver, flags=flags)
        setattr(self, slot, inv)
        self._inverse = inv
        return inv

    def set_levels(self, x_old: np.ndarray, dt: float, x_old2: np.ndarray | None = None,
                   dt_old: float | None = None) -> None:
        """The step's known levels: backward Euler from ``x_old`` over ``dt``, or with ``x_old2``
        (the level dt_old before x_old) the variable-step BDF2 (forms.bdf2_coefficients)."""
        self.gf_old.vec.FV().NumPy()[:] = x_old
        self.dt.Set(dt)
        if x_old2 is None:
            self.rate_c0.Set(1.0)
            self.rate_c2.Set(0.0)
            return
        self.gf_old2.vec.FV().NumPy()[:] = x_old2
        c0, c2 = bdf2_coefficients(dt, dt_old)
        self.rate_c0.Set(c0)
        self.rate_c2.Set(c2)

    def stabilize(self, on: bool) -> bool:
        """Switch the viscous stabilization of the mechanics on or off; True if it is on.
        Switching changes ``form`` (and drops the kept factorization, which was of the other
        form's Jacobian)."""
        on = on and self.damping_value > 0
        if on and self._damped_form is None:
            self._damped_form = self._forms(self.compile, self.damping)
        form = self._damped_form if on else self._plain_form
        if form is not self.form:
            self.form = form
            self._inverse, self._stale, self._exact = None, True, False
            self._single = self._double = None   # factorizations of the other form's matrix
        return on

    def _damping(self, fraction: float) -> float:
        """[MPa s / mm^2] from the stabilization fraction (see Discretization)."""
        if fraction <= 0:
            return 0.0
        pts = np.array([v.point for v in self.mesh.vertices])
        extent = float(np.min(np.ptp(pts, axis=0)))
        return fraction * self.material.shear_modulus * self.material.t_d / extent ** 2

    @property
    def ndof(self) -> int:
        return self.X.ndof

    def _boundary_vertices(self, name):
        verts = set()
        for el in self.mesh.Boundaries(name).Elements():
            verts.update(v.nr for v in el.vertices)
        return np.array(sorted(verts), dtype=int)

    def _freedofs(self, sym):
        """Free dofs: the space's (mu~ fixed on exposed, u_n = 0 on symmetry planes) minus a
        statically determinate set of vertex components (the 3-2-1 rule) that removes the
        remaining rigid motions without constraining any deformation: all supports lie on the
        bottom face z = min, with a -> b along a coordinate axis."""
        fd = self.X.FreeDofs()
        pts = np.array([v.point for v in self.mesh.vertices])
        d = self.dim
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        tol = 1e-9 * max(1.0, float(np.ptp(pts)))
        zc = d - 1
        bottom = np.abs(pts[:, zc] - lo[zc]) < tol

        def fix(vertex, comp):
            fd[self.X.GetDofNrs(ngs.NodeId(ngs.VERTEX, vertex))[comp]] = False

        def line(axis_free):
            """Bottom vertices on the line where the other in-plane coordinate is extreme."""
            sel = bottom.copy()
            if d == 3:
                other = 1 - axis_free
                on_plane = {0: "symmetry_x", 1: "symmetry_y"}[other] in sym
                ref = hi[other] if on_plane else lo[other]
                sel &= np.abs(pts[:, other] - ref) < tol
            idx = np.where(sel)[0]
            if len(idx) < 2 and d == 3 and not on_plane:
                # no straight bottom edge there (a ring, a sector touching y = min at one point):
                # any two bottom vertices apart along axis_free do, with c found off their line
                idx = np.where(bottom)[0]
            if len(idx) < 2:
                raise ValueError("cannot place the rigid-motion supports: too few vertices on the bottom edge")
            return idx

        sx, sy = "symmetry_x" in sym, "symmetry_y" in sym and d == 3
        if d == 2:
            idx = line(0)
            a = idx[np.argmin(pts[idx, 0])]
            b = idx[np.argmax(pts[idx, 0])]
            fix(a, 1)
            if not sx:
                fix(a, 0)
                fix(b, 1)
            return fd
        if sx and sy:
            fix(int(np.where(bottom)[0][0]), 2)
            return fd
        axis = 1 if sx else 0  # the direction a -> b
        idx = line(axis)
        a = idx[np.argmin(pts[idx, axis])]
        b = idx[np.argmax(pts[idx, axis])]
        other = 1 - axis
        for comp in range(3):
            if not ((comp == 0 and sx) or (comp == 1 and sy)):
                fix(a, comp)
        fix(b, 2)
        if not (sx or sy):
            fix(b, other)
            # c: a bottom vertex off the line a-b; fix its normal (z) component
            off = np.abs(pts[:, other] - pts[a, other])
            off[~bottom] = -1.0
            fix(int(np.argmax(off)), 2)
        return fd

    # --- state in and out -------------------------------------------------------------
    def initial_vector(self) -> np.ndarray:
        """The as-made state: u = 0, J^s = 1 (w = ln(1 - phi0)), mu~ = as-made value."""
        x = np.zeros(self.X.ndof)
        x[self.range_mu.start:self.range_mu.stop] = as_made_potential(self.material)
        x[self.range_w.start:self.range_w.stop] = np.log(1.0 - self.material.phi0)
        return x

    def set_boundary_potential(self, vec: np.ndarray, value: float) -> None:
        """Write the Dirichlet value of mu~ at exposed vertices into ``vec`` (in place)."""
        vec[self.range_mu.start + self.exposed_vertices] = value

    def split(self, vec: np.ndarray):
        """(u at vertices (nv, dim), mu~ (nv,), w (nv,)) from a full vector."""
        u = np.empty((self.nv, self.dim))
        ndof_comp = (self.range_u.stop - self.range_u.start) // self.dim
        for k in range(self.dim):
            s = self.range_u.start + k * ndof_comp
            u[:, k] = vec[s:s + self.nv]
        return u, vec[self.range_mu.start:self.range_mu.stop], vec[self.range_w.start:self.range_w.stop]

    def swelling_ratio(self, vec):
        return self.material.phi0 + np.exp(vec[self.range_w.start:self.range_w.stop])

    def solvent_volume(self, vec) -> float:
        """Lumped int J^s dX over the reference body: its change is the solvent taken up."""
        return float(self.masses @ self.swelling_ratio(vec))

    def width_stretch(self, x: np.ndarray, z: np.ndarray) -> np.ndarray | None:
        """F33 = 1 + e + k (z - z_c) at reference heights ``z`` [mm] of a free-width section
        (Discretization.width = "free"; z_c its mid-height, as forms.py), None otherwise."""
        if self.range_width is None:
            return None
        e, k = x[self.range_width.start], x[self.range_width.start + 1]
        return 1.0 + e + k * (np.asarray(z, float) - self._mid_height)

    @functools.cached_property
    def _mid_height(self) -> float:
        """z_c of the section, as the forms take it (forms.section_mid_height)."""
        from .forms import section_mid_height

        return section_mid_height(self.mesh)

    def vertex_points(self) -> np.ndarray:
        return np.array([v.point for v in self.mesh.vertices])

    def locate_dof(self, dof: int) -> tuple[str, np.ndarray | None]:
        """The field and place of a dof, for messages ("w (solvent content) at the vertex (0, 1)
        mm"), and the reference coordinates [mm] of the vertex or edge midpoint that carries it
        (None for a dof of neither): one scan of the mesh's nodes for both."""
        ranges = [("u", self.range_u), ("mu~ (chemical potential)", self.range_mu),
                  ("w (solvent content)", self.range_w)]
        if self.range_p is not None:
            ranges.append(("p (pressure)", self.range_p))
        if self.range_width is not None:
            ranges.append(("the stretch across the width (e, k)", self.range_width))
        name = next((n for n, r in ranges if r.start <= dof < r.stop), None)
        if name is None:
            return f"dof {dof}", None
        if name == "u":
            per_comp = (self.range_u.stop - self.range_u.start) // self.dim
            axes = ("r", "z") if self.axisymmetric else ("x", "y", "z")
            name = f"u_{axes[(dof - self.range_u.start) // per_comp]} (displacement)"
        pts = self.vertex_points()
        for kind, nodes in (("vertex", self.mesh.vertices), ("edge midpoint", self.mesh.edges)):
            for node in nodes:
                if dof in self.X.GetDofNrs(node):
                    where = pts[node.nr] if kind == "vertex" else pts[[v.nr for v in node.vertices]].mean(axis=0)
                    return f"{name} at the {kind} ({', '.join(f'{c:.4g}' for c in where)}) mm", where
        return name, None


class _DifferencedJacobian(ngs.BaseMatrix):
    """J(x) v ~ (R(x + h v) - R(x)) / h on the free dofs (zero rows elsewhere), h =
    DIFFERENCE_STEP max(1, |x / s|_inf) / |v / s|_inf in the dof scales s: a perturbation of
    1e-8 of each dof's typical magnitude, where the forward difference's truncation
    (~h |v|^2 R'') and round-off (~1e-16 |R| / h) errors are about equal and below GMRES's
    1e-6 (DIFFERENCE_STEP)."""

    def __init__(self, problem: GelProblem, x: np.ndarray, r0, scales: np.ndarray):
        super().__init__()
        self.problem, self.x, self.scales = problem, x, scales
        self.r0 = r0.FV().NumPy().copy()
        self.free = problem.free_mask
        self.size = max(1.0, float(np.max(np.abs(x) / scales)))
        self.work = problem.gf.vec.CreateVector()

    def Height(self):
        return self.problem.ndof

    def Width(self):
        return self.problem.ndof

    def IsComplex(self):
        return False

    def CreateRowVector(self):
        return self.problem.gf.vec.CreateVector()

    def CreateColVector(self):
        return self.problem.gf.vec.CreateVector()

    def Mult(self, v, y):
        vv = v.FV().NumPy() * self.free
        vmax = float(np.max(np.abs(vv) / self.scales))
        out = y.FV().NumPy()
        if vmax == 0.0:
            out[:] = 0.0
            return
        h = DIFFERENCE_STEP * self.size / vmax
        gvec = self.problem.gf.vec
        gvec.FV().NumPy()[:] = self.x + h * vv
        self.problem.form.Apply(gvec, self.work)
        out[:] = (self.work.FV().NumPy() - self.r0) / h * self.free
