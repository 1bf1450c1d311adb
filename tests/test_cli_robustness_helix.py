"""model helix: a negative curvature (reversed bending, as analyze reports it) gives the mirror
image of the |kappa| helix; angle errors are in deg; grooves along the strip are refused."""
import json
import math

import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.models import helix_centerline, predict_helix

BASE = ["model", "helix", "--length", "80mm", "--angle", "30deg"]


def _json(capsys, curvature):
    assert main([*BASE, f"--curvature={curvature}", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_negative_curvature_same_numbers_mirrored(capsys):
    pos, neg = _json(capsys, "0.078/mm"), _json(capsys, "-0.078/mm")
    for key in ("loops", "pitch_mm", "radius_mm", "axial_length_mm", "helix_angle_deg", "curvature_per_mm"):
        assert neg[key] == pytest.approx(pos[key], rel=1e-12), key
    assert pos["bending_sign"] == 1 and neg["bending_sign"] == -1
    assert neg["torsion_per_mm"] == pytest.approx(-pos["torsion_per_mm"], rel=1e-12)   # winds the other way


def test_negative_curvature_text_says_mirror_image(capsys):
    assert main([*BASE, "--curvature=-0.078/mm"]) == 0
    out = capsys.readouterr().out
    assert "mirror image" in out and "winds the other way" in out
    assert "radius        6.41 mm" in out


def test_mirrored_centerline_has_opposite_torsion():
    # the centre line of the mirrored prediction really has the opposite torsion
    pred = predict_helix(80.0, math.radians(25), -0.1)
    x = helix_centerline(pred, 4001)
    s = np.linspace(0, 80.0, 4001)
    d1 = np.gradient(x, s, axis=0)
    d2 = np.gradient(d1, s, axis=0)
    d3 = np.gradient(d2, s, axis=0)
    mid = slice(100, -100)
    c = np.cross(d1, d2)[mid]
    tau = np.einsum("ij,ij->i", c, d3[mid]) / np.linalg.norm(c, axis=1) ** 2
    assert pred.torsion < 0
    assert np.allclose(tau, pred.torsion, rtol=1e-3)


@pytest.mark.parametrize("args, msg", [
    (["--angle", "200deg"], "beta = 200 deg must lie in [0, 180] deg"),
    (["--angle", "30deg", "--helix-angle", "100deg"], "gamma = 100 deg must lie in [-90, 90] deg"),
    (["--angle", "0deg"], "grooves along the strip make no helix"),
    (["--angle", "180deg"], "grooves along the strip make no helix"),
    (["--angle", "30deg", "--helix-angle", "90deg"], "makes no helix (radius 0"),
    (["--angle", "30deg", "--curvature=0/mm"], "must not be zero"),
])
def test_bad_angles_are_errors_in_deg(capsys, args, msg):
    argv = ["model", "helix", "--length", "80mm", *args]
    if not any(a.startswith("--curvature") for a in args):
        argv.append("--curvature=0.078/mm")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert msg in err and " rad " not in err


def test_the_angles_have_one_name_each_and_options_are_never_abbreviated(capsys):
    """--groove-angle (beta, model helix) and --cone-angle (alpha, model and design cone) are the
    names; --angle stays their alias. Reference: the same JSON either way. argparse abbreviates
    options by default, and took `model cone --angle 20deg` for --angle-period (before 0.8.6: a
    groove period where a cone angle was meant); an abbreviation is now refused (rc 2)."""
    runs = []
    for args in (["model", "helix", "--length", "80mm", "--angle", "30deg"],
                 ["model", "helix", "--length", "80mm", "--groove-angle", "30deg"]):
        assert main([*args, "--curvature", "0.078/mm", "--json"]) == 0
        runs.append(json.loads(capsys.readouterr().out))
    cone = ["model", "cone", "--A", "0.05", "--inner-radius", "10mm", "--outer-radius", "30mm", "--json"]
    for name in ("--angle", "--cone-angle"):
        assert main([*cone, name, "20deg"]) == 0
        runs.append(json.loads(capsys.readouterr().out))
    assert runs[0] == runs[1] and runs[2] == runs[3]
    assert runs[2]["cone_angle_deg"] == pytest.approx(20.0, rel=1e-12)
    assert runs[2]["angle_period_deg"] == pytest.approx(math.degrees(0.05 / math.tan(math.radians(20))), rel=1e-12)
    with pytest.raises(SystemExit) as stop:
        main([*cone, "--angle-per", "10deg"])
    assert stop.value.code == 2 and "--angle-per" in capsys.readouterr().err
