"""Parameter sweeps: a base design, the keys to vary (lists, ranges, Latin hypercube), one
results folder per case named by a hash of its design (so reruns and other sweeps reuse it),
run on local worker processes or an existing Dask cluster; one tidy table and a design map.

    from groovemorph.sweep import run_sweep
    res = run_sweep("examples/sweeps/pasta_width_gap.toml", "out/width_gap", workers=2)
    res.table            # pandas DataFrame, also out/width_gap/results.parquet and .csv

Format and columns: docs/sweeps.md.
"""
from .cases import Case, case_id, column_name, expand
from .engine import SweepResult, run_sweep
from .runner import CaseTask, run_case
from .spec import SweepError, SweepSpec, load_sweep, sweep_from_dict
from .table import MEASURES, read_table

__all__ = ["run_sweep", "SweepResult", "load_sweep", "sweep_from_dict", "SweepSpec", "SweepError",
           "expand", "Case", "case_id", "column_name", "CaseTask", "run_case", "read_table", "MEASURES"]
