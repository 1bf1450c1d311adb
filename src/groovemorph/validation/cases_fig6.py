"""Fig. 6 shape families in 3D (skipped by --quick): the zero-Gaussian-curvature pasta shapes
(6A helix from parallel inclined grooves, 6B wing and ring from radial grooves) and the twist
of 6C (orthogonal inclined grooves on opposite faces, K < 0; the saddle is in cases_3d).

Each shape is reduced to what a 2-core machine runs in minutes (smaller outlines, coarse
tetrahedra, 0-240 s of cooking; each row says what ran). The measure is the same for every
shape: a quadric fitted to the deformed mid-surface over a patch (in the patch's own plane,
so large rotations do not matter), whose principal curvatures k_big, k_small (|k_big| >=
|k_small|) give the ratio rho = k_small / k_big: 0 for a developable (cylinder, cone) patch,
-1 for a symmetric saddle or twist, +1 for a sphere. Pointwise K maps are shown as pictures.
The same runs give the Applications' flat-pack savings (59-86 % for the Fig. 6 examples):
fabricate.pack's boxes of the as-made sheet and of the last frame's shape.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..design.model import AnnulusSector, MeshSettings, Rectangle, Region, Sheet, Symmetry, shorten
from . import plots
from .base import Case, CaseResult
from .cases_3d import SIZE_3D, _settings
from .cases_strips import _example, _failed, _run_line

END, GROOVE_SIZE = 240.0, 0.35      # s, mm
DEVELOPABLE_RHO = 0.25               # |rho| below this: zero Gaussian curvature (6A/B)
TWIST_RHO = -0.5                     # rho below this: negative Gaussian curvature (6C)
MIN_BEND = 0.01                      # 1/mm: a patch flatter than this has no shape to classify
#: patch radius [mm], one for every shape: small against the distance over which a cone's
#: curvature changes (its apex, ~12 mm away on the wing), large enough for >= 12 mid-surface
#: points on the coarse meshes (27-48 at 2 mm); rho at twice the radius is reported as well
PATCH = 2.0


def _mesh():
    return MeshSettings(size=SIZE_3D, groove_size=GROOVE_SIZE)


def helix_design():
    """Fig. 6A: pasta strip 20 x 5 x 2 mm, Movie S8 grooves (wing's) at beta = 45 deg."""
    wing = _example("wing")
    g = dataclasses.replace(wing.grooves[0], pattern="parallel", angle=math.radians(45.0), center=(0.0, 0.0),
                            region=None)
    return shorten(dataclasses.replace(wing, sheet=Sheet(Rectangle(20.0, 5.0), 2.0), grooves=(g,), mesh=_mesh(),
                                       name="pasta_helix_small"), END)


def wing_design():
    """Fig. 6B wing at half size, 30 x 10 mm (fans from 5 mm beyond each short edge, 4 mm
    groove-free middle band), quarter model."""
    wing = _example("wing")
    a, b = wing.grooves
    a = dataclasses.replace(a, center=(-5.0, 5.0), region=Region(xmax=13.0))
    b = dataclasses.replace(b, center=(35.0, 5.0), region=Region(xmin=17.0))
    return shorten(dataclasses.replace(wing, sheet=Sheet(Rectangle(30.0, 10.0), 2.0), grooves=(a, b),
                                       symmetry=Symmetry(x=True, y=True), mesh=_mesh(), name="wing_small"), END)


def ring_design():
    """Fig. 6B ring with radii 6 and 10 mm instead of 15 and 25 (four alternating groups)."""
    ring = _example("ring")
    return shorten(dataclasses.replace(ring, sheet=Sheet(AnnulusSector(6.0, 10.0, 2 * math.pi), 2.0), mesh=_mesh(),
                                       name="ring_small"), END)


def twist_design():
    """Fig. 6C twist at 15 x 6 mm (the example is 60 x 15)."""
    tw = _example("twist")
    return shorten(dataclasses.replace(tw, sheet=Sheet(Rectangle(15.0, 6.0), 2.0), mesh=_mesh(), name="twist_small"), END)


#: shape -> (design, figure, reference patch centre (x, y) [mm], patch radius [mm], label)
SHAPES = {
    "helix": (helix_design, "6A", (10.0, 2.5), PATCH, "pasta strip 20 x 5 mm, grooves at 45 deg"),
    "wing": (wing_design, "6B", (7.0, 2.5), PATCH, "wing 30 x 10 mm, quarter model"),
    "ring": (ring_design, "6B", (8.0 * math.cos(math.pi / 4), 8.0 * math.sin(math.pi / 4)), PATCH,
             "ring r = 6-10 mm, four groups"),
    "twist": (twist_design, "6C", (7.5, 3.0), PATCH, "twist strip 15 x 6 mm"),
}


#: what we suspect when a reduced shape does not show the paper's geometry (not tested)
SUSPECTS = {
    "ring": "reduced to a 4 mm wide annulus on a 2 mm sheet (ring.toml's full ring, 15-25 mm, is our choice: the paper gives no ring dimensions) -- it is no thin sheet, "
            "and its four quadrants, bending in alternating directions, constrain each other",
    "wing": "the fan's curvature changes over the patch (apex ~12 mm away)",
    "helix": "a 20 mm strip makes a fraction of a turn at 240 s",
    "twist": "a 15 x 6 mm strip, 0-240 s of cooking",
}


def shape_picture(raw, design) -> dict:
    """Mid-surface of the last frame (deformed and reference points, triangles) and its
    pointwise Gaussian curvature."""
    from ..analysis.results import open_results
    from ..analysis.surface import mid_surface, surface_curvatures

    fr = open_results(raw).frame()
    ms = mid_surface(fr.points, fr.displacement, fr.cells["tetra"])
    c = surface_curvatures(ms.points, ms.triangles)
    return {"points": ms.points, "ref": ms.reference, "triangles": ms.triangles, "K": c.K, "time_s": fr.time}


def shape_and_packing(raw, design) -> dict:
    """:func:`shape_picture` and the flat-pack saving of the last frame against the as-made
    sheet (fabricate.pack.pack_results: boxes and hull, as they are and at equal volume)."""
    from ..fabricate.pack import pack_results

    out = shape_picture(raw, design)
    p = pack_results(raw).to_dict()
    out["pack"] = {k: p[k] for k in ("saving", "saving_equal_volume", "volume_ratio")}
    out["pack"]["extents_mm"] = {"flat": p["flat"]["obb_extents_mm"], "morphed": p["morphed"]["obb_extents_mm"]}
    return out


def patch_quadric(points, ref, centre, radius) -> dict:
    """Quadric fit of the deformed points whose reference (x, y) lies within ``radius`` of
    ``centre``, in the frame of their best-fit plane: z' = z0 + p x' + q y' + a x'^2 + b x'y' +
    c y'^2. Returns k_big, k_small (eigenvalues of [[2a, b], [b, 2c]] ordered by magnitude,
    1/mm), rho = k_small / k_big, K = k_big k_small and the patch's point count."""
    p, r = np.asarray(points, float), np.asarray(ref, float)
    sel = np.hypot(r[:, 0] - centre[0], r[:, 1] - centre[1]) <= radius
    q = p[sel]
    if len(q) < 12:
        raise ValueError(f"patch at {centre} holds {len(q)} mid-surface points (need >= 12)")
    q = q - q.mean(axis=0)
    frame = np.linalg.svd(q, full_matrices=False)[2]      # rows: in-plane, in-plane, normal
    x, y, z = (q @ frame.T).T
    A = np.column_stack([np.ones_like(x), x, y, x * x, x * y, y * y])
    c = np.linalg.lstsq(A, z, rcond=None)[0]
    k = np.linalg.eigvalsh(np.array([[2 * c[3], c[4]], [c[4], 2 * c[5]]]))
    big, small = sorted(k, key=abs, reverse=True)
    return {"k_big_per_mm": float(big), "k_small_per_mm": float(small),
            "rho": float(small / big) if big != 0 else math.nan, "K_per_mm2": float(big * small), "points": int(len(q))}


def _run_shapes(ctx, names):
    runs, fits = {}, {}
    for name in names:
        make, fig, centre, radius, label = SHAPES[name]
        run = ctx.simulate3d(make(), _settings(4), f"3D {label}, 0-{END:.0f} s", extract=shape_and_packing)
        runs[name] = run
        ex = run.get("extra", {})
        if run.get("status") == "ok" and "points" in ex:
            try:
                fits[name] = patch_quadric(ex["points"], ex["ref"], centre, radius)
                fits[name]["rho_twice_the_patch"] = patch_quadric(ex["points"], ex["ref"], centre, 2 * radius)["rho"]
            except ValueError as exc:
                fits[name] = {"error": str(exc)}
    return runs, fits


def _picture(ctx, name, run):
    ex = run.get("extra", {})
    if "K" not in ex:
        return []
    fig = SHAPES[name][1]
    return [plots.surface_map(ctx.out, f"fig{fig.lower()}_{name}_K.png", ex["points"], ex["triangles"], ex["K"],
                              label=r"Gaussian curvature K [1/mm$^2$]",
                              title=f"Fig. {fig} {name} (reduced), t = {ex['time_s']:.0f} s")]


def _describe(name, f):
    if "error" in f:
        return f"{name}: {f['error']}"
    return (f"{name}: k = {f['k_big_per_mm']:+.4f}, {f['k_small_per_mm']:+.4f} /mm, rho = {f['rho']:+.2f} "
            f"({f['rho_twice_the_patch']:+.2f} on a {2 * PATCH:g} mm patch)")


def _classify(case_id, names, claim_ok, ok_text, bad_text, ctx) -> CaseResult:
    runs, fits = _run_shapes(ctx, names)
    bad = _failed(case_id, list(runs.values()))
    if bad:
        return bad
    missing = [n for n in names if n not in fits or "error" in fits[n]]
    if missing:
        return CaseResult(case_id, "failed", "; ".join(_describe(n, fits.get(n, {"error": "no mid-surface"}))
                                                       for n in missing),
                          why="the mid-surface patch could not be measured", runs=[_run_line(r) for r in runs.values()])
    verdict = {n: abs(fits[n]["k_big_per_mm"]) >= MIN_BEND and claim_ok(fits[n]["rho"]) for n in names}
    ours = (f"quadric of the mid-surface over a {PATCH:g} mm patch at {END:.0f} s -- "
            + "; ".join(_describe(n, fits[n]) for n in names))
    ok = all(verdict.values())
    why = ok_text if ok else bad_text + ": " + "; ".join(f"{n} ({SUSPECTS.get(n, 'no suspect named')})"
                                                         for n, v in verdict.items() if not v)
    why += (f"; reduced outlines (see runs), coarse tetrahedra (bulk {SIZE_3D:g} mm, grooves {GROOVE_SIZE:g} mm), "
            f"0-{END:.0f} s of cooking (the paper's pasta: maximum bending within 7 to 12 min, Applications)")
    pngs = [p for n in names for p in _picture(ctx, n, runs[n])]
    return CaseResult(case_id, "match" if ok else "differs", ours, why,
                      numbers={n: fits[n] for n in names}, runs=[_run_line(runs[n]) for n in names], plots=pngs)


def run_developable(ctx) -> CaseResult:
    return _classify("fig6ab-developable", ("helix", "wing", "ring"), lambda rho: abs(rho) <= DEVELOPABLE_RHO,
                     f"every patch is bent (|k| >= {MIN_BEND:g} /mm) and developable (|rho| <= {DEVELOPABLE_RHO:g}): "
                     "zero Gaussian curvature", f"not bent or not developable (|rho| > {DEVELOPABLE_RHO:g})", ctx)


def run_twist(ctx) -> CaseResult:
    return _classify("fig6c-twist", ("twist",), lambda rho: rho <= TWIST_RHO,
                     f"bent with rho <= {TWIST_RHO:g}: curvatures of opposite sign, K < 0 (a twisted ribbon)",
                     f"no negative Gaussian curvature (rho > {TWIST_RHO:g})", ctx)


#: Applications: "save space (59 to 86%, based on volumetric calculations comparing flat shapes
#: with morphed shapes with regard to the examples shown in Fig. 6)"; "up to 60%" for a helix
PAPER_SAVING = (0.59, 0.86)
PACK_SHAPES = ("helix", "wing", "ring", "twist")


def run_packaging(ctx) -> CaseResult:
    """The Fig. 6 shapes' flat-pack savings: the minimum oriented box of the as-made sheet
    against the morphed one's, at equal volume (the swelling taken out: our reading) and as
    they are; the paper's 59-86 % are for fully cooked pieces of its own sizes."""
    runs, _ = _run_shapes(ctx, PACK_SHAPES)
    bad = _failed("applications-packaging", list(runs.values()))
    if bad:
        return bad
    packs = {n: runs[n].get("extra", {}).get("pack") for n in PACK_SHAPES}
    missing = [n for n, p in packs.items() if not p]
    if missing:
        return CaseResult("applications-packaging", "failed", f"no packing volumes for {', '.join(missing)}",
                          why="the pack measure failed", runs=[_run_line(r) for r in runs.values()])
    eq = {n: p["saving_equal_volume"]["obb"] for n, p in packs.items()}
    raw = {n: p["saving"]["obb"] for n, p in packs.items()}
    lo, hi = PAPER_SAVING
    below, above = [n for n, v in eq.items() if v < lo], [n for n, v in eq.items() if v > hi]
    inside = not below and not above
    ours = ("minimum-box saving of packing the flat sheet instead of the shape at " + f"{END:.0f} s, at equal volume "
            "(as it is): " + "; ".join(f"{n} {100 * eq[n]:.0f} % ({100 * raw[n]:.0f} %)" for n in PACK_SHAPES))
    why = f"every shape within the paper's {100 * lo:.0f}-{100 * hi:.0f} %" if inside else (
        f"outside the paper's {100 * lo:.0f}-{100 * hi:.0f} %"
        + (f", below it: {', '.join(below)} -- the suite's reduced shapes (see the runs) after {END:.0f} s of cooking "
           "are less morphed than the paper's pieces (maximum bending within 7 to 12 min, Applications), and a piece "
           "bent less packs nearly as flat as the sheet" if below else "")
        + (f", above it: {', '.join(above)}" if above else ""))
    plain_inside = all(lo <= v <= hi for v in raw.values())
    why += (f". As they are (the swelling counted as space saved) the savings are {100 * min(raw.values()):.0f}-"
            f"{100 * max(raw.values()):.0f} %, " + ("all within the paper's range" if plain_inside else "not all within it")
            + f"; the helix at equal volume {100 * eq['helix']:.0f} % against the paper's 'up to 60 %' for a helix")
    why += (". The paper does not define its 'volumetric calculations'; we compare minimum oriented boxes "
            "(fabricate.pack: also axis-aligned boxes and convex hulls), the morphed one divided by the material's "
            "volume ratio J so that the swelling itself saves nothing (the plain ratio in brackets)")
    return CaseResult("applications-packaging", "match" if inside else "differs", ours, why,
                      numbers={n: packs[n] for n in PACK_SHAPES}, runs=[_run_line(runs[n]) for n in PACK_SHAPES])


CASES = [
    Case("fig6ab-developable", "Fig. 6A/B",
         "Pasta with groups of parallel (helix) or radial (wing, ring) grooves on one face at a time morphs into "
         "shapes of zero Gaussian curvature", run_developable, three_d=True, order=58),
    Case("applications-packaging", "Applications (Fig. 6)",
         "Packing the Fig. 6 pasta shapes flat instead of morphed saves 59 to 86 % of the space (volumetric "
         "calculations; up to 60 % for a helix)", run_packaging, three_d=True, order=64),
    Case("fig6c-twist", "Fig. 6C",
         "Pasta with orthogonal inclined grooves on opposite faces forms a twist (negative Gaussian curvature)",
         run_twist, three_d=True, order=62),
]
