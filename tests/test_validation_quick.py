"""`groovemorph validate --quick` on two cheap 2D cases and the disk case (coarse meshes, in
process): the paper's directions hold (Fig. S3D: a thinner sheet bends more; Fig. 4B: kappa_b
falls with the groove period) and tau = H^2/D reproduces 2000 s / 405 s (Eq. 7, exact
arithmetic on Table S1's D)."""
import json

import pytest

from groovemorph.cli import main

pytestmark = pytest.mark.slow


def test_validate_quick_cheap_cases(tmp_path, capsys):
    out = tmp_path / "v"
    rc = main(["validate", "--quick", "--out", str(out), "--json",
               "--only", "fig2b-thickness,fig4b-period", "--only", "fig2a-disks"])
    data = json.loads(capsys.readouterr().out)
    rows = {c["case_id"]: c for c in data["cases"]}
    assert rc == 0, f"no failed run and no reversed trend expected: {rows}"
    assert rows["fig2b-thickness"]["status"] == "match", rows["fig2b-thickness"]
    assert rows["fig2b-thickness"]["numbers"]["direction"] == "decreasing", "Fig. S3D: curvature grows as the sheet thins"
    assert rows["fig4b-period"]["numbers"]["direction"] == "decreasing", "Fig. 4B: kappa_b falls with g"
    assert rows["fig4b-period"]["numbers"]["fit"]["A"] > 0
    disks = rows["fig2a-disks"]["numbers"]
    assert disks["pasta"]["tau_s"] == pytest.approx(2000.0, rel=1e-12), "Eq. 7: (2 mm)^2 / 2e-3 mm^2/s"
    assert disks["pdms"]["tau_s"] == pytest.approx(405.0, rel=1e-12), "Eq. 7: (0.9 mm)^2 / 2e-3 mm^2/s"
    for name in ("pasta", "pdms"):
        assert disks[name]["monotone"], f"{name} disk: R/R0 rises monotonically"
        assert 1.0 < disks[name]["R_over_R0_end"] <= disks[name]["free_swelling_stretch"] * 1.001, \
            "R/R0 stays below the free-swelling stretch (equilibrium bound)"
    md = (out / "validation.md").read_text()
    from groovemorph.validation import all_cases

    table = [ln for ln in md.splitlines() if ln.startswith("| ")][1:]   # minus the header row
    assert len(table) == len(all_cases()), "one row per registered claim, run or not"
    assert (out / "fig4b_kappa_vs_period.png").stat().st_size > 0
    # a second run reuses every cached simulation
    rc2 = main(["validate", "--quick", "--out", str(out), "--json", "--only", "fig2b-thickness"])
    again = json.loads(capsys.readouterr().out)
    assert rc2 == 0 and again["simulations_run"] == 0 and again["simulations_reused"] >= 2
