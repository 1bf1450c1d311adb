"""simulate's summary says the curvature never went negative instead of 'most negative 0.00000 /mm'."""
from types import SimpleNamespace


from groovemorph.cli.run_design import report


def _result(tmp_path, k_min, t_min):
    s = {"status": "ok", "error": None, "dim": 2, "elements": 10, "dofs": 100, "reached_time_s": 60.0,
         "end_time_s": 60.0, "steps": 5, "newton_iterations": 12, "rejected_steps": 0, "factorizations": 12,
         "wall_time_s": 1.0, "solver": {"linear_solver_used": "umfpack", "discretization": {"threads": 1}},
         "peak_curvature_per_mm": 0.05, "time_of_peak_s": 60.0, "peak_curvature_fit_per_mm": 0.049,
         "min_curvature_per_mm": k_min, "time_of_min_s": t_min, "final_curvature_per_mm": 0.05}
    return SimpleNamespace(summary=s, out=str(tmp_path))


def _line(capsys, name):
    return next(line for line in capsys.readouterr().out.splitlines() if line.startswith(name))


def test_never_negative(tmp_path, capsys):
    assert report(_result(tmp_path, 0.0, 0.0)) == 0
    line = _line(capsys, "most negative")
    assert "never negative" in line and "0.00000" not in line


def test_negative_is_reported(tmp_path, capsys):
    assert report(_result(tmp_path, -0.0123, 400.0)) == 0
    assert _line(capsys, "most negative").split(None, 2)[2] == "-0.01230 /mm at t = 400.0 s"


def test_no_rows_does_not_crash(tmp_path, capsys):
    r = _result(tmp_path, None, None)
    r.summary.update(status="failed", error="diverged", peak_curvature_per_mm=None, time_of_peak_s=None,
                     peak_curvature_fit_per_mm=None, final_curvature_per_mm=None)
    assert report(r) == 1
    assert "n/a" in _line(capsys, "most negative")
