"""The Movie S2 strip in 2D (coarse mesh): transient bending, Newton's quadratic convergence,
resume after a kill, and the CLI around it."""
import dataclasses
import json

import numpy as np
import pytest

from groovemorph.cli import main
from groovemorph.design import load
from groovemorph.design.model import Protocol, Stage, Symmetry
from groovemorph.examples import example_path
from groovemorph.physics.protocol import boundary_potential
from groovemorph.solve import newton as newton_mod
from groovemorph.solve.simulate import SolverSettings, build_mesh, simulate
from groovemorph.solve.problem import GelProblem
from groovemorph.solve.newton import NewtonSettings
from groovemorph.solve.stepping import StepSettings, run

# a uniform coarse section (min_size = size: no boundary layers), fast enough for CI
COARSE = SolverSettings(dim=2, size=0.5, min_size=0.5)


def strip(material="pdms", stages=(("swell", 300.0),), corner_radius=0.0):
    """The Movie S2 strip with ``stages``. Sharp groove corners by default: these tests check
    the qualitative history on a coarse uniform mesh, where 0.1 mm fillets would force tiny
    elements (pasta 0-700 s: 7 s sharp, > 4 min rounded); rounded corners are tested by the
    demo test and the mesh tests."""
    d = load(example_path("movie_s2_strip"))
    d = dataclasses.replace(d, protocol=Protocol(tuple(Stage(k, t) for k, t in stages)),
                            mesh=dataclasses.replace(d.mesh, corner_radius=corner_radius))
    if material != "pdms":
        from groovemorph.materials import preset

        d = dataclasses.replace(d, material=preset(material))
    return d


@pytest.fixture(scope="module")
def pdms_swell():
    return simulate(strip("pdms", (("swell", 600.0),)), COARSE)


@pytest.fixture(scope="module")
def pasta_swell():
    return simulate(strip("pasta", (("swell", 700.0),)), COARSE)


def test_pdms_strip_bends_transiently(pdms_swell):
    """Fig. 1A/1D: curvature rises from 0, peaks, then relaxes toward flat as swelling completes
    (reference: the paper's qualitative history; thresholds are 10 % of the peak)."""
    r = pdms_swell
    assert r.ok, r.summary["error"]
    k = r.curvature
    i = int(np.argmax(k))
    assert k[0] == 0.0
    assert k[i] > 0.02  # bends toward the grooved face while swelling
    assert 0 < i < len(k) - 1
    assert k[-1] < 0.9 * k[i]  # relaxing after the peak
    # the two measures (end tangents, circle fit) tell the same story: peaks within 25 %
    assert abs(r.summary["peak_curvature_fit_per_mm"] / k[i] - 1) < 0.25


def test_pasta_bends_later_than_pdms(pdms_swell, pasta_swell):
    """Pasta (softer, more mobile as made, slower t_d) peaks later than PDMS (Figs. 1D, 2B)."""
    assert pasta_swell.ok, pasta_swell.summary["error"]
    assert pasta_swell.summary["time_of_peak_s"] > 2 * pdms_swell.summary["time_of_peak_s"]
    assert pasta_swell.summary["peak_curvature_per_mm"] > 0


def test_newton_converges_quadratically(monkeypatch):
    """Tangent consistency: the observed order p = log(r_{k+1}/r_k) / log(r_k/r_{k-1}) of the
    residual reduction over iteration triples inside the convergence basin (r < 1e-2 r_0) and above
    round-off (r > 1e-11 r_0) is about 2
    (median >= 1.7); an inconsistent Jacobian gives p ~ 1. (Without the simplified-correction
    stop, which ends most steps before a third small residual exists.)"""
    design = strip("pdms", (("swell", 40.0),))
    problem = GelProblem(build_mesh(design, COARSE), design.material)
    bc = boundary_potential(design.material, design.protocol)
    histories = []
    orig = newton_mod.newton

    def spy(*a, **k):
        x, rep = orig(*a, **k)
        histories.append(rep.residuals)
        return x, rep

    monkeypatch.setattr("groovemorph.solve.stepping.newton", spy)
    full = StepSettings(newton=NewtonSettings(simplified_check=False))
    for _ in run(problem, bc, 40.0, settings=full, thickness=2.0):
        pass
    rates = []
    for h in histories:
        h = np.array(h) / h[0]
        for a, b, c in zip(h, h[1:], h[2:]):
            if a < 1e-2 and c > 1e-11 and b < a and c < b:
                rates.append(np.log(c / b) / np.log(b / a))
    assert len(rates) >= 5
    assert np.median(rates) >= 1.7, f"median convergence order {np.median(rates):.2f}"


def killed_run(monkeypatch, design, settings, out, at_step: int, signal=KeyboardInterrupt):
    """Run ``design`` into ``out`` and stop it at its ``at_step``-th accepted step, as a user or
    a batch system would: ``signal`` KeyboardInterrupt (Ctrl-C, SIGTERM through the CLI: the run
    writes what it has) or SystemExit (a hard stop that skips that: SIGKILL, out of memory; the
    periodic checkpoint is all that is left). The module is restored afterwards."""
    from groovemorph.io import results as results_mod

    calls = {"n": 0}
    orig_append = results_mod.CurvatureLog.append

    def killer(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == at_step:
            raise signal("killed")
        return orig_append(self, *a, **k)

    monkeypatch.setattr(results_mod.CurvatureLog, "append", killer)
    with pytest.raises(signal):
        simulate(design, settings, out=out)
    monkeypatch.setattr(results_mod.CurvatureLog, "append", orig_append)


def test_resume_after_kill_matches_uninterrupted_run(tmp_path, monkeypatch):
    """A run killed after a checkpoint keeps its history and a summary (status "interrupted");
    resumed with --resume it ends with the same state as an uninterrupted run, to solver
    tolerance (same step sequence: 1e-8 relative)."""
    design = strip("pdms", (("swell", 60.0),))
    settings = dataclasses.replace(COARSE, checkpoint_every=5)
    full = simulate(design, settings, out=tmp_path / "full")
    killed_run(monkeypatch, design, settings, tmp_path / "cut", at_step=13)
    # the interrupted run wrote what it had: 11 accepted steps and t = 0 (the 13th row was to be
    # step 12's) in curvature.csv and
    # a summary that says so, equal to the uninterrupted run's first rows (same steps; the CSV's digits: 1e-8)
    cut = json.loads((tmp_path / "cut" / "summary.json").read_text())
    rows = np.loadtxt(tmp_path / "cut" / "curvature.csv", delimiter=",", skiprows=1, ndmin=2)
    assert cut["status"] == "interrupted" and cut["steps"] == 11 and "interrupted after t =" in cut["error"]
    assert len(rows) == 12 and cut["reached_time_s"] == pytest.approx(rows[-1, 0], rel=1e-12)
    assert np.allclose(rows[:, 1], full.curvature[:12], rtol=1e-8, atol=1e-15)
    resumed = simulate(design, settings, out=tmp_path / "cut", resume=True)
    assert resumed.summary["steps"] == full.summary["steps"]
    a, b = full.final_state.x, resumed.final_state.x
    assert np.linalg.norm(a - b) <= 1e-8 * np.linalg.norm(a)
    assert np.allclose(resumed.curvature, full.curvature, rtol=1e-8, atol=1e-12)


def test_progress_bar_on_a_terminal(tmp_path, monkeypatch):
    """Not quiet on a terminal, simulate draws a tqdm bar on stderr, also when it resumes (the
    bar starts at the checkpoint's time; until 0.8 it read the start state before setting it
    and a terminal run stopped with UnboundLocalError, which no test saw: pytest's stderr is
    no terminal)."""
    import io
    import sys

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    design = strip("pdms", (("swell", 10.0),))
    settings = dataclasses.replace(COARSE, checkpoint_every=2)
    monkeypatch.setattr(sys, "stderr", Terminal())
    first = simulate(design, settings, out=tmp_path / "r", quiet=False)
    assert first.ok and "/10 s" in sys.stderr.getvalue()
    again = simulate(design, settings, out=tmp_path / "r", quiet=False, resume=True)
    assert again.ok and again.summary["steps"] == first.summary["steps"]


def test_cli_simulate_stopped_by_sigterm_keeps_its_results(tmp_path, monkeypatch, capsys):
    """SIGTERM (a batch system's or `timeout`'s stop) during `simulate`: exit 143, one line on
    stderr naming where it stopped, and the folder holds the run so far -- summary.json with
    status "interrupted", curvature.csv with its rows (5: t = 0 and 4 steps), a checkpoint that
    --resume continues to the end."""
    import os
    import signal

    from groovemorph.io import results as results_mod

    calls = {"n": 0}
    orig_append = results_mod.CurvatureLog.append

    def stop_at_the_sixth_row(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 6:
            os.kill(os.getpid(), signal.SIGTERM)   # handled in the main thread: KeyboardInterrupt
        return orig_append(self, *a, **k)

    monkeypatch.setattr(results_mod.CurvatureLog, "append", stop_at_the_sixth_row)
    out = tmp_path / "run"
    argv = ["simulate", str(example_path("movie_s2_strip")), "--out", str(out), "--size", "0.5mm", "--min-size", "0.5mm",
            "--end", "20s", "--quiet"]
    assert main(argv) == 143   # 128 + SIGTERM, as a shell reports it (Ctrl-C: 130)
    err = capsys.readouterr().err.splitlines()[-1]   # after the coarse-layers warning of this test mesh
    assert err.startswith("interrupted: interrupted after t =") and "--resume" in err
    s = json.loads((out / "summary.json").read_text())
    rows = (out / "curvature.csv").read_text().splitlines()[1:]
    assert s["status"] == "interrupted" and s["steps"] == 4 and len(rows) == 5
    import groovemorph.cli as cli_mod

    assert signal.getsignal(signal.SIGTERM) is not cli_mod._raise_interrupt   # main() restored the handler
    monkeypatch.setattr(results_mod.CurvatureLog, "append", orig_append)
    assert main(argv + ["--resume"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["reached_time_s"] == pytest.approx(20.0)


def test_cli_simulate_settings_from_reproduces_a_run(tmp_path, capsys):
    """`simulate DIR/design.toml --settings-from DIR` reruns a run with its own solver settings
    (here a coarse mesh, BDF2 and a loosened tolerance that design.toml does not hold): the same
    settings (cache-key dicts equal), steps and curvature history (same steps: 1e-10); a solver
    option given beside it, a folder without summary.json, or unknown settings are one-line
    errors (rc 2)."""
    from groovemorph.design.model import shorten
    from groovemorph.solve.simulate import key_settings_dict, settings_dict, settings_from_dict

    first = tmp_path / "first"
    settings = SolverSettings(size=0.5, min_size=0.5, stepping=StepSettings(scheme="bdf2", js_tol=0.02))
    simulate(shorten(load(example_path("movie_s2_strip")), 15.0), settings, out=first)
    again = tmp_path / "again"
    assert main(["simulate", str(first / "design.toml"), "--out", str(again), "--settings-from", str(first), "--quiet"]) == 0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (first, again))
    assert key_settings_dict(settings_from_dict(b["solver"])) == key_settings_dict(settings)
    assert settings_from_dict(json.loads(json.dumps(settings_dict(settings)))).stepping.js_tol == 0.02
    assert b["steps"] == a["steps"]
    ka, kb = (np.loadtxt(d / "curvature.csv", delimiter=",", skiprows=1)[:, 1] for d in (first, again))
    assert np.allclose(kb, ka, rtol=1e-10, atol=1e-15)
    capsys.readouterr()
    assert main(["simulate", str(first / "design.toml"), "--out", str(tmp_path / "x"), "--settings-from", str(first),
                 "--size", "0.25mm"]) == 2
    assert "do not also give --size" in capsys.readouterr().err
    assert main(["simulate", str(first / "design.toml"), "--out", str(tmp_path / "x"), "--settings-from",
                 str(tmp_path / "nowhere")]) == 2
    assert "not found" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"solver": {**a["solver"], "tolerance_typo": 1}}))
    assert main(["simulate", str(first / "design.toml"), "--out", str(tmp_path / "x"), "--settings-from", str(bad)]) == 2
    assert "unknown setting(s) tolerance_typo" in capsys.readouterr().err


def test_cli_resume_says_what_differs_and_how_to_resume(tmp_path, capsys, monkeypatch):
    """`simulate --resume` on a folder made with other options names each difference with both
    values and how to resume: --end to the time it was run to, --settings-from the folder for
    its solver settings -- which after a hard stop (no summary.json) come from the checkpoint;
    resumed so, the run ends with the uninterrupted run's steps and curvatures (the CSV's digits: 1e-8)."""
    from groovemorph.design.model import shorten

    ex = str(example_path("movie_s2_strip"))
    design = shorten(load(example_path("movie_s2_strip")), 6.0)
    settings = SolverSettings(size=0.5, min_size=0.05, checkpoint_every=5)
    full = simulate(design, settings, out=tmp_path / "full")
    out = tmp_path / "a"
    killed_run(monkeypatch, design, settings, out, at_step=13, signal=SystemExit)
    assert not (out / "summary.json").exists() and (out / "checkpoint.npz").exists()
    capsys.readouterr()
    assert main(["simulate", ex, "--out", str(out), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "protocol swell 6 s in the checkpoint, swell 600 s + deswell 600 s now" in err
    assert "settings.size = 0.5 in the checkpoint, unset now" in err and "settings.min_size = 0.05" in err
    assert "--end 6s resumes it" in err and f"--settings-from {out} takes the solver settings" in err
    assert main(["simulate", ex, "--out", str(out), "--resume", "--settings-from", str(out), "--end", "6s",
                 "--quiet"]) == 0
    a = json.loads((out / "summary.json").read_text())
    assert a["solver"]["size"] == 0.5 and a["solver"]["min_size"] == 0.05
    assert a["steps"] == full.summary["steps"]
    k = np.loadtxt(out / "curvature.csv", delimiter=",", skiprows=1)[:, 1]
    assert np.allclose(k, full.curvature, rtol=1e-8, atol=1e-15)


def test_cli_simulate_writes_results_folder(tmp_path, capsys):
    """simulate writes summary.json with the documented keys, curvature.csv, frames and plot;
    --reuse-factorization on is stored and factorizes less often than Newton iterates; the
    CLI's time scheme is the package's default (StepSettings.scheme "auto": Euler in 2D),
    recorded as the scheme it ran; the precision of the factorizations ("auto": double in 2D)
    and the assembly ("auto": the compiled element loops) likewise."""
    out = tmp_path / "run"
    rc = main(["simulate", str(example_path("movie_s2_strip")), "--out", str(out), "--size", "0.5mm", "--min-size", "0.5mm",
               "--end", "30s", "--quiet", "--json", "--reuse-factorization", "on"])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("peak_curvature_per_mm", "time_of_peak_s", "final_curvature_per_mm", "peak_curvature_fit_per_mm",
                "dofs", "steps", "newton_iterations", "factorizations", "krylov_iterations", "jacobian_assemblies",
                "wall_time_s", "design",
                "material", "solver", "version"):
        assert key in s
    assert s["solver"]["discretization"]["reuse_factorization"] is True
    assert s["solver"]["discretization"]["precision"] == "auto" and s["solver"]["precision_used"] == "double"
    assert s["solver"]["discretization"]["assembly"] == "auto" and s["solver"]["assembly_used"] == "numba"
    assert s["precision_fallbacks"] == 0
    assert StepSettings().scheme == "auto" and s["solver"]["stepping"]["scheme"] == "euler"
    assert 0 < s["factorizations"] < s["newton_iterations"]
    assert s["reached_time_s"] == pytest.approx(30.0)
    header = (out / "curvature.csv").read_text().splitlines()[0]
    assert header.startswith("time_s,curvature_per_mm,curvature_fit_per_mm")
    assert (out / "fields.pvd").exists() and (out / "curvature.png").exists()
    # reproducibility: the design and material as given (the design shortened to --end), the version
    import groovemorph
    from groovemorph.cli.run_design import shorten
    from groovemorph.design import to_dict
    from groovemorph.materials import to_dict as material_dict

    given = shorten(load(example_path("movie_s2_strip")), 30.0)
    assert load(out / "design.toml") == given
    assert s["design"] == json.loads(json.dumps(to_dict(given)))
    assert s["material"] == json.loads(json.dumps(material_dict(given.material)))
    assert s["version"] == groovemorph.__version__
    assert {"python", "ngsolve"} <= set(s["provenance"])
    _assert_analyze_reproduces_curvature_csv(out, capsys)


def test_cli_simulate_free_width(tmp_path, capsys):
    """simulate --width free (generalized plane strain) stores the choice in summary.json and its
    frames analyze like the solver's own measure (cross-check to 1e-9 /mm), assembled by NGSolve's
    forms; --dim 3 --width free and --width free --assembly numba are refused with one line (rc
    2), not a traceback."""
    out = tmp_path / "free"
    rc = main(["simulate", str(example_path("movie_s2_strip")), "--out", str(out), "--size", "0.5mm", "--min-size", "0.5mm",
               "--end", "30s", "--quiet", "--width", "free"])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and s["solver"]["discretization"]["width"] == "free"
    assert s["solver"]["assembly_used"] == "ngsolve"   # "auto": the compiled loops are plane strain's
    _assert_analyze_reproduces_curvature_csv(out, capsys)
    # the frames carry F33 = 1 + e + k (z - z_c), affine in the reference height (to round-off),
    # above 1 while swelling; pack extrudes by it (its volume ratio exceeds the area ratio)
    import meshio

    from groovemorph.fabricate.pack import material_volume_ratio, pack_results

    last = meshio.read(sorted(out.glob("fields_*.vtu"))[-1])
    f33, z = np.asarray(last.point_data["width_stretch"]), np.asarray(last.points)[:, 1]
    coef, *_ = np.linalg.lstsq(np.column_stack([np.ones_like(z), z]), f33, rcond=None)
    assert np.abs(coef[0] + coef[1] * z - f33).max() < 1e-12 and f33.min() > 1.0
    area_only = material_volume_ratio(last, last.point_data["displacement"])
    assert pack_results(out).volume_ratio > area_only * (1 + 0.5 * (f33.mean() - 1))
    capsys.readouterr()
    rc = main(["simulate", str(example_path("movie_s2_strip")), "--out", str(tmp_path / "y"), "--width", "free",
               "--assembly", "numba", "--end", "1s", "--quiet"])
    assert rc == 2 and 'assembly = "numba" is for the plain problem' in capsys.readouterr().err
    rc = main(["simulate", str(example_path("movie_s2_strip")), "--out", str(tmp_path / "x"), "--dim", "3",
               "--width", "free", "--end", "1s", "--quiet"])
    assert rc == 2 and "2D plane sections" in capsys.readouterr().err


def _assert_analyze_reproduces_curvature_csv(out, capsys):
    """Cross-check: ``analyze`` measures the outline from the quadratic VTU frames (vertices
    and edge midpoints, the P2 field sampled densely), the solver from its own state: the two
    curvature histories agree to 1e-9 /mm at the frame times."""
    capsys.readouterr()
    assert main(["analyze", str(out), "--json", "--no-plots"]) == 0
    sc = json.loads(capsys.readouterr().out)["measures"]["strip_curvature"]
    assert len(sc["time_s"]) >= 2 and max(abs(k) for k in sc["curvature_per_mm"]) > 1e-4
    assert sc["max_abs_diff_vs_curvature_csv_per_mm"] < 1e-9


def test_half_model_results_analyze_like_the_solver(tmp_path, capsys):
    """The same cross-check on a half model (frames mirrored about x = L/2 by ``analyze``,
    the outline by the solver)."""
    d = dataclasses.replace(strip("pdms", (("swell", 20.0),)), symmetry=Symmetry(x=True))
    r = simulate(d, dataclasses.replace(COARSE, frames=4), out=tmp_path / "half")
    assert r.ok
    _assert_analyze_reproduces_curvature_csv(tmp_path / "half", capsys)


def test_cli_equilibrium_json(capsys):
    """equilibrium --json prints the analytic free swelling (keys of the interface)."""
    assert main(["equilibrium", "--material", "pasta", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    from groovemorph.materials import PRESETS
    from groovemorph.physics.gel import as_made_potential, free_swelling

    mat = PRESETS["pasta"]
    eq = free_swelling(mat)   # reference: the analytic equilibrium (its own test checks T = 0, mu~ = 0)
    for key, value in eq.as_dict().items():
        if key != "chemical_potential_MPa":
            assert out[key] == pytest.approx(value, rel=1e-12), key
    assert out["as_made_chemical_potential_MPa"] == pytest.approx(as_made_potential(mat), rel=1e-12)
    assert out["polymer_fraction"] == pytest.approx(mat.phi0 / out["swelling_ratio"], rel=1e-12)


def test_cli_bad_material_is_one_line_error(capsys):
    assert main(["equilibrium", "--material", "pdmz"]) == 2
    err = capsys.readouterr().err
    assert "did you mean 'pdms'" in err and "Traceback" not in err


@pytest.mark.slow
def test_demo_swells_then_reverses_on_drying(tmp_path, capsys):
    """`groovemorph demo` (the README's first command, in process): the Movie S2 strip with
    rounded corners on its graded half-model section. Fig. 1A/1D: swelling bends it toward the
    grooved face, drying in air bends it the other way by a sizeable fraction of the swelling
    peak (measured 0.31 of it), then it flattens again; the results folder is complete.
    Reference for the peak: the default-settings run of the same 0.2 mm-corner strip (half
    model, default mesh and stepping), 0.0517 /mm by the paper's angle over the length (0.8;
    measured 2026-12-24, the demo 0.0514: -0.6 %; 0.0545 and 0.0542 by 0.4-0.7's measure),
    within 3 %."""
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--quiet", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["status"] == "ok" and s["reached_time_s"] == pytest.approx(600.0)
    assert s["peak_curvature_per_mm"] == pytest.approx(0.0517, rel=0.03)
    assert 100 < s["time_of_peak_s"] < 170
    data = np.loadtxt(out / "curvature.csv", delimiter=",", skiprows=1)
    t, k = data[:, 0], data[:, 1]
    swell, dry = t <= 300.0, t > 300.0
    assert k[dry].min() < -0.2 * k[swell].max()
    assert abs(k[-1]) < 0.8 * abs(k[dry].min())  # past the reversal peak, flattening
    for name in ("summary.json", "design.toml", "curvature.png", "snapshots.png", "fields.pvd", "checkpoint.npz"):
        assert (out / name).exists(), name


def test_half_model_measures_the_whole_strip():
    """Cross-check of the symmetry reduction and of the curvature measure. Reference: the
    whole strip on the same mesh sizes (bulk 0.5 mm, 1/16 mm at the exposed faces; rounded
    corners, the default), 0-60 s of swelling. The half model (symmetry plane x = L/2, its
    outline mirrored before it is measured) follows the whole strip's end-tangent curvature
    history within 1 % of its largest value (measured 0.35 %: the two meshes differ; the half
    outline measured as it is, groovemorph before 0.3, was 1.8 % off)."""
    d = load(example_path("movie_s2_strip"))
    d = dataclasses.replace(d, protocol=Protocol((Stage("swell", 60.0),)))
    settings = SolverSettings(dim=2, size=0.5, min_size=1 / 16, frames=0, checkpoint_every=0)
    full = simulate(d, settings)
    half = simulate(dataclasses.replace(d, symmetry=Symmetry(x=True)), settings)
    assert full.ok and half.ok
    assert half.summary["dofs"] < 0.6 * full.summary["dofs"]
    on_half_times = np.interp(half.times, full.times, full.curvature)
    assert np.max(np.abs(half.curvature - on_half_times)) <= 0.01 * np.max(np.abs(full.curvature))


def test_a_failure_at_a_rounded_corner_says_the_corner_folds(monkeypatch, tmp_path):
    """A run that gives up on a rounded groove corner's arc (there: the fold of
    docs/convergence.md, "Session 16", seen on 8, 16, 24 segments) says so and how to get past
    it, in the result and in summary.json; the stepping itself is replaced by one that gives up
    at once with the worst node on the first groove's left corner."""
    from groovemorph.errors import ConvergenceError
    from groovemorph.solve import simulate as simulate_mod
    from groovemorph.solve.stepping import initial_state

    def gives_up(problem, bc, end, settings, **kw):
        st = initial_state(problem, bc)
        yield st.t, st
        raise ConvergenceError("solver gave up at t = 0 s: no convergence", time=0.0, reason="no convergence",
                               point=np.array([1.521, 1.039]))

    monkeypatch.setattr(simulate_mod, "run", gives_up)
    d = dataclasses.replace(strip(corner_radius=0.1), symmetry=Symmetry(x=True))
    res = simulate(d, SolverSettings(dim=2, size=0.5, min_size=1 / 16), out=tmp_path / "run")
    assert res.summary["status"] == "failed"
    assert "rounded groove corner (radius 0.1 mm, 6 segments per 90 deg)" in res.summary["error"]
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["error"] == res.summary["error"]
    assert res.summary["corner_segments"] == 6 and res.summary["corner_radius_mm"] == 0.1


def test_locate_dof_names_vertices_and_edge_midpoints():
    """Reference: the mesh's own vertex coordinates and the mean of an edge's two ends -- where a
    failed solve's message and the corner-fold hint place the largest increment."""
    d = strip()
    p = GelProblem(build_mesh(d, COARSE), d.material)
    pts = p.vertex_points()
    v = next(iter(p.mesh.vertices))
    w_dof = [k for k in p.X.GetDofNrs(v) if p.range_w.start <= k < p.range_w.stop][0]
    assert np.allclose(p.locate_dof(w_dof)[1], pts[v.nr], atol=0)
    assert p.locate_dof(w_dof)[0].startswith("w (solvent content) at the vertex")
    e = next(iter(p.mesh.edges))
    u_dof = [k for k in p.X.GetDofNrs(e) if p.range_u.start <= k < p.range_u.stop][0]
    ends = [vertex.nr for vertex in e.vertices]
    assert np.allclose(p.locate_dof(u_dof)[1], pts[ends].mean(axis=0), atol=1e-15)
    assert "at the edge midpoint" in p.locate_dof(u_dof)[0]


def test_cli_equilibrium_text_names_each_ratio(capsys):
    """The text output gives J^s beside J (their ratio is the network's elastic part J^e), each
    with its definition, equal to the JSON's."""
    assert main(["equilibrium", "--material", "pdms", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert main(["equilibrium", "--material", "pdms"]) == 0
    text = capsys.readouterr().out
    assert f"swelling ratio J^s  {out['swelling_ratio']:.6f}" in text
    assert f"J^e = {out['volume_ratio'] / out['swelling_ratio']:.6f}" in text
    assert f"volume ratio J      {out['volume_ratio']:.6f}" in text


def test_newton_stops_on_stagnation_only_below_the_floor():
    # the stagnation stop needs both: below the round-off floor, and less than halved by the
    # last iteration (a residual shrinking 0.6x per iteration above the floor is not converged;
    # one halving below it is still converging)
    from groovemorph.solve.newton import _stagnated

    floor = 1e-9
    assert _stagnated(0.6e-9, 1e-9, floor)            # below the floor, fell by 0.6x: round-off
    assert not _stagnated(0.6e-6, 1e-6, floor)        # the same rate above the floor
    assert not _stagnated(0.4e-9, 1e-9, floor)        # below it but still halving
    assert _stagnated(floor, floor, floor)


@pytest.mark.parametrize("name,says", [("movie_s2_strip", None), ("pasta_strip", None),
                                       ("helix_strip", "grooves at 60 deg to the length"),
                                       ("saddle", "grooves on both faces"), ("cone_sector", "radial grooves"),
                                       ("rose", "a polygon outline")])
def test_simulate_notes_when_the_curvature_line_does_not_describe_the_shape(name, says, tmp_path, capsys):
    """The one-screen summary's curvature is the end-tangent measure of a strip with grooves
    across it; for grooves on both faces, inclined or radial grooves or another outline (the
    user's S-shaped double-sided strip read "peak 0.00000 /mm at t = 0") a note says so and
    points to `groovemorph analyze`; the strips of the paper's Figs. 1-3 get none."""
    from types import SimpleNamespace

    from groovemorph.cli.run_design import measure_note, report

    design = load(example_path(name))
    note = measure_note(design)
    assert (note is None) if says is None else (says in note and "groovemorph analyze" in note)
    first = simulate(strip("pdms", (("swell", 2.0),)), COARSE, out=tmp_path / "r")
    capsys.readouterr()
    report(SimpleNamespace(summary=first.summary, out=first.out), design=design)
    printed = capsys.readouterr().out
    assert ("note " in printed) == (says is not None)
