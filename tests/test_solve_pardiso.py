"""Single-precision factorizations (solve/pardiso.py: MKL Pardiso through ctypes) as GMRES
preconditioners on the double-precision Jacobian: the binding solves like SciPy, the NGSolve
wrapper like NGSolve's own inverse, and a 3D run with them reproduces the double-precision one
(cross-checks between two independent computations of the same quantity)."""
import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from groovemorph.design import load
from groovemorph.design.model import Symmetry, shorten
from groovemorph.errors import GroovemorphError
from groovemorph.examples import example_path
from groovemorph.solve import pardiso
from groovemorph.solve.discretization import resolve_precision
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.simulate import SolverSettings, build_mesh, simulate

needs_mkl = pytest.mark.skipif(pardiso.mkl_runtime() is None, reason="MKL not installed (pip install mkl)")


def _matrix(n=400, seed=0):
    """A nonsymmetric, structurally symmetric, diagonally dominant sparse matrix (a 2D
    convection-diffusion stencil on a 20 x 20 grid): condition number ~1e2."""
    m = int(np.sqrt(n))
    lap = sp.kron(sp.eye(m), sp.diags([-1.0, 4.0, -1.0], [-1, 0, 1], (m, m))) + sp.diags([-1.0, -1.0], [-m, m], (n, n))
    skew = sp.diags([0.3, -0.3], [-1, 1], (n, n)) + sp.diags([0.2, -0.2], [-m, m], (n, n))
    a = (lap + skew).tocsr()
    a.sort_indices()
    return a, np.random.default_rng(seed).standard_normal(n)


@needs_mkl
def test_pardiso_lu_solves_like_scipy():
    """Reference: SciPy's spsolve. Double precision agrees to 1e-12 relative, single to 1e-5
    (eps 6e-8 times the condition number ~1e2); a refactorization with new values (same
    pattern) solves the new matrix, not the old one."""
    a, b = _matrix()
    exact = spla.spsolve(a.tocsc(), b)
    for precision, tol in (("double", 1e-12), ("single", 1e-5)):
        lu = pardiso.PardisoLU(a.indptr, a.indices, precision)
        lu.factor(a.data)
        assert np.linalg.norm(lu.solve(b) - exact) < tol * np.linalg.norm(exact)
        a2 = a.copy()
        a2.data = a.data * (1.0 + 0.5 * np.random.default_rng(1).random(a.nnz))
        lu.factor(a2.data)
        exact2 = spla.spsolve(a2.tocsc(), b)
        assert np.linalg.norm(lu.solve(b) - exact2) < tol * np.linalg.norm(exact2)
        assert np.linalg.norm(exact2 - exact) > 1e-2 * np.linalg.norm(exact)


@needs_mkl
def test_pardiso_refuses_a_matrix_with_nan():
    a, _ = _matrix()
    lu = pardiso.PardisoLU(a.indptr, a.indices, "single")
    data = a.data.copy()
    data[7] = np.nan
    with pytest.raises(pardiso.PardisoError, match="not finite"):
        lu.factor(data)


@pytest.fixture(scope="module")
def quarter_strip():
    """The Movie S2 strip, quarter model, 1 mm elements (6k dofs), first 60 s (the ramp)."""
    d = load(example_path("movie_s2_strip"))
    return shorten(dataclasses.replace(d, symmetry=Symmetry(x=True, y=True)), 60.0)


SETTINGS_3D = SolverSettings(dim=3, size=1.0, frames=1, checkpoint_every=0)


@needs_mkl
def test_pardiso_inverse_solves_the_free_block_as_ngsolve(quarter_strip):
    """Reference: NGSolve's UMFPACK inverse on the free dofs of a 3D Jacobian (as-made state,
    dt = 1 s). The double-precision PardisoInverse agrees to 1e-9 relative and is zero on the
    fixed dofs; the single-precision one is within 5e-2 (measured 1.3e-2 at 42k dofs): a
    preconditioner, never an answer."""
    problem = GelProblem(build_mesh(quarter_strip, SETTINGS_3D), quarter_strip.material)
    x = problem.initial_vector()
    problem.set_levels(x, 1.0)
    problem.gf.vec.FV().NumPy()[:] = x
    problem.form.AssembleLinearization(problem.gf.vec)
    rhs = problem.gf.vec.CreateVector()
    rhs.FV().NumPy()[:] = np.random.default_rng(2).standard_normal(problem.ndof)
    exact = (problem.form.mat.Inverse(problem.freedofs, inverse="umfpack") * rhs).Evaluate().FV().NumPy().copy()
    fixed = ~problem.free_mask
    assert fixed.any()
    for precision, tol in (("double", 1e-9), ("single", 5e-2)):
        inv = pardiso.PardisoInverse(problem.form.mat, problem.free_mask, precision)
        y = (inv * rhs).Evaluate().FV().NumPy()
        assert np.all(y[fixed] == 0.0)
        assert np.linalg.norm(y - exact) < tol * np.linalg.norm(exact)


@needs_mkl
def test_single_precision_factorizations_reproduce_double_ones(quarter_strip):
    """Reference: the 3D run with double-precision factorizations. With single-precision ones
    (the 3D default since 0.6) Newton takes the same steps and iterations to within 5 %, the
    curvature history agrees to 1e-7 relative of its peak (GMRES refines each increment to
    REUSE_RTOL on the double Jacobian), and no factorization needed the double fallback
    (measured: 85 = 85 iterations, 3.7e-9)."""
    runs = {p: simulate(quarter_strip, dataclasses.replace(SETTINGS_3D, discretization=Discretization(precision=p)))
            for p in ("double", "single")}
    d, s = runs["double"], runs["single"]
    assert d.ok and s.ok
    assert d.summary["solver"]["precision_used"] == "double" and s.summary["solver"]["precision_used"] == "single"
    assert s.summary["steps"] == d.summary["steps"]
    assert abs(s.summary["newton_iterations"] - d.summary["newton_iterations"]) <= 0.05 * d.summary["newton_iterations"]
    assert s.summary["precision_fallbacks"] == 0
    print(f"its {d.summary['newton_iterations']} / {s.summary['newton_iterations']}, max |dk| / peak "
          f"{np.max(np.abs(s.curvature - d.curvature)) / np.abs(d.curvature).max():.1e}")
    np.testing.assert_allclose(s.curvature, d.curvature, rtol=0, atol=1e-7 * np.abs(d.curvature).max())


@needs_mkl
def test_a_failed_refinement_falls_back_to_double(quarter_strip, monkeypatch):
    """Reference: the run with a fresh double-precision factorization per Newton iteration (no
    reuse). When GMRES never converges on the single-precision preconditioner (forced here),
    every increment comes from the double fallback: the same steps, iterations and curvatures
    to 1e-9 relative of the peak (measured: identical), one fallback per Newton iteration."""
    short = shorten(quarter_strip, 10.0)
    fresh = simulate(short, dataclasses.replace(SETTINGS_3D, discretization=Discretization(reuse_factorization=False)))
    monkeypatch.setattr(GelProblem, "_lagged_gmres", lambda self, rhs, operator: None)
    forced = simulate(short, dataclasses.replace(SETTINGS_3D, discretization=Discretization(precision="single")))
    assert fresh.ok and forced.ok
    assert fresh.summary["solver"]["precision_used"] == "double"
    f, g = fresh.summary, forced.summary
    assert (f["steps"], f["newton_iterations"]) == (g["steps"], g["newton_iterations"])
    assert g["precision_fallbacks"] == g["newton_iterations"] > 0
    print(f"max |dk| / peak {np.max(np.abs(forced.curvature - fresh.curvature)) / np.abs(fresh.curvature).max():.1e}")
    np.testing.assert_allclose(forced.curvature, fresh.curvature, rtol=0, atol=1e-9 * np.abs(fresh.curvature).max())


def test_precision_setting(monkeypatch):
    """'auto' is single on 3D meshes where factorizations are reused with Pardiso and MKL
    loads, else double (2D: a single-precision solve is off by 15 %); 'single' without MKL
    and unknown names are refused with what to do."""
    mkl = pardiso.mkl_runtime() is not None
    assert resolve_precision("auto", 3, True, "pardiso") == ("single" if mkl else "double")
    assert resolve_precision("auto", 2, True, "pardiso") == "double"
    assert resolve_precision("auto", 3, False, "pardiso") == "double"
    assert resolve_precision("auto", 3, True, "umfpack") == "double"
    assert resolve_precision("double", 3, True, "pardiso") == "double"
    with pytest.raises(GroovemorphError, match="precision = 'half'"):
        resolve_precision("half", 3, True, "pardiso")
    monkeypatch.setattr(pardiso, "mkl_runtime", lambda: None)
    assert resolve_precision("auto", 3, True, "pardiso") == "double"
    with pytest.raises(GroovemorphError, match="pip install mkl"):
        resolve_precision("single", 3, True, "pardiso")


@needs_mkl
def test_a_single_precision_breakdown_falls_back_to_double(quarter_strip, monkeypatch):
    """Reference: the run with double-precision factorizations (reused as well). When every
    single-precision factorization breaks down (forced: Pardiso reports an error), each is
    redone in double and the run is that run: the same steps and iterations, curvatures to
    1e-9 relative of the peak."""
    short = shorten(quarter_strip, 10.0)
    double = simulate(short, dataclasses.replace(SETTINGS_3D, discretization=Discretization(precision="double")))

    def breakdown(self, values):
        raise pardiso.PardisoError("MKL Pardiso phase 22: error -4 (zero pivot: the matrix is singular)")

    monkeypatch.setattr(pardiso.PardisoLU, "factor", breakdown)
    forced = simulate(short, dataclasses.replace(SETTINGS_3D, discretization=Discretization(precision="single")))
    assert double.ok and forced.ok
    d, f = double.summary, forced.summary
    assert (d["steps"], d["newton_iterations"]) == (f["steps"], f["newton_iterations"])
    assert f["precision_fallbacks"] == d["factorizations"] > 0
    np.testing.assert_allclose(forced.curvature, double.curvature, rtol=0, atol=1e-9 * np.abs(double.curvature).max())


def test_lagged_simplified_stop_leaves_converged_states(monkeypatch):
    """In 3D, after a lagged GMRES increment (preconditioned by the kept factorization P of an
    older Jacobian, not found stale), Newton estimates the simplified correction by
    P^-1 R(x_k+1) and stops on it when it is below NewtonSettings.lagged_check_margin * tol.
    Reference: at every state so accepted the exact Newton increment (the Jacobian assembled
    there and factorized afresh in double precision, apart from the run's own factorizations:
    test_solve_linear._run_with_exact_increments) is below twice the tolerance, as for the exact simplified stop (tests/test_solve_linear.py);
    and the run without the lagged check (margin 0) takes the same steps and more Newton
    iterations, with a curvature history equal to 1e-7 of its peak. The quarter strip's swell
    stage (0-360 s, the benchmark's run): its lagged stops come late, at 89, 140-150, 195, 276
    and 285 s (measured; a shorter run takes other steps and met one)."""
    from test_solve_linear import _run_with_exact_increments

    from groovemorph.solve.newton import NewtonSettings
    from groovemorph.solve.stepping import StepSettings

    d = load(example_path("movie_s2_strip"))
    strip = shorten(dataclasses.replace(d, symmetry=Symmetry(x=True, y=True)), 360.0)
    lagged, exact = _run_with_exact_increments(strip, monkeypatch,
                                               lambda rep, problem: rep.simplified and not problem.simplified_exact,
                                               SETTINGS_3D)
    off = simulate(strip, dataclasses.replace(
        SETTINGS_3D, stepping=StepSettings(scheme="bdf2", newton=NewtonSettings(lagged_check_margin=0.0))))
    assert lagged.ok and off.ok
    s, f = lagged.summary, off.summary
    print(f"lagged stops {len(exact)}, largest exact increment {max(exact, default=0):.2e}, "
          f"its {s['newton_iterations']} / {f['newton_iterations']}")
    assert len(exact) >= 4 and max(exact) < 2 * NewtonSettings().tol
    assert s["steps"] == f["steps"] and s["newton_iterations"] < f["newton_iterations"]
    np.testing.assert_allclose(lagged.curvature, off.curvature, rtol=0, atol=1e-7 * np.abs(off.curvature).max())
