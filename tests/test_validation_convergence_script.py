"""validation/convergence.py, the refinement study behind docs/convergence.md: its report picks
the reference it says (the marked case for ``--corners``, else the finest refinement), gives the
difference to it by plain arithmetic and says where a run gave up; a short run end to end keeps
the script in step with the package (it broke once when StepSettings grew the "auto" scheme)."""
import importlib.util
import json
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "validation" / "convergence.py"


@pytest.fixture(scope="module")
def conv():
    spec = importlib.util.spec_from_file_location("convergence_script", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def row(case, dofs, peak, options=None, status="ok", reached=200.0):
    return {"case": case, "size_mm": 0.75, "min_size_mm": 1 / 64, "dt_factor": 1.0, "options": options or {},
            "dofs": dofs, "steps": 50, "newton": 120, "wall_s": 20.0, "status": status, "reached_s": reached,
            "peak": peak, "t_peak": 130.0, "peak_fit": peak, "times": [0.0, 1.0], "kappa": [0.0, peak]}


def test_corner_cases_mark_the_default_six_segments(conv):
    marked = [c for c in conv.CORNER_CASES if c[4].get("reference")]
    assert [c[4]["segments"] for c in marked] == [6]
    assert all(c[4]["scheme"] == "bdf2" and (c[1], c[2]) == (0.75, 1 / 64) for c in conv.CORNER_CASES)


def test_report_compares_with_the_marked_case_and_names_failures(conv, tmp_path):
    rows = [row("4 segments", 13980, 0.0658, {"segments": 4}),
            row("6 segments", 15794, 0.0672, {"segments": 6, "reference": True}),
            row("24 segments", 32166, 0.0447, {"segments": 24}, status="failed", reached=62.834)]
    conv.write_report(rows, tmp_path, "pdms_corners", 200.0)
    md = (tmp_path / "convergence_pdms_corners.md").read_text()
    assert "(6 segments, 15794 dofs)" in md                      # not the largest (failed) run
    lines = {line.split("|")[1].strip(): line for line in md.splitlines() if line.startswith("| ") and "segments" in line}
    assert lines["6 segments"].rstrip().endswith("+0.00 % |")
    assert f"{(0.0658 / 0.0672 - 1) * 100:+.2f} %" in lines["4 segments"]
    assert "gave up at 62.8 s" in lines["24 segments"] and lines["24 segments"].rstrip().endswith("| - |")
    assert "| ok |" in lines["4 segments"]


@pytest.mark.slow
def test_a_short_run_end_to_end(conv, tmp_path):
    """The coarse quick case over 0-20 s: the reported peak is the largest curvature of the
    history it wrote (the report's own invariant) and the only case is its own reference."""
    rc = conv.main(["--quick", "--half", "--only", "h0.5 /16", "--end", "20", "--out", str(tmp_path)])
    assert rc in (None, 0)
    rows = json.loads((tmp_path / "convergence_pdms.json").read_text())
    assert len(rows) == 1 and rows[0]["status"] == "ok" and rows[0]["reached_s"] == pytest.approx(20.0)
    assert rows[0]["peak"] == pytest.approx(max(rows[0]["kappa"]), rel=1e-12)
    assert "+0.00 %" in (tmp_path / "convergence_pdms.md").read_text()
