"""Validation suite (issue 5): run the paper's cases and report ours next to its claims.

* :mod:`.base` -- Case / CaseResult and the verdicts (match, differs, reversed, failed, skipped);
* :mod:`.trends` -- pure checks (trend direction, Eq. 2 fit, peaks, agreement);
* :mod:`.runner` -- the cached runs (2D strips, disks, 3D) and running a list of cases;
* :mod:`.cases_strips`, :mod:`.cases_disk_period`, :mod:`.cases_3d` -- one module per claim family;
* :mod:`.report` -- DIR/validation.md; :mod:`.plots` -- the PNGs.

``run_validation(out, quick, only)`` is what ``groovemorph validate`` calls.
"""
from __future__ import annotations

from .base import Case, CaseResult


def all_cases() -> list[Case]:
    from . import cases_3d, cases_disk_period, cases_fig5, cases_fig6, cases_strips

    return sorted(cases_strips.CASES + cases_disk_period.CASES + cases_3d.CASES + cases_fig5.CASES + cases_fig6.CASES,
                  key=lambda c: c.order)


def run_validation(out, quick: bool = False, only=None, keep_raw: bool = False, log=None, threads: int = 1):
    """Run the (selected) cases into ``out``, update OUT/cache/cases.json and write the report.
    ``threads``: assembly threads per simulation (not part of the cache key). Returns (results of this run [CaseResult], all stored rows {id: dict}, report path, Context)."""
    from pathlib import Path

    from .report import write_report
    from .runner import Context, merge_results, run_cases, select

    cases = all_cases()
    chosen = select(cases, only, quick)
    ctx = Context(out, quick, keep_raw=keep_raw, log=log, threads=threads)
    results = run_cases(chosen, ctx)
    stored = merge_results(Path(out) / "cache" / "cases.json", results, "quick" if quick else "full")
    md = write_report(out, cases, stored, header_note=_NOTE)
    return results, stored, md, ctx


_NOTE = ("Each row names the mode it last ran in (quick: coarse 2D meshes, two values per sweep, no 3D; "
         "full: the solver's default 2D mesh, coarse 3D). Simulations are cached in `cache/runs/` (compact "
         "JSON, one file per run, keyed also by a fingerprint of the solver code without its comments and docstrings, shown as `code` per run): "
         "rerunning `groovemorph validate --out DIR` recomputes only what is missing or stale; "
         "`--report-only` rewrites this file from the stored rows.")


def rewrite_report(out):
    """Re-render OUT/validation.md from OUT/cache/cases.json without running anything."""
    import json
    from pathlib import Path

    from ..errors import GroovemorphError
    from .report import write_report

    f = Path(out) / "cache" / "cases.json"
    if not f.exists():
        raise GroovemorphError(f"{f}: no stored rows; run `groovemorph validate --out {out}` first")
    return write_report(out, all_cases(), json.loads(f.read_text()), header_note=_NOTE)


__all__ = ["Case", "CaseResult", "all_cases", "rewrite_report", "run_validation"]
