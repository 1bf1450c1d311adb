"""Axisymmetric gel problems: a free cylinder reaches the analytic free-swelling equilibrium;
the disk swelling curve of Fig. 2A rises monotonically to the equilibrium stretch."""
import numpy as np
import pytest

from groovemorph.materials import PRESETS
from groovemorph.physics.gel import free_swelling
from groovemorph.solve.disk import disk_swelling
from groovemorph.solve.stepping import StepSettings


@pytest.mark.parametrize("scheme", ["euler", "bdf2"])
@pytest.mark.parametrize("name,end", [("pdms", 2e5), ("pasta", 2e6)])
def test_cylinder_reaches_free_swelling_equilibrium(name, end, scheme):
    """Reference: analytic free swelling; R/R0 -> lambda to 1e-6 (the exact field u = (lambda-1) X
    is in the P2 space, hoop term included), by either time scheme."""
    mat = PRESETS[name]
    # 0.1 mm: on coarser meshes the corner where the axis meets the exposed top face goes
    # near-singular on the way (test below; a 6-triangle mesh even finds a spurious
    # non-uniform state: the (ln J^e)^2 energy is not convex)
    r = disk_swelling(mat, radius=1.0, thickness=1.0, end=end, size=0.1, edge_size=0.1,
                      stepping=StepSettings(dt_max=end / 10, scheme=scheme))
    assert r.radius_ratio[-1] == pytest.approx(free_swelling(mat).stretch, rel=1e-6)


def test_a_failed_solve_says_where():
    """On a 0.2 mm mesh of the same PDMS cylinder the Jacobian has a mode at the vertex where
    the axis meets the exposed top face whose singular value falls from 4e-4 to 5e-5 on the
    way to equilibrium (Euler's path, near 3,000 s) and through zero on BDF2's (2,765 s;
    docs/model.md, "Time stepping"; on a 0.1 mm mesh it stays at the corner's scale). Reference:
    that analysis -- the run stops with a ConvergenceError that names the time, the field and
    the place: the solvent content w at the vertex (0, 1) mm."""
    from groovemorph.errors import ConvergenceError

    with pytest.raises(ConvergenceError, match=r"w \(solvent content\) at the vertex \(0, 1\) mm") as err:
        disk_swelling(PRESETS["pdms"], radius=1.0, thickness=1.0, end=2e5, size=0.2, edge_size=0.2,
                      stepping=StepSettings(dt_max=2e4, scheme="bdf2"))
    assert 2000.0 < err.value.time < 4000.0


def test_pdms_disk_swelling_curve_fig2a():
    """Fig. 2A, PDMS disk H = 0.9 mm (tau = H^2/D = 405 s): R/R0 rises monotonically from 1 and at
    t = tau has covered about half the way to the equilibrium stretch (diffusion through the
    thickness is essentially complete after a few tau)."""
    mat = PRESETS["pdms"]
    r = disk_swelling(mat, radius=5.0, thickness=0.9, end=1215.0, size=0.3, edge_size=0.1)
    assert r.tau == pytest.approx(405.0)
    lam = free_swelling(mat).stretch
    assert r.radius_ratio[0] == 1.0
    assert np.all(np.diff(r.radius_ratio) > -1e-9)
    at_tau = np.interp(r.tau, r.times, r.radius_ratio)
    # measured 0.511 (2026-12-25); a factor 2 in D gives 0.629, a half 0.400: both outside. The
    # transport itself is checked against an independent 1D computation in
    # test_solve_column_diffusion.py; this band only guards the disk's set-up
    assert 0.45 < (at_tau - 1) / (lam - 1) < 0.57
    assert r.radius_ratio[-1] < lam * (1 + 1e-6)


@pytest.mark.parametrize("name", ["pdms", "pasta"])
def test_the_hoop_terms_are_the_derivative_of_the_energy_of_revolution(name):
    """Reference: the mechanics rows of an axisymmetric problem are the derivative of the
    elastic energy of the body of revolution per radian, int psi(F) r dA, written here from the
    paper (Table S3: psi = G/2 (I1 - 3 - 2 ln J) + K/2 ln^2(J/J^s), F = diag(F_rz, 1 + u_r/r)
    with the hoop stretch 1 + u_r/r), independently of forms.py: directional derivatives by
    central differences of that integral (the mechanics' degree-4 rule) agree with the
    residual to 1e-6 at a random deformed, partly swollen state. The equilibrium tests above
    cannot see the hoop term's factor (its stress vanishes at free swelling): a factor 2 on it
    moved Fig. 2A's disk by less than the disk test's band."""
    import ngsolve as ngs
    from netgen.occ import OCCGeometry, Rectangle, X, Y

    from groovemorph.solve.problem import GelProblem

    mat = PRESETS[name]
    face = Rectangle(2.0, 1.0).Face()
    face.edges.name = "exposed"
    face.edges.Min(Y).name = "bottom"
    face.edges.Min(X).name = "axis"
    prob = GelProblem(ngs.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=0.4)), mat, axisymmetric=True)
    rng = np.random.default_rng(7)
    free = np.array(prob.freedofs, dtype=bool)
    x = prob.initial_vector()
    u, w = prob.range_u, prob.range_w
    x[u.start:u.stop] += 0.02 * rng.standard_normal(u.stop - u.start)
    x[w.start:w.stop] += 0.5 * rng.random(w.stop - w.start)          # partly swollen: J^s from 1 to ~1.6
    x[~free & (np.arange(len(x)) < u.stop)] = 0.0                      # u_r = 0 on the axis (and the supports)
    prob.set_levels(x, 1.0)
    prob.gf.vec.FV().NumPy()[:] = x
    res = prob.gf.vec.CreateVector()
    prob.form.Apply(prob.gf.vec, res)
    res = res.FV().NumPy().copy()

    g = ngs.GridFunction(prob.X)
    ur_uz, _, wf = g.components
    grad = ngs.Grad(ur_uz)
    r = ngs.x
    hoop = 1.0 + ur_uz[0] / r
    I1 = (1 + grad[0, 0]) ** 2 + grad[0, 1] ** 2 + grad[1, 0] ** 2 + (1 + grad[1, 1]) ** 2 + hoop ** 2
    J = ((1 + grad[0, 0]) * (1 + grad[1, 1]) - grad[0, 1] * grad[1, 0]) * hoop
    js = mat.phi0 + ngs.exp(wf)
    psi = 0.5 * mat.shear_modulus * (I1 - 3 - 2 * ngs.log(J)) + 0.5 * mat.bulk_modulus * ngs.log(J / js) ** 2

    def energy(vec):
        g.vec.FV().NumPy()[:] = vec
        return ngs.Integrate(psi * r, prob.mesh, order=4)

    rows = free & (np.arange(len(x)) >= u.start) & (np.arange(len(x)) < u.stop)
    for _ in range(3):
        d = np.where(rows, rng.standard_normal(len(x)), 0.0)
        eps = 1e-6 / np.abs(d).max()
        de = (energy(x + eps * d) - energy(x - eps * d)) / (2 * eps)
        assert res @ d == pytest.approx(de, rel=1e-6)
