"""The sweep's tidy table: one row per case, DIR/results.parquet and DIR/results.csv.

Columns, in order: ``case`` (id = folder name), the varied keys (quantities as internal-unit
floats, the unit in the name: ``grooves.0.width_mm``), ``status`` (ok/failed), ``error_type``,
``error``, the summary.json measures (MEASURES, then any other scalar the summary has), 3D
shape measures where they apply (helix_*, cone_*), ``wall_time_s`` and ``case_dir``.
"""
from __future__ import annotations

import os
from pathlib import Path

#: the shape measures of summary.json: empty (NaN) unless the case finished ("ok"): a run that
#: stopped early has no peak or final curvature of its own (reached_time_s says how far it got)
SHAPE = ("peak_curvature_per_mm", "time_of_peak_s", "final_curvature_per_mm",
         "peak_curvature_fit_per_mm", "time_of_peak_fit_s", "min_curvature_per_mm", "time_of_min_s")
#: summary.json scalars, always present as columns (None/NaN where a case has none)
MEASURES = (*SHAPE, "dim", "dofs", "vertices", "elements", "corner_radius_mm", "corner_segments", "steps", "newton_iterations", "chord_iterations",
            "rejected_steps",
            "factorizations", "krylov_iterations", "jacobian_assemblies", "precision_fallbacks",
            "end_time_s", "reached_time_s", "resumed_from_s")
HEAD = ("case",)
STATUS = ("status", "error_type", "error")
TAIL = ("wall_time_s", "case_dir")
TEXT = ("case", *STATUS, "case_dir")


def relative_dir(case_dir, out) -> str:
    """The case folder relative to the sweep folder when inside it, else absolute."""
    case_dir, out = Path(case_dir).resolve(), Path(out).resolve()
    try:
        return case_dir.relative_to(out).as_posix()
    except ValueError:
        return str(case_dir)


def _interrupted_summary(case_dir):
    from ..io.results import summary_if_readable

    s = summary_if_readable(case_dir)
    return s if s is not None and s.get("status") == "interrupted" else None


def case_row(case, result: dict | None, case_dir, out) -> dict:
    """One row: the case's varied columns and its outcome (None = not run yet)."""
    row = {"case": case.case_id, **case.columns}
    if case.design is None:          # invalid combination: never ran
        result = {"status": "failed", "error_type": case.error_type or "DesignError", "error": case.error}
        case_dir = None
    elif result is None:
        result = {"status": "pending", "error_type": None, "error": "not run (the sweep stopped before this case finished)"}
        stopped = _interrupted_summary(case_dir)
        if stopped is not None:      # it ran and was stopped: say how far (a rerun resumes it)
            result["error"] = (f"stopped with the sweep: {stopped.get('error')}; "
                               "a rerun resumes it from its checkpoint")
    row.update({k: result.get(k) for k in STATUS})
    if row["status"] == "ok":
        row["error_type"] = row["error"] = None
    row.update({k: result.get(k) for k in MEASURES})
    if row["status"] != "ok":
        row.update(dict.fromkeys(SHAPE))
    extra = {k: v for k, v in result.items() if k not in row and k not in TAIL}
    row.update(dict(sorted(extra.items())))
    row["wall_time_s"] = result.get("wall_time_s")
    row["case_dir"] = relative_dir(case_dir, out) if case_dir is not None else None
    return row


def build_table(rows: list[dict], varied: list[str]):
    """pandas DataFrame with the documented column order (union of all rows' columns)."""
    import pandas as pd

    fixed = [*HEAD, *varied, *STATUS, *MEASURES]
    extra = []
    for r in rows:
        extra += [k for k in r if k not in fixed and k not in TAIL and k not in extra]
    columns = fixed + extra + list(TAIL)
    df = pd.DataFrame([{c: r.get(c) for c in columns} for r in rows], columns=columns)
    for c in (*MEASURES, "wall_time_s", *extra):
        if c in df and df[c].map(lambda v: v is None or isinstance(v, (int, float))).all():
            df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
    for c in TEXT:
        df[c] = df[c].astype(object).where(df[c].notna(), None)
    return df


def write_table(df, out) -> tuple[Path, Path]:
    """DIR/results.parquet and DIR/results.csv (written to temporary names, then renamed)."""
    out = Path(out)
    paths = out / "results.parquet", out / "results.csv"
    tmp = [p.with_name(p.name + ".tmp") for p in paths]
    # text columns as parquet strings even when all empty (a stable schema across sweeps)
    df.astype({c: "string" for c in TEXT if c in df}).to_parquet(tmp[0], index=False)
    df.to_csv(tmp[1], index=False)
    for t, p in zip(tmp, paths):
        os.replace(t, p)
    return paths


def read_table(out):
    """The sweep table of folder ``out`` (from results.parquet)."""
    import pandas as pd

    return pd.read_parquet(Path(out) / "results.parquet")
