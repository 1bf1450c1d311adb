"""Fig. 5C in 3D (skipped by --quick): a PDMS frangipani petal with radial grooves bends one
way while swelling and the other way when deswelling ("all three samples morphed toward the
opposite side during deswelling, which matched ... the simple PDMS strips in Fig. 1A").

The petal is the frangipani example (examples/frangipani.toml, our outline: Fig. S5 is not in
the text) at half size, 20 mm long on the 1.5 mm sheet, grooves of the example's width, gap
and depth from the centre moved with the outline (3 of them instead of 9), coarse tetrahedra, 300 s in
solvent then 200 s in air (the Movie S2 strip of Fig. 1A peaks at ~130 s and is most reversed
~130 s after the switch: docs/validation/validation.md). The measure is the signed bending of
a patch of the deformed mid-surface at the petal's middle, per frame: the principal curvature
of larger magnitude of a quadric fitted in the patch's own plane (as cases_fig6), positive when
the patch curves toward the grooved face (its normal is the reference +z, the grooved top,
carried along by the patch's best rotation), the sign convention of the strips.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..design.model import MeshSettings, Protocol, Stage
from . import plots
from .base import Case, CaseResult
from .cases_3d import SIZE_3D, _settings
from .cases_fig6 import GROOVE_SIZE, PATCH
from .cases_strips import _example, _failed, _run_line
from .trends import rises_returns_reverses

SCALE = 0.5                 # of the example's outline and groove centre
SWELL, DESWELL = 300.0, 200.0   # s
FRAMES = 25
#: the patch centre [mm] in the half-size petal's reference plane: its middle (the outline
#: runs from the base (0, 0) to the tip (5, 20), widest at y ~ 11 from x = -3.1 to 9.4)
CENTRE = (3.0, 11.0)


def petal_design():
    """The frangipani petal at SCALE, swelling SWELL s then drying DESWELL s."""
    d = _example("frangipani")
    outline = d.sheet.outline
    points = tuple((SCALE * x, SCALE * y) for x, y in outline.points)
    g = d.grooves[0]
    groove = dataclasses.replace(g, center=(SCALE * g.center[0], SCALE * g.center[1]))
    return dataclasses.replace(d, sheet=dataclasses.replace(d.sheet, outline=dataclasses.replace(outline, points=points)),
                               grooves=(groove,), protocol=Protocol((Stage("swell", SWELL), Stage("deswell", DESWELL))),
                               mesh=MeshSettings(size=SIZE_3D, groove_size=GROOVE_SIZE), name="frangipani_half")


def _rotation(ref, pts) -> np.ndarray:
    """The rotation R (3 x 3, det +1) that best maps the centred reference points onto the
    centred deformed ones (Kabsch): a patch's material directions, carried along."""
    a = ref - ref.mean(axis=0)
    b = pts - pts.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    return vt.T @ np.diag([1.0, 1.0, d]) @ u.T


def signed_bending(points, ref, centre, radius) -> float:
    """Principal curvature of larger magnitude [1/mm] of the deformed points whose reference
    (x, y) lies within ``radius`` of ``centre``: a quadric z' = ... + a x'^2 + b x'y' + c y'^2
    fitted in the patch's best-fit plane, its normal z' oriented along the reference +z (the
    grooved top face) as the patch's best rotation carries it; positive when the patch curves
    toward that face (its rim rises toward it)."""
    p, r = np.asarray(points, float), np.asarray(ref, float)
    sel = np.hypot(r[:, 0] - centre[0], r[:, 1] - centre[1]) <= radius
    if np.count_nonzero(sel) < 12:
        raise ValueError(f"patch at {centre} holds {np.count_nonzero(sel)} mid-surface points (need >= 12)")
    q, q0 = p[sel], r[sel]
    c = q - q.mean(axis=0)
    frame = np.linalg.svd(c, full_matrices=False)[2]      # rows: in-plane, in-plane, normal
    if frame[2] @ (_rotation(q0, q) @ np.array([0.0, 0.0, 1.0])) < 0:
        frame[2] *= -1.0   # the normal along the carried grooved face's (the eigenvalues do not mind handedness)
    x, y, z = (c @ frame.T).T
    A = np.column_stack([np.ones_like(x), x, y, x * x, x * y, y * y])
    k = np.linalg.lstsq(A, z, rcond=None)[0]
    eig = np.linalg.eigvalsh(np.array([[2 * k[3], k[4]], [k[4], 2 * k[5]]]))
    return float(max(eig, key=abs))


def petal_bending(raw, design) -> dict:
    """Signed bending of the patch at CENTRE in every frame, and the mid-surface at the
    largest bending while swelling and at the smallest after the switch (the pictures)."""
    from ..analysis.results import open_results
    from ..analysis.surface import mid_surface

    res = open_results(raw)
    times, bends, surfaces = [], [], []
    for i in range(len(res.frames)):
        fr = res.frame(i)
        ms = mid_surface(fr.points, fr.displacement, fr.cells["tetra"])
        times.append(fr.time)
        bends.append(signed_bending(ms.points, ms.reference, CENTRE, PATCH))
        surfaces.append(ms)
    t, k = np.asarray(times), np.asarray(bends)
    picks = {}
    if np.any(t <= SWELL):
        picks["swelling"] = int(np.argmax(np.where(t <= SWELL, k, -np.inf)))
    if np.any(t > SWELL):
        picks["drying"] = int(np.argmin(np.where(t > SWELL, k, np.inf)))
    return {"times": times, "bending": bends,
            "snapshots": {name: {"time_s": times[i], "points": surfaces[i].points, "triangles": surfaces[i].triangles}
                          for name, i in picks.items()}}


_SNAPSHOT_TITLES = {"swelling": "most bent, in solvent", "drying": "most bent the other way, in air"}


def _snapshot_png(ctx, name, snap):
    p = np.asarray(snap["points"], float)
    z = p[:, 2]
    return plots.surface_map(ctx.out, f"fig5c_petal_{name}.png", p, snap["triangles"], z - np.median(z),
                             label="height above the median [mm]",
                             title=f"Fig. 5C petal, t = {snap['time_s']:.0f} s: {_SNAPSHOT_TITLES[name]}",
                             note="colours: height of the deformed mid-surface; the grooves are on the face that "
                                  "was up (+z) as made")


def run_fig5c(ctx) -> CaseResult:
    design = petal_design()
    run = ctx.simulate3d(design, _settings(FRAMES), f"3D frangipani petal at half size (20 mm), 0-{SWELL:.0f} s "
                                                    f"swelling, {SWELL:.0f}-{SWELL + DESWELL:.0f} s drying",
                         extract=petal_bending)
    bad = _failed("fig5c-petal", [run])
    if bad:
        return bad
    ex = run.get("extra", {})
    if "bending" not in ex:
        return CaseResult("fig5c-petal", "failed", f"the petal's mid-surface could not be measured: {ex.get('error')}",
                          why="measure failed", runs=[_run_line(run)])
    t, k = np.asarray(ex["times"], float), np.asarray(ex["bending"], float)
    m = rises_returns_reverses(t, k, SWELL)
    ok = m["rises"] and m["reverses"]
    ours = (f"the petal's middle ({PATCH:g} mm patch at {CENTRE} mm) "
            + ("bends toward its grooves while swelling" if m["rises"] else "does not bend toward its grooves while swelling")
            + f", at most {m['peak_per_mm']:+.3g} /mm at {m['time_of_peak_s']:.0f} s, and "
            + (f"the other way after the switch to air, {m['min_after_switch_per_mm']:+.3g} /mm at {m['time_of_min_s']:.0f} s"
               if m["reverses"] else f"stays at or above {m['min_after_switch_per_mm']:+.3g} /mm after the switch to air"))
    why = ("swelling and drying bend it to opposite sides, as Fig. 5C's petal and the Fig. 1A strips"
           if ok else "missing: " + ", ".join(s for s in ("rises", "reverses") if not m[s]))
    why += (f"; a reduced petal (half size, 3 grooves, our outline: Fig. S5 is not in the text) on coarse tetrahedra "
            f"(bulk {SIZE_3D:g} mm, grooves {GROOVE_SIZE:g} mm: fewer than two elements across the 0.5 mm grooves, so "
            "the bending's size is not converged; its sign is the claim). The paper's petal bends \"downward when swelling\" in "
            "its photograph, which does not say which face is up")
    png = plots.histories(ctx.out, "fig5c_petal.png", [("patch at the petal's middle", t, k)],
                          vlines=[(SWELL, "solvent -> air")], ylabel=r"signed bending $k$ [1/mm]",
                          title="Fig. 5C: PDMS frangipani petal (half size), swell then dry")
    pngs = [png] + [_snapshot_png(ctx, name, snap) for name, snap in ex.get("snapshots", {}).items()]
    return CaseResult("fig5c-petal", "match" if ok else "reversed", ours, why,
                      numbers={**m, "times_s": t.tolist(), "bending_per_mm": k.tolist()}, runs=[_run_line(run)],
                      plots=pngs)


CASES = [
    Case("fig5c-petal", "Fig. 5C",
         "A PDMS frangipani petal with radial grooves bends one way when swelling (toward its grooves, as the "
         "Fig. 1A strips) and the opposite way when deswelling, as all three Fig. 5 samples", run_fig5c, three_d=True, order=56),
]
