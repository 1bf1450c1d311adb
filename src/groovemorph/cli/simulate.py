"""groovemorph simulate DESIGN.toml --out DIR: the transient gel simulation of a design."""
from __future__ import annotations

NAME = "simulate"
HELP = "simulate swelling/deswelling of a design; writes a results folder"


def add_args(p):
    from ._common import DESIGN_HELP, add_run_options, mesh_quantity, quantity

    p.add_argument("design", metavar="DESIGN.toml", help=DESIGN_HELP)
    p.add_argument("--out", required=True, help="results folder")
    p.add_argument("--dim", type=int, choices=(2, 3), default=None,
                   help="2 = plane-strain section, 3 = solid (default: 2 where the design has a section, a "
                        "rectangle with grooves across it, else 3; as `groovemorph mesh`)")
    p.add_argument("--size", type=mesh_quantity("--size"), help="bulk element size, e.g. 0.25mm")
    p.add_argument("--min-size", type=mesh_quantity("--min-size"), help="element size at exposed faces (2D)")
    p.add_argument("--groove-size", type=mesh_quantity("--groove-size"),
                   help="3D: element size in and around the grooves, e.g. 0.25mm (sets the design's [mesh] "
                        "groove_size, which the results folder's design.toml records; in 3D it sets most of the mesh)")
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
    p.add_argument("--settings-from", metavar="RESULTS_DIR",
                   help="run with the solver settings of an earlier run (its summary.json, or the checkpoint a hard "
                        "stop left: mesh sizes, "
                        "dimension, time scheme and tolerances, discretization) instead of the options above, "
                        "to reproduce it, e.g. the demo's: simulate DIR/design.toml --settings-from DIR; "
                        "--threads, --end and --resume still apply")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(_replaced={k: p.get_default(k) for k in _REPLACED})
    p.add_argument("--json", action="store_true", help="print summary.json")


def run(args) -> int:
    from ..solve.stepping import StepSettings
    from ._common import design_dim, load_design, run_options
    from .run_design import report, run_design

    from pathlib import Path

    from ..errors import GroovemorphError

    given = Path(args.design)
    if not args.resume and given.is_file() and given.resolve() == (Path(args.out) / "design.toml").resolve():
        # the run writes its normalized (and --end shortened) design there: the file given would be lost
        raise GroovemorphError(f"--out {args.out}: the design given is that folder's design.toml, which the run "
                               "writes over; run into another folder (or copy the file first)")
    design = load_design(args.design)
    settings = _settings_from(args) if args.settings_from else None
    dim = design_dim(design, args.dim)
    if args.dim is None and dim == 3 and settings is None:
        import sys

        print(f"{design.name}: no 2D section (a rectangle with grooves across it): simulating the 3D solid "
              "(--dim 3)", file=sys.stderr)
    if args.groove_size is not None:
        design = _with_groove_size(design, args.groove_size, settings.dim if settings else dim)
    result = run_design(design, args.out, dim=dim, size=args.size, min_size=args.min_size,
                        end=args.end, resume=args.resume, quiet=args.quiet,
                        stepping=StepSettings(scheme=args.time_scheme), width=args.width.replace("-", "_"),
                        settings=settings, **run_options(args))
    return report(result, as_json=args.json, design=design)


def _with_groove_size(design, size: float, dim: int):
    """The design with its [mesh] groove_size set to ``size`` [mm] (--groove-size, 3D only)."""
    import dataclasses

    from ..errors import MeshError
    from ._common import GROOVE_SIZE_2D

    if dim != 3:
        raise MeshError(GROOVE_SIZE_2D)
    return dataclasses.replace(design, mesh=dataclasses.replace(design.mesh, groove_size=size))


#: the options --settings-from replaces (given beside it: an error; their defaults come from the parser)
_REPLACED = ("dim", "size", "min_size", "time_scheme", "width", "linear_solver", "reuse_factorization", "precision",
             "assembly")


def _settings_from(args):
    """SolverSettings of the results folder (or summary.json) named by --settings-from."""
    import json
    from pathlib import Path

    from ..errors import GroovemorphError
    from ..solve.settings import settings_from_dict

    given = [f"--{k.replace('_', '-')}" for k, v in args._replaced.items() if getattr(args, k) != v]
    if given:
        raise GroovemorphError(f"--settings-from sets the solver settings: do not also give {', '.join(given)}")
    path = Path(args.settings_from)
    if path.is_dir() and not (path / "summary.json").exists() and (path / "checkpoint.npz").exists():
        return _settings_from_checkpoint(path)
    path = path / "summary.json" if path.is_dir() else path
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise GroovemorphError(f"--settings-from: {path} not found (a results folder with summary.json)") from None
    except (OSError, ValueError) as exc:
        raise GroovemorphError(f"--settings-from: {path} is not a readable summary.json ({exc})") from None
    if not isinstance(summary, dict) or "solver" not in summary:
        raise GroovemorphError(f"--settings-from: {path} has no 'solver' settings")
    return settings_from_dict(summary["solver"], where=f"{path}: solver")


def _settings_from_checkpoint(folder):
    """The solver settings a killed run's checkpoint records (a hard stop leaves no summary.json):
    those that change results; the round-off-only ones (threads, linear solver) at their defaults."""
    from ..errors import GroovemorphError
    from ..io import checkpoint
    from ..solve.settings import settings_from_dict

    identity = checkpoint.load(folder)[4]
    if not isinstance(identity, dict) or not isinstance(identity.get("settings"), dict):
        raise GroovemorphError(f"--settings-from: {folder} has no summary.json, and its checkpoint (written "
                               "before 0.6.3) records no settings")
    return settings_from_dict(identity["settings"], where=f"{folder}/{checkpoint.FILE}: settings")
