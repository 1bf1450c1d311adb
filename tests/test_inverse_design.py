"""Inverse design on known answers: Eq. 1 and Eqs. 5-6 inverted then run forward give the
targets back exactly; the curvature search on an Eq. 2-exact synthetic strip law finds the
analytic gap; fabrication limits are respected; infeasible targets fail clearly."""
import math

import pytest

from _inverse_fake import A_true, TIMES, fake_law, kappa_true, spec
from groovemorph.design import validate
from groovemorph.design.layout import layout
from groovemorph.errors import GroovemorphError
from groovemorph.inverse import (FabricationLimits, cone_target, design_cone, design_helix, helix_target,
                                 solve_curvature)
from groovemorph.models import angle_period_for, predict_cone, predict_helix

#: limits without the rounding of the chosen numbers (inverse/limits.py): the analytic checks
EXACT = FabricationLimits(length_step=0, angle_step=0, time_step=0)


# --- geometric models: inverse o forward = identity (exact, 1e-12) --------------------------

@pytest.mark.parametrize("n, p, L", [(1.0, 20.0, 80.4), (2.5, 7.0, 200.0), (0.4, 0.0, 30.0)])
def test_helix_target_inverts_eq1(n, p, L):
    t = helix_target(n, p, L)
    pred = predict_helix(L, t.groove_angle, t.kappa_b)     # ideal gamma = pi/2 - beta
    assert pred.loops == pytest.approx(n, rel=1e-12)
    assert pred.pitch == pytest.approx(p, rel=1e-12, abs=1e-12)
    assert t.kappa_b == pytest.approx(2 * math.pi * n / L, rel=1e-12)   # paper: n = 1, L = 80.4 -> 0.078 /mm


def test_helix_target_rejects_impossible():
    with pytest.raises(GroovemorphError, match="axial length"):
        helix_target(3, 30.0, 80.0)                         # n p = 90 mm > L
    with pytest.raises(GroovemorphError, match="loops"):
        helix_target(0, 10.0, 80.0)


@pytest.mark.parametrize("alpha_deg, A", [(20.0, 0.05), (45.0, 0.12), (5.0, 0.02)])
def test_cone_target_inverts_eq5_eq6(alpha_deg, A):
    t = cone_target(12.0, 36.0, angle=math.radians(alpha_deg))
    pred = predict_cone(A, angle_period_for(A, cone_angle=t.cone_angle), 12.0, 36.0)
    assert pred.cone_angle == pytest.approx(t.cone_angle, rel=1e-12)
    assert pred.height == pytest.approx(t.height, rel=1e-12)
    # height target -> the same angle (Eq. 6)
    assert cone_target(12.0, 36.0, height=t.height).cone_angle == pytest.approx(t.cone_angle, rel=1e-12)


def test_cone_target_of_a_whole_disk_says_why():
    """A 360 deg sector is refused with the reason (Eq. 5's sector laid on a cone wraps sector /
    cos(alpha): a whole disk would overlap itself), as `model cone` explains it."""
    with pytest.raises(GroovemorphError, match=r"must lie in \(0, 360\) deg: .* wraps sector / cos\(alpha\)"):
        cone_target(12.0, 36.0, angle=math.radians(20.0), sector_angle=2 * math.pi)


# --- curvature search on the synthetic law ------------------------------------------------

def test_curvature_gap_solves_eq2_exactly():
    # w, d fixed at grid values: A is exact there, so g = A / kappa - w (Eq. 2) to root tolerance
    law = fake_law()
    t = TIMES[96]   # 480 s, a stored time
    target = 0.012
    sol = solve_curvature(law, target, t, EXACT, width=1.5, depth=1.0)
    g_exact = A_true(1.5, 1.0, 2.0, t) / target - 1.5
    assert sol.solved == "gap"
    assert sol.gap == pytest.approx(g_exact, rel=1e-9)
    assert sol.kappa == pytest.approx(target, rel=1e-9)


def test_curvature_at_peak_and_free_width_depth():
    law = fake_law()
    sol = solve_curvature(law, 0.03, None, EXACT)
    assert sol.at_peak and sol.time == 300.0          # synthetic f(t) peaks at tau = 300 s
    assert kappa_true(sol.width, sol.gap, sol.depth, 2.0, 300.0) == pytest.approx(0.03, rel=1e-9)
    assert (sol.width, sol.depth) in {(w, d) for w in law.widths for d in law.depths}


def test_limits_are_respected():
    law = fake_law()
    lim = FabricationLimits(min_width=1.0, min_gap=2.0, max_depth_fraction=0.6)
    sol = solve_curvature(law, 0.012, 300.0, lim)
    assert sol.width >= 1.0 and sol.gap >= 2.0 and sol.depth <= 0.6 * 2.0 + 1e-12
    assert lim.allows(sol.width, sol.gap, sol.depth, 2.0)
    with pytest.raises(GroovemorphError, match="fabrication limits"):
        solve_curvature(law, 0.012, 300.0, lim, width=0.5)


def test_infeasible_target_gives_the_reachable_range():
    law = fake_law()
    # largest synthetic curvature: w 0.5, g 1.5, d 1.5 at the peak = 0.3 * 0.75 / 1.5 / 2 = 0.075 /mm
    with pytest.raises(GroovemorphError, match=r"out of reach.*gives .* to 0\.075 1/mm"):
        solve_curvature(law, 0.2, 300.0)
    with pytest.raises(GroovemorphError, match="out of reach"):
        solve_curvature(law, 0.07, 300.0, FabricationLimits(min_gap=2.0))
    with pytest.raises(GroovemorphError, match="time"):
        solve_curvature(law, 0.02, 9000.0)
    with pytest.raises(GroovemorphError):
        FabricationLimits(max_depth_fraction=1.2)


# --- helix and cone designs on the synthetic law ------------------------------------------

def test_helix_design_meets_eq1_with_the_law():
    law = fake_law()
    t = helix_target(0.5, 15.0, 80.0)
    design, sol, pred = design_helix(t, law, EXACT, time=300.0)
    assert not validate(design)
    g = design.grooves[0]
    assert g.angle == pytest.approx(t.groove_angle, rel=1e-12)
    assert kappa_true(g.width, g.gap, g.depth, 2.0, 300.0) == pytest.approx(t.kappa_b, rel=1e-9)
    assert pred["pitch_mm"] == pytest.approx(15.0, rel=1e-9) and pred["loops"] == pytest.approx(0.5, rel=1e-9)
    assert design.protocol.end_time == 300.0


def test_cone_design_meets_eq5(tmp_path):
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    t = cone_target(12.0, 36.0, angle=math.radians(15.0))
    store = tmp_path / "A.json"
    design, info = design_cone(t, law, EXACT, time=300.0, a_store=store)
    assert not validate(design)
    g = design.grooves[0]
    A = A_true(1.0, 0.75, 1.5, 300.0)             # Eq. 2 exact in the synthetic law
    assert info["A"] == pytest.approx(A, rel=1e-9)
    assert g.angular_period == pytest.approx(A / math.tan(t.cone_angle), rel=1e-9)   # Eq. 5
    assert info["prediction"]["cone_angle_deg"] == pytest.approx(15.0, rel=1e-9)
    assert info["gap_inner_mm"] >= 0.5
    assert len(layout(design)[0].grooves) >= 2
    assert store.exists()
    with pytest.raises(GroovemorphError, match="out of reach"):
        # (a 60 deg sector: a 180 deg one cannot close on an 80 deg cone, which closes at 62.5 deg)
        design_cone(cone_target(12.0, 36.0, angle=math.radians(80.0), sector_angle=math.radians(60.0)), law, time=300.0)
    assert info["grooves"] == len(layout(design)[0].grooves)


def _is_multiple(x, step):
    return abs(x / step - round(x / step)) < 1e-9


def test_the_chosen_numbers_are_rounded_and_predicted_as_rounded():
    """Reference: the synthetic law (Eq. 2 exact) and Eqs. 1, 5 evaluated at the rounded values.
    By default the solved gap is a multiple of 1 um, beta and a cone's Delta theta of 0.01 deg,
    a peak time of 0.1 s (inverse/limits.py; before 0.8.6 design files said "gap =
    2.4145334277527843 mm"); the prediction is the law's at those values (to 1e-12), within
    |dkappa/dg| x 0.5 um of the target, and the written design reads back to the same floats."""
    from groovemorph.design.io import dumps, loads

    law = fake_law()
    lim = FabricationLimits()
    sol = solve_curvature(law, 0.012, 480.0, lim, width=1.5, depth=1.0)
    assert _is_multiple(sol.gap, 1e-3)
    assert sol.kappa == pytest.approx(kappa_true(1.5, sol.gap, 1.0, 2.0, 480.0), rel=1e-9)
    assert sol.kappa == pytest.approx(0.012, abs=0.012 / (sol.gap + 1.5) * 0.5e-3 * 1.01)
    peak = solve_curvature(law, 0.03, None, lim)
    assert _is_multiple(peak.time, 0.1) and _is_multiple(peak.gap, 1e-3)

    t = helix_target(0.5, 15.0, 80.0)
    design, sol, pred = design_helix(t, law, lim, time=300.0)
    g = design.grooves[0]
    assert _is_multiple(math.degrees(g.angle), 0.01) and _is_multiple(g.gap, 1e-3)
    assert abs(math.degrees(g.angle - t.groove_angle)) <= 0.005 + 1e-9
    again = predict_helix(80.0, g.angle, sol.kappa).to_dict()
    assert pred["pitch_mm"] == pytest.approx(again["pitch_mm"], rel=1e-12)
    text = dumps(design)
    assert "gap = \"" + f"{g.gap:g} mm" + "\"" in text and loads(text) == design

    claw = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    cone, info = design_cone(cone_target(12.0, 36.0, angle=math.radians(15.0)), claw, lim, time=300.0)
    c = cone.grooves[0]
    assert _is_multiple(math.degrees(c.angular_period), 0.01)
    assert info["prediction"]["cone_angle_deg"] == pytest.approx(
        math.degrees(predict_cone(info["A"], c.angular_period, 12.0, 36.0).cone_angle), rel=1e-12)
    assert info["prediction"]["cone_angle_deg"] == pytest.approx(15.0, rel=1e-3)
    assert loads(dumps(cone)) == cone


def test_rounding_steps_are_checked():
    with pytest.raises(GroovemorphError, match="length_step"):
        FabricationLimits(length_step=-1e-3)
    assert FabricationLimits(length_step=0).round_length(1.23456789) == 1.23456789
    assert FabricationLimits().round_length(0.4996, lo=0.5) == 0.5   # within the limits
    assert FabricationLimits(length_step=0.125).round_length(2.44) == 2.5   # any step, not only decades


def test_a_cone_design_with_room_for_one_groove_is_refused():
    """Reference: the layout's own count. A flat cone on a 3-6 mm, 150 deg sector (8 deg by the
    real PDMS law, h2 of session 29; 4 deg by this synthetic one: Delta theta = 61.5 deg) left
    room for a single radial groove, which folds the sector about one line; it was returned as
    a cone design. 5 deg (49 deg apart) gives two, and is designed; 2.5 deg leaves room for none."""
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    target = lambda deg: cone_target(3.0, 6.0, angle=math.radians(deg), sector_angle=math.radians(150.0))  # noqa: E731
    for deg, n in ((4.0, 1), (2.5, 0)):
        with pytest.raises(GroovemorphError, match=rf"room for {n} groove\(s\) in the 150 deg sector"):
            design_cone(target(deg), law, time=300.0)
    design, info = design_cone(target(5.0), law, time=300.0)
    assert info["grooves"] == len(layout(design)[0].grooves) == 2
