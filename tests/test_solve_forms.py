"""NGSolve's step equations (forms.py; Discretization(assembly="ngsolve"), the default before
0.7, tests/test_solve_assembly.py for the compiled loops) built from the closed-form P and mu~
(physics.gel.piola_from, mixing_potential, elastic_potential; the default) against the ones
NGSolve derives by symbolic differentiation of the free energy: two independent computations
of the same residual and Jacobian. Reference: agreement to round-off (1e-12 relative) at a perturbed,
swollen state, in plane strain and 3D, with both placements of the elastic coupling."""
import shutil
from pathlib import Path

import numpy as np
import ngsolve as ngs
import pytest
import scipy.sparse as sp

from groovemorph.inverse.strip_law import StripSpec, strip_design
from groovemorph.materials import preset
from groovemorph.solve.forms import gel_forms
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.simulate import SolverSettings, build_mesh


def _mesh(dim):
    """A two-groove PDMS strip (2D section, or 3D solid 2 mm wide), coarse."""
    sp_ = StripSpec(material=preset("pdms"), thickness=1.5, end_time=10.0, n_grooves=2, strip_width=2.0)
    design = strip_design(sp_, 1.0, 1.5, 0.75, name="forms", half=False)
    return build_mesh(design, SolverSettings(dim=dim, size=0.5 if dim == 2 else 1.0, min_size=0.125 if dim == 2 else None))


def _perturbed(pb, seed, amp_u):
    """A deformed, partly swollen state of ``pb`` (random perturbation of the as-made one),
    with the as-made state as the previous step and dt = 3 s."""
    rng = np.random.default_rng(seed)
    x = pb.initial_vector()
    for rg, amp in ((pb.range_u, amp_u), (pb.range_mu, 0.1), (pb.range_w, 0.3)):
        x[rg.start:rg.stop] += amp * rng.random(rg.stop - rg.start)
    pb.gf_old.vec.FV().NumPy()[:] = pb.initial_vector()
    pb.dt.Set(3.0)
    return x


def _csr(m):
    rows, cols, vals = m.COO()
    return sp.csr_matrix((np.array(vals), (np.array(rows), np.array(cols))), shape=(m.height, m.width))


def residual_and_jacobian(pb, x):
    """pb's step residual (numpy) and Jacobian (scipy CSR) at the state ``x``."""
    g = pb.gf.vec
    g.FV().NumPy()[:] = x
    r = g.CreateVector()
    pb.form.Apply(g, r)
    pb.form.AssembleLinearization(g)
    return r.FV().NumPy().copy(), _csr(pb.form.mat)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("lumped", [True, False])
def test_closed_form_equals_symbolic_derivative(dim, lumped):
    mat = preset("pdms")
    mesh = _mesh(dim)
    pb = GelProblem(mesh, mat, Discretization(lumped_coupling=lumped))
    x = _perturbed(pb, 7, 1e-3)
    pb.damping.Set(1e-3)
    forms = [gel_forms(pb.X, mat, pb.gf_old, pb.dt, dim, compile_cf=True, lumped_coupling=lumped,
                       damping=pb.damping, closed_form=cf) for cf in (True, False)]
    g = pb.gf.vec
    g.FV().NumPy()[:] = x
    res, mats = [], []
    for a in forms:
        r = g.CreateVector()
        a.Apply(g, r)
        res.append(r.FV().NumPy().copy())
        a.AssembleLinearization(g)
        mats.append(_csr(a.mat))
    assert np.all(np.isfinite(res[0])) and np.linalg.norm(res[0]) > 0
    assert np.linalg.norm(res[0] - res[1]) <= 1e-12 * np.linalg.norm(res[1])
    assert sp.linalg.norm(mats[0] - mats[1]) <= 1e-12 * sp.linalg.norm(mats[1])


@pytest.mark.parametrize("dim", [2, 3])
def test_quadrature_degree_option(dim):
    """Reference: NGSolve's default rule for these P2 integrands is degree 4, so
    ``quadrature_degree=4`` must give the default residual to 1e-13; degree 2 (3 points per
    triangle, 4 per tetrahedron: the option's use) must give a different one."""
    mat = preset("pdms")
    mesh = _mesh(dim)
    res = {}
    for q in (None, 4, 2):
        pb = GelProblem(mesh, mat, Discretization(quadrature_degree=q, assembly="ngsolve"))
        x = _perturbed(pb, 3, 1e-2)
        g = pb.gf.vec
        g.FV().NumPy()[:] = x
        r = g.CreateVector()
        pb.form.Apply(g, r)
        res[q] = r.FV().NumPy().copy()
    assert np.linalg.norm(res[4] - res[None]) <= 1e-13 * np.linalg.norm(res[None])
    assert np.linalg.norm(res[2] - res[None]) > 1e-6 * np.linalg.norm(res[None])


@pytest.mark.skipif(not (shutil.which("ngscxx") and shutil.which("c++")), reason="no C++ compiler for compile='real'")
def test_real_compiled_forms_equal_the_interpreted_ones():
    """Reference: the forms with NGSolve's Compile (True); compiled to C++ ("real", what
    compile="auto" picks for large 3D meshes) the residual and Jacobian agree to 1e-12."""
    mat = preset("pdms")
    mesh = _mesh(2)
    res, mats = [], []
    for comp in (True, "real"):
        pb = GelProblem(mesh, mat, Discretization(compile=comp, assembly="ngsolve"))
        assert pb.compile == comp
        r, m = residual_and_jacobian(pb, _perturbed(pb, 5, 1e-2))
        res.append(r)
        mats.append(m)
    assert np.linalg.norm(res[1] - res[0]) <= 1e-12 * np.linalg.norm(res[0])
    assert sp.linalg.norm(mats[1] - mats[0]) <= 1e-12 * sp.linalg.norm(mats[0])


def test_compile_auto_resolution(monkeypatch):
    """'auto' compiles to C++ in the background from COMPILE_REAL_DOFS dofs (2D and 3D) and
    only when the compiler wrapper is found; explicit values pass; anything else is refused."""
    import groovemorph.solve.discretization as gp

    monkeypatch.setattr(shutil, "which", lambda name: f"/usr/bin/{name}")
    for dim in (2, 3):
        assert gp.resolve_compile("auto", gp.COMPILE_REAL_DOFS, dim) == "background"
        assert gp.resolve_compile("auto", gp.COMPILE_REAL_DOFS - 1, dim) is True
    assert gp.resolve_compile(False, 10 ** 6, 3) is False and gp.resolve_compile("real", 10, 2) == "real"
    assert gp.resolve_compile("background", 10, 2) == "background"
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert gp.resolve_compile("auto", 10 ** 6, 3) is True
    with pytest.raises(Exception, match="compile"):
        gp.resolve_compile("fast", 10, 2)


def test_compile_auto_falls_back_when_the_compiler_fails(monkeypatch):
    """'auto' chose C++ but setting it up fails: the problem is built with NGSolve's Compile
    instead and says so; an explicit 'real' lets the error through."""
    import groovemorph.solve.problem as gp

    real_forms = gp.gel_forms

    def failing(*a, compile_cf=True, **k):
        if compile_cf in ("real", "background"):
            raise RuntimeError("compiler failed")
        return real_forms(*a, compile_cf=compile_cf, **k)

    monkeypatch.setattr(gp, "gel_forms", failing)
    monkeypatch.setattr("groovemorph.solve.discretization.COMPILE_REAL_DOFS", 0)
    monkeypatch.setattr(shutil, "which", lambda name: f"/usr/bin/{name}")
    mesh = _mesh(3)
    assert GelProblem(mesh, preset("pdms"), Discretization(compile="auto", assembly="ngsolve")).compile is True
    with pytest.raises(RuntimeError, match="compiler failed"):
        GelProblem(mesh, preset("pdms"), Discretization(compile="real", assembly="ngsolve"))


def _compiled_libraries():
    """C++ form libraries NGSolve has loaded into this process (its temporary build folders)."""
    with open("/proc/self/maps") as fh:
        return {ln.split()[-1] for ln in fh if "ngsolve_tmp" in ln and ln.rstrip().endswith(".so")}


@pytest.mark.skipif(not (shutil.which("ngscxx") and shutil.which("c++") and Path("/proc/self/maps").exists()),
                    reason="no C++ compiler for compile='background' (or no /proc to see its libraries)")
def test_background_compilation_switches_to_the_cxx_forms():
    """Reference: the forms with NGSolve's Compile (True). compile="background" builds at once
    on them and loads the C++ code of the three pointer-free forms (mechanics, flux,
    constitutive law) when it is ready (seen as three new libraries in the process's memory
    map; waited for up to 600 s: a loaded machine compiles slowly): residual and Jacobian equal to 1e-12 before and after."""
    import time

    mat = preset("pdms")
    mesh = _mesh(2)
    ref = GelProblem(mesh, mat, Discretization(compile=True, assembly="ngsolve"))
    before = _compiled_libraries()
    bg = GelProblem(mesh, mat, Discretization(compile="background", assembly="ngsolve"))
    assert bg.compile == "background"
    x = _perturbed(ref, 5, 1e-2)
    assert np.array_equal(_perturbed(bg, 5, 1e-2), x)

    r0, m0 = residual_and_jacobian(ref, x)
    results = [residual_and_jacobian(bg, x)]
    deadline = time.monotonic() + 600   # ~4-12 s normally; generous for a loaded machine
    while len(_compiled_libraries() - before) < 3 and time.monotonic() < deadline:
        time.sleep(0.5)
    assert len(_compiled_libraries() - before) >= 3, "the C++ forms were not loaded within 600 s"
    results.append(residual_and_jacobian(bg, x))
    for r, m in results:
        assert np.linalg.norm(r - r0) <= 1e-12 * np.linalg.norm(r0)
        assert sp.linalg.norm(m - m0) <= 1e-12 * sp.linalg.norm(m0)


def test_stabilization_adds_exactly_the_damping_force():
    """The viscous stabilization lives in a second form (ordinary steps assemble no damping
    term). Reference: the damped residual minus the plain one is damping/dt * M (u - u_n),
    M the mass matrix of u's space assembled on its own, to 1e-10 of it (the damping raised
    to 100 MPa s/mm^2 so that the force is not lost in the round-off of the residual);
    switching back gives the plain residual bit for bit, and the kept factorization is
    dropped at each switch."""
    mat = preset("pdms")
    pb = GelProblem(_mesh(2), mat, Discretization(compile=True))
    assert pb.damping_value > 0
    pb.damping.Set(100.0)
    x = _perturbed(pb, 5, 1e-2)
    g = pb.gf.vec

    def residual():
        g.FV().NumPy()[:] = x
        r = g.CreateVector()
        pb.form.Apply(g, r)
        return r.FV().NumPy().copy()

    plain = residual()
    pb.form.AssembleLinearization(g)
    pb.factorize()
    assert pb._inverse is not None
    assert pb.stabilize(True) and pb._inverse is None
    damped = residual()
    assert not pb.stabilize(False)
    again = residual()
    (u, _, _), (v, _, _) = pb.X.TnT()
    mass = ngs.BilinearForm(pb.X)
    mass += ngs.InnerProduct(u, v) * ngs.dx
    mass.Assemble()
    du = g.CreateVector()
    du.FV().NumPy()[:] = x - pb.gf_old.vec.FV().NumPy()
    expected = 100.0 / 3.0 * (mass.mat * du).Evaluate().FV().NumPy()
    assert np.linalg.norm(expected) > 1e-3 * np.linalg.norm(plain)
    assert np.linalg.norm(damped - plain - expected) <= 1e-10 * np.linalg.norm(expected)
    assert np.array_equal(again, plain)
