"""``groovemorph model helix|cone``: the paper's geometric models (Results Eqs. 1-6).

    groovemorph model helix --length 80mm --angle 30deg --curvature "0.078 1/mm" [--helix-angle 40deg] [--json]
    groovemorph model cone --angle-period 10deg --inner-radius 10mm --outer-radius 30mm --A 0.05 [--json]
    groovemorph model cone --height 5mm --inner-radius 10mm --outer-radius 30mm --A 0.05   (inverse)
    groovemorph model cone --a-table A_tables.json --material pasta --width 1mm --depth 1mm \
        --thickness 2mm --time "8 min" --cone-angle 20deg --inner-radius 12mm --outer-radius 36mm
        (A(t) read from a store written by `groovemorph design cone|law --a-table`)

Every quantity needs its unit (A is dimensionless).
"""
from __future__ import annotations

import json
import math

from ..models import angle_period_for, predict_cone, predict_helix
from ..units import parse

NAME = "model"
HELP = "geometric models: helix (Eq. 1) and conical frustum (Eqs. 2-6)"


def add_args(parser):
    sub = parser.add_subparsers(dest="model", metavar="MODEL", required=True)

    h = sub.add_parser("helix", help="helix from a strip with inclined parallel grooves (Eq. 1)")
    h.add_argument("--length", required=True, help="strip length L, e.g. 80mm")
    h.add_argument("--groove-angle", "--angle", dest="angle", required=True,
                   help="groove angle beta to the strip axis, e.g. 30deg (--angle: the same, its name before 0.8.6)")
    h.add_argument("--curvature", required=True,
                   help="bending curvature kappa_b of the same grooves at beta = 90 deg, e.g. '0.078 1/mm' "
                        "(negative, as analyze reports reversed bending: the mirror-image helix)")
    h.add_argument("--helix-angle", help="simulated helix angle gamma (default: ideal pi/2 - beta)")
    h.add_argument("--json", action="store_true", help="print JSON")
    h.set_defaults(_model=_run_helix)

    c = sub.add_parser("cone", help="conical frustum from an annulus sector with radial grooves (Eqs. 2-6)")
    source = c.add_mutually_exclusive_group(required=True)
    source.add_argument("--A", dest="A", help="A(t) of Eq. 2 (dimensionless), e.g. 0.05")
    source.add_argument("--a-table", metavar="JSON", help="read A(t) from this A-table store (with --material, "
                        "--width, --depth, --thickness and --time)")
    c.add_argument("--material", help="with --a-table: the material the table is for (e.g. pasta)")
    c.add_argument("--width", help="groove width w, e.g. 1mm: picks the table with --a-table, and is checked "
                                   "to fit at the inner radius (s1 dtheta > w)")
    c.add_argument("--depth", help="with --a-table: groove depth d, e.g. 1mm")
    c.add_argument("--thickness", help="with --a-table: sheet thickness h, e.g. 2mm")
    c.add_argument("--wall-tilt", default="0 deg", help="with --a-table: groove wall tilt (default 0 deg)")
    c.add_argument("--time", help="with --a-table: time, e.g. '8 min', or 'peak' (largest A; default)")
    target = c.add_mutually_exclusive_group(required=True)
    target.add_argument("--angle-period", help="angle period dtheta of the radial grooves, e.g. 10deg")
    target.add_argument("--cone-angle", "--angle", dest="cone_angle",
                        help="inverse: target cone angle alpha -> dtheta (--angle: the same, as `design cone` takes it)")
    target.add_argument("--height", help="inverse: target frustum height -> dtheta (Eq. 6)")
    c.add_argument("--inner-radius", required=True, help="inner radius s1, e.g. 10mm")
    c.add_argument("--outer-radius", required=True, help="outer radius s2, e.g. 30mm")
    c.add_argument("--sector-angle", help="sector angle theta_a, to report the wrap angle about the axis")
    c.add_argument("--json", action="store_true", help="print JSON")
    c.set_defaults(_model=_run_cone)


def run(args) -> int:
    return args._model(args)


def _run_helix(args) -> int:
    gamma = None if args.helix_angle is None else parse(args.helix_angle, "angle", "--helix-angle")
    pred = predict_helix(parse(args.length, "length", "--length"), parse(args.angle, "angle", "--groove-angle"),
                         parse(args.curvature, "curvature", "--curvature"), gamma)
    out = pred.to_dict()
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"helix (Eq. 1): L = {pred.length:g} mm, beta = {out['groove_angle_deg']:g} deg, "
          f"kappa_b = {pred.bending_sign * pred.kappa_b:g} 1/mm")
    if pred.bending_sign < 0:
        print(f"  kappa_b < 0: the strip bends the other way, so the helix is the mirror image of the "
              f"{pred.kappa_b:g} 1/mm one (same numbers, winds the other way)")
    print(f"  helix angle   {out['helix_angle_deg']:.4g} deg"
          + ("" if gamma is None else f" (given; ideal {out['ideal_helix_angle_deg']:.4g} deg)"))
    print(f"  loops         {pred.loops:.4g}")
    print(f"  pitch         {pred.pitch:.4g} mm")
    print(f"  radius        {pred.radius:.4g} mm")
    print(f"  axial length  {pred.axial_length:.4g} mm")
    return 0


def _A_from_table(args) -> tuple[float, dict]:
    """A and its provenance from the --a-table store."""
    from ..errors import GroovemorphError
    from ..models import load_A_table

    missing = [f"--{n}" for n in ("material", "width", "depth", "thickness") if getattr(args, n) is None]
    if missing:
        raise GroovemorphError(f"--a-table needs {', '.join(missing)} to pick the table")
    table = load_A_table(args.a_table, args.material, parse(args.width, "length", "--width"),
                         parse(args.depth, "length", "--depth"), parse(args.thickness, "length", "--thickness"),
                         parse(args.wall_tilt, "angle", "--wall-tilt"))
    if args.time is None or str(args.time).strip().lower() == "peak":
        t, A = table.peak()
    else:
        t = parse(args.time, "time", "--time")
        A = table.at(t)
    return A, {"A_table": table.key, "time_s": t}


def _run_cone(args) -> int:
    from ..errors import GroovemorphError

    if args.a_table is not None:
        A, provenance = _A_from_table(args)
    else:
        given = [f"--{n.replace('_', '-')}" for n in ("material", "depth", "thickness", "time")
                 if getattr(args, n) is not None] + (["--wall-tilt"] if parse(args.wall_tilt, "angle", "--wall-tilt") else [])
        if given:   # they pick A(t) from a table: beside --A they were silently ignored
            raise GroovemorphError(f"{', '.join(given)}: pick A(t) from --a-table; with --A the model takes A as given "
                                   "(--width alone checks the grooves fit)")
        A, provenance = parse(args.A, "dimensionless", "--A"), {}
    s1 = parse(args.inner_radius, "length", "--inner-radius")
    s2 = parse(args.outer_radius, "length", "--outer-radius")
    if args.angle_period is not None:
        dtheta = parse(args.angle_period, "angle", "--angle-period")
    elif args.cone_angle is not None:
        dtheta = angle_period_for(A, cone_angle=parse(args.cone_angle, "angle", "--cone-angle"))
    else:
        dtheta = angle_period_for(A, height=parse(args.height, "length", "--height"),
                                  inner_radius=s1, outer_radius=s2)
    pred = predict_cone(A, dtheta, s1, s2)
    if args.width is not None:   # the grooves must fit side by side at the inner radius (g = s1 dtheta - w > 0)
        w = parse(args.width, "length", "--width")
        if not pred.period_inner > w:
            raise GroovemorphError(f"the groove period at s1, {pred.period_inner:.4g} mm, is not above the groove width "
                                   f"{w:g} mm: no gap between the grooves (s1 dtheta - w = {pred.period_inner - w:.3g} mm); "
                                   "this cone angle or height is out of reach with this A -- a larger A (deeper or wider "
                                   "grooves, another time) or a smaller angle")
    out = {**pred.to_dict(), **provenance}
    if args.sector_angle is not None:
        out["wrap_angle_deg"] = math.degrees(pred.wrap_angle(parse(args.sector_angle, "angle", "--sector-angle")))
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"conical frustum (Eqs. 2-6): A = {A:g}, s1 = {s1:g} mm, s2 = {s2:g} mm"
          + (f" (A from {provenance['A_table']!r} at t = {provenance['time_s']:g} s)" if provenance else ""))
    print(f"  angle period  {out['angle_period_deg']:.4g} deg")
    print(f"  cone angle    {out['cone_angle_deg']:.4g} deg")
    print(f"  height        {pred.height:.4g} mm")
    print(f"  curvature     {pred.curvature_inner:.4g} 1/mm at s1, {pred.curvature_outer:.4g} 1/mm at s2")
    print(f"  groove period {pred.period_inner:.4g} mm at s1, {pred.period_outer:.4g} mm at s2")
    if "wrap_angle_deg" in out:
        print(f"  wrap angle    {out['wrap_angle_deg']:.4g} deg about the axis")
    return 0
