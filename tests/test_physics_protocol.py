"""Boundary chemical potential of Eq. 6 with stages and Fermi-Dirac smoothing."""
import math

import numpy as np
import pytest

from groovemorph.design.model import Protocol, Stage
from groovemorph.materials import PRESETS
from groovemorph.physics.gel import as_made_potential
from groovemorph.physics.protocol import boundary_potential


@pytest.mark.parametrize("name", ["pdms", "pasta"])
def test_swell_stage_is_eq6(name):
    """mu~(t) = mu~_0 exp(-t/t_d) (Eq. 6 with mu~ measured from mu0), exact."""
    mat = PRESETS[name]
    bp = boundary_potential(mat, Protocol((Stage("swell", 600.0),)))
    mu0 = as_made_potential(mat)
    for t in [0.0, 1.0, mat.t_d, 5 * mat.t_d, 600.0]:
        assert bp(t) == pytest.approx(mu0 * math.exp(-t / mat.t_d), rel=1e-13, abs=1e-300)


def test_deswell_returns_to_dry_value_smoothly():
    """After a switch the value relaxes to the as-made value; the rate is continuous (no kink):
    one-sided difference quotients at the switch agree to O(h)."""
    mat = PRESETS["pdms"]
    bp = boundary_potential(mat, Protocol((Stage("swell", 300.0), Stage("deswell", 300.0))))
    dry = as_made_potential(mat)
    assert bp(600.0) == pytest.approx(dry, rel=1e-6)
    # ten smoothing widths before the switch the value is still the swollen one (to 1e-5 of mu~_dry)
    assert abs(bp(300.0 - 10 * mat.t_d / 8)) < 1e-5 * abs(dry)
    ts, h = 300.0, 1e-4
    left = (bp(ts) - bp(ts - h)) / h
    right = (bp(ts + h) - bp(ts)) / h
    assert abs(left - right) <= 1e-3 * abs(left) + 1e-9
    vals = np.array([bp(t) for t in np.linspace(300, 600, 2000)])
    assert np.all(np.diff(vals) <= 1e-12)  # monotone drying after swelling
