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


@pytest.mark.parametrize("swell", [30.0, 300.0])
def test_the_rate_is_continuous_at_a_switch_after_a_short_stage(swell):
    """Reference: the module's law is C-infinity across a switch. After a 30 s PDMS swell
    (t_d = 16 s: the swell's own rate is still 15 % of its start's at the switch) one-sided
    difference quotients of the value and of its rate agree to O(h) at t_s; the law that froze
    the previous value at t_s jumped there by the previous rate x 2^(-1/8), 57 % of the rate."""
    mat = PRESETS["pdms"]
    bp = boundary_potential(mat, Protocol((Stage("swell", swell), Stage("deswell", 300.0))))
    ts, h = swell, 1e-3
    d = [(bp(ts + k * h) - bp(ts + (k - 1) * h)) / h for k in (-1, 0, 1, 2)]   # rates at ts - 1.5h ... ts + 1.5h
    left, right = d[1], d[2]
    assert abs(left - right) <= 1e-3 * abs(left)
    # the rate's own rate (second differences) on both sides agree too: no kink in the rate
    assert abs((d[1] - d[0]) - (d[3] - d[2])) <= 1e-2 * abs(d[2] - d[1]) + 1e-9 * abs(left)


def test_stage_time_scale_width_and_three_stages():
    """Per-stage t_d, an explicit switch_width and a third stage (reference: Eq. 6 per stage).
    Long after a switch (t - t_s >> width) the elapsed time softplus is t - t_s: the value is
    Eq. 6 of that stage from the previous stage's law, which goes on beneath it (1e-12
    relative); long before, the previous stage's own; at the switch the elapsed time is ln 2 x
    width, so the value has moved 1 - exp(-ln 2 width / t_d) of the swing already (8.3 % at the
    default width t_d / 8: the smoothing starts early); a vanishing width gives the abrupt law."""
    mat = PRESETS["pdms"]
    width = 2.0
    prot = Protocol((Stage("swell", 300.0), Stage("deswell", 300.0, t_d=40.0), Stage("swell", 300.0, t_d=10.0)),
                    switch_width=width)
    bp = boundary_potential(mat, prot)
    dry, mu0 = as_made_potential(mat), as_made_potential(mat)
    m300 = mu0 * math.exp(-300.0 / mat.t_d)                     # stage 1: Eq. 6 exactly
    # 20 widths before the switch: stage 1's Eq. 6 (the smoothing has moved it by ~e^-20 of the swing)
    assert bp(300.0 - 20 * width) == pytest.approx(mu0 * math.exp(-(300.0 - 20 * width) / mat.t_d),
                                                    abs=1e-8 * abs(dry))
    lag = width * math.log(2.0)   # the softplus at the switch: width ln(1 + e^0)

    def stage1(t):
        return mu0 * math.exp(-t / mat.t_d)

    def stage2(t):   # for t - 300 >> width: elapsed = t - 300 (+ O(width e^{-(t-300)/width}))
        return dry + (stage1(t) - dry) * math.exp(-(t - 300.0) / 40.0)

    assert bp(400.0) == pytest.approx(stage2(400.0), rel=1e-12)
    at_switch = dry + (m300 - dry) * math.exp(-lag / 40.0)      # elapsed = width ln 2 at t = t_s
    assert bp(300.0) == pytest.approx(at_switch, rel=1e-12)
    assert bp(600.0 - 20 * width) == pytest.approx(stage2(600.0 - 20 * width), rel=1e-9)
    # stage 3 over stage 2's law (ln 2 x width / t_d = 13.9 % of it gone by t_s), relaxing to 0
    assert bp(600.0) == pytest.approx(stage2(600.0) * math.exp(-lag / 10.0), rel=1e-9)
    assert bp(700.0) == pytest.approx(stage2(700.0) * math.exp(-100.0 / 10.0), rel=1e-9)
    assert bp(900.0) == pytest.approx(0.0, abs=1e-9 * abs(dry))
    # the abrupt law is the limit of a vanishing width
    sharp = boundary_potential(mat, Protocol(prot.stages, switch_width=1e-9))
    assert sharp(300.0 + 5.0) == pytest.approx(stage2(305.0), rel=1e-9)


def test_the_default_switch_width_is_the_stage_s_own():
    # reference: Eq. 6 with the softplus switch (module doc): at the switch the elapsed time is
    # ln 2 x width, and the default width is t_d / 8 of the stage that starts -- 40 / 8 = 5 s here,
    # not the material's 16 / 8 = 2 s (1e-12 relative)
    mat = PRESETS["pdms"]
    bp = boundary_potential(mat, Protocol((Stage("swell", 300.0), Stage("deswell", 300.0, t_d=40.0))))
    dry = as_made_potential(mat)
    m300 = dry * math.exp(-300.0 / mat.t_d)
    assert bp.switch_width == (mat.t_d / 8, 5.0)
    assert bp(300.0) == pytest.approx(dry + (m300 - dry) * math.exp(-math.log(2.0) * 5.0 / 40.0), rel=1e-12)
