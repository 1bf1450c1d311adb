"""groovemorph demo: the Movie S2 PDMS strip in 2D, swell then deswell, with plot and summary."""
from __future__ import annotations

NAME = "demo"
HELP = "run the built-in example (Movie S2 PDMS strip, 2D, swell then deswell)"


def add_args(p):
    p.add_argument("--out", default="groovemorph-demo", help="results folder (default ./groovemorph-demo)")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--json", action="store_true")


def run(args) -> int:
    from ..design import load
    from ..examples import example_path
    from .run_design import report, run_design

    design = load(example_path("movie_s2_strip"))
    if not args.quiet:
        print(f"groovemorph demo: {design.name}: PDMS strip 25.5 x 5 x 2 mm, grooves 1.5 mm wide, 1.5 mm apart, "
              f"1 mm deep; {' then '.join(f'{s.kind} {s.duration:.0f} s' for s in design.protocol.stages)}")
    # a coarse uniform section (0.5 mm, ~2k dofs) so the demo takes about a minute; `simulate`
    # uses the graded boundary-layer mesh by default
    result = run_design(design, args.out, dim=2, size=0.5, min_size=0.5, quiet=args.quiet)
    return report(result, as_json=args.json)
