"""``groovemorph mould DESIGN.toml --out mould.stl``: a stamp (dough) or casting (PDMS) mould.

    groovemorph mould design.toml --out stamp.stl [--kind stamp] [--side top|bottom]
                      [--plate-thickness 3mm] [--margin 2mm] [--stopper-width 3mm] [--corner-radius 0.1mm]
    groovemorph mould design.toml --out cast.3mf --kind cast [--wall 3mm] [--floor 3mm] [--corner-radius 0.1mm]

The file is ready to print (plate on z = 0, ridges up; top-face layouts mirrored so the
pressed or turned-over sheet carries the design's grooves; see groovemorph.fabricate.mould).
"""
from __future__ import annotations

import json
import os

from ..errors import GroovemorphError

NAME = "mould"
ALIASES = ("mold",)
HELP = "stamp or casting mould for a design, as a watertight STL/3MF"


def add_args(parser):
    from ._common import DESIGN_HELP

    parser.add_argument("design", metavar="DESIGN.toml", help=DESIGN_HELP)
    parser.add_argument("--out", required=True, help="output file, .stl or .3mf")
    parser.add_argument("--kind", choices=("stamp", "cast"), default="stamp",
                        help="stamp (default): plate with ridges and depth stoppers, pressed into dough; cast: open box with ridges to cast PDMS in")
    parser.add_argument("--side", choices=("top", "bottom"), help="stamp: which grooved face (double-sided designs)")
    # defaults are filled in run(): an option of the other kind is an error, not ignored
    parser.add_argument("--plate-thickness", help="stamp plate thickness (default 3 mm)")
    parser.add_argument("--margin", help="stamp: clearance outline to stoppers (default 2 mm)")
    parser.add_argument("--stopper-width", help="stamp: stopper bar width (default 3 mm)")
    parser.add_argument("--wall", help="cast: wall thickness (default 3 mm)")
    parser.add_argument("--floor", help="cast: floor thickness (default: the wall thickness)")
    parser.add_argument("--corner-radius", help="radius of the ridges' tip corners, the grooves' bottom corners "
                        "(default: as the design is simulated -- a 2D section's mesh.corner_radius, 0.1 mm unless "
                        "set; 0 for designs meshed in 3D --; '0 mm': sharp)")
    parser.add_argument("--json", action="store_true", help="print JSON")


#: options of each kind: flag -> (attribute, default)
_STAMP = {"--plate-thickness": ("plate_thickness", "3 mm"), "--margin": ("margin", "2 mm"),
          "--stopper-width": ("stopper_width", "3 mm")}
_CAST = {"--wall": ("wall", "3 mm"), "--floor": ("floor", None)}


def _sizes(args, own: dict, other: dict, other_kind: str) -> dict:
    """Lengths of this kind's options (positive; --margin may be 0); the other kind's are refused."""
    from ._common import nonnegative_length, parse_positive

    given = [flag for flag, (attr, _) in other.items() if getattr(args, attr) is not None]
    if given:
        raise GroovemorphError(f"{', '.join(given)}: for --kind {other_kind} moulds only")
    opts = {}
    for flag, (attr, default) in own.items():
        text = getattr(args, attr)
        text = default if text is None else text   # an empty value is refused by the parse, not the default
        if text is None:
            opts[attr] = None
        elif attr == "margin":
            opts[attr] = nonnegative_length(text, flag)
        else:
            opts[attr] = parse_positive(text, "length", flag)
    return opts


def run(args) -> int:
    from ..fabricate.mould import cast_mould, cast_volume, save_mould, stamp_mould, stamp_volume
    from ._common import load_design, nonnegative_length

    design = load_design(args.design)
    radius = nonnegative_length(args.corner_radius, "--corner-radius", "0 mm = sharp")
    if args.kind == "stamp":
        opts = {**_sizes(args, _STAMP, _CAST, "cast"), "side": args.side, "corner_radius": radius}
        mesh, volume = stamp_mould(design, **opts), stamp_volume(design, **opts)
    else:
        if args.side:
            raise GroovemorphError("--side applies to stamps; a casting mould moulds the only grooved face")
        opts = {**_sizes(args, _CAST, _STAMP, "stamp"), "corner_radius": radius}
        mesh, volume = cast_mould(design, **opts), cast_volume(design, **opts)
    save_mould(mesh, args.out)
    info = {"file": os.path.abspath(args.out), "kind": args.kind, "side": mesh.metadata["side"],
            "mirrored_y": mesh.metadata["mirrored_y"], "corner_radius_mm": mesh.metadata["corner_radius"],
            "volume_mm3": float(mesh.volume),
            "analytic_volume_mm3": volume, "extents_mm": [float(v) for v in mesh.extents],
            "watertight": bool(mesh.is_watertight), "triangles": int(len(mesh.faces))}
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    ex = info["extents_mm"]
    print(f"{args.kind} mould for {mesh.metadata['side']}-face grooves -> {args.out}")
    print(f"  size {ex[0]:.4g} x {ex[1]:.4g} x {ex[2]:.4g} mm, volume {mesh.volume:.6g} mm^3 "
          f"(analytic {volume:.6g}), {len(mesh.faces)} triangles, watertight: {mesh.is_watertight}")
    r = info["corner_radius_mm"]
    print(f"  ridge tip corners (the grooves' bottom corners) rounded by {r:g} mm, as simulated" if r > 0 and
          args.corner_radius is None else f"  ridge tip corners {'sharp' if r == 0 else f'rounded by {r:g} mm'}")
    if info["mirrored_y"]:
        print("  layout mirrored in y: " + ("press it face down" if args.kind == "stamp"
                                            else "turn the cast sheet over") + " to get the design's grooves")
    return 0
