"""The side-view measurement line of 3D sheets: the straight edge at y = min for strips, the
smooth-face mid-line for outlines without one (an annulus sector centred on the x axis)."""
import numpy as np
import pytest

from groovemorph.analysis.curvature import end_tangent_measure

from groovemorph.mesh import mesh_3d
from groovemorph.solve.measure import MeasureLine
from groovemorph.solve.problem import GelProblem
from groovemorph.validation.cases_3d import cone_design


def test_sector_without_straight_edge_gets_a_mid_line_that_measures_a_circle():
    """Reference: the line's vertices moved onto a circle of radius R in the (x, z) side view;
    the circle fit returns 1/R to 1e-9 and the end tangents within 1 %; the smooth (bottom) face
    being pulled down at the middle makes the grooved (top) face convex: negative."""
    d = cone_design()   # 12-24 mm, 90 deg sector, symmetric about the x axis: no edge at y = min
    problem = GelProblem(mesh_3d(d), d.material)
    line = MeasureLine(problem, d.sheet.thickness, +1)
    ref = line.reference
    assert len(line.vertices) >= 3
    assert np.all(np.abs(ref[:, 2]) < 1e-9)                  # on the smooth face z = 0
    assert np.ptp(ref[:, 1]) < 0.1 * np.ptp(ref[:, 0])       # close to one line along x
    R = 50.0
    x = problem.initial_vector()
    per_comp = (problem.range_u.stop - problem.range_u.start) // 3
    dz = R - np.sqrt(R ** 2 - (ref[:, 0] - ref[:, 0].mean()) ** 2)
    x[problem.range_u.start + 2 * per_comp + line.vertices] = -dz
    k_end, k_fit = line.curvatures(x)
    assert k_fit == pytest.approx(-1 / R, rel=1e-9)
    # the paper's angle / length: 0.95 of the circle's curvature (the 5 % window lines' tangent
    # points at their nominal places), the mean curvature within 1e-2 of it
    m = end_tangent_measure(line.deformed(x), side=line.side)
    assert k_end == m.curvature == pytest.approx(0.95 * m.mean_curvature, rel=1e-12)
    assert 0.9 < m.window_distance / m.length < 1.0
    assert m.mean_curvature == pytest.approx(-1 / R, rel=1e-2)
    assert not line.dense   # the mid-line is not a chain of edges: its vertex polyline is measured


def _state_with_displacement(problem, cf):
    """A full state vector whose displacement is the interpolant of ``cf`` (exact for a
    quadratic: the field is P2), the other fields zero."""
    import ngsolve as ngs

    gf = ngs.GridFunction(problem.X)
    gf.components[0].Set(cf)
    return gf.vec.FV().NumPy().copy()


def test_measure_samples_the_p2_field_along_the_face_exactly():
    """Reference: a displacement quadratic in x (u_z = (x - L/2)^2 / (2 R), u_x = 0), which
    the P2 field holds exactly. The measured outline (0.4) is that parabola at uniform
    reference x, to 1e-12 mm, and its end-tangent curvature equals that of the analytic
    parabola sampled at the same points (to 1e-10)."""
    import ngsolve as ngs

    from groovemorph.analysis.curvature import end_tangent_curvature
    from groovemorph.design import load
    from groovemorph.examples import example_path
    from groovemorph.mesh import mesh_2d
    from groovemorph.solve.measure import MeasureLine

    d = load(example_path("movie_s2_strip"))
    problem = GelProblem(mesh_2d(d, size=0.5, min_size=0.5), d.material)
    L, R = float(np.ptp(problem.vertex_points()[:, 0])), 20.0
    x = _state_with_displacement(problem, ngs.CF((0.0, (ngs.x - L / 2) ** 2 / (2 * R))))
    line = MeasureLine(problem, d.sheet.thickness, +1)
    assert line.dense and line.mirror_x is None
    p = line.deformed(x)
    xs = np.linspace(0.0, L, len(p))
    exact = np.column_stack([xs, (xs - L / 2) ** 2 / (2 * R)])
    assert len(p) == 1025 and np.abs(p - exact).max() < 1e-12
    k_end, _ = line.curvatures(x)
    assert k_end > 0 and k_end == pytest.approx(end_tangent_curvature(exact), rel=1e-10)


def test_frames_hold_the_p2_field_at_edge_midpoints(tmp_path):
    """Reference: a quadratic displacement (exact in P2) on a 3D tet mesh. The VTU frame has
    tetra10 cells (corners, then edge midpoints), the frames reader gives their corners as
    'tetra' too, and the displacement at every midpoint node equals the field there to 1e-12."""
    import ngsolve as ngs

    from groovemorph.analysis.results import load_frame
    from groovemorph.io.frames import FrameWriter
    from groovemorph.solve.stepping import State

    d = cone_design()
    problem = GelProblem(mesh_3d(d), d.material)
    field = lambda X, Y, Z: (0.01 * X * Y, -0.02 * Z * Z + 0.003 * X, 0.001 * X * X)  # noqa: E731
    x = _state_with_displacement(problem, ngs.CF(field(ngs.x, ngs.y, ngs.z)))
    writer = FrameWriter(tmp_path, problem, every=1.0)
    writer(0.0, State(t=0.0, x=x, step=0, dt=1.0, newton_iterations=0), force=True)
    fr = load_frame(tmp_path / "fields_00000.vtu")
    nv = problem.nv
    assert fr.cells["tetra10"].shape == (problem.mesh.ne, 10)
    assert np.array_equal(fr.cells["tetra"], fr.cells["tetra10"][:, :4]) and fr.cells["tetra"].max() < nv
    P = fr.points
    assert len(P) > nv
    assert np.allclose(P[fr.cells["tetra10"][:, 4]], 0.5 * (P[fr.cells["tetra"][:, 0]] + P[fr.cells["tetra"][:, 1]]),
                       atol=1e-9)   # node 4 is the midpoint of corners 0-1 (VTK order)
    exact = np.column_stack(field(*P.T))
    assert np.abs(fr.displacement - exact).max() < 1e-12
