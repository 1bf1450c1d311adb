"""groovemorph validate [--quick] [--out DIR] [--only ID,...] [--json]: the paper's claims vs ours."""
from __future__ import annotations

NAME = "validate"
HELP = "run the paper's validation cases and write DIR/validation.md (exit 1 only for failed runs or reversed trends)"
DESCRIPTION = (
    "Run the cases of Tao et al. 2021 (Figs. 1-4, 6 and the pasta cooking time) and write DIR/validation.md "
    "(one row per claim: figure, the paper's claim, our result, verdict and why) with PNGs. Every simulation "
    "is cached in DIR/cache, so a rerun only computes what is missing or stale (the solver code changed). --quick runs coarse 2D meshes, two "
    "values per sweep and skips the 3D cases (what CI runs). Exit code: 0 when nothing failed -- a claim that "
    "differs for a stated reason is reported, not a failure; 1 when a run failed or a trend the paper states "
    "goes the other way (REVERSED); 2 for bad options.")


def add_args(p):
    from ._common import add_threads_option

    p.add_argument("--quick", action="store_true", help="reduced sizes: coarse 2D meshes, 2 values per sweep, no 3D")
    p.add_argument("--out", default="validation_out", help="output folder (default ./validation_out)")
    p.add_argument("--only", metavar="ID[,ID]", action="append",
                   help="run only these cases (repeatable); the report keeps earlier rows of the others")
    p.add_argument("--list", action="store_true", help="list the case ids and exit")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite DIR/validation.md from the stored rows (DIR/cache/cases.json), run nothing")
    p.add_argument("--keep-raw", action="store_true", help="keep the raw results folders in DIR/cache/raw")
    p.add_argument("--json", action="store_true", help="print the rows of this run as JSON")
    add_threads_option(p, None, "per simulation; results agree to round-off "
                                         "whatever the count, so cached runs are reused")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def run(args) -> int:
    import sys

    from ..validation import all_cases, run_validation

    if args.list:
        for c in all_cases():
            print(f"{c.case_id:20s} {c.figure:18s} {'3D' if c.three_d else '2D'}  {c.claim[:70]}")
        return 0
    if args.report_only:
        from ..errors import GroovemorphError
        from ..validation import rewrite_report

        try:
            print(f"report: {rewrite_report(args.out)}")
        except (ValueError, KeyError) as exc:   # JSONDecodeError is a ValueError
            raise GroovemorphError(f"--report-only: the stored rows in {args.out} are not readable "
                                   f"({type(exc).__name__}: {exc}); run validate without --report-only") from None
        return 0
    log = None if (args.quiet or args.json) else (lambda msg: print(msg, file=sys.stderr, flush=True))
    results, stored, md, ctx = run_validation(args.out, quick=args.quick, only=args.only, keep_raw=args.keep_raw,
                                              log=log, threads=args.threads)
    if args.json:
        from ._common import print_json
        from ..analysis.report import json_safe

        print_json(json_safe({"report": str(md), "cases": [r.to_dict() for r in results],
                              "simulations_run": ctx.computed, "simulations_reused": ctx.reused,
                              "simulation_cpu_s": ctx.cpu_s}))
    else:
        for r in results:
            print(f"{r.case_id:20s} {r.status:9s} {r.ours}")
        print(f"report: {md} ({ctx.computed} simulations run, {ctx.reused} reused, {ctx.cpu_s:.0f} s CPU)")
    return 1 if any(r.failure for r in results) else 0
