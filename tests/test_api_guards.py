"""The Python API checks what the CLI's readers check: a design built or changed in Python,
solver settings, a material, a protocol; an interruption keeps the run; the plotting modules
leave pyplot's backend alone (a notebook's inline backend and open figures survive)."""
import dataclasses
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from _interrupt import interrupting_measure_line

from groovemorph.design import Protocol, Stage, Symmetry, load_design, shorten, validate
from groovemorph.errors import DesignError, GroovemorphError, MaterialError
from groovemorph.materials import preset
from groovemorph.physics.gel import free_swelling
from groovemorph.physics.protocol import boundary_potential
from groovemorph.solve.simulate import SolverSettings, simulate
from groovemorph.solve.stepping import StepSettings

COARSE = SolverSettings(dim=2, size=0.5, min_size=0.5)


@pytest.fixture(scope="module")
def strip():
    return load_design("movie_s2_strip")


def test_load_design_takes_a_bare_example_name(tmp_path, monkeypatch):
    # reference: the example file itself, read from another working folder
    from groovemorph.design import load
    from groovemorph.examples import example_path

    monkeypatch.chdir(tmp_path)
    assert load_design("pasta_strip") == load(example_path("pasta_strip"))
    with pytest.raises(DesignError, match="no such file"):
        load_design("no_such_design")


@pytest.mark.parametrize("change, message", [
    (lambda d: dataclasses.replace(d, grooves=(dataclasses.replace(d.grooves[0], offset=0.5),),
                                   symmetry=Symmetry(x=True)), "mirror-symmetric"),
    (lambda d: dataclasses.replace(d, protocol=Protocol((Stage("swelling", 20.0),))), "'swelling' is not 'swell' or 'deswell'"),
    (lambda d: dataclasses.replace(d, protocol=Protocol((Stage("swell", -1.0),))), "must be positive"),
    (lambda d: dataclasses.replace(d, protocol=Protocol(())), "at least one stage"),
    (lambda d: dataclasses.replace(d, material=d.material.replace(diffusivity=-1.0)), "diffusivity"),
    # wrong Python types (a TypeError or AttributeError inside the rules before 0.8.3)
    (lambda d: dataclasses.replace(d, grooves=(dataclasses.replace(d.grooves[0], depth="1 mm"),)),
     "grooves[0].depth: '1 mm' is not a number"),
    (lambda d: dataclasses.replace(d, mesh=None), "design.mesh: None is not a MeshSettings"),
    (lambda d: dataclasses.replace(d, grooves=(dataclasses.replace(d.grooves[0], side="left"),)),
     "grooves[0].side: 'left' is not 'top' or 'bottom'"),
    (lambda d: dataclasses.replace(d, material="pdms"), "design.material: 'pdms' is not a Material"),
])
def test_simulate_validates_a_design_built_in_python(strip, change, message):
    # each of these ran to status "ok" (flat, no steps or a wrong half model) before 0.8.2
    bad = change(strip)
    assert any(message in p for p in validate(bad))
    with pytest.raises(DesignError, match=re.escape(message)):
        simulate(bad, COARSE)


@pytest.mark.parametrize("settings, message", [
    (SolverSettings(dim=4), "settings.dim"),
    (SolverSettings(dim="2"), "settings.dim"),
    (SolverSettings(size=-1.0), "settings.size"),
    (SolverSettings(frames=-1), "settings.frames"),
    (SolverSettings(stepping=StepSettings(u_tol=-1.0, js_tol=-1.0)), "stepping.u_tol"),
    (SolverSettings(stepping=StepSettings(dt_max=0.0)), "stepping.dt_max"),
    ({"dim": 2}, "expected a SolverSettings"),
])
def test_simulate_refuses_bad_settings(strip, settings, message):
    with pytest.raises(GroovemorphError, match=message):
        simulate(strip, settings)


def test_simulate_refuses_a_smallest_step_past_the_end(strip):
    """A dt_min at or above the run's end could never retry a rejected step: refused before
    meshing, naming the end it must stay below."""
    end = strip.protocol.end_time
    with pytest.raises(GroovemorphError, match=rf"stepping\.dt_min = {end + 1.0!r} s: below the run's end, {end:g} s"):
        simulate(strip, dataclasses.replace(COARSE, stepping=dataclasses.replace(COARSE.stepping, dt_min=end + 1.0)))


def test_simulate_wants_a_design_not_a_path():
    with pytest.raises(GroovemorphError, match="load_design"):
        simulate("movie_s2_strip.toml", COARSE)


def test_shorten_refuses_an_end_that_is_not_a_positive_time(strip):
    assert shorten(strip, 1e9).protocol == strip.protocol    # past the end: the whole protocol
    for end in (0.0, -5.0, float("nan")):
        with pytest.raises(ValueError, match="positive time"):
            shorten(strip, end)


def test_protocol_law_refuses_an_unknown_stage_kind():
    with pytest.raises(GroovemorphError, match="swell or deswell"):
        boundary_potential(preset("pdms"), Protocol((Stage("soak", 10.0),)))


def test_free_swelling_checks_its_material():
    # reference: the preset by name equals the preset object's (docs/model.md: PDMS lambda 1.75299)
    assert free_swelling("pdms").stretch == pytest.approx(1.75299, abs=1e-5)
    assert free_swelling("pdms") == free_swelling(preset("pdms"))
    with pytest.raises(MaterialError, match="phi0"):
        free_swelling(preset("pdms").replace(phi0=1.2))


def test_an_interrupted_run_keeps_its_result(strip, monkeypatch):
    # a notebook's "interrupt kernel" (KeyboardInterrupt) at the fourth measured state (t = 0 and
    # two steps recorded): the
    # exception carries the Result so far -- its rows are the steps taken (invariant: t rising
    # from 0, status "interrupted", the state at the last row's time)
    import groovemorph.solve.simulate as sim

    Stop = interrupting_measure_line(4)

    monkeypatch.setattr(sim, "MeasureLine", Stop)
    with pytest.raises(KeyboardInterrupt) as info:
        simulate(shorten(strip, 30.0), COARSE)
    result = info.value.result
    assert result.summary["status"] == "interrupted"
    assert len(result.times) == 3 and result.times[0] == 0.0 and np.all(np.diff(result.times) > 0)
    assert result.final_state.t == pytest.approx(result.times[-1])
    assert str(info.value) == f"interrupted after t = {result.times[-1]:.6g} s (step 2)"   # no CLI advice


def test_plotting_leaves_the_pyplot_backend_alone(tmp_path):
    # reference: matplotlib.get_backend() before and after; the PNG is written all the same
    code = f"""
import matplotlib
matplotlib.use("svg")
import groovemorph.viz.plots as p, groovemorph.viz.snapshots, groovemorph.viz.design_plot
import groovemorph.analysis.report, groovemorph.sweep.plot, groovemorph.validation.plots
p.plot_curvature([0, 1, 2], [0, 0.1, 0.05], path={str(tmp_path / 'k.png')!r})
print(matplotlib.get_backend())
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "svg"
    assert (tmp_path / "k.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_summary_records_the_mesh_sizes_it_meshed_with(strip):
    # reference: the mesher's documented defaults (2D: bulk min(0.25 mm, thickness / 8), the
    # exposed faces size / 32; 3D: the grooves' size never coarser than the bulk); a mesh
    # handed to simulate is recorded as not built from the design and settings
    from groovemorph.mesh import mesh_2d
    from groovemorph.solve.simulate import mesh_sizes

    assert mesh_sizes(strip, SolverSettings(dim=2)) == {"size": 0.25, "min_size": 0.25 / 32}
    assert mesh_sizes(strip, SolverSettings(dim=2, size=0.5)) == {"size": 0.5, "min_size": 0.5 / 32}
    coarse = dataclasses.replace(strip, mesh=dataclasses.replace(strip.mesh, size=0.4))
    assert mesh_sizes(coarse, SolverSettings(dim=2)) == {"size": 0.4, "min_size": 0.4 / 32}
    s3 = mesh_sizes(strip, SolverSettings(dim=3, size=0.6))
    assert s3["size"] == 0.6 and 0 < s3["groove_size"] <= 0.6
    run = simulate(shorten(strip, 2.0), dataclasses.replace(COARSE, min_size=0.125))
    assert run.summary["mesh_sizes_mm"] == {"size": 0.5, "min_size": 0.125}
    mesh = mesh_2d(strip, size=0.5, min_size=0.5)
    given = simulate(shorten(strip, 2.0), COARSE, mesh=mesh)
    assert given.summary["mesh_sizes_mm"] is None


def test_a_full_disk_ends_the_run_as_failed_and_keeps_what_fits(strip, tmp_path, monkeypatch):
    # a full disk (ENOSPC) while writing a frame: the run stops there, as a failure that says
    # where and why; the history, summary and a checkpoint at the last step are written, and
    # --resume continues to the same end as an uninterrupted run (reference: that run, 1e-9)
    import groovemorph.io.frames as frames

    design = shorten(strip, 20.0)
    whole = simulate(design, COARSE, out=tmp_path / "whole")
    calls = {"n": 0}
    real = frames.FrameWriter.__call__

    def full_disk(self, t, state, force=False):
        calls["n"] += 1
        if calls["n"] == 4:
            raise OSError(28, "No space left on device", "fields_00003.vtu")
        return real(self, t, state, force=force)

    monkeypatch.setattr(frames.FrameWriter, "__call__", full_disk)
    out = tmp_path / "full"
    run = simulate(design, COARSE, out=out)
    assert run.summary["status"] == "failed"
    assert "cannot write the results folder after t = " in run.summary["error"]
    assert "No space left on device (fields_00003.vtu)" in run.summary["error"]
    assert (out / "summary.json").exists() and (out / "curvature.csv").exists() and (out / "checkpoint.npz").exists()
    monkeypatch.setattr(frames.FrameWriter, "__call__", real)
    again = simulate(design, COARSE, out=out, resume=True)
    assert again.ok and again.times[-1] == pytest.approx(20.0)
    np.testing.assert_allclose(again.curvature[-1], whole.curvature[-1], rtol=1e-9)

    def nothing_fits(*args, **kwargs):
        raise OSError(28, "No space left on device", "summary.json.tmp")

    import groovemorph.io.results as results
    monkeypatch.setattr(results, "write_summary", nothing_fits)
    with pytest.raises(GroovemorphError, match="in memory only") as info:
        simulate(design, COARSE, out=tmp_path / "none")
    assert info.value.result.times[-1] == pytest.approx(20.0)


def test_an_interrupted_run_whose_last_frame_does_not_fit_stays_interrupted(strip, tmp_path, monkeypatch):
    # Ctrl-C, then the final frame cannot be written (a full disk): the run is still an
    # interruption (KeyboardInterrupt, status interrupted, the write named), and its checkpoint,
    # tried on its own, is written
    import groovemorph.io.frames as frames
    import groovemorph.solve.simulate as sim

    Stop = interrupting_measure_line(4)

    real = frames.FrameWriter.__call__

    def no_last_frame(self, t, state, force=False):
        if force:
            raise OSError(28, "No space left on device", "fields_00009.vtu")
        return real(self, t, state, force=force)

    monkeypatch.setattr(sim, "MeasureLine", Stop)
    monkeypatch.setattr(frames.FrameWriter, "__call__", no_last_frame)
    out = tmp_path / "r"
    with pytest.raises(KeyboardInterrupt):
        simulate(shorten(strip, 30.0), COARSE, out=out)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted" and "the last frame could not be written" in s["error"]
    assert (out / "checkpoint.npz").exists()


def test_simulate_warns_of_a_coarse_mesh_and_records_it(strip):
    """The CLI's coarse-mesh warning (mesh2d.coarse_layers_warning: exposed-face elements over
    1/32 mm) from the Python API too: a MeshWarning and summary.json's "warnings"; none on the
    default sizes (a notebook's coarse run bent far too little without a word)."""
    from groovemorph.errors import MeshWarning

    short = shorten(strip, 1.0)
    with pytest.warns(MeshWarning, match=r"0\.2 mm elements at the exposed faces .*SolverSettings\.min_size"):
        run = simulate(short, SolverSettings(dim=2, size=0.5, min_size=0.2))
    assert len(run.summary["warnings"]) == 1 and run.summary["warnings"][0].startswith("0.2 mm elements")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshWarning)
        assert simulate(short, SolverSettings(dim=2, size=0.5)).summary["warnings"] == []


def test_the_cli_prints_the_coarse_mesh_warning_once(tmp_path, capsys):
    from groovemorph.cli import main

    assert main(["simulate", "movie_s2_strip", "--out", str(tmp_path / "r"), "--size", "0.5mm", "--min-size", "0.2mm",
                 "--end", "1s"]) == 0
    err = capsys.readouterr().err
    assert err.count("0.2 mm elements at the exposed faces") == 1 and "MeshWarning" not in err
    # the folder records the command line that made it (a `--end 1s` run is not a 1 s design);
    # the Python API's runs record none
    argv = ["simulate", "movie_s2_strip", "--out", str(tmp_path / "r"), "--size", "0.5mm", "--min-size", "0.2mm",
            "--end", "1s"]
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["provenance"]["command"] == ["groovemorph", *argv]


def test_the_summary_records_the_numerical_libraries(strip):
    import numpy
    import scipy

    prov = simulate(shorten(strip, 1.0), COARSE).summary["provenance"]
    assert (prov["numpy"], prov["scipy"]) == (numpy.__version__, scipy.__version__)
    assert "numba" in prov and "mkl" in prov and "omp_num_threads" in prov
    assert "command" not in prov


def test_api_functions_say_what_they_take(tmp_path):
    """A notebook's natural slips are one-line GroovemorphErrors naming what the function takes
    (they were AttributeError / TypeError / Netgen's 'incompatible function arguments'); a
    results folder's path serves where its opened Results do, a preset's name where a Material."""
    from groovemorph.analysis.report import analyze_results
    from groovemorph.analysis.results import ResultsError
    from groovemorph.calibrate import fit_swelling
    from groovemorph.fabricate.mould import cast_mould, stamp_mould
    from groovemorph.inverse.cone import cone_target

    for mould in (stamp_mould, cast_mould):
        with pytest.raises(GroovemorphError, match=rf"{mould.__name__} takes a Design, got str \(read a file"):
            mould("movie_s2_strip")
    with pytest.raises(GroovemorphError, match=r"fit_swelling: thickness = '0.9 mm': a positive length in mm"):
        fit_swelling([0.0, 100.0, 200.0], [1.0, 1.1, 1.2], "pdms", "0.9 mm", 5.0)
    with pytest.raises(ResultsError, match="not a results folder"):
        analyze_results(tmp_path / "nope")
    with pytest.raises(GroovemorphError, match=r"exactly one of angle and height \(--angle, --height\)"):
        cone_target(10.0, 30.0)
    with pytest.raises(GroovemorphError, match=r"shorten takes a Design, got str \(read a file"):
        shorten("movie_s2_strip", 30.0)   # was an AttributeError


@pytest.mark.parametrize("text", ['material = "pdms"\n', 'material = ["pdms"]\n', 'material = 3\n'])
def test_a_material_file_whose_material_is_no_table_says_so(tmp_path, text):
    from groovemorph.materials import load

    (tmp_path / "m.toml").write_text(text)
    with pytest.raises(MaterialError, match=r"m.toml: material: a table of parameters"):
        load(tmp_path / "m.toml")   # was a TypeError (dict() of a string / list / int)


def test_a_result_prints_in_one_line_pickles_and_gives_its_fields_in_memory(strip, tmp_path):
    """Reference: the folder's own last VTU frame. The in-memory frame of Result.final_frame has
    the same points, cells and fields (to the VTU's float64 round trip, exactly); the repr is one
    line; a pickled Result keeps its arrays and summary bit for bit (without the problem)."""
    import pickle

    import groovemorph as gm

    run = simulate(shorten(strip, 4.0), COARSE, out=tmp_path / "r")
    text = repr(run)
    assert "\n" not in text and len(text) < 200 and text.startswith("Result('ok', 2D, ")
    s = run.summary   # the steps taken (not the rows: t = 0 is one) and summary.json's signed extremes
    assert f" {s['steps']} steps " in text and f"{s['min_curvature_per_mm']:.4g} to {s['peak_curvature_per_mm']:.4g} /mm" in text
    mem, disk = run.final_frame(), gm.open_results(tmp_path / "r").frame()
    assert mem.time == disk.time == run.times[-1]
    np.testing.assert_array_equal(mem.points, disk.points)
    assert mem.cells.keys() == disk.cells.keys()
    for kind in mem.cells:
        np.testing.assert_array_equal(mem.cells[kind], disk.cells[kind])
    assert mem.point_data.keys() == disk.point_data.keys()
    for name in mem.point_data:
        np.testing.assert_array_equal(mem.point_data[name], disk.point_data[name])
    back = pickle.loads(pickle.dumps(run))
    np.testing.assert_array_equal(back.curvature, run.curvature)
    assert back.summary == run.summary and back.problem is None
    np.testing.assert_array_equal(back.final_state.x, run.final_state.x)
    from groovemorph.analysis.results import ResultsError

    with pytest.raises(ResultsError, match="open_results"):
        back.final_frame()


def test_the_source_revision_tells_uncommitted_changes_apart(tmp_path):
    """Reference: git itself. A checkout with changes is "-dirty" plus a hash of its diff, so
    two different changes record two different sources (the hash read an empty diff -- the
    package folder's path spec -- and named no code)."""
    import shutil

    import groovemorph

    src = tmp_path / "src"
    shutil.copytree(Path(groovemorph.__file__).parent, src / "groovemorph", ignore=shutil.ignore_patterns("__pycache__"))
    git = ["git", "-c", "user.email=t@t", "-c", "user.name=t", "-C", str(tmp_path)]
    for args in (["init", "-q"], ["add", "-A"], ["commit", "-q", "-m", "x"]):
        subprocess.run(git + args, check=True)
    probe = [sys.executable, "-c", "from groovemorph.solve.simulate import source_revision; print(source_revision())"]

    def revision():
        return subprocess.run(probe, env={**os.environ, "PYTHONPATH": str(src)}, capture_output=True,
                              text=True, check=True).stdout.strip()

    clean = revision()
    assert clean and "dirty" not in clean
    seen = set()
    for change in ("# one\n", "# two\n"):
        with open(src / "groovemorph" / "units.py", "a") as fh:
            fh.write(change)
        rev = revision()
        assert re.fullmatch(rf"{re.escape(clean)}-dirty\+[0-9a-f]{{10}}", rev), rev
        seen.add(rev)
    assert len(seen) == 2
