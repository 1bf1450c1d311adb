"""The side-view measurement line of 3D sheets: the straight edge at y = min for strips, the
smooth-face mid-line for outlines without one (an annulus sector centred on the x axis)."""
import numpy as np
import pytest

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
    assert k_end == pytest.approx(-1 / R, rel=1e-2)
