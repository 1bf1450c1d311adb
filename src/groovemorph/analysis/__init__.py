"""Analysis stage: shape measures of a deformed sheet, as the lab measures samples.

* :mod:`.curvature` -- strip bending curvature (paper's end-tangent method, circle fit),
  outline selection; numpy only, called by the solver every time step.
* :mod:`.helix` -- helix fit of a strip centre line (Fig. 3C/D, Eq. 1 conventions).
* :mod:`.cone` -- conical frustum heights and angle of an annulus sector (Fig. 4D, Eqs. 4-6).
* :mod:`.surface` -- Gaussian / mean curvature maps, mid-surface of a sheet (Fig. 6).
* :mod:`.swelling` -- disk R/R0 and tau = H^2/D (Fig. 2A, Eq. 7).
* :mod:`.regions` -- field averages over named regions (Fig. 1E).
* :mod:`.results` -- reading a results folder; :mod:`.report` -- ``groovemorph analyze``.

Importing this package loads numpy only; scipy/meshio/matplotlib are imported on use.
"""
from .cone import ConeFit, FrustumMeasures, fit_cone, frustum_measures, sector_polar
from .curvature import (EndTangentMeasure, bottom_outline, bottom_outline_indices, circle_fit_curvature,
                        end_tangent_curvature, end_tangent_measure, mirrored_outline, strip_curvatures)
from .helix import HelixFit, fit_helix, strip_centreline
from .regions import Box, nodal_measure, region_average, region_averages, strip_regions
from .surface import MidSurface, SurfaceCurvature, curvature_stats, mid_surface, surface_curvatures
from .swelling import diffusion_time, normalised_time, paper_disk_time_scales, radial_swelling_ratio

__all__ = ["Box", "ConeFit", "EndTangentMeasure", "FrustumMeasures", "HelixFit", "MidSurface",
           "SurfaceCurvature", "bottom_outline", "bottom_outline_indices", "circle_fit_curvature",
           "curvature_stats", "diffusion_time", "end_tangent_curvature", "end_tangent_measure", "fit_cone",
           "fit_helix", "frustum_measures", "mid_surface", "nodal_measure", "normalised_time",
           "paper_disk_time_scales", "radial_swelling_ratio", "region_average", "region_averages",
           "mirrored_outline", "sector_polar", "strip_centreline", "strip_curvatures", "strip_regions", "surface_curvatures"]
