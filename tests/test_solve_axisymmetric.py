"""Axisymmetric gel problems: a free cylinder reaches the analytic free-swelling equilibrium;
the disk swelling curve of Fig. 2A rises monotonically to the equilibrium stretch."""
import numpy as np
import pytest

from groovemorph.materials import PRESETS
from groovemorph.physics.gel import free_swelling
from groovemorph.solve.disk import disk_swelling
from groovemorph.solve.stepping import StepSettings


@pytest.mark.parametrize("name,end", [("pdms", 2e5), ("pasta", 2e6)])
def test_cylinder_reaches_free_swelling_equilibrium(name, end):
    """Reference: analytic free swelling; R/R0 -> lambda to 1e-6 (the exact field u = (lambda-1) X
    is in the P2 space, hoop term included)."""
    mat = PRESETS[name]
    # (a 6-triangle mesh finds a spurious non-uniform state: the (ln J^e)^2 energy is not convex)
    r = disk_swelling(mat, radius=1.0, thickness=1.0, end=end, size=0.2, edge_size=0.2,
                      stepping=StepSettings(dt_max=end / 10))
    assert r.radius_ratio[-1] == pytest.approx(free_swelling(mat).stretch, rel=1e-6)


def test_pdms_disk_swelling_curve_fig2a():
    """Fig. 2A, PDMS disk H = 0.9 mm (tau = H^2/D = 405 s): R/R0 rises monotonically from 1 and at
    t = tau has covered most of the way to the equilibrium stretch (> 50 %; diffusion through the
    thickness is essentially complete after a few tau)."""
    mat = PRESETS["pdms"]
    r = disk_swelling(mat, radius=5.0, thickness=0.9, end=1215.0, size=0.3, edge_size=0.1)
    assert r.tau == pytest.approx(405.0)
    lam = free_swelling(mat).stretch
    assert r.radius_ratio[0] == 1.0
    assert np.all(np.diff(r.radius_ratio) > -1e-9)
    at_tau = np.interp(r.tau, r.times, r.radius_ratio)
    assert (at_tau - 1) / (lam - 1) > 0.5
    assert r.radius_ratio[-1] < lam * (1 + 1e-6)
