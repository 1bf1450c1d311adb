"""The step equations assembled by the compiled element loops (solve/assembly.py, kernel2d.py,
kernel3d.py; Discretization(assembly="numba"), the default since 0.7) against NGSolve's
assembly of forms.py: two independent computations of the same residual and Jacobian.

References: agreement to round-off (1e-12 relative, field block by field block) at perturbed,
swollen states with the variable-step BDF2 levels -- graded plane-strain sections (PDMS, and
pasta on a half model with its symmetry plane) and a 3D strip of curved (second-order)
tetrahedra; whole runs take the same steps and Newton iterations with curvatures equal to
1e-9 of the peak (2D) and 1e-8 (3D, where GMRES's stopping sees the round-off)."""
import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp

from groovemorph.errors import GroovemorphError
from groovemorph.inverse.strip_law import StripSpec, strip_design
from groovemorph.materials import preset
from groovemorph.mesh import mesh_2d, mesh_3d
from groovemorph.solve.discretization import resolve_assembly
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.simulate import SolverSettings, build_mesh, simulate
from groovemorph.solve.stepping import StepSettings

from test_solve_forms import residual_and_jacobian


def _design(material="pdms", half=False, end=20.0, width=None):
    spec = StripSpec(material=preset(material), thickness=1.5, end_time=end, n_grooves=2,
                     **({"strip_width": width} if width else {}))
    return strip_design(spec, 1.0, 1.5, 0.75, name="assembly", half=half)


def _mesh(dim, material="pdms", half=False):
    design = _design(material, half, width=2.0 if dim == 3 else None)
    if dim == 2:
        return build_mesh(design, SolverSettings(dim=2, size=0.5, min_size=1 / 32))
    return build_mesh(design, SolverSettings(dim=3, size=1.0))


def _curved_mesh():
    """The cone-sector example (an annulus sector: arcs) on second-order curved tetrahedra."""
    from groovemorph.design import load
    from groovemorph.examples import example_path

    mesh = mesh_3d(load(example_path("cone_sector")), size=6.0, groove_size=4.0, order=2)
    assert mesh.GetCurveOrder() == 2
    return mesh


def _at_perturbed_state(problem, seed):
    """Residual and Jacobian of ``problem`` at a deformed, partly swollen state, one BDF2 step
    (dt 0.7 s after 0.5 s) from two other such levels."""
    rng = np.random.default_rng(seed)
    x0 = problem.initial_vector()
    levels = []
    for amp_u, amp_w in ((2e-3, 0.3), (1e-3, 0.2), (0.0, 0.1)):
        x = x0.copy()
        for rg, amp in ((problem.range_u, amp_u), (problem.range_mu, 0.05), (problem.range_w, amp_w)):
            x[rg.start:rg.stop] += amp * rng.standard_normal(rg.stop - rg.start)
        levels.append(x)
    x, x_old, x_old2 = levels
    problem.set_levels(x_old, 0.7, x_old2, 0.5)
    return residual_and_jacobian(problem, x)


@pytest.mark.parametrize("case,material", [("section", "pdms"), ("half section", "pasta"), ("strip 3D", "pdms"),
                                           ("curved 3D", "pasta")])
def test_numba_assembly_equals_ngsolve_assembly(case, material):
    mesh = _curved_mesh() if case == "curved 3D" else _mesh(2 if "section" in case else 3, material, "half" in case)
    out = {}
    for assembly in ("numba", "ngsolve"):
        problem = GelProblem(mesh, preset(material), Discretization(assembly=assembly))
        assert problem.assembly == assembly
        out[assembly] = _at_perturbed_state(problem, 11)
    (r1, j1), (r2, j2) = out["numba"], out["ngsolve"]
    assert np.all(np.isfinite(r1)) and np.linalg.norm(r1) > 0
    assert np.linalg.norm(r1 - r2) <= 1e-12 * np.linalg.norm(r2)
    assert sp.linalg.norm(j1 - j2) <= 1e-12 * sp.linalg.norm(j2)
    # every field's block, not only the dominant mechanics one (their scales differ by 1e8)
    for rg_r in (problem.range_u, problem.range_mu, problem.range_w):
        rows = slice(rg_r.start, rg_r.stop)
        assert np.linalg.norm((r1 - r2)[rows]) <= 1e-12 * np.linalg.norm(r2[rows]) + 1e-300
        for rg_c in (problem.range_u, problem.range_mu, problem.range_w):
            cols = slice(rg_c.start, rg_c.stop)
            block = j2[rows, cols]
            assert sp.linalg.norm(j1[rows, cols] - block) <= 1e-12 * sp.linalg.norm(block) + 1e-300


@pytest.mark.parametrize("dim", [2, 3])
def test_whole_runs_agree(dim):
    """Reference: the same run with NGSolve's assembly -- same steps and iterations, the
    curvature history to 1e-9 (2D) or 1e-8 (3D) of its peak (the assemblies differ by
    round-off only; in 3D the lagged GMRES's stopping test sees it)."""
    design = _design(end=20.0, width=2.0 if dim == 3 else None)
    runs = {}
    for assembly in ("numba", "ngsolve"):
        sizes = dict(size=0.5, min_size=1 / 32) if dim == 2 else dict(size=1.0)
        settings = SolverSettings(dim=dim, **sizes, frames=0, checkpoint_every=0,
                                  discretization=Discretization(assembly=assembly), stepping=StepSettings())
        runs[assembly] = simulate(design, settings)
    a, b = runs["numba"], runs["ngsolve"]
    assert a.ok and b.ok
    assert a.summary["solver"]["assembly_used"] == "numba" and b.summary["solver"]["assembly_used"] == "ngsolve"
    assert len(a.times) == len(b.times) and np.allclose(a.times, b.times, rtol=1e-12)
    assert a.summary["newton_iterations"] == b.summary["newton_iterations"]
    peak = np.max(np.abs(b.curvature))
    assert peak > 5e-4   # it bends (20 s of swelling: 8.5e-4 /mm in 3D, more in plane strain)
    assert np.max(np.abs(a.curvature - b.curvature)) <= (1e-9 if dim == 2 else 1e-8) * peak


def test_assembly_setting_resolution():
    design = _design()
    mesh = build_mesh(design, SolverSettings(dim=2, size=0.5, min_size=1 / 32))
    mat = preset("pdms")
    assert GelProblem(mesh, mat).assembly == "numba"                       # "auto" on a plane section
    assert GelProblem(_mesh(3), mat).assembly == "numba"                   # and on a 3D mesh
    assert GelProblem(mesh, mat, Discretization(width="free")).assembly == "ngsolve"
    assert GelProblem(mesh, mat, Discretization(quadrature_degree=2)).assembly == "ngsolve"
    assert resolve_assembly(Discretization(), axisymmetric=True) == "ngsolve"      # disks: NGSolve's forms
    with pytest.raises(GroovemorphError, match="the plain problem"):
        GelProblem(mesh, mat, Discretization(assembly="numba", mixed=True))
    with pytest.raises(GroovemorphError, match="expected one of"):
        GelProblem(mesh, mat, Discretization(assembly="fortran"))
    # quadrilaterals (mesh_2d(quads=True)): "auto" falls back to NGSolve, "numba" says why
    quads = mesh_2d(design, size=0.5, min_size=1 / 32, quads=True)
    assert GelProblem(quads, mat).assembly == "ngsolve"
    with pytest.raises(GroovemorphError, match="triangles only"):
        GelProblem(quads, mat, Discretization(assembly="numba"))


def test_cache_keys_ignore_the_assembly():
    from groovemorph.solve.simulate import key_settings_dict

    a = SolverSettings(discretization=Discretization(assembly="numba"))
    b = SolverSettings(discretization=Discretization(assembly="ngsolve"))
    assert key_settings_dict(a) == key_settings_dict(b) == key_settings_dict(SolverSettings())
    assert dataclasses.asdict(a) != dataclasses.asdict(b)
