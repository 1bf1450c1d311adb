"""groovemorph: groove-driven morphing of swelling sheets (Tao et al., Sci. Adv. 2021).

Pipeline: design (grooves on an outline) -> mesh -> simulate (transient gel FE) ->
analyse (curvature, helix, cone, fields) -> design back (inverse, mould, packaging).
"""
__version__ = "0.8.6"

__all__ = ["__version__", "load_design", "simulate", "SolverSettings", "Result", "open_results"]


def __getattr__(name):
    """Lazy top-level API (importing groovemorph stays cheap; NGSolve loads on first use)."""
    if name in ("simulate", "SolverSettings", "Result"):
        from .solve import simulate as _sim

        return getattr(_sim, name)
    if name == "load_design":
        from .design.io import load_design

        return load_design
    if name == "open_results":   # a results folder, read without the solver
        from .analysis.results import open_results

        return open_results
    raise AttributeError(f"module 'groovemorph' has no attribute {name!r}")
