"""The Fig. 6 shape measure (validation.cases_fig6.patch_quadric) on exact surfaces with known
principal curvatures, and the reduced Fig. 6 designs are valid."""
import math

import numpy as np
import pytest

from groovemorph.design.validate import validate
from groovemorph.validation.cases_fig6 import SHAPES, patch_quadric


def _grid(n=21, half=3.0):
    x, y = np.meshgrid(np.linspace(-half, half, n), np.linspace(-half, half, n))
    return x.ravel(), y.ravel()


def _rotate(p, angle):
    """Rotation about the x axis by ``angle`` then about z by angle / 2 (a tilted patch)."""
    c, s = math.cos(angle), math.sin(angle)
    rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    c2, s2 = math.cos(angle / 2), math.sin(angle / 2)
    rz = np.array([[c2, -s2, 0], [s2, c2, 0], [0, 0, 1]])
    return p @ (rz @ rx).T


@pytest.mark.parametrize("tilt", [0.0, 1.0], ids=["flat", "tilted"])
def test_cylinder_patch_is_developable(tilt):
    """Reference: a cylinder of radius R = 20 mm, k = 1/R and 0 (rho = 0); tolerance 2 % on
    k and 0.02 on rho (the quadric is a second-order fit of a circle over a 6 mm patch),
    whatever the patch's orientation in space."""
    R = 20.0
    x, y = _grid()
    ref = np.column_stack([x, y, np.zeros_like(x)])
    a = x / R
    pts = np.column_stack([R * np.sin(a), y, R * (1 - np.cos(a))])
    f = patch_quadric(_rotate(pts, tilt), ref, (0.0, 0.0), 3.0)
    assert abs(abs(f["k_big_per_mm"]) * R - 1) < 0.02
    assert abs(f["rho"]) < 0.02


def test_sphere_patch_has_rho_one():
    """Reference: a sphere of radius 25 mm: k1 = k2 = 1/R, rho = 1; tolerance 2 %."""
    R = 25.0
    x, y = _grid()
    ref = np.column_stack([x, y, np.zeros_like(x)])
    pts = np.column_stack([x, y, R - np.sqrt(R * R - x * x - y * y)])
    f = patch_quadric(pts, ref, (0.0, 0.0), 3.0)
    assert abs(f["rho"] - 1) < 0.02 and abs(abs(f["k_big_per_mm"]) * R - 1) < 0.02


@pytest.mark.parametrize("shape", ["saddle", "twist"])
def test_saddle_and_twist_have_rho_minus_one(shape):
    """Reference: z = (x^2 - y^2) / 2R and the twisted ribbon z = tau x y (a hyperbolic
    paraboloid): principal curvatures +-1/R and +-tau at the centre (K = -1/R^2, -tau^2), rho = -1;
    tolerance 0.05 on rho and 5 % on K (a finite patch of an exact quadric)."""
    x, y = _grid()
    ref = np.column_stack([x, y, np.zeros_like(x)])
    if shape == "saddle":
        R = 30.0
        z, K = (x * x - y * y) / (2 * R), -1 / R ** 2
    else:
        tau = 0.02
        z, K = tau * x * y, -tau ** 2
    f = patch_quadric(np.column_stack([x, y, z]), ref, (0.0, 0.0), 3.0)
    assert abs(f["rho"] + 1) < 0.05
    assert abs(f["K_per_mm2"] / K - 1) < 0.05


def test_patch_outside_the_sheet_is_an_error():
    x, y = _grid()
    ref = np.column_stack([x, y, np.zeros_like(x)])
    with pytest.raises(ValueError, match="holds 0 mid-surface points"):
        patch_quadric(ref, ref, (50.0, 50.0), 1.0)


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_reduced_fig6_designs_are_valid(name):
    """The suite's reduced Fig. 6 shapes pass design validation (no impossible grooves)."""
    assert validate(SHAPES[name][0]()) == []
