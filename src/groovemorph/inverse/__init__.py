"""Inverse design (issue 3): a wanted shape -> a groove pattern, checked by simulation.

* :mod:`.limits` -- fabrication limits (minimum groove width and wall, maximum depth).
* :mod:`.strip_law` -- cached 2D strip simulations kappa_b(t) over (w, g, d), interpolated;
  A(t) of Eq. 2 fitted from them and stored with :func:`groovemorph.models.save_A_table`.
* :mod:`.curvature` -- (w, g, d) within the limits that give a target kappa_b at a time.
* :mod:`.helix` -- loops n, pitch p, length L -> kappa_b and beta (Eq. 1) -> a strip design.
* :mod:`.cone` -- cone angle and radii -> A(t), Delta theta (Eq. 5) -> an annulus design.
* :mod:`.verify` -- run the proposed design, measure it, target vs achieved, one correction.
"""
from .limits import FabricationLimits
from .strip_law import StripCache, StripLaw, StripSpec, build_strip_law, default_grid, strip_design
from .curvature import CurvatureSolution, solve_curvature
from .helix import HelixTarget, design_helix, helix_target
from .cone import ConeTarget, cone_target, design_cone

__all__ = ["ConeTarget", "CurvatureSolution", "FabricationLimits", "HelixTarget", "StripCache", "StripLaw",
           "StripSpec", "build_strip_law", "cone_target", "default_grid", "design_cone", "design_helix",
           "helix_target", "solve_curvature", "strip_design"]
