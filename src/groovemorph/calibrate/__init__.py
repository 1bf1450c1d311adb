"""Material calibration: neo-Hookean fit of compression tests (Methods Eq. 1, compression.py)
and D (and t_d) from disk swelling curves by axisymmetric simulations (Fig. 2A, swelling.py)."""
from .compression import (CompressionData, CompressionFit, fit_compression, material_from_fit,
                          neo_hookean_stress, plot_compression_fit, read_compression_csv)

__all__ = ["CompressionData", "CompressionFit", "fit_compression", "material_from_fit", "neo_hookean_stress",
           "plot_compression_fit", "read_compression_csv", "SwellingFit", "fit_swelling", "read_swelling_csv",
           "check_swelling_data"]

_SWELLING = ("SwellingFit", "fit_swelling", "read_swelling_csv", "check_swelling_data")


def __getattr__(name):
    """The swelling fit on first use (it loads NGSolve for its disk simulations)."""
    if name in _SWELLING:
        from . import swelling

        return getattr(swelling, name)
    raise AttributeError(f"module 'groovemorph.calibrate' has no attribute {name!r}")
