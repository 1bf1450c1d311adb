"""Material calibration: neo-Hookean fit of compression tests (Methods Eq. 1)."""
from .compression import (CompressionData, CompressionFit, fit_compression, material_from_fit,
                          neo_hookean_stress, plot_compression_fit, read_compression_csv)

__all__ = ["CompressionData", "CompressionFit", "fit_compression", "material_from_fit", "neo_hookean_stress",
           "plot_compression_fit", "read_compression_csv"]
