"""Bad input found by the session-26 fuzzing: each was a silent wrong answer or a traceback and
is now one clear error (exit 2 from the CLI) or read right."""
import re

import pytest

from groovemorph.cli import main
from groovemorph.errors import GroovemorphError, UnitError
from groovemorph.units import parse


def test_a_unicode_minus_is_a_minus_and_a_decimal_comma_is_refused():
    # reference: the same value written with '-' (pint dropped U+2212's sign: xmin -5 read as 5)
    assert parse("\u22125 mm", "length", "x") == parse("-5 mm", "length", "x") == -5.0
    with pytest.raises(UnitError, match="decimal point"):
        parse("1,5 mm", "length", "x")
    with pytest.raises(UnitError, match="not finite"):
        parse("-inf mm", "length", "x")


def test_a_design_file_with_a_byte_order_mark_reads(tmp_path):
    from groovemorph.design import load
    from groovemorph.examples import example_path

    text = example_path("movie_s2_strip").read_text(encoding="utf-8")
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert load(tmp_path / "bom.toml").sheet == load(example_path("movie_s2_strip")).sheet


def test_material_and_sweep_files_with_a_byte_order_mark_read(tmp_path):
    # reference: the same files without the mark
    from groovemorph.materials import load as load_material
    from groovemorph.sweep.spec import load_sweep

    material = 'name = "pdms"\nshear_modulus = "0.2 MPa"\n'
    sweep = 'name = "s"\nbase = "builtin:pasta_strip"\n[vary]\n"grooves.0.width" = ["1 mm", "1.5 mm"]\n'
    for name, text in (("m.toml", material), ("s.toml", sweep)):
        (tmp_path / name).write_text(text, encoding="utf-8")
        (tmp_path / f"bom_{name}").write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert load_material(tmp_path / "bom_m.toml") == load_material(tmp_path / "m.toml")
    assert load_sweep(tmp_path / "bom_s.toml") == load_sweep(tmp_path / "s.toml")


def test_simulate_refuses_to_write_over_the_design_it_was_given(tmp_path, capsys):
    from groovemorph.examples import example_path

    (tmp_path / "design.toml").write_text(example_path("movie_s2_strip").read_text())
    assert main(["simulate", str(tmp_path / "design.toml"), "--out", str(tmp_path), "--end", "1s"]) == 2
    assert "writes over" in capsys.readouterr().err
    assert (tmp_path / "design.toml").read_text() == example_path("movie_s2_strip").read_text()


def test_more_threads_than_cores_and_too_short_an_end_are_refused(tmp_path, capsys):
    from groovemorph.cli._common import available_cores

    n = available_cores() + 1
    with pytest.raises(SystemExit) as stop:   # an option's type: argparse's exit 2
        main(["simulate", "movie_s2_strip", "--out", str(tmp_path / "a"), "--threads", str(n)])
    assert stop.value.code == 2
    assert f"--threads {n}: this process may use" in capsys.readouterr().err
    assert main(["simulate", "movie_s2_strip", "--out", str(tmp_path / "b"), "--end", "1e-13s"]) == 2
    assert "shorter than 0.001 s" in capsys.readouterr().err


def test_an_unreadable_checkpoint_is_one_error(tmp_path):
    from groovemorph.io.checkpoint import load

    (tmp_path / "checkpoint.npz").write_bytes(b"PK\x03\x04 truncated")
    with pytest.raises(GroovemorphError, match="not a readable checkpoint"):
        load(tmp_path)


def test_equilibrium_of_an_extreme_material_is_one_error(tmp_path, capsys):
    (tmp_path / "m.toml").write_text('[material]\nname = "pdms"\nchi = 30\n')
    assert main(["equilibrium", "--material", str(tmp_path / "m.toml")]) == 2
    assert "no free-swelling equilibrium" in capsys.readouterr().err


def test_settings_order_quadrature_and_sizes_are_checked():
    from dataclasses import replace

    from groovemorph.solve.problem import Discretization
    from groovemorph.solve.simulate import SolverSettings, settings_problems

    assert settings_problems(SolverSettings()) == []
    for disc, key in ((Discretization(order=1), "order"), (Discretization(quadrature_degree=-2), "quadrature_degree"),
                      (Discretization(stabilization=-1.0), "stabilization")):
        assert any(key in p for p in settings_problems(SolverSettings(discretization=disc)))
    assert any("1 um" in p for p in settings_problems(replace(SolverSettings(), size=1e-9)))


def test_recorded_settings_get_the_same_checks_as_built_ones():
    # settings read back from a summary's "solver" block (simulate --settings-from) are
    # checked by settings_problems, as settings built in Python are: each problem named by its place
    from groovemorph.solve.simulate import SolverSettings, settings_dict, settings_from_dict

    good = settings_dict(SolverSettings())
    assert settings_from_dict(good) == SolverSettings(stepping=SolverSettings().stepping.resolved(2))
    with pytest.raises(GroovemorphError, match=r"run: solver\.size = 1e-09: a length in mm of at least"):
        settings_from_dict({**good, "size": 1e-9}, where="run: solver")
    with pytest.raises(GroovemorphError, match=r"solver\.frames = -1: a whole number >= 0"):
        settings_from_dict({**good, "frames": -1})


def test_sweep_run_sizes_below_a_micron_are_refused():
    from groovemorph.sweep.spec import SweepError
    from groovemorph.sweep import sweep_from_dict

    with pytest.raises(SweepError, match="below the smallest element size"):
        sweep_from_dict({"base": "builtin:pasta_strip", "vary": {"grooves.0.width": ["1 mm"]},
                         "run": {"size": "1e-9 mm"}})


def test_sweep_values_of_mixed_plain_types_are_refused():
    # ["rubber", 5] ran every case, then the table's parquet could not be written (ArrowTypeError)
    from groovemorph.sweep import sweep_from_dict
    from groovemorph.sweep.spec import SweepError

    with pytest.raises(SweepError, match="values of different types"):
        sweep_from_dict({"base": "builtin:pasta_strip", "vary": {"material.name": ["pasta", 5]}})
    with pytest.raises(SweepError, match="values of different types"):
        sweep_from_dict({"base": "builtin:pasta_strip", "vary": {"symmetry.x": [True, "yes"]}})
    assert sweep_from_dict({"base": "builtin:pasta_strip", "vary": {"material.name": ["pasta", "pdms"]}})


def test_unitless_values_read_a_unicode_minus_and_refuse_a_decimal_comma():
    # the dimensionless branch (chi, phi0, scale, --growth) skipped the normalization: '0,5' read 0.0
    from groovemorph import materials
    from groovemorph.errors import MaterialError

    assert materials.from_dict({"name": "pdms", "chi": "\u22120.3"}).chi == -0.3
    with pytest.raises(MaterialError, match="decimal point"):
        materials.from_dict({"name": "pdms", "chi": "0,5"})


def test_the_last_stage_and_the_default_width_are_not_limited():
    # --end cuts the last stage short: the switch-width rule looks at the stages before a switch
    from groovemorph.design import Protocol, Stage, load_design, shorten, validate
    import dataclasses

    d = load_design("movie_s2_strip")
    d = dataclasses.replace(d, protocol=Protocol(d.protocol.stages, switch_width=2.0))
    assert validate(d) == [] and validate(shorten(d, d.protocol.stages[0].duration + 30.0)) == []
    assert validate(dataclasses.replace(d, protocol=Protocol((Stage("swell", 20.0), Stage("deswell", 20.0))))) == []


def test_an_outline_drawn_twice_is_no_hole(tmp_path):
    from groovemorph.design.outline_file import read_outline

    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="20mm" viewBox="0 0 20 10">'
           '<rect width="20" height="10"/><rect width="20" height="10"/></svg>')
    (tmp_path / "twice.svg").write_text(svg)
    assert len(read_outline(tmp_path / "twice.svg")) == 4


def test_a_folder_named_like_an_example_does_not_hide_it(tmp_path, monkeypatch):
    from groovemorph.design import load_design

    monkeypatch.chdir(tmp_path)
    (tmp_path / "pasta_strip").mkdir()          # e.g. simulate pasta_strip --out pasta_strip
    assert load_design("pasta_strip").name == "pasta_strip"


def test_a_bow_tie_outline_is_named_as_one(tmp_path):
    # a symmetric bow-tie has signed area 0 and was reported as "no closed path"
    from groovemorph.design.outline_file import OutlineFileError, read_outline

    (tmp_path / "bow.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg" width="40mm" viewBox="0 0 40 20">'
                                      '<path d="M0 0 L40 20 L40 0 L0 20 Z"/></svg>')
    with pytest.raises(OutlineFileError, match="crosses itself"):
        read_outline(tmp_path / "bow.svg")


def test_a_helix_beyond_floating_point_and_an_empty_case_list_are_refused(tmp_path, capsys):
    # model helix with kappa_b = 1e-320 printed radius inf (--json wrote Infinity, not JSON);
    # validate --only "" ran nothing and exited 0
    assert main(["model", "helix", "--length", "80mm", "--angle", "30deg", "--curvature", "1e-320 1/mm",
                 "--json"]) == 2
    assert "too small" in capsys.readouterr().err
    assert main(["validate", "--only", "", "--out", str(tmp_path / "v")]) == 2
    assert "--only: no case named" in capsys.readouterr().err


@pytest.mark.parametrize("shape, message", [
    ('<circle cx="0" cy="0" r="1e9"/>', "the drawing reaches (1e+09, "),                           # hung > 120 s
    ('<path d="M 0 0 L 1e300 0 L 1e300 1e300 Z"/>', "beyond the 10000 mm (10 m)"),                   # shapely ValueError
    ('<path d="M 0 0 C 1e400 0 10 10 0 10 Z"/>', "cannot read the drawing (OverflowError"),          # a traceback
])
def test_drawings_out_of_range_are_one_error(tmp_path, shape, message):
    from groovemorph.design.outline_file import OutlineFileError, read_outline

    (tmp_path / "o.svg").write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="20mm" viewBox="0 0 20 10">{shape}</svg>')
    with pytest.raises(OutlineFileError, match=re.escape(message)):
        read_outline(tmp_path / "o.svg")
