"""Zero or negative durations and sizes are argument errors (rc 2) before anything is written."""
import pytest

from groovemorph.cli import main


@pytest.mark.parametrize("opt", [("--end", "0 s"), ("--end", "-5 s"), ("--size", "0 mm"), ("--min-size", "-1 mm")])
def test_simulate_rejects_nonpositive(tmp_path, capsys, opt):
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "movie_s2_strip", "--out", str(out), *opt])
    assert exc.value.code == 2
    assert f"{opt[0]}: '{opt[1]}' must be positive" in capsys.readouterr().err
    assert not out.exists(), "nothing may be written for a bad argument"


@pytest.mark.parametrize("opt, msg", [(["--law-size=-1mm"], "--law-size: '-1mm' must be positive"),
                                      (["--law-end=0s"], "--law-end: '0s' must be positive"),
                                      (["--thickness=0mm"], "--thickness: '0mm' must be positive"),
                                      (["--gaps=1mm,-1mm"], "--gaps: '-1mm' must be positive"),
                                      (["--max-runs=-1"], "--max-runs -1: must be >= 0"),
                                      (["--corner-radius=-1mm"], "--corner-radius: '-1mm' must not be negative")])
def test_design_law_rejects_nonpositive(tmp_path, capsys, opt, msg):
    # checked before the strip law is looked up, so no simulation runs
    assert main(["design", "law", "--cache", str(tmp_path / "cache"), "--max-runs", "0", *opt]) == 2
    assert msg in capsys.readouterr().err


def test_mesh_rejects_zero_size(tmp_path, capsys):
    assert main(["mesh", "movie_s2_strip", "--out", str(tmp_path / "m"), "--size", "0mm"]) == 2
    assert "--size: '0mm' must be positive" in capsys.readouterr().err


def test_design_law_takes_a_custom_materials_defaults_from_the_nearest_preset(tmp_path, capsys):
    """Reference: the presets' own defaults (PDMS: 1.5 mm, 300 s, 3 strips w = 1 mm over the
    Fig. 4B gaps; pasta: 2 mm, 720 s, 8 strips). A fitted PDMS ("pdms-fit", G 10 % up) got the
    pasta grid because the defaults were looked up by the exact name; it now gets PDMS's, and
    says so."""
    from groovemorph.materials import closest_preset, preset, save

    fit = preset("pdms").replace(name="pdms-fit", shear_modulus=1.1)
    assert closest_preset(fit) == "pdms" and closest_preset(preset("pasta").replace(name="durum", chi=0.45)) == "pasta"
    assert closest_preset(preset("pasta")) == "pasta"
    save(fit, tmp_path / "fit.toml")
    assert main(["design", "law", "--material", str(tmp_path / "fit.toml"), "--cache", str(tmp_path / "c"),
                 "--max-runs", "0"]) == 2
    err = capsys.readouterr().err
    assert "'pdms-fit' is no preset; --thickness, --law-end, --widths, --gaps, --depths default to those of " \
           "the nearest preset, pdms" in err
    assert "3 of 3 strip simulations are not cached" in err   # PDMS's grid (pasta's has 8)
