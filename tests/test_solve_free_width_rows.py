"""The two global rows of the free width (generalized plane strain, Discretization.width =
"free"; solve/forms.py, gel_forms): F33 = 1 + e + k (z - z_c), z_c the section's mid-height
(halfway between its lowest and highest vertex, forms.section_mid_height), and the rows of e
and k are the net force and moment across the width per unit width,

    R_e = int P33 dA,    R_k = int P33 (z - z_c) dA     [MPa mm^2 = N/mm; sign +1, factor 1],

over the reference section, P33 = d psi / d F33 from NGSolve's symbolic differentiation of
the free energy. Reference: an independent computation of both integrals from the state
vector -- the 3 x 3 F = [[1 + Grad u, 0], [0, F33]] and J^s = phi0 + e^w at the Gauss points
of the form's rule (degree 4, 6 per triangle), coordinates and weights mapped in numpy from
the vertices, P33 by physics.gel.first_piola (closed form, numpy); and the closed-form P33 as
an NGSolve CoefficientFunction integrated to exact quadrature (degree 12). The section is a
two-groove PDMS strip: its grooves move the area centroid 0.07 mm below the mid-height, so
the test also pins which z_c the moment row uses."""
import numpy as np
import ngsolve as ngs
import pytest

from groovemorph.design.model import Protocol, Stage
from groovemorph.inverse.strip_law import StripSpec, strip_design
from groovemorph.materials import preset
from groovemorph.physics.gel import first_piola
from groovemorph.physics.protocol import boundary_potential
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.simulate import SolverSettings, build_mesh
from groovemorph.solve.stepping import StepSettings, run

THICKNESS = 1.5   # [mm]


@pytest.fixture(scope="module")
def section():
    """A coarse two-groove PDMS strip section (2D, straight-sided triangles), 1.5 mm thick."""
    spec = StripSpec(material=preset("pdms"), thickness=THICKNESS, end_time=10.0, n_grooves=2, strip_width=2.0)
    design = strip_design(spec, 1.0, 1.5, 0.75, name="width-rows", half=False)
    return build_mesh(design, SolverSettings(dim=2, size=0.5, min_size=0.125))


def _mid_height(mesh):
    """z_c: halfway between the lowest and highest vertex (computed here, not by forms.py)."""
    z = np.array([v.point[1] for v in mesh.vertices])
    return 0.5 * (z.min() + z.max())


def _width_rows(pb, x):
    """The residual rows of e and k at the state ``x`` (a separate vector: pb.gf is untouched)."""
    v = pb.gf.vec.CreateVector()
    v.FV().NumPy()[:] = x
    r = v.CreateVector()
    pb.form.Apply(v, r)
    return r.FV().NumPy()[pb.range_width.start:pb.range_width.stop].copy()


def _independent_integrals(pb, x, degree=4):
    """(int P33, int P33 (z - z_c), int |P33|, int |P33 (z - z_c)|) over the reference section
    by Gauss quadrature of ``degree``: points and weights mapped in numpy from the vertices
    (NGSolve's triangle: reference vertices (1, 0), (0, 1), (0, 0)), Grad u and w of the state's
    FE fields evaluated there, e and k read from ``x``, P33 by physics.gel.first_piola."""
    mesh, mat = pb.mesh, pb.material
    gf = ngs.GridFunction(pb.X)
    gf.vec.FV().NumPy()[:] = x
    ir = ngs.IntegrationRule(ngs.TRIG, degree)
    ref, wref = np.array(ir.points)[:, :2], np.array(ir.weights)
    verts = np.array([v.point for v in mesh.vertices])
    els = np.array([[v.nr for v in el.vertices] for el in mesh.Elements(ngs.VOL)])
    bary = np.column_stack([ref[:, 0], ref[:, 1], 1.0 - ref[:, 0] - ref[:, 1]])
    pts = np.einsum("qa,eai->eqi", bary, verts[els]).reshape(-1, 2)
    a, b, c = (verts[els[:, i]] for i in range(3))
    det = np.abs((a[:, 0] - c[:, 0]) * (b[:, 1] - c[:, 1]) - (a[:, 1] - c[:, 1]) * (b[:, 0] - c[:, 0]))
    weights = (det[:, None] * wref[None, :]).ravel()
    mips = mesh.MapToAllElements(ir, ngs.VOL)
    # the mapped points are NGSolve's evaluation points: same element order and point order
    assert np.abs(ngs.CF((ngs.x, ngs.y))(mips) - pts).max() < 1e-12
    grad_u = ngs.Grad(gf.components[0])(mips).reshape(-1, 2, 2)
    js = mat.phi0 + np.exp(gf.components[2](mips).ravel())
    e, k = x[pb.range_width.start], x[pb.range_width.start + 1]
    lever = pts[:, 1] - _mid_height(mesh)
    f33 = 1.0 + e + k * lever
    p33 = np.empty(len(weights))
    for i in range(len(weights)):
        F = np.eye(3)
        F[:2, :2] += grad_u[i]
        F[2, 2] = f33[i]
        p33[i] = first_piola(mat, F, js[i])[2, 2]
    return (weights @ p33, weights @ (p33 * lever), weights @ np.abs(p33), weights @ np.abs(p33 * lever))


def _closed_form_integrals(pb, x, order):
    """int P33 and int P33 (z - z_c) with P33 = G (F33 - 1/F33) + K ln(J/J^s)/F33 written out as
    an NGSolve CoefficientFunction (J = det(1 + Grad u) F33), integrated to ``order``."""
    mat = pb.material
    gf = ngs.GridFunction(pb.X)
    gf.vec.FV().NumPy()[:] = x
    e, k = x[pb.range_width.start], x[pb.range_width.start + 1]
    lever = ngs.y - _mid_height(pb.mesh)
    f33 = 1.0 + e + k * lever
    jac = ngs.Det(ngs.Id(2) + ngs.Grad(gf.components[0])) * f33
    js = mat.phi0 + ngs.exp(gf.components[2])
    p33 = mat.shear_modulus * (f33 - 1.0 / f33) + mat.bulk_modulus * ngs.log(jac / js) / f33
    return ngs.Integrate(p33, pb.mesh, order=order), ngs.Integrate(p33 * lever, pb.mesh, order=order)


def test_width_rows_are_the_net_force_and_moment_at_a_perturbed_state(section):
    """Reference: the independent integrals of the module docstring at a deformed, partly
    swollen, out-of-equilibrium state (random u up to 1e-2 mm, mu~ + 0.1 MPa, w + 0.3, e = 0.05,
    k = 0.02 /mm). Measured: the rows R_e = 36.65 N/mm and R_k = 0.958 N equal int P33 dA and
    int P33 (z - z_c) dA with sign +1 and factor 1. Tolerances, relative to int |P33| dA = 42.2
    and int |P33 (z - z_c)| dA = 15.3: 1e-12 against first_piola at the form's own Gauss points
    (round-off; measured 5e-16 and 1.4e-16), 1e-8 against the closed form integrated to degree
    12 (quadrature level; measured 2.3e-9 and 4.2e-9). Both rows are far from zero (0.87 and
    0.063 of their scales, asserted over 0.02), and the z_c pinned is the mid-height, 0.068 mm
    above the area centroid: the moment about z (z_c = 0) or about the centroid would be off by
    1.8 and 0.16 of the scale."""
    mat = preset("pdms")
    pb = GelProblem(section, mat, Discretization(width="free"))
    assert pb.free_mask[pb.range_width.start:pb.range_width.stop].all()   # Newton solves these rows
    rng = np.random.default_rng(3)
    x = pb.initial_vector()
    for rg, amp in ((pb.range_u, 1e-2), (pb.range_mu, 0.1), (pb.range_w, 0.3)):
        x[rg.start:rg.stop] += amp * rng.random(rg.stop - rg.start)
    x[pb.range_width.start], x[pb.range_width.start + 1] = 0.05, 0.02
    rows = _width_rows(pb, x)
    force, moment, force_scale, moment_scale = _independent_integrals(pb, x)
    assert abs(rows[0]) > 0.02 * force_scale and abs(rows[1]) > 0.02 * moment_scale
    assert abs(rows[0] - force) <= 1e-12 * force_scale, (rows[0], force)
    assert abs(rows[1] - moment) <= 1e-12 * moment_scale, (rows[1], moment)
    exact_force, exact_moment = _closed_form_integrals(pb, x, order=12)
    assert abs(rows[0] - exact_force) <= 1e-8 * force_scale, (rows[0], exact_force)
    assert abs(rows[1] - exact_moment) <= 1e-8 * moment_scale, (rows[1], exact_moment)
    # the section discriminates the lever arm: mid-height and area centroid differ
    centroid = ngs.Integrate(ngs.y, section) / ngs.Integrate(1.0, section)
    assert _mid_height(section) - centroid > 0.05


def test_width_rows_vanish_after_converged_steps(section):
    """After 10 s of swelling (backward Euler, default stepping: 40 steps, Newton's default
    tolerances) the section is free across the width: the rows of e and k at every accepted
    state, and the independent int P33 dA and int P33 (z - z_c) dA (first_piola at the Gauss
    points) at the last, are below 1e-8 of the last state's int |P33| dA = 0.28 N/mm and
    int |P33 (z - z_c)| dA = 0.12 N (Newton's level; measured: rows at worst 2.4e-11 and
    1.8e-12 over the steps, integrals 2.5e-14 and 7e-14 at the last state), with the width
    swelling and bending (e = 3.5e-3 > 1e-3, k = 6.0e-4 /mm > 1e-4 /mm). At equilibrium the
    rows cannot tell z_c: int P33 = 0 makes every lever arm's moment equal; the perturbed
    state above does."""
    mat = preset("pdms")
    end = 10.0
    pb = GelProblem(section, mat, Discretization(width="free"))
    bc = boundary_potential(mat, Protocol((Stage("swell", end),)))
    worst = np.zeros(2)
    for _, st in run(pb, bc, end, StepSettings(), thickness=THICKNESS):
        worst = np.maximum(worst, np.abs(_width_rows(pb, st.x)))
    assert st.t == pytest.approx(end)
    force, moment, force_scale, moment_scale = _independent_integrals(pb, st.x)
    assert worst[0] <= 1e-8 * force_scale and worst[1] <= 1e-8 * moment_scale, worst
    assert abs(force) <= 1e-8 * force_scale and abs(moment) <= 1e-8 * moment_scale, (force, moment)
    e, k = st.x[pb.range_width.start:pb.range_width.stop]
    assert e > 1e-3 and k > 1e-4, (e, k)
