"""``groovemorph fit KIND ...``: calibrate material parameters from measurements.

    groovemorph fit compression DATA.csv [--out DIR] [--json] [--material-out material.toml]

Each KIND is one entry of ``KINDS``: name -> (help, add_args(parser), run(args) -> int).
Adding a kind (e.g. ``swelling``) is one more entry; nothing else changes.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import GroovemorphError
from ._common import add_kinds, run_kind

NAME = "fit"
HELP = "fit material parameters to measurements (compression: neo-Hookean C1, G, E; swelling: D and t_d from disk R/R0(t))"


def add_args(parser):
    add_kinds(parser, "fit_kind", KINDS)


def run(args) -> int:
    return run_kind(args, "fit_kind", KINDS)


# --- compression (Methods Eq. 1) ---------------------------------------------------------

def _add_compression(p):
    p.add_argument("data", metavar="DATA.csv",
                   help="CSV with a header: 'strain' (or 'strain_percent') and 'stress_<unit>', e.g. stress_MPa")
    p.add_argument("--out", metavar="DIR",
                   help="folder for <stem>_fit.json and <stem>_fit.png (default: the folder of DATA.csv)")
    p.add_argument("--max-strain", type=float, default=0.08, help="fit window |strain| <= this (default 0.08)")
    p.add_argument("--confidence", type=float, default=0.95, help="confidence level of the interval (default 0.95)")
    p.add_argument("--material-out", metavar="TOML", help="write a material with G = 2 C1, K = 100 G (a design uses it "
                   "with [material] file = \"TOML\")")
    p.add_argument("--base", default="pasta", help="preset for the other material parameters (default pasta)")
    p.add_argument("--name", help="material name (default <base>-fit)")
    p.add_argument("--json", action="store_true", help="print JSON")


def _run_compression(args) -> int:
    from ..calibrate import fit_compression, material_from_fit, plot_compression_fit, read_compression_csv
    from ..materials import save

    data = read_compression_csv(args.data)
    fit = fit_compression(data, max_strain=args.max_strain, confidence=args.confidence)
    out_dir = args.out or os.path.dirname(os.path.abspath(args.data))
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as exc:
        raise GroovemorphError(f"--out {out_dir}: cannot create folder ({exc.strerror})") from None
    stem = os.path.splitext(os.path.basename(args.data))[0]
    plot_path = os.path.join(out_dir, f"{stem}_fit.png")
    json_path = os.path.join(out_dir, f"{stem}_fit.json")
    plot_compression_fit(data, fit, plot_path)
    from .. import __version__

    result = {"data": os.path.abspath(args.data), **fit.to_dict(), "plot": plot_path,
              "settings": {"max_strain": args.max_strain, "confidence": args.confidence}, "version": __version__}
    if args.material_out:
        material = material_from_fit(fit, base=args.base, name=args.name)
        save(material, args.material_out)
        result["material"] = os.path.abspath(args.material_out)
    with open(json_path, "w", encoding="utf-8") as fh:
        json.dump(result, fh, indent=2)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    lo, hi = fit.C1_ci
    pct = f"{100 * fit.confidence:g}%"
    print(f"neo-Hookean fit (Methods Eq. 1) of {fit.n_points} points with |strain| <= {fit.max_strain:g}:")
    print(f"  C1 = {fit.C1:.4g} MPa   ({pct} CI {lo:.4g} .. {hi:.4g})")
    print(f"  G  = {fit.shear_modulus:.4g} MPa   ({pct} CI {2 * lo:.4g} .. {2 * hi:.4g})")
    print(f"  E  = {fit.youngs_modulus:.4g} MPa   ({pct} CI {6 * lo:.4g} .. {6 * hi:.4g})")
    print(f"  R^2 = {fit.r2:.5f}")
    print(f"  plot: {plot_path}")
    if args.material_out:
        print(f"  material: {args.material_out}")
    return 0


def _add_swelling(p):
    from ._common import mesh_quantity

    p.add_argument("data", metavar="DATA.csv", help="columns time_s (or time_min) and radius_ratio (R/R0)")
    p.add_argument("--material", required=True, help="starting material: preset name or material TOML")
    # at least 1 um, as every length the geometry kernel builds (1e-9 mm: "BRep_API: command not done")
    p.add_argument("--thickness", required=True, type=mesh_quantity("--thickness"), help="disk thickness H")
    p.add_argument("--radius", type=mesh_quantity("--radius"), default=5.0, help="disk radius R0 (default 5 mm)")
    p.add_argument("--fit-td", action="store_true", help="fit t_d (Eq. 6) as well as D")
    p.add_argument("--material-out", metavar="TOML", help="write the fitted material (a design uses it with "
                   "[material] file = \"TOML\")")
    p.add_argument("--quiet", action="store_true", help="no progress lines (one per disk simulation)")
    p.add_argument("--json", action="store_true", help="print JSON")


def _run_swelling(args) -> int:
    from pathlib import Path

    from .. import materials
    from ..calibrate.swelling import fit_swelling, read_swelling_csv
    from ._common import print_json

    m = materials.load(args.material) if Path(args.material).suffix == ".toml" else materials.preset(args.material)
    import sys

    from ..calibrate.swelling import check_swelling_data

    t, ratio = read_swelling_csv(args.data)
    check_swelling_data(t, args.fit_td)   # before announcing minutes of work
    def progress(k, D, td, rms, seconds):
        print(f"  evaluation {k}: D = {D * 1e-6:.4g} m^2/s" + (f", t_d = {td:.4g} s" if args.fit_td else "")
              + f", rms misfit {rms:.2e} ({seconds:.0f} s)", file=sys.stderr, flush=True)

    if not args.quiet:   # on stderr: stdout stays the result (and valid JSON with --json)
        print(f"fitting {'D and t_d' if args.fit_td else 'D'} to {len(t)} points: each evaluation runs one disk "
              f"simulation to t = {t.max():g} s (about 30-60 s for 10 min on a small machine); "
              f"usually 5-20 evaluations", file=sys.stderr, flush=True)
    fit = fit_swelling(t, ratio, m, args.thickness, args.radius, fit_t_d=args.fit_td,
                       progress=None if args.quiet else progress)
    out = {"diffusivity_m2_per_s": fit.diffusivity * 1e-6, "t_d_s": fit.t_d, "rms_misfit": fit.rms,
           "tau_s": args.thickness ** 2 / fit.diffusivity, "evaluations": fit.evaluations}
    if args.material_out:
        materials.save(fit.material, args.material_out)
        _record_fit(args, fit)
    if args.json:
        print_json(out)
    else:
        print(f"D = {out['diffusivity_m2_per_s']:.4g} m^2/s, t_d = {fit.t_d:.4g} s, tau = H^2/D = {out['tau_s']:.4g} s "
              f"(rms misfit {fit.rms:.2e}, {fit.evaluations} disk simulations)")
    return 0


def _record_fit(args, fit) -> None:
    """What made the fitted material file, as TOML comments above its table: the data, the
    disk, the fit's misfit and the version (the file alone could not say where its D came from)."""
    from ..provenance import made_by

    path = Path(args.material_out)
    by = made_by()
    head = [f"# fitted by groovemorph {by['version']} (source {by['source']}): fit swelling {args.data}",
            f"#   --material {args.material} --thickness {args.thickness:g} mm --radius {args.radius:g} mm"
            + (" --fit-td" if args.fit_td else ""),
            f"#   rms misfit {fit.rms:.3e} over {fit.evaluations} disk simulations"]
    path.write_text("\n".join(head) + "\n" + path.read_text(encoding="utf-8"), encoding="utf-8")


#: fit kinds: name -> (help, add_args, run)
KINDS = {
    "compression": ("neo-Hookean C1 (G = 2 C1, E = 6 C1) from uniaxial compression, Methods Eq. 1 (compression "
                    "data only: positive magnitudes are read as compression, so a tension test would be misread)",
                    _add_compression, _run_compression),
    "swelling": ("diffusivity D (and t_d) from disk swelling R/R0(t), Fig. 2A, by running the disk simulation",
                 _add_swelling, _run_swelling),
}
