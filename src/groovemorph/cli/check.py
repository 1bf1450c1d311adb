"""``groovemorph check DESIGN.toml [--json]``: validate a design file and print it with
normalised units plus a short summary (grooves per group, analytic volume), or every
problem found (exit code 2)."""
from __future__ import annotations

import dataclasses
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
    out = {"groups": groups, "sheet_volume_mm3": sheet, "groove_volume_mm3": sheet - solid,
           "volume_mm3": solid}
    rounded = _rounded_section_volume(design)
    if rounded is not None:
        out["section_volume_mm3"], out["corner_radius_mm"] = rounded
    return out


def _rounded_section_volume(design):
    """(volume [mm^3], corner radius [mm]) of the 2D section a 2D run meshes, its groove-bottom
    corners rounded (the whole strip, the width times the section's area), or None: no section
    or sharp corners (then it is the volume above)."""
    from ..mesh import has_section
    from ..mesh.section2d import corner_radius, section_area

    r = corner_radius(design) if has_section(design) else 0.0
    if r <= 0:
        return None
    whole = dataclasses.replace(design, symmetry=dataclasses.replace(design.symmetry, x=False))
    return section_area(whole) * design.sheet.outline.width, r


def _refuse_corners_without_section(design) -> None:
    """[mesh] corner_radius / corner_segments on a design with no 2D section: every mesh of it is
    3D, which keeps sharp corners and refuses them (mesh.mesh_3d), so check says so too."""
    from ..errors import DesignError
    from ..mesh import has_section, rounded_corners_asked

    asked = rounded_corners_asked(design)
    if asked and not has_section(design):
        raise DesignError([f"mesh.{key}: rounded groove corners are built in 2D sections only, and this design has "
                           "none (a rectangle with grooves across it): remove it (3D meshes keep "
                           "sharp corners)" for key in asked])


def _summary_lines(s) -> list[str]:
    lines = ["# summary"]
    for g in s["groups"]:
        period = (f"period {g['period_mm']:.6g} mm" if "period_mm" in g
                  else f"angular period {g['angular_period_deg']:.6g} deg at r1 = {g['inner_radius_mm']:.6g} mm")
        lines.append(f"#   grooves[{g['group']}] ({g['side']}, {g['pattern']}): {g['grooves']} grooves, {period}")
    lines.append(f"#   volume {s['volume_mm3']:.10g} mm^3 (sheet {s['sheet_volume_mm3']:.10g} mm^3 "
                 f"minus grooves {s['groove_volume_mm3']:.10g} mm^3; sharp groove corners)")
    if "section_volume_mm3" in s:
        lines.append(f"#   a 2D run's section, its groove-bottom corners rounded by {s['corner_radius_mm']:g} mm: "
                     f"{s['section_volume_mm3']:.10g} mm^3 over the sheet's width")
    return lines


def run(args) -> int:
    from ..design import io
    from ._common import load_design

    design = load_design(args.design)
    _refuse_corners_without_section(design)
    s = summary(design)
    if args.json:
        print(json.dumps({"design": io.to_dict(design), "summary": s}, indent=2))
    else:
        print(io.dumps(design), end="")
        print("\n".join(_summary_lines(s)))
    return 0
