"""The design loops' correction step on a stand-in for the simulation with a known bias:
the "achieved" shape is the model's with a fixed factor on the bending (and, for the helix,
a fixed helix-angle factor and a swelling stretch, Fig. 3C). One correction step must then hit the target exactly
(reference: the secant through the origin is exact for a proportional bias; 1e-8)."""
import math

import pytest

from _inverse_fake import fake_law, spec
from groovemorph.inverse import FabricationLimits, cone_target, helix_target

#: the stand-ins test the corrections' arithmetic (to 1e-8): no rounding of the chosen numbers
EXACT = FabricationLimits(length_step=0, angle_step=0, time_step=0)
from groovemorph.inverse import loop
from groovemorph.solve.simulate import SolverSettings

RUN = {"dim": 2, "dofs": 0, "wall_time_s": 0.0}


def test_curvature_correction_step(monkeypatch, tmp_path):
    law = fake_law()

    def fake(design, settings, out, time=None, half=True):
        g = design.grooves[0]
        return {"kappa_b_per_mm": 0.8 * law.kappa(g.width, g.gap, g.depth, time)}, RUN

    monkeypatch.setattr(loop, "measure_curvature", fake)
    design, rep = loop.curvature_loop(law, 0.012, 300.0, EXACT, {"width": 1.5, "depth": 1.0},
                                      SolverSettings(), tmp_path, correct=True)
    its = rep["iterations"]
    assert its[0]["comparison"]["kappa_b"]["rel_error"] == pytest.approx(-0.2, rel=1e-9)
    assert its[1]["comparison"]["kappa_b"]["rel_error"] == pytest.approx(0.0, abs=1e-8)
    assert rep["chosen_iteration"] == 1 and rep["within_tolerance"]
    assert design.grooves[0].gap < its[0]["design"]["gap_mm"]     # more bending needs a smaller gap (Eq. 2)


def test_helix_correction_step(monkeypatch, tmp_path):
    """Stand-in: the strip swells by lambda = 1.3 along its length, delivers 0.9 x the law's
    curvature and a helix angle 1.6 x the ideal one. One correction step (proportional
    secants in the swollen frame) must hit loops and pitch exactly."""
    law = fake_law()
    target = helix_target(0.5, 15.0, 80.0)
    stretch, c_gamma = 1.3, 1.6

    def fake(design, settings, out):
        g = design.grooves[0]
        k = 0.9 * law.kappa(g.width, g.gap, g.depth, design.protocol.end_time)
        gamma = c_gamma * (math.pi / 2 - g.angle)
        return {"kappa_b_per_mm": k, "helix_angle_deg": math.degrees(gamma),
                "pitch_mm": 2 * math.pi / k * math.sin(gamma), "loops": stretch * 80.0 * k / (2 * math.pi)}, RUN

    monkeypatch.setattr(loop, "measure_helix", fake)
    design, rep = loop.helix_loop(law, target, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                                  results_dir=tmp_path, correct=True)
    final = rep["final"]
    assert abs(rep["iterations"][0]["comparison"]["pitch"]["rel_error"]) > 0.1
    assert rep["iterations"][0]["developed_length_mm"] == pytest.approx(stretch * 80.0, rel=1e-12)
    assert final["pitch"]["rel_error"] == pytest.approx(0.0, abs=1e-8)
    assert final["loops"]["rel_error"] == pytest.approx(0.0, abs=1e-8)
    # gamma_t from n p = lambda L sin(gamma_t); the grooves' ideal angle is gamma_t / 1.6
    gamma_t = math.asin(0.5 * 15.0 / (stretch * 80.0))
    assert math.degrees(design.grooves[0].angle) == pytest.approx(90.0 - math.degrees(gamma_t / c_gamma), rel=1e-9)


def test_helix_loop_with_coupled_knobs_converges(monkeypatch, tmp_path):
    """Stand-in where the loops depend on beta as well as on the gap (curvature x sin(beta)^8)
    and the helix angle on the gap as well as on beta (x kappa / 0.03). Reference: the target
    itself; the loop must land within 0.5 % on both in four corrections. A curvature secant
    through runs of different beta reads the beta effect as the gap's: with it (session 6's
    step) the same loop was still 1.3 % off after four corrections and 1.8 % after five, and
    the 3D loop of docs/inverse.md sent the gap from 4.6 to 1.6 mm."""
    rep, errors = _coupled_loop(monkeypatch, tmp_path, helix_target(0.3, 30.0, 80.0), 1.3,
                                lambda k0, beta: 0.9 * k0 * math.sin(beta) ** 8,
                                lambda k0, beta: 1.6 * (math.pi / 2 - beta) * (k0 / 0.03), correct=4, tolerance=0.005)
    assert errors[0] > 0.1 and errors[-1] < 0.005, errors
    assert rep["within_tolerance"]


def _coupled_loop(monkeypatch, tmp_path, target, stretch, bending, helix_angle, correct, tolerance):
    """The helix loop on a stand-in whose screw curvature is ``bending(kappa_law, beta)`` and
    helix angle ``helix_angle(kappa_law, beta)`` [rad], the strip swelling by ``stretch``:
    (report, the larger relative error of pitch and loops per run)."""
    law = fake_law()

    def fake(design, settings, out):
        g = design.grooves[0]
        k0 = law.kappa(g.width, g.gap, g.depth, design.protocol.end_time)
        k, gamma = bending(k0, g.angle), helix_angle(k0, g.angle)
        return {"kappa_b_per_mm": k, "helix_angle_deg": math.degrees(gamma), "pitch_mm": 2 * math.pi / k * math.sin(gamma),
                "loops": stretch * target.length * k / (2 * math.pi)}, RUN

    monkeypatch.setattr(loop, "measure_helix", fake)
    design, rep = loop.helix_loop(law, target, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                                  results_dir=tmp_path, correct=correct, tolerance=tolerance)
    return rep, [max(abs(i["comparison"][n]["rel_error"]) for n in ("pitch", "loops")) for i in rep["iterations"]]


def test_helix_loop_secant_model_follows_strongly_coupled_knobs(monkeypatch, tmp_path):
    """Stand-in nearer the 3D runs of docs/inverse.md: the curvature falls by 4 % per degree
    of beta (loops = 5.10 - 0.136 g/mm - 0.052 beta/deg on the 60 mm PDMS strip) and the helix
    angle is atan(2.5 tan gamma_bar) x (kappa_law / 0.03)^0.5 (43 deg at gamma_bar = 21 deg,
    the full-turn run). Reference: the target itself. The 2 x 2 secant model
    (inverse.secant) lands within 3 % in five corrections; the one-knob secants of
    helix_correction alone were 9.7 % off after five and never within 3 % in eight."""
    rep, errors = _coupled_loop(monkeypatch, tmp_path, helix_target(0.3, 100.0, 80.0), 1.25,
                                lambda k0, beta: 0.9 * k0 * (1 - 0.04 * (math.degrees(beta) - 68.0)),
                                lambda k0, beta: math.atan(2.5 / math.tan(beta)) * (k0 / 0.03) ** 0.5,
                                correct=5, tolerance=0.03)
    assert errors[0] > 0.5 and errors[-1] < 0.03, errors
    assert rep["within_tolerance"] and "secant" in rep["iterations"][1]


def test_secant_model_with_one_other_run_is_the_broyden_update_of_eq1(monkeypatch):
    """inverse.secant.fit_jacobian: with one other run and a vanishing ridge the fitted J
    reproduces that run's secant exactly (Broyden: J dz = dy) and keeps Eq. 1's identity
    across it (J w = w for w orthogonal to dz). Reference: both identities, 1e-6."""
    import numpy as np
    from groovemorph.inverse import secant

    monkeypatch.setattr(secant, "RIDGE", 1e-9)
    runs = [secant.HelixRun(0.03, 80.0, 0.25, 90.0, 30.0, 70.0), secant.HelixRun(0.033, 81.0, 0.3, 100.0, 25.0, 72.0)]
    J = secant.fit_jacobian(runs, 1)
    dz, dy = runs[0].z - runs[1].z, runs[0].y - runs[1].y
    np.testing.assert_allclose(J @ dz, dy, atol=1e-6)
    ortho = np.array([-dz[1], dz[0]]) / np.linalg.norm(dz)
    np.testing.assert_allclose(J @ ortho, ortho, atol=1e-6)


def test_helix_correction_beyond_the_law_is_made_at_its_limit(monkeypatch, tmp_path):
    """A first run that bends 0.3 x the law asks the ratio rule for a law curvature beyond the
    law's reach (0.008-0.075 /mm here); the loop makes the correction at the reachable limit
    (a note in the iteration) and goes on instead of stopping. Reference: the law's largest
    curvature, 1e-4."""
    rep, errors = _coupled_loop(monkeypatch, tmp_path, helix_target(0.5, 40.0, 80.0), 1.25,
                                lambda k0, beta: 0.3 * k0, lambda k0, beta: 2.0 * (math.pi / 2 - beta),
                                correct=2, tolerance=0.01)
    its = rep["iterations"]
    assert len(its) == 3 and "clamped" not in its[0] and "out of reach" in its[1]["clamped"]
    assert its[1]["design"]["kappa_b_law_per_mm"] == pytest.approx(0.075, rel=1e-4)


def test_helix_pitch_out_of_reach(monkeypatch, tmp_path):
    """A run whose swollen strip is shorter than the target's axial length n p stops the
    loop with a note (no correction can reach it), keeping the verified first design."""
    law = fake_law()
    target = helix_target(0.5, 150.0, 80.0)   # n p = 75 mm of an 80 mm strip

    def fake(design, settings, out):
        k = 0.05
        return {"kappa_b_per_mm": k, "helix_angle_deg": 10.0, "pitch_mm": 2 * math.pi / k * math.sin(0.17),
                "loops": 0.6 * 80.0 * k / (2 * math.pi)}, RUN          # developed length 48 mm < 75 mm

    monkeypatch.setattr(loop, "measure_helix", fake)
    design, rep = loop.helix_loop(law, target, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                                  results_dir=tmp_path, correct=2)
    assert len(rep["iterations"]) == 1 and "pitch out of reach" in rep["note"]
    assert rep["within_tolerance"] is False


def test_cone_correction_step(monkeypatch, tmp_path):
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    target = cone_target(12.0, 36.0, angle=math.radians(15.0))
    A = law.a_table(1.0, 0.75).at(300.0)

    def fake(design, settings, out):
        a = math.degrees(math.atan(0.7 * A / design.grooves[0].angular_period))   # Eq. 5 with 0.7 A
        return {"cone_angle_fit_deg": a}, RUN

    monkeypatch.setattr(loop, "measure_cone", fake)
    design, rep = loop.cone_loop(law, target, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                                 results_dir=tmp_path, correct=True)
    assert rep["final"]["cone_angle"]["rel_error"] == pytest.approx(0.0, abs=1e-8)
    assert design.grooves[0].angular_period == pytest.approx(0.7 * A / math.tan(target.cone_angle), rel=1e-9)


def test_a_height_target_is_judged_and_corrected_by_the_heights(monkeypatch, tmp_path):
    """Reference: a stand-in whose cone fit always hits the angle while the Eq. 6 heights are
    those of tan(alpha) = 0.7 A / Delta theta (docs/inverse/cone25: fit +1.3 %, heights +45 %
    and +74 %, judged "within 10 %" by the fit alone). A --height target is judged by the
    heights and corrected through the angle they make, so one step hits them to 1e-8; an
    --angle target met by the fit gets a note that the heights disagree."""
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    A = law.a_table(1.0, 0.75).at(300.0)
    span = 24.0

    def fake_for(target):
        def fake(design, settings, out):
            h = span * math.sin(math.atan(0.7 * A / design.grooves[0].angular_period))
            return {"cone_angle_fit_deg": math.degrees(target.cone_angle), "height_centre_mm": h,
                    "height_edge_mm": h}, RUN
        return fake

    by_height = cone_target(12.0, 36.0, height=24.0 * math.sin(math.radians(15.0)))
    assert by_height.given == "height" and by_height.to_dict()["given"] == "height"
    monkeypatch.setattr(loop, "measure_cone", fake_for(by_height))
    _, rep = loop.cone_loop(law, by_height, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                            results_dir=tmp_path / "h", correct=True)
    first = rep["iterations"][0]["comparison"]
    assert first["cone_angle"]["rel_error"] == pytest.approx(0.0, abs=1e-12) and abs(first["height_centre"]["rel_error"]) > 0.1
    assert len(rep["iterations"]) == 2 and rep["within_tolerance"]   # not stopped at run 0 by the fit
    assert rep["final"]["height_centre"]["rel_error"] == pytest.approx(0.0, abs=1e-8)

    by_angle = cone_target(12.0, 36.0, angle=math.radians(15.0))
    monkeypatch.setattr(loop, "measure_cone", fake_for(by_angle))
    _, rep = loop.cone_loop(law, by_angle, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                            results_dir=tmp_path / "a", correct=True)
    assert len(rep["iterations"]) == 1 and rep["within_tolerance"]
    assert "no clean frustum" in rep["note"] and "height_centre" in rep["note"] and "cone_angle" not in rep["note"]


@pytest.mark.parametrize("achieved_deg,note", [(89.96, "is no cone"), (80.0, "correction step out of reach")])
def test_cone_correction_that_cannot_be_made_keeps_the_first_run(monkeypatch, tmp_path, achieved_deg, note):
    """A verified sector that curled into a cylinder (fit alpha -> 90 deg, as the coarse 3D run
    of docs/inverse.md did) or a correction beyond the fabrication limits ends the loop with a
    note: the first design and its comparison are reported, not lost to an error."""
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    target = cone_target(12.0, 36.0, angle=math.radians(15.0))
    monkeypatch.setattr(loop, "measure_cone", lambda design, settings, out: ({"cone_angle_fit_deg": achieved_deg}, RUN))
    design, rep = loop.cone_loop(law, target, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                                 results_dir=tmp_path, correct=True)
    assert note in rep["note"]
    assert len(rep["iterations"]) == 1 and rep["chosen_iteration"] == 0 and not rep["within_tolerance"]
    assert rep["final"]["cone_angle"]["achieved"] == pytest.approx(achieved_deg)


def test_correction_scale_is_exact_for_a_power_law():
    """Reference: y = a m^b. One point: the through-origin secant (exact only for b = 1); two
    points: the log-log secant recovers a and b, so the rescaled model hits the target to 1e-12.
    A measure that saturates or responds against the model (slope outside [0.2, 5]; as the 3D
    cone of docs/inverse.md did) falls back to the last run's ratio, which moves the design on
    instead of repeating one already run."""
    from groovemorph.inverse.verify import correction_scale

    a, b, target = 2.2, 0.7, 1.0
    y = lambda m: a * m ** b  # noqa: E731
    assert correction_scale([(0.5, y(0.5))], target) == pytest.approx(y(0.5) / 0.5, rel=1e-12)
    s = correction_scale([(0.5, y(0.5)), (0.3, y(0.3))], target)
    assert y(target / s) == pytest.approx(target, rel=1e-12)
    flat = [(0.5, 3.0), (0.3, 2.99)]                        # b ~ 0.006: saturated
    assert correction_scale(flat, target) == pytest.approx(2.99 / 0.3, rel=1e-12)
    against = [(1.0, 1.43), (0.7, 1.61)]                    # b < 0: less model, more achieved
    s = correction_scale(against, target)
    assert s == pytest.approx(1.61 / 0.7, rel=1e-12) and target / s < 0.7  # further than run 1
    with pytest.raises(Exception, match="positive and finite"):
        correction_scale([(0.5, -1.0)], target)


def test_cone_loop_with_several_corrections_converges_on_a_power_law_bias(monkeypatch, tmp_path):
    """Achieved tan(alpha) = 1.5 (A / Delta theta)^0.8 (not proportional: one through-origin
    step misses): the second correction (log-log secant through runs 0 and 1) is exact, so
    run 2 hits the target to 1e-8 and is the one kept."""
    law = fake_law(spec("pdms", 1.5), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,))
    target = cone_target(12.0, 36.0, angle=math.radians(20.0))
    A = law.a_table(1.0, 0.75).at(300.0)

    def fake(design, settings, out):
        m = A / design.grooves[0].angular_period
        return {"cone_angle_fit_deg": math.degrees(math.atan(1.5 * m ** 0.8))}, RUN

    monkeypatch.setattr(loop, "measure_cone", fake)
    _, rep = loop.cone_loop(law, target, 300.0, EXACT, {}, verify_settings=SolverSettings(),
                            results_dir=tmp_path, correct=3, tolerance=1e-9)
    errs = [abs(i["comparison"]["cone_angle"]["rel_error"]) for i in rep["iterations"]]
    assert len(errs) == 3 and errs[1] > 1e-4                # through-origin step: not exact for b != 1
    assert errs[2] == pytest.approx(0.0, abs=1e-8)
    assert rep["chosen_iteration"] == 2 and rep["within_tolerance"]


def test_loop_stops_after_the_requested_number_of_corrections(monkeypatch, tmp_path):
    law = fake_law()
    calls = []

    def fake(design, settings, out, time=None, half=True):
        calls.append(out)
        g = design.grooves[0]
        return {"kappa_b_per_mm": 1.2 * law.kappa(g.width, g.gap, g.depth, time) ** 1.05}, RUN

    monkeypatch.setattr(loop, "measure_curvature", fake)
    _, rep = loop.curvature_loop(law, 0.012, 300.0, EXACT, {"width": 1.5, "depth": 1.0},
                                 SolverSettings(), tmp_path, correct=2, tolerance=1e-12)
    assert len(rep["iterations"]) == 3 == len(calls)
    assert [c.name for c in calls] == ["iter_0", "iter_1", "iter_2"]
