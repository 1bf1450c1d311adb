"""The linear algebra under Newton: refactorization with a fixed sparsity pattern, threads and
the choice of direct solver change nothing but round-off (cross-checks between two independent
computations of the same quantity)."""
import dataclasses

import numpy as np
import pytest

from groovemorph.cli.demo import demo_design
from groovemorph.design.model import shorten
from groovemorph.errors import GroovemorphError
from groovemorph.solve.discretization import pardiso_available, resolve_linear_solver
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.simulate import SolverSettings, build_mesh, simulate

SETTINGS = SolverSettings(dim=2, size=0.5, min_size=1 / 16, frames=1, checkpoint_every=0)


@pytest.fixture(scope="module")
def design():
    """The demo strip (half model, 0.2 mm corners), first 60 s: the ramp, where steps are hardest."""
    return shorten(demo_design(), 60.0)


def _state(problem, scale):
    """A deformed, partly swollen state: the as-made one plus ``scale`` times a fixed pattern."""
    x = problem.initial_vector()
    rng = np.random.default_rng(7)
    u = slice(problem.range_u.start, problem.range_u.stop)
    x[u] += scale * 1e-3 * rng.standard_normal(u.stop - u.start)
    return x


def _jacobian_solve(problem, x, fresh):
    problem.gf.vec.FV().NumPy()[:] = x
    problem.gf_old.vec.FV().NumPy()[:] = problem.initial_vector()
    problem.form.AssembleLinearization(problem.gf.vec)
    rhs = problem.gf.vec.CreateVector()
    problem.form.Apply(problem.gf.vec, rhs)
    if fresh:
        inv = problem.form.mat.Inverse(problem.freedofs, inverse=problem.linear_solver)
    else:
        inv = problem.factorize()
    return (inv * rhs).Evaluate().FV().NumPy().copy()


def test_refactorization_solves_the_new_jacobian(design):
    """Reference: a fresh factorization of the same Jacobian; tolerance 1e-10 relative. The
    updated factorization must use the new matrix: the two states' increments differ by far more."""
    problem = GelProblem(build_mesh(design, SETTINGS), design.material)
    problem.dt.Set(1.0)
    first = _jacobian_solve(problem, _state(problem, 1.0), fresh=False)   # analyses the pattern
    updated = _jacobian_solve(problem, _state(problem, 3.0), fresh=False)  # numeric refactorization only
    exact = _jacobian_solve(problem, _state(problem, 3.0), fresh=True)
    assert np.linalg.norm(updated - exact) < 1e-10 * np.linalg.norm(exact)
    assert np.linalg.norm(first - exact) > 1e-3 * np.linalg.norm(exact)


def test_two_threads_reproduce_one(design):
    """Reference: the single-threaded run; the threaded one takes the same steps and Newton
    iterations and its curvature history agrees to 1e-8 relative (parallel assembly only
    reorders sums)."""
    one = simulate(design, SETTINGS)
    two = simulate(design, dataclasses.replace(SETTINGS, discretization=Discretization(threads=2)))
    assert one.ok and two.ok
    assert (one.summary["steps"], one.summary["newton_iterations"]) == (two.summary["steps"], two.summary["newton_iterations"])
    np.testing.assert_allclose(two.curvature, one.curvature, rtol=1e-8, atol=1e-8 * np.abs(one.curvature).max())


@pytest.mark.skipif(not pardiso_available(), reason="MKL Pardiso not installed (pip install 'groovemorph[pardiso]')")
def test_pardiso_reproduces_umfpack(design):
    """Reference: the UMFPACK run; Pardiso's curvature history agrees to 1e-8 relative."""
    um = simulate(design, dataclasses.replace(SETTINGS, discretization=Discretization(linear_solver="umfpack")))
    pa = simulate(design, dataclasses.replace(SETTINGS, discretization=Discretization(linear_solver="pardiso")))
    assert pa.summary["solver"]["linear_solver_used"] == "pardiso"
    np.testing.assert_allclose(pa.curvature, um.curvature, rtol=1e-8, atol=1e-8 * np.abs(um.curvature).max())


@pytest.mark.skipif(not pardiso_available(), reason="MKL Pardiso not installed (pip install 'groovemorph[pardiso]')")
def test_pardiso_without_refinement_solves_as_umfpack(design):
    """Reference: UMFPACK's solve of the same Jacobian. Pardiso as we configure it (no iterative
    refinement, PARDISO_FLAGS) agrees to 1e-8 relative and leaves a residual below 1e-8 of the
    right-hand side."""
    sols = {}
    for name in ("umfpack", "pardiso"):
        problem = GelProblem(build_mesh(design, SETTINGS), design.material, Discretization(linear_solver=name))
        problem.dt.Set(1.0)
        x = _state(problem, 2.0)
        sols[name] = _jacobian_solve(problem, x, fresh=False)
    problem.gf.vec.FV().NumPy()[:] = sols["pardiso"]
    rhs, out = problem.gf.vec.CreateVector(), problem.gf.vec.CreateVector()
    problem.gf.vec.FV().NumPy()[:] = x
    problem.form.Apply(problem.gf.vec, rhs)
    dx = problem.gf.vec.CreateVector()
    dx.FV().NumPy()[:] = sols["pardiso"]
    out.data = rhs - problem.form.mat * dx
    free = problem.free_mask
    assert np.linalg.norm(out.FV().NumPy()[free]) < 1e-8 * np.linalg.norm(rhs.FV().NumPy()[free])
    assert np.linalg.norm(sols["pardiso"] - sols["umfpack"]) < 1e-8 * np.linalg.norm(sols["umfpack"])


def test_linear_solver_names():
    assert resolve_linear_solver("auto") == ("pardiso" if pardiso_available() else "umfpack")
    assert resolve_linear_solver("umfpack") == "umfpack"
    with pytest.raises(GroovemorphError, match="unknown linear solver"):
        resolve_linear_solver("superlu")
    if not pardiso_available():
        with pytest.raises(GroovemorphError, match=r"pip install 'groovemorph\[pardiso\]'"):
            resolve_linear_solver("pardiso")


def test_reused_factorizations_reproduce_fresh_ones(design):
    """Reference: the run with a fresh factorization per Newton iteration. With reuse (GMRES on
    the exact Jacobian, preconditioned by an earlier factorization) Newton takes the same steps
    and at most 5 % more iterations (an inexact increment: GMRES stops at 1e-6 of its
    preconditioned residual; measured 125 vs 123), the curvature history agrees to 1e-7
    relative, and it factorizes less often than it iterates. Both runs without the simplified
    stop and its chord steps (which need a fresh factorization of the iterate's Jacobian, so
    they would count for the fresh run only: about 26 against 57 iterations here)."""
    from groovemorph.solve.newton import NewtonSettings
    from groovemorph.solve.stepping import StepSettings

    plain = dataclasses.replace(SETTINGS, stepping=StepSettings(newton=NewtonSettings(simplified_check=False)))
    fresh = simulate(design, dataclasses.replace(plain, discretization=Discretization(reuse_factorization=False)))
    reused = simulate(design, dataclasses.replace(plain, discretization=Discretization(reuse_factorization=True)))
    assert fresh.ok and reused.ok
    s, r = fresh.summary, reused.summary
    assert s["steps"] == r["steps"] and abs(r["newton_iterations"] - s["newton_iterations"]) <= 0.05 * s["newton_iterations"]
    assert s["factorizations"] == s["newton_iterations"] and s["krylov_iterations"] == 0
    assert r["factorizations"] < r["newton_iterations"] and r["krylov_iterations"] > 0
    np.testing.assert_allclose(reused.curvature, fresh.curvature, rtol=1e-7, atol=1e-7 * np.abs(fresh.curvature).max())


def test_differenced_jacobian_products_equal_the_assembled_jacobian(design):
    """Reference: the assembled exact Jacobian (NGSolve's linearization) applied to the same
    vectors (a random one at the dofs' scales, and the Newton increment), on the free dofs of a
    deformed, partly swollen state; the forward difference of the residual
    (Discretization.jacobian_products = "differenced") agrees to 1e-6 relative, the GMRES
    tolerance it serves (measured 4.0e-7 and 4.4e-7)."""
    from groovemorph.solve.problem import _DifferencedJacobian
    from groovemorph.solve.stepping import _scales

    problem = GelProblem(build_mesh(design, SETTINGS), design.material)
    problem.dt.Set(1.0)
    problem.gf_old.vec.FV().NumPy()[:] = problem.initial_vector()
    x = _state(problem, 3.0)
    g = problem.gf.vec
    g.FV().NumPy()[:] = x
    r0 = g.CreateVector()
    problem.form.Apply(g, r0)
    problem.form.AssembleLinearization(g)
    free = problem.free_mask
    increment = (problem.form.mat.Inverse(problem.freedofs, inverse="umfpack") * r0).Evaluate().FV().NumPy().copy()
    random = np.random.default_rng(3).standard_normal(problem.ndof) * _scales(problem, 1.0)
    for direction in (random, increment):
        v = g.CreateVector()
        v.FV().NumPy()[:] = direction * free
        g.FV().NumPy()[:] = x
        exact = (problem.form.mat * v).Evaluate().FV().NumPy()[free]
        y = g.CreateVector()
        _DifferencedJacobian(problem, x, r0, _scales(problem, 1.0)).Mult(v, y)
        assert np.linalg.norm(y.FV().NumPy()[free] - exact) < 1e-6 * np.linalg.norm(exact)


def test_differenced_products_reproduce_assembled_ones(design):
    """Reference: the run whose lagged GMRES multiplies by the assembled Jacobian. With
    differenced residuals (Jacobian-free Newton-Krylov) Newton takes the same steps and
    iterations to within 5 %, the curvature history agrees to 1e-7 relative, and the Jacobian is
    assembled only to refactorize (assemblies = factorizations, fewer than the iterations)."""
    runs = {}
    for products in ("assembled", "differenced"):
        disc = Discretization(reuse_factorization=True, jacobian_products=products)
        runs[products] = simulate(design, dataclasses.replace(SETTINGS, discretization=disc))
    a, d = runs["assembled"], runs["differenced"]
    assert a.ok and d.ok
    s, r = a.summary, d.summary
    assert s["steps"] == r["steps"] and abs(r["newton_iterations"] - s["newton_iterations"]) <= 0.05 * s["newton_iterations"]
    assert s["jacobian_assemblies"] == s["newton_iterations"]
    assert r["jacobian_assemblies"] == r["factorizations"] < r["newton_iterations"]
    np.testing.assert_allclose(d.curvature, a.curvature, rtol=1e-7, atol=1e-7 * np.abs(a.curvature).max())


def test_reuse_setting():
    """'auto' switches reuse on from REUSE_AUTO_DOFS[dim] dofs (2D: 150k; 3D: always, where it
    paid at every measured size); anything but a bool or 'auto' is refused."""
    from groovemorph.solve.discretization import REUSE_AUTO_DOFS, resolve_reuse

    assert not resolve_reuse("auto", REUSE_AUTO_DOFS[2] - 1, 2) and resolve_reuse("auto", REUSE_AUTO_DOFS[2], 2)
    assert resolve_reuse("auto", max(REUSE_AUTO_DOFS[3], 1000), 3)
    assert resolve_reuse(True, 10, 2) and not resolve_reuse(False, 10 ** 7, 3)
    with pytest.raises(GroovemorphError, match="reuse_factorization"):
        resolve_reuse("yes", 10, 2)
    from groovemorph.solve.discretization import resolve_products
    assert resolve_products("auto") == "differenced" and resolve_products("assembled") == "assembled"
    with pytest.raises(GroovemorphError, match="jacobian_products"):
        resolve_products("matrix-free")


def test_cache_keys_ignore_roundoff_and_later_fields_at_their_old_value():
    """Cache keys (strip laws, verified runs, sweeps) hash key_settings_dict. Reference: the
    solver block of a summary.json written before ``quadrature_degree`` existed must give the
    same key as today's defaults (compile "auto" then, True before), with threads, direct
    solver, reuse and compilation changed (round-off only); a non-default quadrature degree
    must give another key."""
    from groovemorph.solve.simulate import key_settings_dict, settings_dict, without_roundoff

    old = settings_dict(SolverSettings())
    del old["discretization"]["quadrature_degree"]
    del old["discretization"]["jacobian_products"]          # added in session 8 (round-off only)
    old["discretization"].update(threads=2, linear_solver="umfpack", reuse_factorization=True, compile=True)
    old["linear_solver_used"] = "umfpack"
    old["compile_used"] = "real"
    assert without_roundoff(old) == key_settings_dict(SolverSettings())
    q2 = SolverSettings(discretization=Discretization(quadrature_degree=2))
    assert key_settings_dict(q2) != key_settings_dict(SolverSettings())


def test_cache_keys_of_euler_runs_made_before_the_time_scheme_existed():
    """Reference: a groovemorph 0.1 solver block (backward Euler, no ``scheme``, js_tol 1e-2
    written out; here with today's curvature measure) keys like today's 2D default (scheme
    "auto" = Euler in 2D, js_tol None) and an explicit Euler run, and unlike a BDF2 run (other
    numerics: a cached Euler strip law is not reused for a BDF2 request); the 3D default keys
    as BDF2, and summaries record "auto" as the scheme it ran."""
    from groovemorph.solve.simulate import key_settings_dict, settings_dict, without_roundoff
    from groovemorph.solve.stepping import StepSettings

    old = settings_dict(SolverSettings())
    assert old["stepping"]["scheme"] == "euler"
    del old["stepping"]["scheme"]
    old["stepping"]["js_tol"] = 1e-2
    assert without_roundoff(old) == key_settings_dict(SolverSettings())
    assert without_roundoff(old) == key_settings_dict(SolverSettings(stepping=StepSettings(scheme="euler")))
    assert without_roundoff(old) != key_settings_dict(SolverSettings(stepping=StepSettings(scheme="bdf2")))
    assert key_settings_dict(SolverSettings(dim=3)) == key_settings_dict(SolverSettings(dim=3, stepping=StepSettings(scheme="bdf2")))
    assert settings_dict(SolverSettings(dim=3))["stepping"]["scheme"] == "bdf2"


def _run_with_exact_increments(design, monkeypatch, which, settings=SETTINGS):
    """simulate(design, settings), and the exact Newton increment (the Jacobian assembled there
    and factorized afresh, apart from the run's own kept factorizations; max over the dofs, in
    their scales) at every accepted Newton state whose report satisfies ``which(report,
    problem)``."""
    from groovemorph.solve import stepping

    orig = stepping.newton
    exact = []

    def spy(problem, x, scales, settings):
        x_new, rep = orig(problem, x, scales, settings)
        if which(rep, problem):
            g = problem.gf.vec
            g.FV().NumPy()[:] = x_new
            res = g.CreateVector()
            problem.form.Apply(g, res)
            problem.form.AssembleLinearization(g)   # form.mat is assembled afresh before every use
            inv = problem.form.mat.Inverse(problem.freedofs, inverse=problem.linear_solver)
            exact.append(np.max(np.abs((inv * res).Evaluate().FV().NumPy()) / scales))
        return x_new, rep

    monkeypatch.setattr(stepping, "newton", spy)
    result = simulate(design, settings)
    monkeypatch.undo()
    return result, exact


def test_simplified_newton_stop_leaves_converged_states(design, monkeypatch):
    """Newton may stop when the simplified correction J(x_k)^-1 R(x_k+1) (one solve with the
    factorization at hand) is below its tolerance (NewtonSettings.simplified_check). Reference:
    the exact Newton increment at each state so accepted (a Jacobian assembled and factorized
    there) is below twice the tolerance, 2e-7 of the dofs' scales (the correction is made with
    J(x_k), the check with J(x_k+1): since 0.4.2's trajectory one of 37 states reads 1.56e-7,
    the others below 6e-8); and the run without the
    simplified stop takes the same steps and more Newton iterations, with a curvature history
    equal to 1e-7 relative (the two stop within Newton's tolerance of the same solutions)."""
    from groovemorph.solve.newton import NewtonSettings
    from groovemorph.solve.stepping import StepSettings

    fast, exact = _run_with_exact_increments(design, monkeypatch, lambda rep, _: rep.simplified)
    full = simulate(design, dataclasses.replace(SETTINGS, stepping=StepSettings(newton=NewtonSettings(simplified_check=False))))
    assert fast.ok and full.ok
    assert len(exact) >= 5 and max(exact) < 2 * NewtonSettings().tol
    s, f = fast.summary, full.summary
    assert s["steps"] == f["steps"] and s["newton_iterations"] < f["newton_iterations"]
    np.testing.assert_allclose(fast.curvature, full.curvature, rtol=1e-7, atol=1e-7 * np.abs(full.curvature).max())


def test_chord_steps_leave_converged_states(design, monkeypatch):
    """After a full Newton step, Newton goes on with quasi-Newton (Broyden-updated chord) steps
    on the factorization at hand while they contract (NewtonSettings.chord_contraction).
    Reference: at every state accepted after chord steps the exact Newton increment (a
    Jacobian assembled and factorized there) is below twice Newton's tolerance, 2e-7 of the
    dofs' scales (as for the simplified stop, above: the same state reads 1.56e-7); the run
    without chord steps takes the same steps and more exact iterations, with a curvature
    history equal to 1e-7 relative; cache keys ignore the setting."""
    from groovemorph.solve.newton import NewtonSettings
    from groovemorph.solve.simulate import key_settings_dict
    from groovemorph.solve.stepping import StepSettings

    chord, exact = _run_with_exact_increments(design, monkeypatch, lambda rep, _: rep.converged and rep.chord_iterations)
    plain_settings = dataclasses.replace(SETTINGS, stepping=StepSettings(newton=NewtonSettings(chord_contraction=0.0)))
    plain = simulate(design, plain_settings)
    assert chord.ok and plain.ok
    assert len(exact) >= 3 and max(exact) < 2 * NewtonSettings().tol
    c, p = chord.summary, plain.summary
    assert c["chord_iterations"] > 0 and p["chord_iterations"] == 0
    assert c["steps"] == p["steps"] and c["newton_iterations"] < p["newton_iterations"]
    np.testing.assert_allclose(chord.curvature, plain.curvature, rtol=1e-7, atol=1e-7 * np.abs(plain.curvature).max())
    assert key_settings_dict(plain_settings) == key_settings_dict(SETTINGS)
    no_broyden = dataclasses.replace(SETTINGS, stepping=StepSettings(newton=NewtonSettings(broyden=False)))
    assert key_settings_dict(no_broyden) == key_settings_dict(SETTINGS)


def test_cache_keys_of_runs_with_the_old_curvature_measure_do_not_match():
    """Half and quarter models measure the whole strip's mirrored outline since 0.3, the P2
    field sampled densely since 0.4 (solve/measure.py), the paper's angle over the whole length
    since 0.8 (analysis/curvature.py): a solver block written before (no ``curvature_measure``,
    or 3) must key differently, so cached curvatures of an old measure
    are never reused."""
    from groovemorph.solve.simulate import CURVATURE_MEASURE, key_settings_dict, settings_dict, without_roundoff

    old = settings_dict(SolverSettings())
    assert old["curvature_measure"] == CURVATURE_MEASURE == 4
    assert without_roundoff({**old, "curvature_measure": 3}) != key_settings_dict(SolverSettings())
    del old["curvature_measure"]
    assert without_roundoff(old) != key_settings_dict(SolverSettings())
