"""run_sweep: expand the cases, skip the finished ones, run the rest, write table and map."""
from __future__ import annotations

import contextlib

import json
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__
from .backends import default_workers, run_dask, run_local
from .cases import Case, column_name, expand
from .runner import SUMMARY, CaseTask, finished, outcome, run_case
from .spec import SweepSpec, load_sweep
from .table import build_table, case_row, write_table


@dataclass
class SweepResult:
    """What a sweep produced: the table (pandas DataFrame, also in DIR/results.*), the cases,
    which case ids ran now (``computed``) and which were found finished (``reused``)."""

    spec: SweepSpec
    out: Path
    table: object
    cases: list
    computed: list = field(default_factory=list)
    reused: list = field(default_factory=list)
    files: dict = field(default_factory=dict)

    @property
    def n_ok(self) -> int:
        return int((self.table["status"] == "ok").sum())

    @property
    def n_failed(self) -> int:
        return int((self.table["status"] != "ok").sum())

    def failures(self) -> Counter:
        """{(error_type, error): number of cases}."""
        bad = self.table[self.table["status"] != "ok"]
        return Counter(zip(bad["error_type"], bad["error"]))


def run_sweep(spec, out, workers: int | None = None, scheduler=None, quiet: bool = False,
              rerun_failed: bool = False, cases_dir=None, runner=run_case) -> SweepResult:
    """Run a sweep (a SweepSpec or the path of a SWEEP.toml) into folder ``out``.

    Each case runs in ``cases_dir`` (default out/cases)/<case id>; cases with a summary.json
    (status ok, or failed unless ``rerun_failed``) are not run again. ``workers``: local
    processes (default [run] workers, else the cores; 0 = in this process, one after the
    other). ``scheduler``: a Dask scheduler address or ``distributed.Client`` instead of the
    local pool. ``runner`` is the worker function (tests replace it)."""
    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    cases_dir = Path(cases_dir).resolve() if cases_dir is not None else out / "cases"
    cases = expand(spec)
    settings = spec.run.solver_settings()
    results, tasks, reused = {}, [], []
    for case in _unique_valid(cases):
        d = cases_dir / case.case_id
        summary = finished(d, rerun_failed)
        if summary is not None:
            results[case.case_id] = outcome(summary, d)
            reused.append(case.case_id)
            continue
        if rerun_failed and (d / SUMMARY).exists():
            (d / SUMMARY).unlink()
        tasks.append(CaseTask(case.case_id, str(d), case.design, settings))
    _write_sweep_info(spec, out, cases_dir, cases)
    computed = []
    bar = _progress(spec.name, len(tasks) + len(reused), len(reused), quiet)

    def on_result(task, result):
        results[task.case_id] = outcome(result)
        computed.append(task.case_id)
        if bar is not None:
            bar.update(1)
            failed = sum(r.get("status") != "ok" for r in results.values())
            if failed:
                bar.set_postfix_str(f"{failed} failed")

    try:
        if tasks and scheduler is not None:
            run_dask(tasks, scheduler, on_result, runner)
        elif tasks:
            n = workers if workers is not None else spec.run.workers
            n = default_workers() if n is None else n
            run_local(tasks, min(n, len(tasks)), on_result, runner)
    finally:
        if bar is not None:
            bar.close()
        # written even when interrupted: cases not run yet have status "pending"; a second
        # Ctrl-C must not stop the table half-written (4 of 6 doubly interrupted sweeps had none)
        with _deferred_interrupts():
            result = _finish(spec, out, cases_dir, cases, results)
    result.computed, result.reused = computed, reused
    return result


@contextlib.contextmanager
def _deferred_interrupts():
    """SIGINT and SIGTERM held off while the block runs (main thread only): one that arrives
    meanwhile is raised as KeyboardInterrupt after it, unless one is on its way already."""
    import signal
    import sys
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    seen = []
    old = {s: signal.signal(s, lambda signum, frame: seen.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)   # None: set outside Python
    if seen and sys.exc_info()[0] is None:
        raise KeyboardInterrupt


def _unique_valid(cases: list[Case]):
    seen = set()
    for c in cases:
        if c.design is not None and c.case_id not in seen:
            seen.add(c.case_id)
            yield c


def _progress(name, total, done, quiet):
    if quiet:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="case", desc=f"sweep {name}", dynamic_ncols=True)


def _write_sweep_info(spec, out, cases_dir, cases) -> None:
    info = {"name": spec.name, "base": spec.base_source, "keys": spec.keys,
            "columns": [column_name(k, spec.kind(k)) for k in spec.keys], "cases": len(cases),
            "sample": None if spec.sample is None else {"n": spec.sample.n, "seed": spec.sample.seed},
            "run": {k: getattr(spec.run, k) for k in ("dim", "size", "min_size", "end", "frames")},
            "cases_dir": str(cases_dir), "version": __version__}
    (out / "sweep.json").write_text(json.dumps(info, indent=2) + "\n")
    # the base design as it was read (a file named by the sweep may change or go later)
    from ..design.io import dumps, from_dict

    (out / "base.toml").write_text(dumps(from_dict(spec.base)))


def _finish(spec, out, cases_dir, cases, results) -> SweepResult:
    from .plot import plot_design_map

    rows = [case_row(c, results.get(c.case_id), cases_dir / c.case_id, out) for c in cases]
    table = build_table(rows, [column_name(k, spec.kind(k)) for k in spec.keys])
    parquet, csv = write_table(table, out)
    files = {"parquet": parquet, "csv": csv}
    png = plot_design_map(spec, table, out / "design_map.png")
    if png is not None:
        files["design_map"] = png
    return SweepResult(spec, out, table, cases, files=files)
