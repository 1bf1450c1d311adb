"""The section extruded into prisms (mesh/extrude.py): layers, volumes and named faces."""
import dataclasses

import numpy as np
import pytest

from groovemorph.design import load
from groovemorph.design.model import Symmetry
from groovemorph.examples import example_path
from groovemorph.mesh import boundary_measures, mesh_2d, mesh_volume
from groovemorph.mesh.extrude import extrude_section, width_layers


def test_width_layers_are_graded_toward_the_exposed_ends():
    """Reference: the boundary-layer law h_k = min_size * growth**k (mesh2d.layer_heights) from
    each graded end, the rest divided evenly into layers of at most ``size``; exact to 1e-12."""
    ys = width_layers(5.0, 0.125, 1.0, 1.35)
    h = np.diff(ys)
    assert ys[0] == 0.0 and ys[-1] == pytest.approx(5.0, abs=1e-12)
    assert h[:3] == pytest.approx([0.125, 0.125 * 1.35, 0.125 * 1.35 ** 2], rel=1e-12)
    assert h[::-1][:3] == pytest.approx(h[:3], rel=1e-12)          # symmetric: both ends exposed
    assert h.max() <= 1.0 + 1e-12
    one = width_layers(2.5, 0.125, 0.5, graded=(True, False))
    assert np.diff(one)[0] == pytest.approx(0.125) and np.diff(one)[-1] > 0.3   # graded at y = 0 only
    assert np.diff(width_layers(0.5, 0.125, 1.0, graded=(False, False))).tolist() == pytest.approx([0.5])


def test_extruded_section_keeps_volume_and_names_its_faces():
    """Invariants: volume = section area x width, the y faces' areas = the section's area, the
    exposed area = exposed edge length x width + the exposed y face (all to 1e-10 relative)."""
    d = load(example_path("movie_s2_strip"))
    d = dataclasses.replace(d, symmetry=Symmetry(x=True, y=False),
                            mesh=dataclasses.replace(d.mesh, corner_radius=0.0))
    m2 = mesh_2d(d, size=1.0, min_size=0.25)
    ys = width_layers(2.5, 0.25, 1.0, graded=(True, False))
    m3 = extrude_section(m2, ys, ("exposed", "symmetry_y"))
    area, edges = mesh_volume(m2), boundary_measures(m2)
    faces = boundary_measures(m3)
    assert m3.ne == m2.ne * (len(ys) - 1)
    assert mesh_volume(m3) == pytest.approx(area * 2.5, rel=1e-10)
    assert faces["symmetry_y"] == pytest.approx(area, rel=1e-10)
    assert faces["symmetry_x"] == pytest.approx(edges["symmetry_x"] * 2.5, rel=1e-10)
    assert faces["exposed"] == pytest.approx(edges["exposed"] * 2.5 + area, rel=1e-10)


def test_extrude_rejects_levels_that_do_not_increase():
    d = load(example_path("movie_s2_strip"))
    m2 = mesh_2d(dataclasses.replace(d, mesh=dataclasses.replace(d.mesh, corner_radius=0.0)), size=1.0, min_size=1.0)
    with pytest.raises(ValueError, match="must increase"):
        extrude_section(m2, [0.0, 1.0, 1.0])
