"""``groovemorph mesh DESIGN.toml --out DIR [--dim 2|3] [--size 0.25mm] [--min-size 0.01mm]``:
mesh a design, write DIR/mesh.vtu (ParaView) and DIR/design.png, print the counts."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

NAME = "mesh"
HELP = "mesh a design (2D section or 3D solid), write mesh.vtu and design.png"
DESCRIPTION = ("Mesh a design: --dim 2 is the plane-strain section of a strip with grooves across it "
               "(beta = 90 deg), graded toward every exposed face; --dim 3 the grooved solid, refined "
               "in and around the grooves (default: 2 when the design has a section, else 3). Writes "
               "DIR/mesh.vtu, DIR/design.png and DIR/mesh.json (the counts, the design, the options, the version, "
               "the source revision and the command line) "
               "and prints element, vertex and DOF counts "
               "(P2 displacement + two P1 fields). Sizes need units, e.g. 0.25mm.")


#: above this many dofs a simulation is out of reach of a small (2-core) machine: warn
LARGE_DOFS = 300_000


def add_args(parser):
    from ._common import DESIGN_HELP

    parser.add_argument("design", metavar="DESIGN.toml", help=DESIGN_HELP)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--dim", type=int, choices=(2, 3), default=None,
                        help="2 = plane-strain section, 3 = solid (default: 2 if possible)")
    parser.add_argument("--size", default=None, metavar="LEN", help="bulk element size, e.g. 0.25mm")
    parser.add_argument("--min-size", default=None, metavar="LEN",
                        help="element height at exposed faces (2D; 3D: adds prism layers), e.g. 0.01mm")
    parser.add_argument("--groove-size", default=None, metavar="LEN", help="3D: element size in and around grooves")
    parser.add_argument("--growth", default="1.35", metavar="RATIO", help="ratio of successive layer heights")
    parser.add_argument("--order", type=int, default=1, help="geometric order of the 3D mesh (curved arcs)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args) -> int:
    from ..errors import DesignError, MeshError
    from ..mesh import dof_count, mesh_2d, mesh_3d, mesh_summary, write_vtu
    from ..units import parse
    from ..viz.design_plot import plot_design
    from ._common import GROOVE_SIZE_2D, design_dim, load_design, mesh_length as _length, warn_coarse_grooves, warn_coarse_layers

    size = _length(args.size, "--size")
    min_size = _length(args.min_size, "--min-size")
    groove_size = _length(args.groove_size, "--groove-size")
    growth = parse(args.growth, "dimensionless", "--growth")
    design = load_design(args.design)
    dim = design_dim(design, args.dim)
    if dim == 2 and groove_size is not None:
        raise MeshError(GROOVE_SIZE_2D)
    if args.order < 1 or (dim == 2 and args.order != 1):
        raise MeshError(f"--order {args.order}: the geometric order of a 3D mesh, 1 or more (2D sections "
                        "are straight-sided: 1)")
    t0 = time.perf_counter()
    if dim == 2:
        mesh = mesh_2d(design, size=size, min_size=min_size, growth=growth)
    else:
        mesh = mesh_3d(design, size=size, groove_size=groove_size, order=args.order,
                       min_size=min_size, growth=growth)
    seconds = time.perf_counter() - t0
    if dim == 3:
        warn_coarse_grooves(design, groove_size, size)
    else:
        warn_coarse_layers(size, min_size)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DesignError(f"--out {out}: cannot create the folder ({exc})") from None
    write_vtu(mesh, out / "mesh.vtu")
    plot_design(design, out / "design.png")
    info = mesh_summary(mesh)
    info.update(design=design.name, dofs_p2p1p1=dof_count(mesh), mesh_seconds=round(seconds, 3),
                files=[str(out / "mesh.vtu"), str(out / "design.png"), str(out / "mesh.json")])
    _record(out / "mesh.json", info, design, dim=dim, size=size, min_size=min_size, groove_size=groove_size,
            growth=growth, order=args.order)
    if info["dofs_p2p1p1"] > LARGE_DOFS:   # on stderr: --json output stays valid
        print(f"warning: {info['dofs_p2p1p1']:,} dofs is far beyond what `groovemorph simulate` handles on a small "
              f"machine (~{LARGE_DOFS:,}); coarsen it with "
              + ("--groove-size or [mesh] groove_size (in 3D the grooves' zone sets most of the mesh; --size the "
                 "bulk away from them)" if dim == 3 else "--size or [mesh] size (and --min-size for the layers)"),
              file=sys.stderr)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    what = "area" if dim == 2 else "volume"
    unit = "mm^2" if dim == 2 else "mm^3"
    print(f"{design.name}: {dim}D mesh in {seconds:.2f} s")
    print(f"  elements {info['elements']}, vertices {info['vertices']}, boundary elements {info['boundary_elements']}")
    print(f"  DOFs (P2 displacement + P1 + P1): {info['dofs_p2p1p1']}")
    print(f"  {what} {info['volume']:.6g} {unit}; boundaries: "
          + ", ".join(f"{k} {v:.6g}" for k, v in info["boundaries"].items()))
    print(f"  wrote {out / 'mesh.vtu'}, {out / 'design.png'} and {out / 'mesh.json'}")
    return 0


def _record(path, info, design, **options) -> None:
    """mesh.json: the printed summary with what made the mesh -- the design, the options (None:
    the mesher's default) and the version -- so the folder says how to make it again."""
    from ..design.io import to_dict
    from ..provenance import made_by

    record = {**info, "design": to_dict(design), "options": options, **made_by()}
    path.write_text(json.dumps(record, indent=2, default=str) + "\n")
