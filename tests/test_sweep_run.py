"""Sweeps with the real solver: a 2 x 2 sweep of tiny 2D cases (pasta strip, uniform 0.5 mm
section, protocol cut at 20 s) on the local pool and on a Dask LocalCluster, reruns that skip
finished cases, an invalid case, the CLI."""
import shutil
from pathlib import Path

import numpy as np
import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

from groovemorph.cli import main  # noqa: E402
from groovemorph.sweep import MEASURES, read_table, run_sweep, sweep_from_dict  # noqa: E402

pytestmark = pytest.mark.slow   # ~1 min in all (each case ~5 s of one core)

RUN = {"dim": 2, "size": "0.5 mm", "min_size": "0.5 mm", "end": "20 s", "frames": 5}
VARY = {"grooves.0.width": ["1.0 mm", "1.5 mm"], "grooves.0.gap": ["1.5 mm", "2.5 mm"]}
SWEEP_TOML = """base = "builtin:pasta_strip"
[vary]
"grooves.0.depth" = ["1 mm", "2 mm"]
[run]
dim = 2
size = "0.5 mm"
min_size = "0.5 mm"
end = "20 s"
frames = 5
"""
# measures compared between runs: the solver is deterministic, so equal to round-off (not the
# effort counters: a resumed run counts only the factorizations and GMRES iterations it did)
NUMERIC = [c for c in MEASURES if c not in ("factorizations", "krylov_iterations", "jacobian_assemblies",
                                            "precision_fallbacks", "resumed_from_s")]


def spec(vary=VARY):
    return sweep_from_dict({"name": "tiny", "base": "builtin:pasta_strip", "vary": vary, "run": RUN})


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "local"
    return run_sweep(spec(), out, workers=2, quiet=True)


def copy_of(res, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(res.out, out)
    return out


def assert_same_table(a, b):
    """Same rows (cases, varied values, status) and measures equal to 1e-12 (determinism)."""
    assert list(a.columns) == list(b.columns)
    for col in ("case", "grooves.0.width_mm", "grooves.0.gap_mm", "status", "case_dir"):
        assert list(a[col]) == list(b[col]), col
    np.testing.assert_allclose(a[NUMERIC].to_numpy(float), b[NUMERIC].to_numpy(float), rtol=0, atol=1e-12)


def test_local_sweep_table(local_sweep):
    """4 ok rows in sweep order; each row is its case's summary.json and the case's design.toml
    has the varied values (reference: the inputs); grooves bend the strip by 20 s."""
    import json

    from groovemorph.design import load

    t = local_sweep.table
    assert list(t["status"]) == ["ok"] * 4
    assert list(zip(t["grooves.0.width_mm"], t["grooves.0.gap_mm"])) == [(1.0, 1.5), (1.0, 2.5), (1.5, 1.5), (1.5, 2.5)]
    assert list(t.columns[:6]) == ["case", "grooves.0.width_mm", "grooves.0.gap_mm", "status", "error_type", "error"]
    assert list(t.columns[-2:]) == ["wall_time_s", "case_dir"]
    for _, row in t.iterrows():
        d = local_sweep.out / row["case_dir"]
        s = json.loads((d / "summary.json").read_text())
        assert all(s[m] == row[m] for m in ("peak_curvature_per_mm", "time_of_peak_s", "final_curvature_per_mm", "dofs"))
        g = load(d / "design.toml").grooves[0]
        assert (g.width, g.gap) == (row["grooves.0.width_mm"], row["grooves.0.gap_mm"])
        assert s["end_time_s"] == 20.0
    # w = g = 1.5 mm bends toward the grooves while swelling (Fig. 2B; sign convention docs/results.md)
    assert t.loc[2, "peak_curvature_per_mm"] > 1e-4
    assert_same_table(t, read_table(local_sweep.out))


def test_dask_local_cluster_gives_the_same_table(local_sweep, tmp_path):
    """The same sweep through a Dask LocalCluster on loopback (2 worker processes, 1 thread
    each) gives the same table (reference: the local pool's, to 1e-12)."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        res = run_sweep(spec(), tmp_path / "dask", scheduler=cluster.scheduler_address, quiet=True)
    assert len(res.computed) == 4
    assert_same_table(local_sweep.table, res.table)


def test_rerun_recomputes_only_the_unfinished_case(local_sweep, tmp_path, monkeypatch):
    """A case whose summary.json is missing (as after its worker was killed) is the only one
    rerun; it resumes from its checkpoint (its first VTU frame is not rewritten) and gives the
    same measures (reference: the first run, 1e-12); the others are not touched (mtimes)."""
    import groovemorph.solve.simulate as sim

    out = copy_of(local_sweep, tmp_path)
    cases = [out / d for d in local_sweep.table["case_dir"]]
    victim = cases[1]
    (victim / "summary.json").unlink()
    before = {c: (c / "summary.json").stat().st_mtime_ns for c in cases if c != victim}
    frame0 = (victim / "fields_00000.vtu").stat().st_mtime_ns
    calls = []
    real = sim.simulate
    monkeypatch.setattr(sim, "simulate", lambda *a, **k: calls.append(a[0].name) or real(*a, **k))
    res = run_sweep(spec(), out, workers=0, quiet=True)     # in this process, so calls are seen
    assert len(calls) == 1 and res.computed == [victim.name]
    assert sorted(res.reused) == sorted(c.name for c in cases if c != victim)
    assert {c: (c / "summary.json").stat().st_mtime_ns for c in cases if c != victim} == before
    assert (victim / "fields_00000.vtu").stat().st_mtime_ns == frame0
    assert_same_table(local_sweep.table, res.table)
    resumed = res.table.set_index("case_dir")["resumed_from_s"]
    assert 0 < resumed[f"cases/{victim.name}"] <= 20.0 and resumed.isna().sum() == len(cases) - 1   # its last checkpoint


def test_invalid_case_is_reported_and_shared_cases_reused(local_sweep, tmp_path, capsys):
    """depth 1 mm (the base: w = g = 1.5 mm, a case of the 2 x 2 sweep, so shared, not rerun)
    and depth 2 mm = thickness (invalid): the CLI reports one failure with the DesignError
    message, completes the other, exits 1."""
    out = copy_of(local_sweep, tmp_path)
    (tmp_path / "depth.toml").write_text(SWEEP_TOML)
    code = main(["sweep", str(tmp_path / "depth.toml"), "--out", str(out), "--quiet", "--workers", "1"])
    text = capsys.readouterr().out
    assert code == 1
    assert "2 cases (0 run now, 1 reused): 1 ok, 1 failed" in text
    assert "1 x DesignError: grooves[0]" in text and "depth 2 mm >= sheet thickness 2 mm" in text
    t = read_table(out)
    assert list(t["status"]) == ["ok", "failed"]
    assert t.loc[0, "case"] == local_sweep.table.loc[2, "case"]
    assert pd.isna(t.loc[1, "case_dir"]) and np.isnan(t.loc[1, "peak_curvature_per_mm"])
    assert list(t.columns) == ["case", "grooves.0.depth_mm", "status", "error_type", "error", *MEASURES,
                               "wall_time_s", "case_dir"]
    # the folder keeps what made it: the sweep file as run, and the base design as read
    from groovemorph.design import load
    from groovemorph.examples import example_path

    assert (out / "sweep.toml").read_text() == SWEEP_TOML
    assert load(out / "base.toml") == load(example_path("pasta_strip"))


def test_case_is_the_design_it_names(local_sweep, tmp_path):
    """The (1.5, 1.5) case is the base design: a direct simulate() of the built-in strip cut
    at 20 s gives the same curvature history (reference: curvature.csv, to 1e-12)."""
    from groovemorph.design.model import shorten
    from groovemorph.design import load
    from groovemorph.examples import example_path
    from groovemorph.io.results import read_curvature
    from groovemorph.solve.simulate import SolverSettings, simulate

    design = shorten(load(example_path("pasta_strip")), 20.0)
    r = simulate(design, SolverSettings(dim=2, size=0.5, min_size=0.5, frames=5), out=tmp_path / "direct")
    t, k, _ = read_curvature(local_sweep.out / local_sweep.table.loc[2, "case_dir"])
    t2, k2, _ = read_curvature(Path(r.out))
    assert np.array_equal(t, t2)
    np.testing.assert_allclose(k, k2, rtol=0, atol=1e-12)


def test_a_case_that_cannot_mesh_keeps_its_design_in_the_summary(tmp_path):
    """simulate writes design.toml only once the design has meshed, so a failed case's
    summary.json records the design and material it was asked to run (reproducibility)."""
    import json

    from groovemorph.design import load, to_dict
    from groovemorph.examples import example_path
    from groovemorph.solve.simulate import SolverSettings
    from groovemorph.sweep.runner import CaseTask, run_case

    design = load(example_path("cone_sector"))          # no 2D section: a DesignError in 2D
    outcome = run_case(CaseTask("c1", str(tmp_path / "c1"), design, SolverSettings(dim=2)))
    assert outcome["status"] == "failed" and outcome["error_type"] == "DesignError"
    s = json.loads((tmp_path / "c1" / "summary.json").read_text())
    assert s["design"] == json.loads(json.dumps(to_dict(design))) and s["material"]["name"] == design.material.name
    assert not (tmp_path / "c1" / "design.toml").exists()
