"""Cross-check of the 3D code path against 2D plane strain: the strip's section extruded into one
layer of prisms, its two y faces held at u_y = 0 and sealed (no solvent flux), is the plane-strain
problem solved with 3D kinematics, 3D supports and the prism quadrature. Its solution must be
the 2D one, up to the time-step controller."""
import dataclasses

import numpy as np
import pytest

from groovemorph.design.model import shorten
from groovemorph.design import load
from groovemorph.examples import example_path
from groovemorph.mesh import mesh_2d
from groovemorph.mesh.extrude import extrude_section
from groovemorph.solve.simulate import SolverSettings, simulate
from groovemorph.solve.stepping import StepSettings


@pytest.mark.slow
def test_plane_strain_section_equals_constrained_prism_slab():
    """Reference: the 2D plane-strain run; tolerance 1e-4 of the peak on the whole history (the
    time-step controllers of the two runs pick slightly different steps)."""
    d = shorten(load(example_path("movie_s2_strip")), 120.0)
    # sharp groove corners (0.1 mm fillets would force tiny elements into this uniform section;
    # the cross-check is of the 3D code path, not of the corners)
    d = dataclasses.replace(d, mesh=dataclasses.replace(d.mesh, corner_radius=0.0))
    mesh2 = mesh_2d(d, size=0.5, min_size=0.5)
    mesh3 = extrude_section(mesh2, 0.5, ("symmetry_y", "symmetry_y"))
    # one time scheme for both: the default "auto" takes Euler in 2D and BDF2 in 3D, whose
    # histories differ by 4e-3 of the peak (time-discretization error, measured)
    step = StepSettings(scheme="euler")
    r2 = simulate(d, SolverSettings(dim=2, stepping=step), mesh=mesh2)
    r3 = simulate(d, SolverSettings(dim=3, stepping=step), mesh=mesh3)
    assert r2.ok and r3.ok, (r2.summary["error"], r3.summary["error"])
    peak = r2.curvature.max()
    assert peak > 0.02
    # the adaptive step sequences differ slightly (the 3D error estimate sees more dofs), so compare
    # the histories at the 2D times; the difference is time-discretization error of the controller
    k3 = np.interp(r2.times, r3.times, r3.curvature)
    diff = np.max(np.abs(k3 - r2.curvature)) / peak
    print(f"max |k3D - k2D| / peak = {diff:.2e}")
    assert diff < 1e-4  # measured 7.9e-8 (0.5.0; 1.1e-5 in earlier versions)
