"""The validation report writer, result merging and exit code on synthetic case results
(no simulation): every registered claim gets exactly one row, verdicts map to the exit code."""
import json

import pytest

import groovemorph

from groovemorph.cli import main
from groovemorph.validation import all_cases
from groovemorph.validation.base import Case, CaseResult
from groovemorph.validation.report import render, write_report
from groovemorph.validation.runner import Context, merge_results, run_cases, select


def _cases():
    return [Case("a", "Fig. 1", "claim a | with a pipe", lambda ctx: None, order=2),
            Case("b", "Fig. 2", "claim b", lambda ctx: None, order=1),
            Case("c", "Fig. 3", "claim c", lambda ctx: None, three_d=True, order=3)]


def test_render_one_row_per_claim_in_order(tmp_path):
    results = {"a": {**CaseResult("a", "differs", "ours 0.03 /mm", "mesh too stiff", plots=["a.png"],
                                  runs=[{"label": "run a", "mesh": "2D", "status": "ok", "cpu_s": 3.0}]).to_dict(),
                     "mode": "quick"},
               "b": {**CaseResult("b", "match", "ours ok").to_dict(), "mode": "full"}}
    md = render(_cases(), results)
    table = [ln for ln in md.splitlines() if ln.startswith("| Fig.")]
    assert [ln.split("|")[1].strip() for ln in table] == ["Fig. 2", "Fig. 1", "Fig. 3"], "ordered by Case.order"
    assert "claim a \\| with a pipe" in table[1], "pipes escaped inside cells"
    assert "**match**" in table[0] and "differs" in table[1] and "not run" in table[2]
    assert "ours 0.03 /mm (quick)" in table[1], "the mode a row ran in is shown"
    assert "![a](a.png)" in md and "run a: 2D [ok, 3 s CPU]" in md
    assert f"(groovemorph {groovemorph.__version__})" in md.splitlines()[2], "the version that made it"
    p = write_report(tmp_path, _cases(), results)
    assert p.read_text() == md
    data = json.loads((tmp_path / "validation.json").read_text())
    assert set(data) == {"a", "b", "made_by"} and data["made_by"]["version"] == groovemorph.__version__


def test_registry_ids_unique_and_cover_issue_claims():
    ids = [c.case_id for c in all_cases()]
    assert len(ids) == len(set(ids))
    figs = " ".join(c.figure for c in all_cases())
    for fig in ("Fig. 1A", "Fig. 2A", "Fig. 2B", "S3", "Fig. 2C", "Fig. 3B", "Fig. 3D", "Fig. 4B", "Fig. 4C",
                "Fig. 6", "Applications"):
        assert fig in figs, f"issue 5 lists {fig}"


def test_select_unknown_id_is_an_error():
    from groovemorph.errors import GroovemorphError

    assert [c.case_id for c in select(_cases(), "a, c")] == ["a", "c"]
    with pytest.raises(GroovemorphError, match="unknown case zz"):
        select(_cases(), ["a,zz"])


def test_run_cases_skips_3d_in_quick_and_turns_exceptions_into_failed_rows(tmp_path):
    def boom(ctx):
        raise RuntimeError("kaput")

    cases = [Case("x", "F", "c", boom), Case("y", "F", "c", lambda ctx: CaseResult("y", "match", "fine")),
             Case("z", "F", "c", boom, three_d=True)]
    res = {r.case_id: r for r in run_cases(cases, Context(tmp_path, quick=True))}
    assert res["x"].status == "failed" and "kaput" in res["x"].ours and res["x"].failure
    assert res["y"].match is True and not res["y"].failure
    assert res["z"].status == "skipped" and res["z"].match is None


def test_differs_is_not_a_failure_but_reversed_is():
    assert not CaseResult("i", "differs", "").failure and CaseResult("i", "differs", "").match is False
    assert CaseResult("i", "reversed", "").failure and CaseResult("i", "failed", "").failure
    with pytest.raises(ValueError):
        CaseResult("i", "fine", "")


def test_merge_keeps_full_rows_when_quick_skips_them(tmp_path):
    f = tmp_path / "cases.json"
    merge_results(f, [CaseResult("c", "match", "3D ran")], "full")
    stored = merge_results(f, [CaseResult("c", "skipped", "not run"), CaseResult("a", "match", "2D")], "quick")
    assert stored["c"]["status"] == "match" and stored["c"]["mode"] == "full"
    assert stored["a"]["mode"] == "quick"


def test_cli_list_and_bad_only(capsys, tmp_path):
    assert main(["validate", "--list"]) == 0
    assert "fig4b-period" in capsys.readouterr().out
    assert main(["validate", "--quick", "--out", str(tmp_path), "--only", "nope"]) == 2
    assert "unknown case nope" in capsys.readouterr().err


def test_report_only_rewrites_from_stored_rows(tmp_path, capsys):
    from groovemorph.validation.runner import merge_results

    assert main(["validate", "--report-only", "--out", str(tmp_path)]) == 2, "nothing stored yet"
    capsys.readouterr()
    merge_results(tmp_path / "cache" / "cases.json", [CaseResult("fig4b-period", "differs", "A = 0.1, R^2 = 0.9")],
                  "full")
    assert main(["validate", "--report-only", "--out", str(tmp_path)]) == 0
    md = (tmp_path / "validation.md").read_text()
    assert "A = 0.1, R^2 = 0.9 (full)" in md
    assert md.count("not run yet") == len(all_cases()) - 1, "the other registered claims are listed as not run"
