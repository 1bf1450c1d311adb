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


class _FakeContext:
    """Stands in for the validation runner: every 3D shape "ran" and left a flat mid-surface
    and the packing savings given (the verdict's logic only; pack_results itself is tested on
    analytic boxes in test_fabricate_pack.py)."""

    def __init__(self, savings):
        self.savings = savings

    def simulate3d(self, design, settings, label, extract=None):
        x, y = np.meshgrid(np.linspace(-20, 40, 61), np.linspace(-20, 40, 61))
        pts = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
        name = next(n for n in self.savings if n in label or n in design.name)
        s = self.savings[name]
        pack = {"saving": {"obb": s + 0.05}, "saving_equal_volume": {"obb": s}, "volume_ratio": 1.1}
        return {"status": "ok", "label": label, "mesh": "fake", "extra": {"points": pts, "ref": pts, "pack": pack}}


@pytest.mark.parametrize("savings, verdict", [
    ({"helix": 0.60, "wing": 0.70, "ring": 0.80, "twist": 0.65}, "match"),
    ({"helix": 0.30, "wing": 0.70, "ring": 0.80, "twist": 0.65}, "differs"),
    ({"helix": 0.60, "wing": 0.90, "ring": 0.80, "twist": 0.65}, "differs"),
], ids=["all within", "one below", "one above"])
def test_the_packaging_row_holds_every_shape_to_the_papers_59_to_86_percent(savings, verdict):
    """Reference: the paper's range (Applications: 59-86 % for the Fig. 6 examples), judged on
    the equal-volume minimum-box saving of each shape; the row names those outside and gives
    both readings."""
    from groovemorph.validation.cases_fig6 import run_packaging

    r = run_packaging(_FakeContext(savings))
    assert r.status == verdict
    assert "helix 60 % (65 %)" in r.ours or "helix 30 % (35 %)" in r.ours
    if verdict == "differs":
        assert ("below it: helix" in r.why) or ("above it: wing" in r.why)
