"""groovemorph sweep SWEEP.toml --out DIR: run a parameter sweep (local processes or Dask)."""
from __future__ import annotations

NAME = "sweep"
HELP = "run a parameter sweep of a design (local worker processes or a Dask cluster)"
DESCRIPTION = ("Vary keys of a base design (lists, ranges, Latin hypercube), run every case in "
               "DIR/cases/<hash> (finished cases are reused, interrupted ones resumed) and write "
               "DIR/results.parquet, DIR/results.csv and DIR/design_map.png. Format: docs/sweeps.md.")


def add_args(p):
    p.add_argument("sweep", metavar="SWEEP.toml", help="sweep file (base design, [vary], [run])")
    p.add_argument("--out", required=True, help="sweep folder")
    p.add_argument("--workers", type=int, help="local worker processes (default: [run] workers, else the cores; "
                                               "0 = run the cases one after another in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://host:8786 (the sweep folder must be "
                        "shared by all its machines at the same path)")
    p.add_argument("--cases", metavar="DIR", help="case folder cache (default OUT/cases); share one between sweeps")
    p.add_argument("--rerun-failed", action="store_true", help="run failed cases again instead of reusing them")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args) -> int:
    from ..errors import GroovemorphError
    from ..sweep import run_sweep
    from ..sweep.spec import load_sweep
    from ._common import warn_coarse_layers

    if args.workers is not None and args.workers < 0:
        raise GroovemorphError(f"--workers: expected a number >= 0, got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise GroovemorphError("--workers and --scheduler exclude each other (Dask workers are started with `dask worker`)")
    spec = load_sweep(args.sweep)   # read once: the warning below and the run take the same spec
    if spec.run.dim == 2:
        warn_coarse_layers(spec.run.size, spec.run.min_size, "[run] min_size")
    _keep_inputs(args.sweep, args.out)
    try:
        res = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler, quiet=args.quiet,
                        rerun_failed=args.rerun_failed, cases_dir=args.cases)
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"the table so far is in {args.out}/results.csv; the same command resumes the "
                                "sweep (finished cases are reused, stopped ones continue from their checkpoints)") from None
    n = len(res.table)
    print(f"sweep {res.spec.name}: {n} case{'s' if n != 1 else ''} ({len(res.computed)} run now, "
          f"{len(res.reused)} reused): {res.n_ok} ok, {res.n_failed} failed")
    for (etype, error), count in res.failures().most_common():
        print(f"  {count} x {etype}: {error}")
    print("results: " + ", ".join(str(p) for p in res.files.values()))
    return 0 if res.n_failed == 0 else 1


def _keep_inputs(sweep_file, out) -> None:
    """A copy of the sweep file in the sweep folder (sweep.toml; the base design beside it is
    the engine's base.toml): what the folder's table was made from, with its [vary] values."""
    import shutil
    from pathlib import Path

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    target = out / "sweep.toml"
    if not (target.exists() and target.samefile(sweep_file)):
        shutil.copyfile(sweep_file, target)
