"""Helix model (Results Eq. 1): paper numbers, the helix identities behind it, the CLI."""
import json
import math

import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.errors import GroovemorphError
from groovemorph.models import helix_centerline, predict_helix


def test_paper_one_loop_at_kappa_2pi_over_L():
    # Results: "a full helix loop would form at t = 56 s, kappa_b = 2 pi / L = 0.078 mm^-1", L = 80 mm
    pred = predict_helix(80.0, math.radians(30), 2 * math.pi / 80.0)
    assert pred.loops == pytest.approx(1.0, rel=1e-12)
    # the paper's rounded 0.078 /mm gives 80 * 0.078 / (2 pi) = 0.99313 loops
    assert predict_helix(80.0, math.radians(30), 0.078).loops == pytest.approx(0.99313, abs=1e-5)


def test_eq1_closed_forms():
    # Eq. 1 with beta = 30 deg: gamma_bar = 60 deg, p = (2 pi / kappa) sin 60, r = cos 60 / kappa
    k = 0.078
    pred = predict_helix(80.0, math.radians(30), k)
    assert math.degrees(pred.ideal_helix_angle) == pytest.approx(60.0, rel=1e-12)
    assert pred.helix_angle == pred.ideal_helix_angle
    assert pred.pitch == pytest.approx(2 * math.pi / k * math.sin(math.radians(60)), rel=1e-12)
    assert pred.radius == pytest.approx(math.cos(math.radians(60)) / k, rel=1e-12)
    assert pred.axial_length == pytest.approx(pred.loops * pred.pitch, rel=1e-12)   # H = n p


def test_simulated_helix_angle_changes_pitch_not_loops():
    # Eq. 1 uses the simulated gamma in p only (Fig. 3D); n = L kappa / 2 pi stays
    ideal = predict_helix(80.0, math.radians(30), 0.078)
    sim = predict_helix(80.0, math.radians(30), 0.078, helix_angle=math.radians(40))
    assert sim.loops == ideal.loops
    assert sim.pitch == pytest.approx(2 * math.pi / 0.078 * math.sin(math.radians(40)), rel=1e-12)
    assert math.degrees(sim.ideal_helix_angle) == pytest.approx(60.0)


def test_beta_90_is_a_ring():
    # beta = 90 deg: pure bending, gamma_bar = 0, pitch 0, radius 1/kappa
    pred = predict_helix(21.5, math.pi / 2, 0.2)
    assert pred.pitch == pytest.approx(0.0, abs=1e-12)
    assert pred.radius == pytest.approx(5.0, rel=1e-12)


def test_centerline_is_unit_speed_with_eq1_curvature_and_torsion():
    # Invariant of the derivation: the centre line has arc length L, curvature kappa_b cos(gamma),
    # torsion kappa_b sin(gamma) (|Darboux vector| = kappa_b). Finite differences, tol 1e-4 relative.
    pred = predict_helix(80.0, math.radians(25), 0.1)
    x = helix_centerline(pred, 20001)
    seg = np.linalg.norm(np.diff(x, axis=0), axis=1)
    assert seg.sum() == pytest.approx(80.0, rel=1e-6)
    h = 80.0 / 20000
    d1 = np.gradient(x, h, axis=0)
    d2 = np.gradient(d1, h, axis=0)
    d3 = np.gradient(d2, h, axis=0)
    mid = slice(100, -100)
    c = np.cross(d1, d2)[mid]
    kappa = np.linalg.norm(c, axis=1) / np.linalg.norm(d1[mid], axis=1) ** 3
    tau = np.einsum("ij,ij->i", c, d3[mid]) / np.linalg.norm(c, axis=1) ** 2
    assert np.allclose(kappa, pred.curvature, rtol=1e-4)
    assert np.allclose(tau, pred.torsion, rtol=1e-4)
    assert math.hypot(pred.curvature, pred.torsion) == pytest.approx(0.1, rel=1e-12)


def test_bad_input_is_a_one_line_error():
    with pytest.raises(GroovemorphError, match="kappa_b"):
        predict_helix(80.0, 0.5, 0.0)
    with pytest.raises(GroovemorphError, match="length"):
        predict_helix(-1.0, 0.5, 0.1)


def test_cli_helix_json(capsys):
    rc = main(["model", "helix", "--length", "80mm", "--angle", "30deg", "--curvature", "0.078 1/mm", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["loops"] == pytest.approx(80 * 0.078 / (2 * math.pi), rel=1e-12)       # Eq. 1
    assert out["helix_angle_deg"] == pytest.approx(60.0, rel=1e-12)
    assert out["pitch_mm"] == pytest.approx(2 * math.pi / 0.078 * math.sin(math.radians(60)), rel=1e-12)
    assert out["radius_mm"] == pytest.approx(0.5 / 0.078, rel=1e-12)


def test_cli_helix_given_angle_and_text(capsys):
    rc = main(["model", "helix", "--length", "8cm", "--angle", "30deg", "--curvature", "0.078 1/mm",
               "--helix-angle", "40deg"])
    assert rc == 0
    text = capsys.readouterr().out
    pitch = 2 * math.pi / 0.078 * math.sin(math.radians(40))
    assert f"{pitch:.4g} mm" in text and "ideal 60 deg" in text


def test_cli_needs_units(capsys):
    rc = main(["model", "helix", "--length", "80", "--angle", "30deg", "--curvature", "0.078 1/mm"])
    assert rc == 2
    assert "--length" in capsys.readouterr().err


def test_cli_curvature_slash_form(capsys):
    assert main(["model", "helix", "--length", "80mm", "--angle", "30deg", "--curvature", "0.078/mm", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # "0.078/mm" is read as 0.078 /mm: Eq. 1 as test_paper_one_loop_at_kappa_2pi_over_L
    assert out["kappa_b_per_mm"] == pytest.approx(0.078, rel=1e-12)
    assert out["loops"] == pytest.approx(0.99313, abs=1e-5)
