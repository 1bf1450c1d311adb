"""Mesh stage: Design -> Netgen/NGSolve meshes with named boundaries (lengths in mm).

- :func:`mesh_2d`: plane-strain section (x, z) of a strip with beta = 90 deg grooves,
  anisotropic boundary layers graded toward every exposed edge (the fast mode);
- :func:`mesh_3d`: tetrahedral mesh of the grooved solid, refined in and around grooves;
- :func:`build_solid` / :func:`build_section`: the OCC geometry behind them;
- :func:`write_vtu`, :func:`mesh_volume`, :func:`dof_count`: export and measures.

Boundary names: "exposed" (in contact with solvent), "symmetry_x" (x = L/2), "symmetry_y"
(y = W/2); material "sheet".
"""
from .export import boundary_measures, mesh_points, mesh_summary, mesh_volume, to_meshio, write_vtu
from .geometry import EXPOSED, SYMMETRY_X, SYMMETRY_Y, build_solid, outline_face, symmetry_planes
from .mesh2d import default_size_2d, layer_heights, mesh_2d, section_sizes
from .mesh3d import default_groove_size, default_size_3d, dof_count, mesh_3d, rounded_corners_asked, solid_sizes
from .section2d import build_section, check_sectionable, feature_size, notches, section_area


def has_section(design) -> bool:
    """True if the design can be meshed as a 2D plane-strain section."""
    from ..errors import DesignError

    try:
        notches(design)
    except DesignError:
        return False
    return True


__all__ = ["EXPOSED", "SYMMETRY_X", "SYMMETRY_Y", "boundary_measures", "build_section", "build_solid",
           "check_sectionable", "default_groove_size", "default_size_2d", "default_size_3d", "dof_count",
           "feature_size", "has_section", "layer_heights", "mesh_2d", "mesh_3d", "mesh_points",
           "mesh_summary", "mesh_volume", "notches", "outline_face", "rounded_corners_asked", "section_area", "section_sizes",
           "solid_sizes", "symmetry_planes", "to_meshio", "write_vtu"]
