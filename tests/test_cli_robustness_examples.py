"""Every command taking a design accepts a built-in example's bare name (examples/README.md)."""
import pytest

from groovemorph.cli import main


def test_mould_accepts_bare_name(tmp_path):
    assert main(["mould", "movie_s2_strip", "--out", str(tmp_path / "m.stl")]) == 0
    assert (tmp_path / "m.stl").stat().st_size > 0


def test_check_accepts_name_with_suffix(capsys):
    assert main(["check", "pasta_strip.toml", "--json"]) == 0
    assert '"name": "pasta_strip"' in capsys.readouterr().out


def test_simulate_resolves_bare_name(tmp_path, monkeypatch):
    # stop at the run itself: the design handed on must be the example, not "no such file"
    import groovemorph.cli.run_design as rd

    seen = {}

    def fake_run_design(design, out, **kw):
        seen["name"] = design.name
        raise SystemExit(0)
    monkeypatch.setattr(rd, "run_design", fake_run_design)
    with pytest.raises(SystemExit):
        main(["simulate", "pasta_strip", "--out", str(tmp_path / "r")])
    assert seen["name"] == "pasta_strip"


def test_unknown_name_still_says_no_such_file(tmp_path, capsys):
    assert main(["mould", "no_such_example", "--out", str(tmp_path / "m.stl")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_an_example_is_named_the_same_way_everywhere(tmp_path, monkeypatch):
    # reference: the example file itself. load_design took "pasta_strip" but not
    # "builtin:pasta_strip", a sweep's base the reverse ("pasta_strip: no such file"); a
    # misspelt name now suggests the example and lists them
    import groovemorph as gm
    from groovemorph.errors import DesignError
    from groovemorph.examples import example_path
    from groovemorph.sweep import sweep_from_dict

    monkeypatch.chdir(tmp_path)
    expected = gm.load_design(example_path("pasta_strip"))
    assert gm.load_design("builtin:pasta_strip") == expected == gm.load_design("pasta_strip")
    vary = {"grooves.0.width": ["1 mm", "1.5 mm"]}
    assert sweep_from_dict({"base": "pasta_strip", "vary": vary}).base == sweep_from_dict(
        {"base": "builtin:pasta_strip", "vary": vary}).base
    with pytest.raises(DesignError, match=r"pasta_strp: no such file \(did you mean 'pasta_strip'\? the built-in"):
        gm.load_design("pasta_strp")


def test_a_relative_results_folder_gets_its_snapshots(tmp_path, monkeypatch, capsys):
    # reference: the files a run writes (docs/results.md). With --out relative (the demo's
    # default ./groovemorph-demo) the snapshots joined the folder twice ("r/r/fields_00040.vtu")
    # and the run ended with exit 2 after its last step (0.8.4 before this test)
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "pasta_strip", "--out", "r", "--size", "1mm", "--end", "1s"]) == 0
    assert (tmp_path / "r" / "snapshots.png").stat().st_size > 0
    assert "error" not in capsys.readouterr().err
