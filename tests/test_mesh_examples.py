"""Every built-in example design passes check and meshes in 3D (and in 2D where it has a
section), with the meshed volume equal to the analytic volume of sheet minus grooves."""
import time

import pytest

from groovemorph.design import load
from groovemorph.design.layout import analytic_volume
from groovemorph.design.model import AnnulusSector
from groovemorph.examples import example_path, list_examples
from groovemorph.mesh import has_section, mesh_2d, mesh_3d, mesh_volume, section_area


@pytest.mark.slow
@pytest.mark.parametrize("name", list_examples())
def test_example_meshes_with_exact_volume(name):
    """Reference: layout.analytic_volume (exact); tolerance 1e-6 relative for straight outlines,
    1e-6 with second-order (curved) elements for arcs (first order facets them)."""
    design = load(example_path(name))
    order = 2 if isinstance(design.sheet.outline, AnnulusSector) else 1
    T = design.sheet.thickness
    widths = [g.bottom_width for g in design.grooves] + [g.width for g in design.grooves]
    t0 = time.perf_counter()
    # coarse sizes: the geometry is still meshed exactly, only fewer elements
    mesh = mesh_3d(design, size=max(T, 1.0), groove_size=max(min(widths), 0.4), order=order)
    print(f"{name}: {mesh.ne} tets in {time.perf_counter() - t0:.1f} s")
    assert mesh_volume(mesh) == pytest.approx(analytic_volume(design), rel=1e-6)
    if has_section(design):
        m2 = mesh_2d(design, size=0.5, min_size=0.5)
        assert mesh_volume(m2) == pytest.approx(section_area(design), rel=1e-9)
