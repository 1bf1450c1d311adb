"""``groovemorph pack RESULTS_DIR``: packing volume of the flat sheet vs the morphed shape.

    groovemorph pack results/helix [--frame last|first|peak|N|TIME] [--width 5mm] [--json]

Saving = 1 - V_flat / V_morphed for the axis-aligned box, the minimum oriented box and
the convex hull (Applications: the paper reports 59-86 % for Fig. 6, up to 60 % for a helix);
"at equal volume" takes the morphed shape's swelling J out, 1 - V_flat / (V_morphed / J): the
two shapes with the same amount of material (our reading of the paper's "volumetric calculations
comparing flat shapes with morphed shapes", which it does not define; the plain saving is the other).
"""
from __future__ import annotations

import json
import sys

from ..fabricate.pack import MEASURES, pack_results

NAME = "pack"
HELP = "flat-pack saving: packing volume of the flat sheet vs the morphed shape"

_LABEL = {"aabb": "axis-aligned box", "obb": "oriented box", "hull": "convex hull"}


def add_args(parser):
    parser.add_argument("results", metavar="RESULTS_DIR", help="folder written by groovemorph simulate")
    parser.add_argument("--frame", default="last",
                        help="morphed frame: last (default), first, peak (the frame nearest summary.json's "
                             "time_of_peak_s, the peak over every step; analyze's frame peak may be "
                             "another frame), an index, or a time with its unit (e.g. 300s: the nearest frame)")
    parser.add_argument("--width", help="sheet width for extruding a 2D section (default: from the design)")
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args) -> int:
    from ._common import optional_length

    width = optional_length(args.width, "--width")
    res = pack_results(args.results, frame=args.frame, width=width)
    if args.json:
        print(json.dumps(res.to_dict(), indent=2))
        return 0
    t = res.source.get("morphed_time_s")
    when = f" at t = {t:g} s" if t is not None else ""
    status = res.source.get("run_status")
    if status != "ok":   # on stderr: the numbers are of an unfinished run
        print("note: " + (f"the run {status}: {res.source.get('run_error')}" if status else
                          "no summary.json: the run may not have finished") + "; packing the frames it wrote",
              file=sys.stderr)
    print(f"flat-pack saving, {res.source['flat_frame']} (flat) vs {res.source['morphed_frame']}{when}:")
    equal = res.saving_equal_volume
    print(f"  {'measure':<17} {'flat mm^3':>12} {'morphed mm^3':>13} {'saving':>8}"
          + (f" {'at equal volume':>16}" if equal else ""))
    for m in MEASURES:
        print(f"  {_LABEL[m]:<17} {getattr(res.flat, m):12.5g} {getattr(res.morphed, m):13.5g} "
              f"{100 * res.saving[m]:7.1f}%" + (f" {100 * equal[m]:15.1f}%" if equal else ""))
    if equal:
        print(f"  the morphed material occupies {res.volume_ratio:.4g}x its as-made volume; 'at equal volume' "
              "takes that out (the flat and the morphed shape with the same material, as the paper compares dry pasta)")
    return 0
