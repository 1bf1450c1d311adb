"""``groovemorph design`` in-process on a synthetic strip-law cache (no simulation), plus one
reduced-size slow test that builds a real coarse 2D law and verifies a curvature design."""
import dataclasses
import json
import math

import pytest

from _inverse_fake import A_true, fake_law, kappa_true, spec
from groovemorph.cli import main
from groovemorph.design import load


@pytest.fixture()
def pasta_cache(tmp_path):
    d = tmp_path / "cache"
    fake_law(spec("pasta", 2.0, 720.0), widths=(0.5, 1.5), gaps=(1.5, 3.0), depths=(1.0, 1.5), cache_dir=d)
    return d


@pytest.fixture()
def pdms_cache(tmp_path):
    d = tmp_path / "cache"
    fake_law(spec("pdms", 1.5, 300.0), widths=(1.0,), gaps=(1.5, 3.0, 6.5), depths=(0.75,), cache_dir=d)
    return d


def test_curvature_command_writes_a_valid_design(tmp_path, pasta_cache, capsys):
    out = tmp_path / "strip.toml"
    rc = main(["design", "curvature", "--target", "0.016/mm", "--time", "4 min", "--material", "pasta",
               "--cache", str(pasta_cache), "--width", "1.5mm", "--depth", "1mm", "--out", str(out), "--json"])
    assert rc == 0
    rep = json.loads(capsys.readouterr().out)
    d = load(out)
    g = d.grooves[0]
    # reference: Eq. 2 exact in the synthetic law -> g = A(240 s) / kappa - w, to the 1 um the
    # design file is written to (--length-step); the report's kappa is the law's there
    assert g.gap == round(A_true(1.5, 1.0, 2.0, 240.0) / 0.016 - 1.5, 3)
    assert rep["iterations"][0]["design"]["kappa_b_law_per_mm"] == pytest.approx(A_true(1.5, 1.0, 2.0, 240.0) / (g.gap + 1.5), rel=1e-9)
    rc = main(["design", "curvature", "--target", "0.016/mm", "--time", "4 min", "--material", "pasta", "--cache",
               str(pasta_cache), "--width", "1.5mm", "--depth", "1mm", "--out", str(tmp_path / "fine.toml"),
               "--length-step", "0mm", "--json"])
    capsys.readouterr()
    assert rc == 0 and load(tmp_path / "fine.toml").grooves[0].gap == pytest.approx(
        A_true(1.5, 1.0, 2.0, 240.0) / 0.016 - 1.5, rel=1e-9)
    assert d.protocol.end_time == 240.0 and d.material.name == "pasta"
    assert rep["iterations"][0]["design"]["solved_for"] == "gap"
    assert (tmp_path / "strip.design.json").exists()
    assert main(["check", str(out)]) == 0


def test_helix_command(tmp_path, pasta_cache, capsys):
    out = tmp_path / "helix.toml"
    rc = main(["design", "helix", "--loops", "0.5", "--pitch", "15mm", "--length", "80mm", "--time", "5 min",
               "--cache", str(pasta_cache), "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "helix design" in text and "beta" in text
    g = load(out).grooves[0]
    # Eq. 1: sin(gamma) = n p / L, beta = 90 deg - gamma; kappa_b = 2 pi n / L; beta to the
    # 0.01 deg and the gap to the 1 um the file is written to (--angle-step, --length-step)
    assert math.degrees(g.angle) == pytest.approx(round(90 - math.degrees(math.asin(0.5 * 15 / 80)), 2), abs=1e-12)
    assert kappa_true(g.width, g.gap, g.depth, 2.0, 300.0) == pytest.approx(2 * math.pi * 0.5 / 80, rel=1e-3)
    assert main(["check", str(out)]) == 0


def test_cone_command_and_A_table(tmp_path, pdms_cache, capsys):
    out = tmp_path / "cone.toml"
    rc = main(["design", "cone", "--angle", "15deg", "--inner-radius", "12mm", "--outer-radius", "36mm",
               "--material", "pdms", "--time", "5 min", "--cache", str(pdms_cache), "--out", str(out), "--json"])
    assert rc == 0
    rep = json.loads(capsys.readouterr().out)
    g = load(out).grooves[0]
    A = A_true(1.0, 0.75, 1.5, 300.0)
    # Eq. 5, to the 0.01 deg the file is written to (--angle-step)
    assert math.degrees(g.angular_period) == pytest.approx(round(math.degrees(A / math.tan(math.radians(15))), 2), abs=1e-12)
    assert (pdms_cache / "A_tables.json").exists()
    # the stored A table is what `groovemorph model cone` takes: same cone angle back
    assert main(["model", "cone", "--A", repr(rep["iterations"][0]["design"]["A"]), "--angle-period",
                 f"{math.degrees(g.angular_period)!r} deg", "--inner-radius", "12mm", "--outer-radius", "36mm",
                 "--json"]) == 0
    m = json.loads(capsys.readouterr().out)
    assert m["cone_angle_deg"] == pytest.approx(rep["iterations"][0]["design"]["prediction"]["cone_angle_deg"], rel=1e-9)
    assert m["cone_angle_deg"] == pytest.approx(15.0, rel=1e-3)
    assert main(["check", str(out)]) == 0


def test_law_command_lists_the_cache(pdms_cache, tmp_path, capsys):
    store = tmp_path / "A.json"
    assert main(["design", "law", "--material", "pdms", "--cache", str(pdms_cache), "--a-table", str(store),
                 "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert len(rep["samples"]) == 3 and rep["A_tables"][0]["r2_at_peak"] == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("argv, msg", [
    (["curvature", "--target", "0.05", "--time", "8 min"], "no unit"),
    (["curvature", "--target", "0.5/mm", "--time", "8 min"], "out of reach"),
    (["curvature", "--target", "0.01/mm", "--time", "8 min", "--min-gap", "5mm"], "fabrication limits"),
    (["helix", "--loops", "3", "--pitch", "40mm", "--length", "80mm"], "axial length"),
    (["cone", "--angle", "20deg", "--inner-radius", "30mm", "--outer-radius", "12mm"], "radii"),
    (["curvature", "--target", "0.01/mm", "--time", "30 min"], "time"),
])
def test_bad_input_is_one_line_exit_2(argv, msg, tmp_path, pasta_cache, capsys):
    rc = main(["design", *argv, "--cache", str(pasta_cache), "--out", str(tmp_path / "x.toml")])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("error:") and msg in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.toml").exists()


@pytest.mark.slow
def test_curvature_design_loop_verified_by_simulation(tmp_path, capsys):
    """Reduced size: PDMS, h = 1.5 mm, w = 1 mm, d = 0.75 mm, two gaps, 2D half model on a
    coarse mesh (bulk 0.5 mm, first layer 1/32 mm, corners rounded with 0.2 mm), 100 s. The
    target is the law's curvature half-way between the gaps at 80 s; the verification run of
    the designed strip must land within 10 % (the issue's bar)."""
    from groovemorph.inverse.strip_law import StripCache, StripSpec, build_strip_law, default_solver_settings
    from groovemorph.materials import preset

    cache = tmp_path / "cache"
    common = ["--material", "pdms", "--thickness", "1.5mm", "--widths", "1mm", "--depths", "0.75mm",
              "--gaps", "1.5mm,4mm", "--law-end", "100 s", "--law-min-size", "0.03125mm",
              "--corner-radius", "0.2mm", "--cache", str(cache)]
    settings = dataclasses.replace(default_solver_settings(), min_size=0.03125)   # what --law-min-size makes
    law = build_strip_law(StripSpec(preset("pdms"), 1.5, 100.0, corner_radius=0.2), (1.0,), (1.5, 4.0), (0.75,),
                          settings, StripCache(cache), log=lambda m: None)
    target = law.kappa(1.0, 2.75, 0.75, 80.0)
    assert law.kappa(1.0, 4.0, 0.75, 80.0) < target < law.kappa(1.0, 1.5, 0.75, 80.0)
    out = tmp_path / "strip.toml"
    rc = main(["design", "curvature", "--target", f"{target!r}/mm", "--time", "80 s", *common,
               "--out", str(out), "--verify", "--json"])
    assert rc == 0
    rep = json.loads(capsys.readouterr().out)
    c = rep["final"]["kappa_b"]
    assert abs(c["rel_error"]) <= 0.10, c
    assert json.loads((tmp_path / "strip.verify.json").read_text())["within_tolerance"]


def test_helix_command_says_when_a_run_was_clamped(tmp_path, pasta_cache, capsys, monkeypatch):
    """A correction made at the law's limit (inverse.loop's "clamped" note) is printed, and a
    corrected law curvature is shown beside Eq. 1's (a user read the clamped value as the target)."""
    import groovemorph.inverse.loop as loop_mod

    real = loop_mod.helix_loop

    def noted(*a, **k):
        design, report = real(*a, **k)
        report["iterations"][-1].update(clamped="law curvature 0.08787 1/mm out of reach: made at 0.06959",
                                        kappa_scale=0.5)
        return design, report
    monkeypatch.setattr(loop_mod, "helix_loop", noted)
    assert main(["design", "helix", "--loops", "0.5", "--pitch", "15mm", "--length", "80mm", "--time", "5 min",
                 "--cache", str(pasta_cache), "--out", str(tmp_path / "h.toml")]) == 0
    text = capsys.readouterr().out
    assert "run 0 clamped: law curvature 0.08787 1/mm out of reach" in text
    assert f"Eq. 1's {2 * math.pi * 0.5 / 80:.4g} 1/mm corrected by the runs" in text


def test_cone_out_of_reach_hint_matches_the_reason(tmp_path, pdms_cache, capsys):
    """Too small a cone angle needs a Delta theta beyond the sector: the hint says a larger
    angle or sector (it used to give the too-large angle's hint, a smaller angle)."""
    rc = main(["design", "cone", "--angle", "0.5deg", "--inner-radius", "12mm", "--outer-radius", "24mm",
               "--sector-angle", "90deg", "--material", "pdms", "--time", "5 min", "--cache", str(pdms_cache),
               "--out", str(tmp_path / "c.toml")])
    err = capsys.readouterr().err
    assert rc == 2 and "does not fit the 90 deg sector" in err
    assert "a larger cone angle or a larger sector angle" in err and "a smaller cone angle" not in err
