"""Neo-Hookean compression fit (Methods Eq. 1) on synthetic data from Table S2."""
import json

import numpy as np
import pytest

from groovemorph.calibrate import (CompressionData, fit_compression, material_from_fit, neo_hookean_stress,
                                   read_compression_csv)
from groovemorph.cli import main
from groovemorph.errors import GroovemorphError
from groovemorph.materials import load

TABLE_S2_C1 = [0.0223, 0.0285, 0.0141, 0.0207, 0.0106, 0.0058, 0.0138]   # MPa


def synthetic(C1, rng, n=81, max_strain=0.20, noise=0.02):
    """Strain 0 .. -0.20 (the test's maximum strain, Fig. S7), stress from Eq. 1 plus Gaussian
    noise with sd = noise * |stress at 8 %|."""
    strain = -np.linspace(0.0, max_strain, n)
    stress = neo_hookean_stress(C1, 1.0 + strain)
    sd = noise * abs(float(neo_hookean_stress(C1, 0.92)))
    return strain, stress + sd * rng.standard_normal(n)


def write_csv(path, strain, stress, header="strain,stress_MPa", scale=1.0):
    rows = "\n".join(f"{float(e)!r},{float(s) * scale!r}" for e, s in zip(strain, stress))
    path.write_text(f"{header}\n{rows}\n")
    return path


@pytest.mark.parametrize("C1", TABLE_S2_C1)
def test_recovers_table_s2_C1(C1, tmp_path):
    # reference: the C1 that generated the data; tolerance 3 % and inside the 99 % CI
    rng = np.random.default_rng(20210507)
    data = read_compression_csv(write_csv(tmp_path / "d.csv", *synthetic(C1, rng)))
    fit = fit_compression(data)
    assert fit.n_points == 33                          # |strain| <= 0.08 on a 0.0025 grid
    assert fit.C1 == pytest.approx(C1, rel=0.03)
    wide = fit_compression(data, confidence=0.99)
    assert wide.C1_ci[0] <= C1 <= wide.C1_ci[1]
    assert fit.shear_modulus == pytest.approx(2 * fit.C1) and fit.youngs_modulus == pytest.approx(6 * fit.C1)
    assert fit.r2 > 0.99


def test_noise_free_is_exact():
    strain = -np.linspace(0, 0.08, 9)
    data = CompressionData(tuple(strain), tuple(neo_hookean_stress(0.0223, 1 + strain)), -1, -1)
    fit = fit_compression(data)
    assert fit.C1 == pytest.approx(0.0223, rel=1e-12) and fit.std_error < 1e-12


def test_confidence_interval_coverage():
    # the t-interval is exact for Gaussian noise: over 400 data sets (seed 7) the 95 % CI covers
    # the true C1 in 95 % of them; binomial sd 1.1 %, accept 91-99 %
    rng = np.random.default_rng(7)
    C1 = 0.0141
    hits = 0
    for _ in range(400):
        e, s = synthetic(C1, rng, noise=0.05)
        fit = fit_compression(CompressionData(tuple(e), tuple(s), -1, -1))
        hits += fit.C1_ci[0] <= C1 <= fit.C1_ci[1]
    assert 0.91 <= hits / 400 <= 0.99


def test_sign_conventions_and_units_agree(tmp_path):
    # the same test written as negative strain/stress in MPa and as positive magnitudes in kPa
    # must give the same C1 (to 1e-12 relative)
    rng = np.random.default_rng(3)
    e, s = synthetic(0.0207, rng)
    neg = fit_compression(read_compression_csv(write_csv(tmp_path / "a.csv", e, s)))
    pos = fit_compression(read_compression_csv(write_csv(tmp_path / "b.csv", -e, -s, "strain,stress [kPa]", scale=1e3)))
    assert pos.C1 == pytest.approx(neg.C1, rel=1e-12)
    pct = fit_compression(read_compression_csv(write_csv(tmp_path / "c.csv", -e * 100, -s, "strain_percent,stress (MPa)")))
    assert pct.C1 == pytest.approx(neg.C1, rel=1e-12)


def test_bad_headers(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("strain,stress\n0,0\n-0.01,-0.001\n")
    with pytest.raises(GroovemorphError, match="names no unit"):
        read_compression_csv(p)
    p.write_text("strain,stress_mm\n0,0\n-0.01,-0.001\n")
    with pytest.raises(GroovemorphError, match="stress"):
        read_compression_csv(p)
    p.write_text("eps,stress_MPa\n0,0\n-0.01,-0.001\n")
    with pytest.raises(GroovemorphError, match="need a 'strain'"):
        read_compression_csv(p)


def test_material_keeps_table_s1_ratio():
    strain = -np.linspace(0, 0.08, 9)
    fit = fit_compression(CompressionData(tuple(strain), tuple(neo_hookean_stress(0.0223, 1 + strain)), -1, -1))
    m = material_from_fit(fit)
    # G = 2 C1 (Methods), K/G = 100 as both presets of Table S1
    assert m.shear_modulus == pytest.approx(0.0446, rel=1e-12) and m.bulk_modulus == pytest.approx(4.46, rel=1e-12)
    assert m.chi == 0.5 and m.name == "pasta-fit"


def test_cli_fit_compression(tmp_path, capsys):
    rng = np.random.default_rng(11)
    csv_path = write_csv(tmp_path / "sample1.csv", *synthetic(0.0223, rng))
    out = tmp_path / "out"
    rc = main(["fit", "compression", str(csv_path), "--out", str(out), "--json",
               "--material-out", str(tmp_path / "m.toml")])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert res["C1_MPa"] == pytest.approx(0.0223, rel=0.03)                 # Table S2 sample 1
    assert res["G_MPa"] == pytest.approx(2 * res["C1_MPa"], rel=1e-12)
    assert res["E_ci_MPa"][0] == pytest.approx(6 * res["C1_ci_MPa"][0], rel=1e-12)
    assert (out / "sample1_fit.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    stored = json.loads((out / "sample1_fit.json").read_text())
    assert stored["C1_MPa"] == res["C1_MPa"]
    import groovemorph

    assert stored["version"] == groovemorph.__version__ and stored["settings"]["max_strain"] == pytest.approx(0.08)
    m = load(tmp_path / "m.toml")                                            # usable by every command
    assert m.shear_modulus == pytest.approx(res["G_MPa"], rel=1e-9)
    assert m.bulk_modulus == pytest.approx(100 * res["G_MPa"], rel=1e-9)


def test_cli_fit_reports_errors(tmp_path, capsys):
    assert main(["fit", "compression", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err


def test_standard_error_and_interval_by_hand():
    # reference: least squares through the origin in x = 2 (lambda - lambda^-2): se =
    # sqrt(SS_res / (n - 1) / sum x^2), the half-width t_{0.975, n-1} se (1e-12)
    import math

    from scipy import stats

    from groovemorph.calibrate.compression import CompressionData, fit_compression

    strain = (-0.01, -0.02, -0.03, -0.04, -0.05)
    stress = (-0.0031, -0.0058, -0.0095, -0.0118, -0.0152)     # compression written negative
    fit = fit_compression(CompressionData(strain, stress, -1, -1), max_strain=0.08, confidence=0.95)
    lam = 1.0 + np.asarray(strain)
    x, y = 2.0 * (lam - lam ** -2), np.asarray(stress)
    C1 = float(x @ y / (x @ x))
    se = math.sqrt(float((y - C1 * x) @ (y - C1 * x)) / 4 / float(x @ x))
    assert fit.C1 == pytest.approx(C1, rel=1e-12) and fit.std_error == pytest.approx(se, rel=1e-12)
    assert fit.C1_ci[1] - fit.C1 == pytest.approx(stats.t.ppf(0.975, 4) * se, rel=1e-12)


@pytest.mark.parametrize("rows, message", [
    (["-0.01,-0.003"] * 5, "5 point(s) within 0.08 strain, 1 distinct; need at least two distinct strains"),  # printed R^2 = nan
    (["-0.01,-1e299", "-0.02,-2e299", "-0.03,-3e299"], "the fit overflows (stresses up to 3e+299: in MPa?)"),  # CI -inf .. inf
])
def test_degenerate_compression_data_is_one_line(tmp_path, capsys, rows, message):
    from groovemorph.cli import main

    f = tmp_path / "d.csv"
    f.write_text("strain,stress_MPa\n" + "\n".join(rows) + "\n")
    assert main(["fit", "compression", str(f)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Warning" not in err
