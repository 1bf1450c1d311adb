"""The Fig. 5C petal measure (validation.cases_fig5.signed_bending) on exact cylinders whose
side of bending is known, in any orientation, and the reduced petal design is valid."""
import math

import numpy as np
import pytest

from groovemorph.design.layout import layout
from groovemorph.design.validate import validate
from groovemorph.validation import all_cases
from groovemorph.validation.cases_fig5 import CENTRE, petal_design, signed_bending


def _rotation(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


@pytest.mark.parametrize("turn", [0.0, 0.7, math.pi], ids=["as made", "tilted", "upside down"])
@pytest.mark.parametrize("side", [+1, -1], ids=["toward the top", "away from it"])
def test_a_cylinder_bent_toward_a_face_has_that_sign_in_any_orientation(side, turn):
    """Reference: a sheet patch bent into a cylinder of radius R = 20 mm toward its top face
    (+z, the grooved one: the rim rises toward it) has signed bending +1/R, toward the bottom
    -1/R; tolerance 2 % (a quadric over a 6 mm patch of a circle). Turned as a rigid body, even
    upside down, the sign stays: it follows the material's top face, not the lab's z."""
    R = 20.0
    x, y = np.meshgrid(np.linspace(-3, 3, 21), np.linspace(-3, 3, 21))
    x, y = x.ravel(), y.ravel()
    ref = np.column_stack([x, y, np.full_like(x, 0.75)])
    a = x / R
    bent = np.column_stack([R * np.sin(a), y, 0.75 + side * R * (1 - np.cos(a))])
    moved = bent @ _rotation([1.0, 0.4, 0.2], turn).T + np.array([5.0, -2.0, 3.0])
    k = signed_bending(moved, ref, (0.0, 0.0), 3.0)
    assert k * R * side == pytest.approx(1.0, abs=0.02)


def test_the_reduced_petal_is_valid_grooved_and_registered():
    """The suite's half-size petal passes design validation, has radial grooves over the
    measured patch's neighbourhood, swells then dries, and is a case of the suite."""
    d = petal_design()
    assert validate(d) == []
    assert len(layout(d)[0].grooves) == 3   # (the example has 9: the same width and gap on half the radii)
    assert [s.kind for s in d.protocol.stages] == ["swell", "deswell"]
    xs, ys = zip(*d.sheet.outline.points)
    assert min(xs) < CENTRE[0] < max(xs) and min(ys) < CENTRE[1] < max(ys)
    assert "fig5c-petal" in [c.case_id for c in all_cases()]
