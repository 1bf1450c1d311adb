"""Files and options that cannot work are one-line errors (rc 2), never a traceback (session 24's
review): a missing, binary or non-TOML material file; swelling data that is missing, lacks a
value or has R/R0 <= 0; a file where a results folder is wanted; a corrupt summary.json for
pack; mesh sizes below the 1 um smallest feature; --end past the protocol's end; a sweep's
misspelt [map] measure and a NaN length. And --resume without a checkpoint says it starts
afresh."""
import json

import pytest

from groovemorph.cli import main
from groovemorph.sweep import SweepError, sweep_from_dict


def _err(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


def test_material_files_that_cannot_be_read(tmp_path, capsys):
    assert main(["equilibrium", "--material", str(tmp_path / "nosuch.toml")]) == 2
    assert "nosuch.toml not found (or name a preset: pdms, pasta)" in _err(capsys)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    assert main(["equilibrium", "--material", str(binary)]) == 2
    assert "is not a readable TOML file" in _err(capsys)
    broken = tmp_path / "broken.toml"
    broken.write_text("[material\nname = 'x'\n")
    assert main(["equilibrium", "--material", str(broken)]) == 2
    assert "is not a readable TOML file" in _err(capsys)


@pytest.mark.parametrize("text, message", [
    (None, "not found"),
    ("time_s,radius_ratio\n10,1.1\n20,\n", "line 3 has no radius_ratio value"),
    ("time_s,radius_ratio\n10,1.1\n20,-1\n", "radius_ratio R/R0 must be positive"),
    (b"\xff\xfe\x00", "not a readable CSV text file"),
])
def test_swelling_data_that_cannot_be_fitted(tmp_path, capsys, text, message):
    data = tmp_path / "d.csv"
    if isinstance(text, bytes):
        data.write_bytes(text)
    elif text is not None:
        data.write_text(text)
    assert main(["fit", "swelling", str(data), "--material", "pdms", "--thickness", "0.9mm", "--quiet"]) == 2
    assert message in _err(capsys)


@pytest.mark.parametrize("flag", ["--thickness", "--radius"])
def test_swelling_fit_sizes_must_be_positive(tmp_path, capsys, flag):
    args = ["fit", "swelling", str(tmp_path / "d.csv"), "--material", "pdms", "--thickness", "0.9mm"]
    with pytest.raises(SystemExit) as exc:
        main(args + [flag, "0mm"])
    assert exc.value.code == 2 and "'0mm' must be positive" in _err(capsys)


def test_a_file_where_a_results_folder_is_wanted(tmp_path, capsys):
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["simulate", "movie_s2_strip", "--out", str(afile), "--size", "0.5mm", "--quiet"]) == 2
    assert "a file where a folder is wanted?" in _err(capsys)


def test_pack_with_a_corrupt_summary_or_frame(tmp_path, capsys):
    (tmp_path / "fields_00000.vtu").write_text("not a vtu")
    (tmp_path / "summary.json").write_text("{ not json")
    assert main(["pack", str(tmp_path)]) == 2
    assert "summary.json: cannot read" in _err(capsys)
    # meshio reports an unparsable file by sys.exit: a one-line error instead, and no SystemExit
    # for library callers (a sweep, a notebook)
    (tmp_path / "summary.json").write_text(json.dumps({"status": "ok", "dim": 2}))
    assert main(["pack", str(tmp_path), "--width", "5mm"]) == 2
    cap = capsys.readouterr()
    assert "fields_00000.vtu: not a readable VTU frame" in cap.err and "Traceback" not in cap.err
    # meshio's own print goes into the message, not on the terminal beside it
    assert "SystemExit" not in cap.err and "\nError: Couldn't read" not in cap.err and cap.out == ""


def test_analyze_leaves_out_the_torn_last_frame_of_a_killed_run(tmp_path, capsys):
    """A run stopped while writing its last frame (no summary.json or status not ok) is analysed
    without that frame, with a note that says so; a finished run's unreadable frame stays an
    error (rc 2), never a traceback."""
    out = tmp_path / "r"
    assert main(["simulate", "movie_s2_strip", "--out", str(out), "--size", "0.5mm", "--min-size", "0.05mm",
                 "--end", "4s", "--quiet"]) == 0
    last = sorted(out.glob("fields_*.vtu"))[-1]
    last.write_bytes(last.read_bytes()[:2000])
    capsys.readouterr()
    assert main(["analyze", str(out), "--no-plots"]) == 2
    assert f"{last.name}: not a readable VTU frame" in _err(capsys)
    summary = json.loads((out / "summary.json").read_text())
    (out / "summary.json").write_text(json.dumps({**summary, "status": "interrupted"}))
    assert main(["analyze", str(out), "--no-plots", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert any(n.startswith("left out the last frame, t = 4 s") for n in report["notes"])
    assert report["frames"] == len(list(out.glob("fields_*.vtu"))) - 1


@pytest.mark.parametrize("command", [["mesh", "movie_s2_strip", "--out", "{out}"],
                                     ["simulate", "movie_s2_strip", "--out", "{out}", "--quiet"]])
@pytest.mark.parametrize("flag", ["--size", "--min-size"])
def test_mesh_sizes_below_a_micrometre(tmp_path, capsys, command, flag):
    argv = [a.replace("{out}", str(tmp_path / "o")) for a in command] + [flag, "0.00001mm"]
    try:
        rc = main(argv)
    except SystemExit as exc:   # simulate checks it while parsing, mesh while running
        rc = exc.code
    assert rc == 2 and "below the smallest feature size 0.001 mm" in _err(capsys)


def test_end_after_the_protocol(tmp_path, capsys):
    assert main(["simulate", "movie_s2_strip", "--out", str(tmp_path / "o"), "--end", "2000s", "--quiet"]) == 2
    assert "--end 2000 s is after the end of the design's protocol (1200 s)" in _err(capsys)


def test_resume_without_a_checkpoint_says_it_starts_afresh(tmp_path, capsys):
    out = tmp_path / "typo"
    assert main(["simulate", "movie_s2_strip", "--out", str(out), "--size", "0.5mm", "--min-size", "0.5mm",
                 "--end", "2s", "--resume", "--quiet"]) == 0
    assert "no checkpoint to resume from; starting the run afresh" in _err(capsys)
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"


@pytest.mark.parametrize("extra, message", [
    ({"map": {"measure": "peak_curvatur"}}, "did you mean peak_curvature_per_mm"),
    ({"map": {"measure": "loops"}}, "is not a column of the sweep table"),
])
def test_sweep_map_measure_must_be_a_column(extra, message):
    with pytest.raises(SweepError, match=message):
        sweep_from_dict({"base": "builtin:pasta_strip", "vary": {"grooves.0.width": ["1 mm", "1.5 mm"]},
                         "run": {"dim": 2}, **extra})


def test_sweep_nan_length_says_not_finite():
    with pytest.raises(SweepError, match="grooves.0.width: .*not finite"):
        sweep_from_dict({"base": "builtin:pasta_strip", "vary": {"grooves.0.width": ["nan mm"]}, "run": {"dim": 2}})


def test_resume_without_a_checkpoint_keeps_a_finished_run(tmp_path, capsys):
    # --resume into a finished run whose checkpoint is gone deleted its results and started
    # afresh; now it is refused and the run stays as it was
    out = tmp_path / "done"
    args = ["simulate", "movie_s2_strip", "--out", str(out), "--size", "0.5mm", "--min-size", "0.5mm",
            "--end", "2s", "--quiet"]
    assert main(args) == 0
    before = (out / "curvature.csv").read_text()
    (out / "checkpoint.npz").unlink()
    assert main(args + ["--resume"]) == 2
    assert "holds a run (summary.json) but no checkpoint.npz" in _err(capsys)
    assert (out / "curvature.csv").read_text() == before and (out / "summary.json").exists()


def test_ctrl_c_while_the_commands_load_is_one_line(monkeypatch, capsys):
    """Ctrl-C in the first second (pint and the commands loading, before any command runs)
    printed a traceback; now the interrupt's line and Ctrl-C's exit code 130, as during a run."""
    import groovemorph.cli as cli

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["check", "movie_s2_strip"]) == 130
    assert capsys.readouterr().err == "interrupted\n"


def test_a_store_or_file_of_the_wrong_shape_is_one_line(tmp_path, capsys):
    # an A-table store that is a JSON list (AttributeError), a TOML file nested 5000 deep
    # (tomllib's RecursionError)
    store = tmp_path / "A.json"
    store.write_text("[]")
    assert main(["model", "cone", "--inner-radius", "10mm", "--outer-radius", "30mm", "--angle", "20deg",
                 "--width", "1.5mm", "--a-table", str(store), "--material", "pdms", "--depth", "1mm",
                 "--thickness", "2mm"]) == 2
    assert "not an A-table store (format 'list')" in _err(capsys)
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    assert main(["check", str(deep)]) == 2
    assert "nests its tables or lists too deeply" in _err(capsys)


@pytest.mark.parametrize("entry, message", [
    ({"dim": "x"}, "dim = 'x' is not 2 or 3"),                        # int('x') in pack
    ({"solver": "x"}, "solver = 'x' is not a table"),                 # AttributeError in pack and analyze
    ({"time_of_peak_s": "x"}, "time_of_peak_s = 'x' is not a finite number"),   # TypeError for --frame peak
])
def test_a_damaged_summary_is_one_line_for_pack_and_analyze(tmp_path, capsys, entry, message):
    (tmp_path / "fields_00000.vtu").write_text("not a vtu")
    (tmp_path / "fields.pvd").write_text('<VTKFile><Collection><DataSet timestep="0" file="fields_00000.vtu"/>'
                                         "</Collection></VTKFile>")
    (tmp_path / "summary.json").write_text(json.dumps({"status": "ok", "dim": 2, **entry}))
    for command in (["pack", str(tmp_path), "--frame", "peak", "--width", "5mm"], ["analyze", str(tmp_path)]):
        assert main(command) == 2
        assert message in _err(capsys)
