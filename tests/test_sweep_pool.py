"""The local worker pool's bookkeeping with a stand-in runner (no finite elements): killed
workers, reruns that skip finished cases, the table. The real solver: test_sweep_run.py."""
import json
import os
from pathlib import Path

import pytest

pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

from groovemorph.io.results import write_summary  # noqa: E402
from groovemorph.sweep import MEASURES, read_table, run_sweep, sweep_from_dict  # noqa: E402
from groovemorph.sweep.runner import mark_started  # noqa: E402

KILL_ALWAYS = 2.0   # groove width [mm] whose worker always dies
KILL_ONCE = 1.5     # ... dies the first time only
WIDTHS, GAPS = ["1.0 mm", "1.25 mm", "1.5 mm", "2.0 mm"], ["1.5 mm"]


def fake_runner(task):
    """Stand-in for run_case (runs in the spawned workers): writes a summary.json whose
    'peak curvature' is width * gap; kills its own process for the widths above."""
    out = mark_started(task)
    g = task.design.grooves[0]
    flag = Path(task.out).parents[1] / f"killed_{task.case_id}"
    if g.width == KILL_ALWAYS or (g.width == KILL_ONCE and not flag.exists()):
        flag.touch()
        os._exit(9)   # as if killed: no exception, no summary
    with open(Path(task.out).parents[1] / "calls.log", "a") as fh:
        fh.write(task.case_id + "\n")
    write_summary(out, {"status": "ok", "error": None, "dim": 2, "peak_curvature_per_mm": g.width * g.gap,
                        "time_of_peak_s": 1.0, "wall_time_s": 0.0})
    return {"status": "ok", "error": None, "dim": 2, "peak_curvature_per_mm": g.width * g.gap,
            "time_of_peak_s": 1.0, "wall_time_s": 0.0}


def sweep(widths, gaps=("1.5 mm", "2 mm")):
    return sweep_from_dict({"name": "fake", "base": "builtin:pasta_strip",
                            "vary": {"grooves.0.width": widths, "grooves.0.gap": list(gaps)},
                            "run": {"dim": 2, "end": "20 s"}})


def calls(out):
    p = Path(out) / "calls.log"
    return p.read_text().split() if p.exists() else []


def test_killed_worker_is_isolated_and_the_rest_completes(tmp_path):
    """Widths 1.0 (fine), 1.25 (fine), 1.5 (its worker dies once), 2.0 (dies every time), 2 workers:
    the 1.5 mm case completes on its second attempt, the 2.0 mm one is recorded as failed
    (WorkerDied) without summary.json, nothing else is lost; a rerun runs only the killed
    case (reference: the runner's own log of calls)."""
    out = tmp_path / "s"
    res = run_sweep(sweep(WIDTHS, GAPS), out, workers=2, quiet=True, runner=fake_runner)
    t = res.table
    assert list(t["status"]) == ["ok", "ok", "ok", "failed"]
    assert set(t.loc[t.status == "failed", "error_type"]) == {"WorkerDied"}
    ok = t[t.status == "ok"]
    assert (ok["peak_curvature_per_mm"] == ok["grooves.0.width_mm"] * ok["grooves.0.gap_mm"]).all()
    killed = list(t.loc[t.status == "failed", "case"])
    assert all(not (out / "cases" / c / "summary.json").exists() for c in killed)
    assert sorted(calls(out)) == sorted(ok["case"])          # each finished case ran exactly once
    # rerun with a healthy runner (as after fixing what killed the workers)
    res2 = run_sweep(sweep(WIDTHS, GAPS), out, workers=2, quiet=True, runner=healthy_runner)
    assert sorted(res2.computed) == sorted(killed)
    assert sorted(res2.reused) == sorted(ok["case"])
    assert list(res2.table["status"]) == ["ok"] * 4
    assert sorted(calls(out)) == sorted(t["case"])           # still once per case in total


def healthy_runner(task):
    """fake_runner without the kills (for the rerun)."""
    out = mark_started(task)
    g = task.design.grooves[0]
    with open(Path(task.out).parents[1] / "calls.log", "a") as fh:
        fh.write(task.case_id + "\n")
    s = {"status": "ok", "error": None, "dim": 2, "peak_curvature_per_mm": g.width * g.gap,
         "time_of_peak_s": 1.0, "wall_time_s": 0.0}
    write_summary(out, s)
    return s


def test_table_columns_and_files(tmp_path):
    """One row per case with the documented columns, in order; parquet and csv agree."""
    import pandas as pd

    out = tmp_path / "s"
    res = run_sweep(sweep(["1.0 mm", "1.25 mm"]), out, workers=0, quiet=True, runner=healthy_runner)
    t = read_table(out)
    assert list(t.columns) == ["case", "grooves.0.width_mm", "grooves.0.gap_mm", "status", "error_type", "error",
                               *MEASURES, "wall_time_s", "case_dir"]
    assert len(t) == 4 and list(t["case_dir"]) == [f"cases/{c}" for c in t["case"]]
    csv = pd.read_csv(out / "results.csv")
    assert list(csv.columns) == list(t.columns)
    assert list(csv["peak_curvature_per_mm"]) == list(t["peak_curvature_per_mm"])   # exact round trip
    assert (out / "design_map.png").stat().st_size > 1000
    info = json.loads((out / "sweep.json").read_text())
    assert info["columns"] == ["grooves.0.width_mm", "grooves.0.gap_mm"] and info["cases"] == 4
    assert res.files["design_map"] == out / "design_map.png"


def test_3d_shape_measures_become_columns(tmp_path):
    """helix/cone columns come from the analysis report's fit objects (HelixFit, FrustumMeasures:
    reference = the values put in); a dim-3 summary with a cached measures file gets them."""
    import math

    from groovemorph.analysis.cone import ConeFit, FrustumMeasures
    from groovemorph.analysis.helix import HelixFit
    from groovemorph.sweep.runner import MEASURES as MEASURES_FILE
    from groovemorph.sweep.runner import outcome, shape_measures

    h = HelixFit(axis=(1, 0, 0), centre=(0, 0, 0), radius=4.0, pitch=10.0, gamma=math.radians(30), loops=2.5,
                 handedness=1, rms=0.01, arc_length=60.0)
    f = FrustumMeasures(height_centre=3.0, height_edge=2.0, height_edge_0=2.1, height_edge_a=1.9, alpha_centre=0.2,
                        alpha_edge=0.1, s_inner=12, s_outer=36, direction=(0, 0, 1),
                        cone=ConeFit(apex=(0, 0, 5), axis=(0, 0, 1), alpha=0.15, rms=0.02))
    screw = {"pitch": 11.0, "loops": 2.4, "radius": 4.1, "gamma": 0.5}
    cols = shape_measures({"measures": {"helix": {"time_s": 56.0, "fit": h.to_dict(), "screw": screw},
                                        "cone": {"time_s": 60.0, "measures": f.to_dict()}}})
    assert cols["helix_radius_mm"] == 4.0 and cols["helix_pitch_mm"] == 10.0 and cols["helix_loops"] == 2.5
    assert cols["helix_kappa_b_per_mm"] == pytest.approx(math.cos(math.radians(30)) / 4.0, rel=1e-15)
    assert cols["cone_height_centre_mm"] == 3.0 and cols["cone_alpha_fit_rad"] == 0.15
    assert cols["helix_time_s"] == 56.0 and cols["cone_time_s"] == 60.0
    assert (cols["helix_screw_pitch_mm"], cols["helix_screw_loops"]) == (11.0, 2.4)
    (tmp_path / MEASURES_FILE).write_text(json.dumps({"measures": cols}))
    row = outcome({"status": "ok", "dim": 3, "peak_curvature_per_mm": 0.1, "design": {}}, tmp_path)
    assert row["helix_pitch_mm"] == 10.0 and "design" not in row


def failing_runner(task):
    """Records a failed case (as simulate does when the solver gives up)."""
    out = mark_started(task)
    with open(Path(task.out).parents[1] / "calls.log", "a") as fh:
        fh.write(task.case_id + "\n")
    s = {"status": "failed", "error": "Newton gave up at t = 3 s", "dim": 2, "steps": 7, "reached_time_s": 3.0,
         "peak_curvature_per_mm": 0.15, "time_of_peak_s": 2.9}   # the truncated history's "peak"
    write_summary(out, s)
    return s


def test_failed_cases_are_reused_unless_asked_and_duplicates_run_once(tmp_path):
    """A recorded failure is a finished case (not rerun); --rerun-failed runs it again; two
    spellings of one design (1.5 mm, 1500 um) are one case, run once, two rows."""
    out = tmp_path / "s"
    s = sweep(["1.5 mm", "1500 um"], ["2 mm"])
    res = run_sweep(s, out, workers=0, quiet=True, runner=failing_runner)
    assert len(res.table) == 2 and res.table["case"].nunique() == 1 and len(calls(out)) == 1
    assert list(res.table["error_type"]) == ["ConvergenceError"] * 2
    # a failed case has no peak of its own: empty, while how far it got stays
    assert res.table["peak_curvature_per_mm"].isna().all() and res.table["time_of_peak_s"].isna().all()
    assert list(res.table["reached_time_s"]) == [3.0, 3.0] and list(res.table["steps"]) == [7.0, 7.0]
    res = run_sweep(s, out, workers=0, quiet=True, runner=healthy_runner)
    assert res.computed == [] and list(res.table["status"]) == ["failed"] * 2
    res = run_sweep(s, out, workers=0, quiet=True, runner=healthy_runner, rerun_failed=True)
    assert len(res.computed) == 1 and list(res.table["status"]) == ["ok"] * 2 and len(calls(out)) == 2


def test_two_sweeps_share_a_case_cache(tmp_path):
    """Sweeps in different folders with one --cases folder run each common case once."""
    cache = tmp_path / "cache"
    a = run_sweep(sweep(["1.0 mm", "1.5 mm"], ["2 mm"]), tmp_path / "a", workers=0, quiet=True,
                  runner=healthy_runner, cases_dir=cache)
    b = run_sweep(sweep(["1.5 mm", "2.0 mm"], ["2 mm"]), tmp_path / "b", workers=0, quiet=True,
                  runner=healthy_runner, cases_dir=cache)
    assert len(a.computed) == 2 and len(b.computed) == 1 and b.reused == [a.table.loc[1, "case"]]
    assert b.table.loc[0, "case_dir"] == str((cache / b.table.loc[0, "case"]).resolve())
    assert len((tmp_path / "calls.log").read_text().split()) == 3   # the log lives beside the cache


def test_an_unexpected_error_is_named_once(tmp_path, monkeypatch, capsys):
    # an error that is not the package's (here an OSError from the run) is reported, not cached:
    # its type in the error_type column and its message in error, not "OSError: OSError: ..."
    import groovemorph.solve.simulate as sim

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(sim, "simulate", disk_full)
    res = run_sweep(sweep(["1.0 mm"], ["1.5 mm"]), tmp_path / "s", workers=0, quiet=True)
    row = res.table.iloc[0]
    assert (row["status"], row["error_type"]) == ("failed", "OSError")
    assert row["error"] == "[Errno 28] No space left on device"


def slow_runner(task):
    """Stand-in for run_case that takes long and, interrupted, writes what simulate writes."""
    import time as _time

    out = mark_started(task)
    try:
        for _ in range(12000):    # 10 min at most: it waits to be interrupted
            _time.sleep(0.05)
    except KeyboardInterrupt:
        write_summary(out, {"status": "interrupted", "error": "interrupted after t = 1 s (step 3)", "dim": 2})
        raise
    return {"status": "ok", "error": None, "dim": 2, "peak_curvature_per_mm": 1.0, "time_of_peak_s": 1.0}


@pytest.fixture
def ctrl_c():
    """Ctrl-C raises KeyboardInterrupt here even where this process was started with SIGINT
    ignored (a background job of a non-interactive shell, as CI may run the tests)."""
    import signal

    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def test_an_interrupted_sweep_lets_its_workers_save_and_writes_its_table(tmp_path, ctrl_c):
    # Ctrl-C on the sweep (here a SIGINT to this process once the workers started): the workers are
    # terminated, each saves its case as simulate does on Ctrl-C (status interrupted), and the
    # table says how far each got; before 0.8.3 the workers died with nothing written
    import signal
    import threading

    from groovemorph.sweep.runner import MARKER

    out = tmp_path / "s"

    def interrupt_once_both_started():
        import time as _time

        for _ in range(1200):     # spawned workers take a few seconds to import groovemorph
            if len(list((out / "cases").glob(f"*/{MARKER}"))) == 2:
                break
            _time.sleep(0.1)
        _time.sleep(0.5)
        os.kill(os.getpid(), signal.SIGINT)   # a real signal (interrupt_main does not wake a blocked wait)

    threading.Thread(target=interrupt_once_both_started, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        run_sweep(sweep(["1.0 mm", "1.25 mm"], ["1.5 mm"]), out, workers=2, quiet=True, runner=slow_runner)
    t = read_table(out)
    assert list(t["status"]) == ["pending", "pending"]
    assert all(e.startswith("stopped with the sweep: interrupted after t = 1 s") for e in t["error"])
    for d in (out / "cases").iterdir():
        assert json.loads((d / "summary.json").read_text())["status"] == "interrupted"


def test_the_table_write_holds_off_a_ctrl_c_and_then_honours_it(ctrl_c):
    # a Ctrl-C while the table is written waits for it, then stops the sweep (one signal, sent
    # to this process inside the block: the block completes, KeyboardInterrupt comes after)
    import signal

    from groovemorph.sweep.engine import _deferred_interrupts

    done = []
    with pytest.raises(KeyboardInterrupt):
        with _deferred_interrupts():
            os.kill(os.getpid(), signal.SIGINT)
            done.append(True)
    assert done == [True] and signal.getsignal(signal.SIGINT) is signal.default_int_handler
