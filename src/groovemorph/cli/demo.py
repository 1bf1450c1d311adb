"""groovemorph demo: the Movie S2 PDMS strip in 2D, swell then deswell, with plot and summary."""
from __future__ import annotations

NAME = "demo"
HELP = "run the built-in example (Movie S2 PDMS strip, 2D, swell then deswell)"
DEMO_SIZE, DEMO_MIN_SIZE = 0.5, 1 / 64  # mm
#: groove-bottom corner radius of the demo [mm]: with 0.1 mm (the simulate default) the coarse
#: demo mesh stalls at 575 s on a near-singular Jacobian; with 0.2 mm it runs through
DEMO_CORNER_RADIUS = 0.2


def add_args(p):
    p.add_argument("--out", default="groovemorph-demo", help="results folder (default ./groovemorph-demo)")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--json", action="store_true")


def run(args) -> int:
    import dataclasses

    from ..design.model import Symmetry
    from ..design import load
    from ..examples import example_path
    from .run_design import report, run_design

    design = load(example_path("movie_s2_strip"))
    if not args.quiet:
        print(f"groovemorph demo: {design.name}: PDMS strip 25.5 x 5 x 2 mm, grooves 1.5 mm wide, 1.5 mm apart, "
              f"1 mm deep; {' then '.join(f'{s.kind} {s.duration:.0f} s' for s in design.protocol.stages)}")
    # half model (the strip is symmetric about x = L/2) on a coarse graded section: bulk 0.5 mm,
    # first layer 1/64 mm (the dried skin of the deswell stage needs it), groove corners rounded
    # with 0.2 mm; with rounded corners this mesh is within ~1 % of the refined solution
    # (docs/convergence.md)
    design = dataclasses.replace(design, symmetry=Symmetry(x=True),
                                 mesh=dataclasses.replace(design.mesh, corner_radius=DEMO_CORNER_RADIUS))
    result = run_design(design, args.out, dim=2, size=DEMO_SIZE, min_size=DEMO_MIN_SIZE, quiet=args.quiet)
    return report(result, as_json=args.json)
