"""groovemorph: groove-driven morphing of swelling sheets (Tao et al., Sci. Adv. 2021).

Pipeline: design (grooves on an outline) -> mesh -> simulate (transient gel FE) ->
analyse (curvature, helix, cone, fields) -> design back (inverse, mould, packaging).
"""
__version__ = "0.1.0"

__all__ = ["__version__"]
