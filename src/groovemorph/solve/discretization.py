"""The discretization's settings (a frozen dataclass) and what their "auto" values resolve to
on a given mesh: the linear solver, the precision of its factorizations, the reuse of
factorizations, compiled forms and the element loops (docs/model.md; the measurements behind
each default: benchmarks/README.md)."""
from __future__ import annotations

import functools
from dataclasses import dataclass

from ..errors import GroovemorphError

@dataclass(frozen=True)
class Discretization:
    """The finite element discretization and its linear algebra (each field's comment says
    what it does and what was measured; "auto" values resolve per mesh: resolve_*)."""

    order: int = 2              #: polynomial order of u (mu~, w are P1)
    #: compile coefficient functions: True = NGSolve Compile (free, ~2x faster assembly),
    #: "real" = C++ compilation before the run starts (~12 s, ~4 s when ccache has the forms;
    #: another 1.5-1.7x on the assembly), "background" = the same C++ compiled while the run
    #: starts on NGSolve's Compile (each form switches when its code is ready: no wait, results
    #: equal to round-off but not bit-for-bit from run to run), False = none; "auto" =
    #: "background" from COMPILE_REAL_DOFS dofs when NGSolve's compiler wrapper and a C++
    #: compiler are on PATH, else True
    compile: bool | str = "auto"
    #: sparse direct solver: "auto" = MKL Pardiso when MKL loads (a dependency on x86_64, ~1 GB),
    #: else UMFPACK; or name one ("umfpack", "pardiso"). With
    #: refactorization (see GelProblem.factorize) the demo took 39 s with Pardiso, 57 s with
    #: UMFPACK (2 threads; identical steps and curvatures to 1e-12)
    linear_solver: str = "auto"
    #: threads of NGSolve's task manager during Newton (its assembly, with ``assembly`` =
    #: "ngsolve", and vector operations; UMFPACK factorizes on one thread either way; the
    #: compiled element loops of assembly = "numba" run on one: benchmarks/README.md, "Session
    #: 20"). On the 2-core machine 2 threads halved the demo's NGSolve assembly (0.086 -> 0.044
    #: s); 1 (default) is right when processes share the cores (tests, sweeps, benchmarks)
    threads: int = 1
    #: evaluate the elastic part of Eq. 5, -K ln(J^e)/J^s, at the vertices with the mixing part
    #: (True, default) or at Gauss points (False: less mesh-dependent -- on the pasta strip the
    #: peak changed 18 % from h = 0.5 to 0.25 mm instead of 30 % -- but Newton stalled on a
    #: uniform 0.5 mm PDMS section at 93 s; experimental, docs/convergence.md)
    lumped_coupling: bool = True
    #: Taylor-Hood mixed pressure field p = K ln J^e (P1) next to u (P2), ~10 % more dofs.
    #: Not the default: with rounded corners the three-field form converges too, and the mixed
    #: one stalled on the demo mesh at 62 s (docs/convergence.md)
    mixed: bool = False
    #: keep a factorized Jacobian as the preconditioner of GMRES on later (exact) Jacobians,
    #: across iterations and steps, and refactorize only when GMRES needs more than
    #: REUSE_REFRESH(_LARGE) iterations (Newton-Krylov with a lagged factorization: the increment is
    #: exact up to the GMRES tolerance REUSE_RTOL, so Newton's iterations barely change: 19 = 19
    #: at 252k dofs, 125 vs 123 on the demo's first 60 s). "auto" = on from REUSE_AUTO_DOFS[dim]
    #: dofs. Measured with Pardiso, one thread, first steps of the Movie S2 strip
    #: (benchmarks/README.md, "Session 7"): 3D quarter strip 6k dofs 8.5 -> 8.1 s, 24k 33.4 ->
    #: 28.9 s, 73k 131.6 -> 108.7 s, 252k 637.5 -> 380.6 s; 2D half strip 16k dofs 33.5 -> 34.6
    #: s (there the assembly, not the factorization, dominates an iteration)
    reuse_factorization: bool | str = "auto"
    #: precision of the factorizations: "double"; "single" (MKL Pardiso through ctypes,
    #: solve/pardiso.py: about half the time and memory of a double one; its solves, accurate
    #: to ~1e-2 on these Jacobians, only precondition GMRES on the double-precision Jacobian,
    #: which refines every increment to REUSE_RTOL; with a double factorization as the fallback
    #: where that GMRES fails); "auto" = single on 3D meshes where factorizations are reused
    #: (there they are GMRES preconditioners already) and Pardiso is the solver, else double
    #: (2D Jacobians are too ill-conditioned: a single-precision solve of the 16k-dof half
    #: strip's is off by 15 %; benchmarks/README.md, "Session 15")
    precision: str = "auto"
    #: how the lagged GMRES applies the Jacobian: "assembled" (the exact Jacobian, assembled
    #: every Newton iteration) or "differenced" (forward differences of the residual,
    #: J v ~ (R(x + h v) - R(x)) / h: Jacobian-free Newton-Krylov, Knoll & Keyes 2004; the
    #: Jacobian is assembled only to refactorize). Measured on the 3D quarter strip, one thread,
    #: compiled forms: a residual costs 1/21 of a Jacobian assembly (24k dofs: 29 vs 602 ms),
    #: so a GMRES iteration (residual + triangular solve) is ~1/14 of one. "auto" = differenced
    #: (benchmarks/README.md, "Session 8")
    jacobian_products: str = "auto"
    #: viscous stabilization of the mechanics for the retries of a step whose Newton failed, as a
    #: fraction: damping = stabilization * G t_d / l^2 (l = smallest extent of the mesh), so a
    #: step of t_d feels 'stabilization' times the elastic stiffness of the sheet. Used only
    #: where Newton fails (near-singular Jacobians: the demo stalled at 575 s without it), so
    #: ordinary steps are untouched; 0 = never.
    stabilization: float = 1e-4
    #: degree of the Gauss rules of the mechanics and flux terms; None = NGSolve's default for
    #: these P2 integrands (4: 6 points per triangle, 14 per tetrahedron)
    quadrature_degree: int | None = None
    #: what a 2D section assumes across the width: "plane_strain" (F33 = 1, default: the section
    #: can neither swell nor bend across the width) or "free" (generalized plane strain: F33 =
    #: 1 + e + k (z - z_c) with two global unknowns and zero net force and moment across the
    #: width, a free strip away from its side faces; docs/model.md, "Balance laws and boundary
    #: conditions"). Not with mixed = True, axisymmetric problems or 3D meshes
    width: str = "plane_strain"
    #: what evaluates the residual and Jacobian of the plain step: "numba" (solve/assembly.py:
    #: one compiled loop over the elements, the same equations, rules, dofs and element maps;
    #: one thread. On the 16k-dof half strip a Jacobian 13 instead of 83-140 ms, a residual 2.8
    #: instead of 15-28 ms; the 252k-dof 3D quarter strip 0-360 s 1,386 instead of 1,984 s:
    #: benchmarks/README.md, "Session 20"), "ngsolve" (forms.py through NGSolve); "auto" = numba
    #: where it applies (plane strain or 3D, not axisymmetric, mixed or free-width, P2 u, the
    #: default quadrature and lumped coupling, triangles or tetrahedra) and numba imports, else
    #: ngsolve. Results equal to round-off (tests/test_solve_assembly.py)
    assembly: str = "auto"


#: what Discretization.width may be
WIDTHS = ("plane_strain", "free")
#: what Discretization.assembly may be
ASSEMBLIES = ("auto", "numba", "ngsolve")


#: ``reuse_factorization="auto"`` turns reuse on from this many dofs, by mesh dimension: in 3D
#: wherever measured (6k: 1.05x, 24k: 1.16x, 73k: 1.21x, 252k: 1.67x); in 2D it lost 3 % at 16k
#: dofs, and 2D meshes of the 150k dofs from which session 6 turned it on were not measured
REUSE_AUTO_DOFS = {2: 150_000, 3: 0}


def resolve_precision(value: str, dim: int, reuse: bool, linear_solver: str) -> str:
    """What Discretization.precision stands for on a ``dim``-dimensional mesh, given whether
    factorizations are reused and the direct solver in use."""
    from .pardiso import mkl_runtime

    if value == "auto":
        auto = dim == 3 and reuse and linear_solver == "pardiso"
        return "single" if auto and mkl_runtime() is not None else "double"
    if value == "single" and mkl_runtime() is None:
        raise GroovemorphError("precision 'single' needs MKL Pardiso: pip install mkl (or use 'double')")
    if value in ("single", "double"):
        return value
    raise GroovemorphError(f"precision = {value!r}: use 'single', 'double' or 'auto'")


def resolve_products(value: str) -> str:
    """What Discretization.jacobian_products stands for ("auto": "differenced")."""
    if value == "auto":
        return "differenced"
    if value in ("assembled", "differenced"):
        return value
    raise GroovemorphError(f"jacobian_products = {value!r}: use 'assembled', 'differenced' or 'auto'")


def resolve_reuse(value, ndof: int, dim: int) -> bool:
    """Whether a ``dim``-dimensional problem of ``ndof`` dofs reuses factorizations
    (Discretization.reuse_factorization)."""
    if value == "auto":
        return ndof >= REUSE_AUTO_DOFS[dim]
    if isinstance(value, bool):
        return value
    raise GroovemorphError(f"reuse_factorization = {value!r}: use true, false or 'auto'")


#: ``compile="auto"`` compiles the forms to C++ in the background from this many dofs (2D and
#: 3D; measured: benchmarks/README.md, "Session 10"; below it a run takes seconds, and the many
#: small problems of a test suite or a sweep would start compilers for little)
COMPILE_REAL_DOFS = 10_000
COMPILE_MODES = (True, False, "real", "background")


def resolve_compile(value, ndof: int, dim: int):
    """What Discretization.compile stands for on a ``dim``-dimensional mesh of ``ndof`` dofs:
    one of COMPILE_MODES ("auto": "background" from COMPILE_REAL_DOFS dofs when ``ngscxx``,
    NGSolve's compiler wrapper, and ``c++`` are on PATH -- the CLI puts the interpreter's
    folder there -- else True)."""
    import shutil

    if value == "auto":
        big = ndof >= COMPILE_REAL_DOFS
        return "background" if big and shutil.which("ngscxx") and shutil.which("c++") else True
    if value in COMPILE_MODES:
        return value
    raise GroovemorphError(f"compile = {value!r}: use true, false, 'real', 'background' or 'auto'")


@functools.cache
def numba_available() -> bool:
    """True when numba (the compiler of solve/kernel2d.py and kernel3d.py) can be imported."""
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def resolve_assembly(disc: Discretization, axisymmetric: bool) -> str:
    """What Discretization.assembly stands for on this problem: "numba" or "ngsolve"."""
    if disc.assembly not in ASSEMBLIES:
        raise GroovemorphError(f"discretization.assembly = {disc.assembly!r}: expected one of {', '.join(ASSEMBLIES)}")
    applies = (not axisymmetric and not disc.mixed and disc.width == "plane_strain"
               and disc.order == 2 and disc.lumped_coupling and disc.quadrature_degree in (None, 4))
    if disc.assembly == "ngsolve" or (disc.assembly == "auto" and not (applies and numba_available())):
        return "ngsolve"
    if not applies:
        raise GroovemorphError('discretization.assembly = "numba" is for the plain problem (plane strain or 3D, '
                               'P2 u, the default quadrature and lumped coupling); use "auto" or "ngsolve"')
    if not numba_available():
        raise GroovemorphError('discretization.assembly = "numba" needs numba (pip install numba)')
    return "numba"


@functools.cache
def pardiso_available() -> bool:
    """True when NGSolve can load MKL Pardiso (probed on a 1 x 1 matrix)."""
    import ngsolve as ngs

    m = ngs.la.SparseMatrixd.CreateFromCOO([0], [0], [1.0], 1, 1)
    try:
        m.Inverse(inverse="pardiso")
    except Exception:
        return False
    return True


def resolve_linear_solver(name: str) -> str:
    """The sparse direct solver a Discretization's ``linear_solver`` stands for."""
    if name == "auto":
        return "pardiso" if pardiso_available() else "umfpack"
    if name == "pardiso" and not pardiso_available():
        raise GroovemorphError("linear solver 'pardiso' needs MKL: pip install 'groovemorph[pardiso]' (or use 'umfpack')")
    if name not in ("umfpack", "pardiso"):
        raise GroovemorphError(f"unknown linear solver {name!r}: use auto, umfpack or pardiso")
    return name
