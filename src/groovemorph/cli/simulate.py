"""groovemorph simulate DESIGN.toml --out DIR: the transient gel simulation of a design."""
from __future__ import annotations

NAME = "simulate"
HELP = "simulate swelling/deswelling of a design; writes a results folder"


def add_args(p):
    from ._common import DESIGN_HELP, add_run_options, quantity

    p.add_argument("design", metavar="DESIGN.toml", help=DESIGN_HELP)
    p.add_argument("--out", required=True, help="results folder")
    p.add_argument("--dim", type=int, choices=(2, 3), default=2, help="2 = plane-strain section (default), 3 = solid")
    p.add_argument("--size", type=quantity("length", "--size", positive=True), help="bulk element size, e.g. 0.25mm")
    p.add_argument("--min-size", type=quantity("length", "--min-size", positive=True), help="element size at exposed faces (2D)")
    p.add_argument("--end", type=quantity("time", "--end", positive=True), help="stop at this time (shortens the protocol)")
    p.add_argument("--resume", action="store_true", help="continue from the folder's last checkpoint")
    # (the package default, StepSettings.scheme, spelled out: the parser does not import the solver)
    p.add_argument("--time-scheme", choices=("auto", "bdf2", "euler"), default="auto",
                   help="time integration of the fluid balance: bdf2 (second order, variable steps), euler "
                        "(backward Euler) or auto (default: bdf2 in 3D, where it takes half the steps, euler in "
                        "2D, where it is 2-26 %% cheaper; docs/model.md)")
    p.add_argument("--width", choices=("plane-strain", "free"), default="plane-strain",
                   help="what a 2D section assumes across the width: plane strain (default: held, F33 = 1) or "
                        "free (generalized plane strain: it swells and bends across the width like a free strip; "
                        "docs/model.md)")
    add_run_options(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print summary.json")


def run(args) -> int:
    from ..solve.stepping import StepSettings
    from ._common import load_design, run_options
    from .run_design import report, run_design

    design = load_design(args.design)
    result = run_design(design, args.out, dim=args.dim, size=args.size, min_size=args.min_size,
                        end=args.end, resume=args.resume, quiet=args.quiet,
                        stepping=StepSettings(scheme=args.time_scheme), width=args.width.replace("-", "_"),
                        **run_options(args))
    return report(result, as_json=args.json)
