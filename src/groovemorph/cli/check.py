"""``groovemorph check DESIGN.toml [--json]``: validate a design file and print it with
normalised units plus a short summary (grooves per group, analytic volume), or every
problem found (exit code 2)."""
from __future__ import annotations

import json
import math

NAME = "check"
HELP = "validate a design file and print it with normalised units"
DESCRIPTION = ("Validate a design file (TOML) and print it with normalised units (mm, deg, s) and a "
               "summary, or list every problem found (exit code 2). DESIGN may also name a built-in "
               "example (e.g. movie_s2_strip).")


def add_args(parser):
    from ._common import DESIGN_HELP

    parser.add_argument("design", metavar="DESIGN.toml", help=DESIGN_HELP)
    parser.add_argument("--json", action="store_true", help="print JSON {design, summary} instead of TOML")


def summary(design) -> dict:
    """Grooves per group and volumes [mm^3] of a valid design."""
    from ..design.layout import analytic_volume, layout, sheet_volume

    groups = []
    for lay in layout(design):
        g = design.grooves[lay.group]
        entry = {"group": lay.group, "side": g.side, "pattern": g.pattern, "grooves": len(lay.grooves)}
        if g.pattern == "parallel":
            entry["period_mm"] = lay.period
        else:
            entry["angular_period_deg"] = math.degrees(lay.period)
            entry["inner_radius_mm"] = lay.inner_radius
        groups.append(entry)
    solid = analytic_volume(design)
    sheet = sheet_volume(design)
    return {"groups": groups, "sheet_volume_mm3": sheet, "groove_volume_mm3": sheet - solid,
            "volume_mm3": solid}


def _summary_lines(s) -> list[str]:
    lines = ["# summary"]
    for g in s["groups"]:
        period = (f"period {g['period_mm']:.6g} mm" if "period_mm" in g
                  else f"angular period {g['angular_period_deg']:.6g} deg at r1 = {g['inner_radius_mm']:.6g} mm")
        lines.append(f"#   grooves[{g['group']}] ({g['side']}, {g['pattern']}): {g['grooves']} grooves, {period}")
    lines.append(f"#   volume {s['volume_mm3']:.10g} mm^3 (sheet {s['sheet_volume_mm3']:.10g} mm^3 "
                 f"minus grooves {s['groove_volume_mm3']:.10g} mm^3)")
    return lines


def run(args) -> int:
    from ..design import io
    from ._common import load_design

    design = load_design(args.design)
    s = summary(design)
    if args.json:
        print(json.dumps({"design": io.to_dict(design), "summary": s}, indent=2))
    else:
        print(io.dumps(design), end="")
        print("\n".join(_summary_lines(s)))
    return 0
