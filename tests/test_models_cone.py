"""Conical frustum model (Results Eqs. 2-6), A(t) fit and store, the CLI."""
import json
import math

import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.errors import GroovemorphError
from groovemorph.models import (ATable, angle_period_for, fit_A, fit_A_table, list_A_tables, load_A_table,
                                predict_cone, save_A_table)


def test_forward_closed_forms():
    # Eq. 5 tan(alpha) = A / dtheta, Eq. 6 h = (s2 - s1) sin(alpha), Eq. 3 kappa = A / (dtheta s)
    A, dth = 0.05, math.radians(10)
    p = predict_cone(A, dth, 10.0, 30.0)
    assert math.tan(p.cone_angle) == pytest.approx(A / dth, rel=1e-12)
    assert p.height == pytest.approx(20.0 * math.sin(math.atan(A / dth)), rel=1e-12)
    assert p.curvature_inner == pytest.approx(A / (dth * 10.0), rel=1e-12)
    # Eq. 4 kappa_c = tan(alpha) / s equals Eq. 3's kappa_b at every radius (Eq. 5 by construction)
    assert p.curvature_outer == pytest.approx(math.tan(p.cone_angle) / 30.0, rel=1e-12)
    assert p.period_inner == pytest.approx(10.0 * dth, rel=1e-12)


def test_inverse_round_trips():
    # inverse(forward) = identity, for both targets, to 1e-12 relative
    A = 0.08
    p = predict_cone(A, math.radians(7), 12.0, 36.0)
    assert angle_period_for(A, cone_angle=p.cone_angle) == pytest.approx(math.radians(7), rel=1e-12)
    assert angle_period_for(A, height=p.height, inner_radius=12.0, outer_radius=36.0) == pytest.approx(
        math.radians(7), rel=1e-12)


def test_inverse_rejects_unreachable_height():
    with pytest.raises(GroovemorphError, match="s2 - s1"):
        angle_period_for(0.05, height=25.0, inner_radius=10.0, outer_radius=30.0)
    with pytest.raises(GroovemorphError, match="exactly one"):
        angle_period_for(0.05)


def test_wrap_angle_closes_the_cone():
    # a sector of theta_a = 2 pi cos(alpha) wraps exactly once (developable: lengths kept)
    p = predict_cone(0.05, math.radians(10), 10.0, 30.0)
    assert p.wrap_angle(2 * math.pi * math.cos(p.cone_angle)) == pytest.approx(2 * math.pi, rel=1e-12)


def test_fit_A_exact_and_noisy():
    # Fig. 4B setting: g = 1.5..6.5 mm, w = 1 mm. Exact data -> exact A, R^2 = 1
    gaps = np.arange(1.5, 7.0, 1.0)
    A_true = 0.042
    A, r2 = fit_A(gaps, 1.0, A_true / (gaps + 1.0))
    assert A == pytest.approx(A_true, rel=1e-12) and r2 == pytest.approx(1.0, abs=1e-12)
    # 1% noise (seed 1): A within 2% and R^2 > 0.95
    rng = np.random.default_rng(1)
    k = A_true / (gaps + 1.0) * (1 + 0.01 * rng.standard_normal(gaps.size))
    A, r2 = fit_A(gaps, 1.0, k)
    assert A == pytest.approx(A_true, rel=0.02) and r2 > 0.95


def test_fit_A_matches_normal_equations():
    # reference: numpy lstsq on the single-column design matrix
    g = np.array([1.5, 2.5, 4.0]); w = np.array([1.0, 1.0, 0.5]); k = np.array([0.02, 0.011, 0.009])
    x = 1 / (g + w)
    ref = np.linalg.lstsq(x[:, None], k, rcond=None)[0][0]
    assert fit_A(g, w, k)[0] == pytest.approx(ref, rel=1e-12)


def test_A_table_store_round_trip(tmp_path):
    times = [0.0, 60.0, 120.0, 240.0]
    gaps = [1.5, 2.5, 3.5]
    A_t = np.array([0.0, 0.03, 0.05, 0.02])
    kappas = A_t[None, :] / (np.array(gaps)[:, None] + 1.0)
    table = fit_A_table("pasta", 1.0, 0.75, 1.5, times, gaps, kappas, source="synthetic")
    assert np.allclose(table.A, A_t, rtol=1e-12, atol=1e-15)
    store = tmp_path / "A.json"
    save_A_table(table, store)
    other = ATable("pdms", 1.0, 0.75, 1.5, (0.0, 10.0), (0.0, 0.1), (1.0, 1.0))
    save_A_table(other, store)
    save_A_table(table, store)                       # replaces, does not duplicate
    assert len(list_A_tables(store)) == 2
    back = load_A_table(store, "Pasta", 1.0, 0.75, 1.5)
    assert back.A == table.A and back.times == table.times and back.source == "synthetic"
    assert math.isnan(back.r2[0])                    # kappa = 0 at t = 0: R^2 undefined, stored as null
    assert back.at(90.0) == pytest.approx(0.04, rel=1e-12)   # linear interpolation between 60 and 120 s
    assert back.peak() == pytest.approx((120.0, 0.05), rel=1e-12)
    with pytest.raises(GroovemorphError, match="no A table"):
        load_A_table(store, "pasta", 0.5, 0.75, 1.5)


def test_cli_cone_json(capsys):
    rc = main(["model", "cone", "--angle-period", "10deg", "--inner-radius", "10mm", "--outer-radius", "30mm",
               "--A", "0.05", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    alpha = math.atan(0.05 / math.radians(10))            # Eq. 5
    assert out["cone_angle_deg"] == pytest.approx(math.degrees(alpha), rel=1e-12)
    assert out["height_mm"] == pytest.approx(20 * math.sin(alpha), rel=1e-12)
    assert out["curvature_inner_per_mm"] == pytest.approx(0.05 / (math.radians(10) * 10), rel=1e-12)


def test_cli_cone_inverse_height(capsys):
    rc = main(["model", "cone", "--height", "5mm", "--inner-radius", "10mm", "--outer-radius", "30mm",
               "--A", "0.05", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["height_mm"] == pytest.approx(5.0, rel=1e-12)
    assert out["angle_period_deg"] == pytest.approx(math.degrees(0.05 / math.tan(math.asin(0.25))), rel=1e-12)


def test_cli_cone_bad_radii(capsys):
    rc = main(["model", "cone", "--angle-period", "10deg", "--inner-radius", "30mm", "--outer-radius", "10mm",
               "--A", "0.05"])
    assert rc == 2 and "radii" in capsys.readouterr().err


def test_cli_cone_refuses_grooves_that_do_not_fit_and_options_it_would_ignore(capsys):
    """Reference: Eq. 5 at alpha = 89 deg with A = 0.05 gives dtheta = 0.05 / tan(89 deg) =
    8.73e-4 rad, a period s1 dtheta = 0.00873 mm at s1 = 10 mm: below a 1 mm groove (no gap),
    printed as a layout before; beside --A the table's options were ignored without a word."""
    base = ["model", "cone", "--inner-radius", "10mm", "--outer-radius", "30mm", "--A", "0.05"]
    assert main([*base, "--cone-angle", "89deg", "--width", "1mm"]) == 2
    err = capsys.readouterr().err
    assert "groove period at s1, 0.008728 mm, is not above the groove width 1 mm" in err
    assert main([*base, "--cone-angle", "20deg", "--width", "1mm", "--json"]) == 0   # 10 * 0.05/tan(20 deg) = 1.37 mm
    capsys.readouterr()
    assert main([*base, "--cone-angle", "20deg", "--time", "3min"]) == 2
    assert "--time: pick A(t) from --a-table" in capsys.readouterr().err


def test_cli_cone_reads_A_from_a_table_store(tmp_path, capsys):
    """model cone --a-table: A(t) interpolated linearly in the stored table (exact arithmetic),
    then Eq. 5 tan(alpha) = A / dtheta; 'peak' picks the largest A; a missing key is one line."""
    store = tmp_path / "A.json"
    save_A_table(ATable("pasta", 1.0, 1.0, 2.0, (60.0, 120.0, 480.0), (0.02, 0.04, 0.03), (0.99, 0.98, 0.97)), store)
    common = ["model", "cone", "--a-table", str(store), "--material", "pasta", "--width", "1mm", "--depth", "1mm",
              "--thickness", "2mm", "--inner-radius", "12mm", "--outer-radius", "36mm", "--json"]
    assert main([*common, "--time", "90 s", "--cone-angle", "15deg"]) == 0   # (20 deg: a 0.99 mm period, no gap)
    out = json.loads(capsys.readouterr().out)
    assert out["A"] == pytest.approx(0.03, rel=1e-12) and out["time_s"] == 90.0
    assert math.radians(out["angle_period_deg"]) == pytest.approx(0.03 / math.tan(math.radians(15)), rel=1e-12)
    assert main([*common, "--time", "peak", "--angle-period", "10deg"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["A"] == 0.04 and out["time_s"] == 120.0
    assert math.tan(math.radians(out["cone_angle_deg"])) == pytest.approx(0.04 / math.radians(10), rel=1e-12)
    assert main(["model", "cone", "--a-table", str(store), "--material", "pasta", "--inner-radius", "12mm",
                 "--outer-radius", "36mm", "--cone-angle", "20deg"]) == 2
    err = capsys.readouterr().err
    assert "--a-table needs --width, --depth, --thickness" in err and "Traceback" not in err


def test_fit_A_r2_is_about_the_mean_and_may_be_negative():
    # by hand: gaps 1 and 3 mm, w = 1 mm, so x = 1/(g + w) = 0.5, 0.25; kappa 1.0, 1.1 /mm;
    # A = sum x k / sum x^2 = 0.775 / 0.3125 = 2.48; SS_res = 0.24^2 + 0.48^2 = 0.288;
    # SS_tot about the mean 1.05: 0.005; R^2 = 1 - 0.288 / 0.005 = -56.6 (an R^2 about zero: 0.870)
    A, r2 = fit_A(np.array([1.0, 3.0]), 1.0, np.array([1.0, 1.1]))
    assert A == pytest.approx(2.48, rel=1e-12)
    assert r2 == pytest.approx(-56.6, rel=1e-12)
