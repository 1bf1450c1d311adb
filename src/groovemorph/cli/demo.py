"""groovemorph demo: the Movie S2 PDMS strip in 2D, swell then deswell, with plot and summary.

The demo trades some accuracy for speed, every choice measured on this strip (docs/convergence.md,
"The demo"): a half model on a coarse graded section, groove corners rounded with 0.2 mm, 5 min
in solvent then 5 min in air (the paper's Movie S2 runs longer; the bending peaks at ~2 min and
the reversal ~2 min after the switch, so both fit), time-step tolerances 6x the defaults and
a Newton tolerance of 1e-5. On the 2-core reference machine it takes 57 s with both cores
(assembly on 2 threads, UMFPACK) and 39 s with MKL Pardiso (installed with groovemorph on x86_64);
82 s with UMFPACK on one core. Its
swelling peak lies within 1 % of the default settings' run of the same 0.2 mm-corner strip;
`groovemorph simulate` is the tool for numbers.
"""
from __future__ import annotations

NAME = "demo"
HELP = "run the built-in example (Movie S2 PDMS strip, 2D, swell then deswell)"
DEMO_SIZE, DEMO_MIN_SIZE = 0.5, 1 / 64  # mm: bulk, first layer (the dried skin needs <= 1/64)
#: groove-bottom corner radius of the demo [mm]: with 0.1 mm (the simulate default) the coarse
#: demo mesh stalled at 575 s before 0.8.2 and since runs through with 41 rejected steps
#: (docs/status.md); with 0.2 mm it rejects few
DEMO_CORNER_RADIUS = 0.2
DEMO_STAGES = (("swell", 300.0), ("deswell", 300.0))  # s
#: time scheme, time-step and Newton tolerances: backward Euler at 6x its default tolerances
#: (u 2e-3 x thickness, J^s 1e-2) and Newton 1e-5, a quick look. BDF2 at these loose
#: tolerances takes larger steps into the fast events near the end of the swell and the
#: switch and is rejected in cascades (827 Newton iterations against Euler's 370; at BDF2's
#: own defaults 401, with a peak 1.1 % and a reversal 5.5 % from Euler's here: measured,
#: docs/model.md, "Time stepping")
DEMO_SCHEME, DEMO_U_TOL, DEMO_JS_TOL, DEMO_NEWTON_TOL = "euler", 2.4e-2, 6e-2, 1e-5


def add_args(p):
    from ._common import add_run_options

    p.add_argument("--out", default="groovemorph-demo", help="results folder (default ./groovemorph-demo)")
    add_run_options(p, default_threads=None)
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--json", action="store_true")


def demo_design():
    """The Movie S2 example as the demo runs it: half model, 0.2 mm corners, 5 + 5 min."""
    import dataclasses

    from ..design import load
    from ..design.model import Protocol, Stage, Symmetry
    from ..examples import example_path

    design = load(example_path("movie_s2_strip"))
    return dataclasses.replace(design, symmetry=Symmetry(x=True),
                               mesh=dataclasses.replace(design.mesh, corner_radius=DEMO_CORNER_RADIUS),
                               protocol=Protocol(tuple(Stage(k, t) for k, t in DEMO_STAGES),
                                                 design.protocol.switch_width))


def demo_stepping():
    from ..solve.newton import NewtonSettings
    from ..solve.stepping import StepSettings

    return StepSettings(scheme=DEMO_SCHEME, u_tol=DEMO_U_TOL, js_tol=DEMO_JS_TOL,
                        newton=NewtonSettings(tol=DEMO_NEWTON_TOL, rtol=DEMO_NEWTON_TOL))


def run(args) -> int:
    from ._common import run_options
    from .run_design import report, run_design

    design = demo_design()
    if not args.quiet:
        print(f"groovemorph demo: {design.name}: PDMS strip 25.5 x 5 x 2 mm, grooves 1.5 mm wide, 1.5 mm apart, "
              f"1 mm deep; {' then '.join(f'{s.kind} {s.duration:.0f} s' for s in design.protocol.stages)} "
              f"(2D half model, coarse mesh, groove corners rounded by {DEMO_CORNER_RADIUS:g} mm -- movie_s2_strip's are "
              f"0.1 mm and it peaks ~23 % higher --, {args.threads} thread(s): about 15-30 s on a 2-core machine)")
    result = run_design(design, args.out, dim=2, size=DEMO_SIZE, min_size=DEMO_MIN_SIZE, quiet=args.quiet,
                        stepping=demo_stepping(), **run_options(args))
    return report(result, as_json=args.json)
