"""``groovemorph analyze``'s engine: the measures that apply to a result's design, as a
JSON-ready dict, plus PNG plots. Pure functions of an opened results folder."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import __version__

from .cone import frustum_measures, sector_polar
from .curvature import bottom_outline_indices, circle_fit_curvature, end_tangent_measure, mirrored_outline
from .design_info import describe
from .helix import fit_helix, strip_centreline
from .outline import measured_outline, measurement_vertices
from .screw import screw_helix
from .regions import region_averages, strip_regions
from .results import Results, ResultsError, read_curvature_csv
from .surface import curvature_stats, mid_surface, surface_curvatures, vertex_areas
from .swelling import diffusion_time, disk_radii

__all__ = ["analyze_results", "write_plots", "json_safe"]

_MAX_FIT_FRAMES = 40   # helix/cone fits per series (evenly subsampled beyond)


def json_safe(obj):
    """Recursively turn numpy values into Python ones and non-finite floats into None."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


class _Frames:
    """Frames of a results folder, read on demand (one kept): large 3D results need not fit
    in memory all at once."""

    def __init__(self, res: Results):
        self.res = res
        self._cache = (None, None)

    def __len__(self):
        return len(self.res.frames)

    def __getitem__(self, i):
        i = range(len(self))[i]
        if self._cache[0] != i:
            self._cache = (i, self.res.frame(i))
        return self._cache[1]

    def __iter__(self):
        return (self[i] for i in range(len(self)))


def _subsample(n, k=_MAX_FIT_FRAMES):
    return list(range(n)) if n <= k else sorted(set(np.linspace(0, n - 1, k).round().astype(int).tolist()))


def _cells(frame):
    if "tetra" in frame.cells:
        return 3, frame.cells["tetra"]
    if "triangle" in frame.cells:
        return 2, frame.cells["triangle"]
    raise ResultsError(f"{frame.path.name}: no triangle or tetra cells")


def _peak(times, values, lowest=False):
    """(value, time) of the largest signed value (``lowest``: the smallest), as summary.json's
    peak_curvature_per_mm and min_curvature_per_mm (until 0.8.3 the largest |value|: a strip
    that only bends backwards read its negative extreme as its "peak" here, 0 in the summary)."""
    v = np.asarray(values, dtype=float)
    if not np.any(np.isfinite(v)):
        return None, None
    i = int(np.nanargmin(v) if lowest else np.nanargmax(v))
    return float(v[i]), float(times[i])


def _section_outline(frame, idx):
    """(outline node ids, dense?) of a 2D section: with quadratic cells (frames since 0.4) the
    face's vertices and edge midpoints alternate along it and the P2 field is sampled densely
    there (analysis/outline.py); otherwise (older frames) the vertex polyline."""
    if "triangle6" not in frame.cells:
        return idx, False
    corners = np.zeros(len(frame.points), dtype=bool)
    corners[np.unique(frame.cells["triangle6"][:, :3])] = True
    pattern = corners[idx]
    if len(idx) % 2 == 1 and len(idx) >= 3 and pattern[0::2].all() and not pattern[1::2].any():
        return idx, True
    return idx[corners[idx]], False


def _corner_mask(frame):
    """True at the mesh vertices (corners of the quadratic cells), False at edge midpoints."""
    for quadratic, k in (("tetra10", 4), ("triangle6", 3)):
        if quadratic in frame.cells:
            corners = np.zeros(len(frame.points), dtype=bool)
            corners[np.unique(frame.cells[quadratic][:, :k])] = True
            return corners
    return np.ones(len(frame.points), dtype=bool)


def _solid_outline(frame, face):
    """(outline node ids, dense?, tol) of a 3D strip: the solver's measurement line
    (analysis.outline.measurement_vertices, shared with solve/measure.py), its vertices and
    the edge midpoints between them alternating along it when the cells are quadratic (the P2
    field sampled densely, as curvature.csv does), else its vertices; the mid-line proxy of a
    face without a straight edge at y = min is measured as a vertex polyline, as the solver does."""
    p = frame.points
    corners = np.flatnonzero(_corner_mask(frame))
    z = p[corners, 2]
    vid, tol, proxy = measurement_vertices(p[corners], z.min() if face == "bottom" else z.max())
    verts = corners[vid]
    if len(verts) < 3:
        raise ResultsError(f"{frame.path.name}: the {face} face's measurement line has {len(verts)} vertices")
    if proxy:
        return verts, False, tol
    # the nodes on the line (vertices and midpoints), ordered along it: dense if they alternate
    line = np.flatnonzero((np.abs(p[:, 2] - p[verts[0], 2]) < tol) & (np.abs(p[:, 1] - p[verts[0], 1]) < tol))
    line = line[np.argsort(p[line, 0])]
    is_vertex = np.isin(line, verts)
    if len(line) == 2 * len(verts) - 1 and is_vertex[0::2].all() and not is_vertex[1::2].any():
        return line, True, tol
    return verts, False, tol


#: cross-check of the analyze series against curvature.csv: |difference| <= this absolute
#: floor + this fraction of |curvature.csv| (the csv's 9 significant digits round to 5e-9
#: relative; the measures are the same code on the same field, docs in _strip_series)
CSV_ATOL_PER_MM = 1e-9
CSV_RTOL = 1e-8


def _csv_check(res, times, k_end, notes, k_mean=None):
    """Compare the series with curvature.csv at the frames whose time is a csv row (frames
    are written at accepted steps; a frame time that is not a row is left out, not
    interpolated). A csv written before 0.8 (summary's ``curvature_measure`` 3) holds the mean
    curvature between the end lines: it is compared with ``k_mean`` instead, and said so.
    Returns the report keys (empty without a usable csv)."""
    try:
        csv = read_curvature_csv(res.path)
    except ResultsError as exc:
        notes.append(str(exc))
        return {}
    if not csv or "time_s" not in csv or "curvature_per_mm" not in csv or not len(csv["time_s"]):
        return {}
    ct, ck = np.asarray(csv["time_s"]), np.asarray(csv["curvature_per_mm"])
    measure = ((res.summary or {}).get("solver") or {}).get("curvature_measure")
    old = measure == 3 and k_mean is not None
    if old:
        k_end = k_mean
        notes.append("curvature.csv was written by groovemorph 0.4-0.7 (curvature measure 3: the end lines' angle "
                     "over their tangent points' distance, ~5 % above this version's angle over the length): its "
                     "peak and the cross-check are in that measure")
    i_peak, i_min = int(np.nanargmax(ck)), int(np.nanargmin(ck))
    extremes = {"peak_curvature_csv_per_mm": float(ck[i_peak]), "time_of_peak_csv_s": float(ct[i_peak]),
                "min_curvature_csv_per_mm": float(ck[i_min]), "time_of_min_csv_s": float(ct[i_min]),
                "curvature_csv_measure": measure}
    diffs, refs = [], []
    for t, k in zip(times, k_end):
        j = int(np.argmin(np.abs(ct - t)))
        if abs(ct[j] - t) <= 1e-8 * max(1.0, abs(t)) and math.isfinite(ck[j]):
            diffs.append(abs(k - ck[j]))
            refs.append(abs(ck[j]))
    if not diffs:
        notes.append("curvature.csv has no row at the frame times: no cross-check")
        return extremes
    diffs, refs = np.array(diffs), np.array(refs)
    tol = CSV_ATOL_PER_MM + CSV_RTOL * refs
    i = int(np.argmax(diffs - tol))
    out = {**extremes,
           "max_abs_diff_vs_curvature_csv_per_mm": float(diffs.max()),
           "curvature_csv_tolerance_per_mm": float(CSV_ATOL_PER_MM + CSV_RTOL * refs.max()),
           "frames_compared_with_curvature_csv": len(diffs),
           "agrees_with_curvature_csv": bool(np.all(diffs <= tol))}
    if not out["agrees_with_curvature_csv"]:
        out["csv_warning"] = (f"analyze's curvature differs from curvature.csv (the solver's measure) by up to "
                              f"{diffs.max():.3g} 1/mm (tolerance {tol[i]:.3g} 1/mm): the frames and "
                              f"curvature.csv do not measure the same outline (older results, edited files?)")
    return out


def _strip_series(res, frames, dim, info, notes):
    """Bending curvature of every frame, measured on the solver's measurement line the way
    the solver measures it (solve/measure.py), so the series reproduces curvature.csv to its
    9 digits: 2D the flat-face outline, 3D the flat face's edge at y = min seen from the side
    (its (x, z) coordinates), both with the P2 field sampled densely along the edges
    (quadratic frames) and mirrored about the symmetry plane of a half/quarter model.

    (Until 0.6.2 the 3D series came from the x-binned mean of the whole flat face projected on
    its least-squares plane: on an unstructured mesh the bin means scatter across the width
    (~0.25 mm on the Movie S2 strip) far more than a nearly flat strip bends, so that "plane"
    was the face itself, and the measure read the in-plane zig-zag, with a sign set by
    round-off: -0.0094 1/mm on the flat frame 0.)"""
    side = info.side
    face = "bottom" if side == 1 else "top"
    f0 = frames[0]
    pts = f0.points if dim == 3 else f0.points[:, :2]
    # a half/quarter model: measure the whole strip's mirrored outline, as curvature.csv does
    plane = info.length / 2.0 if info.symmetry_x and info.length else None
    if dim == 2:
        idx = bottom_outline_indices(pts, face=face)
        idx, dense = _section_outline(f0, idx)
        cols, tol = [0, 1], 1e-6 * (plane or 1.0)
    else:
        idx, dense, tol = _solid_outline(f0, face)
        cols = [0, 2]   # the side view: the (x, z) plane
    times, k_end, k_fit, angle, k_mean = [], [], [], [], []
    for fr in frames:
        if len(fr.points) != len(f0.points):
            raise ResultsError(f"{fr.path.name}: the mesh changes between frames")
        u = fr.displacement
        ref = fr.points[idx][:, cols]
        cur = ref + u[idx][:, cols]
        if dense:   # the P2 field along the face, as curvature.csv measures it
            line = measured_outline(ref, cur, plane, tol=tol)
        else:
            line = cur if plane is None else mirrored_outline(cur, plane, tol=tol)
        m = end_tangent_measure(line, side)
        times.append(fr.time)
        k_end.append(m.curvature)
        angle.append(m.bending_angle)
        k_mean.append(m.mean_curvature)
        k_fit.append(circle_fit_curvature(line, side))
    out = {"side": side, "outline_face": face, "time_s": times, "curvature_per_mm": k_end,
           "curvature_fit_per_mm": k_fit, "bending_angle_rad": angle,
           "mean_curvature_per_mm": k_mean,   # between the end lines' tangent points: exact on arcs
           "outline": ("flat-face outline" if dim == 2 else f"{face} face edge at y = min, (x, z)")
                      + (", P2 sampled densely" if dense else ", vertex polyline")
                      + (", mirrored at the symmetry plane" if plane is not None else "")}
    out["peak_curvature_per_mm"], out["time_of_peak_s"] = _peak(times, k_end)
    out["peak_curvature_fit_per_mm"], _ = _peak(times, k_fit)
    out["min_curvature_per_mm"], out["time_of_min_s"] = _peak(times, k_end, lowest=True)
    out["final_curvature_per_mm"] = k_end[-1]
    out.update(_csv_check(res, times, k_end, notes, k_mean))
    return out


def _helix_series(frames, sel):
    out = {"time_s": [], "pitch_mm": [], "radius_mm": [], "gamma_rad": [], "loops": [], "kappa_b_per_mm": []}
    for i in _subsample(len(frames)):
        fr = frames[i]
        h = fit_helix(strip_centreline(fr.points, fr.displacement))
        for key, val in (("time_s", fr.time), ("pitch_mm", h.pitch), ("radius_mm", h.radius),
                         ("gamma_rad", h.gamma), ("loops", h.loops), ("kappa_b_per_mm", h.kappa_b)):
            out[key].append(val)
    h = fit_helix(strip_centreline(sel.points, sel.displacement))
    return out, h


def _helix_block(frames, sel, info):
    series, h = _helix_series(frames, sel)
    block = {"time_s": sel.time, "fit": h.to_dict(), "series": series}
    periods = [g.period_along_x for g in info.grooves if g.period_along_x]
    try:   # sections whole groove periods apart (analysis.screw): well posed below a full turn
        block["screw"] = screw_helix(sel.points, sel.displacement, tets=sel.cells.get("tetra"),
                                     period=periods[0] if periods else None).to_dict()
    except ValueError as exc:
        block["screw"] = None
        block.setdefault("notes", []).append(f"no screw measure: {exc}")
    betas = [g.angle for g in info.grooves if g.pattern == "parallel"]
    if betas and math.isfinite(h.radius):
        beta = betas[0]
        gbar = math.pi / 2 - beta
        k = h.kappa_b
        L = h.arc_length
        # Eq. 1 with the fitted developed curvature: ideal angle, the pitch it implies, loops
        block["eq1"] = {"beta_rad": beta, "gamma_bar_rad": gbar, "gamma_fit_rad": h.gamma,
                        "kappa_b_per_mm": k, "centreline_length_mm": L,
                        "loops_eq1": L * k / (2 * math.pi), "loops_fit": h.loops,
                        "pitch_eq1_gamma_bar_mm": 2 * math.pi / k * math.sin(gbar) if k else None,
                        "pitch_eq1_gamma_fit_mm": 2 * math.pi / k * math.sin(h.gamma) if k else None,
                        "pitch_fit_mm": h.pitch}
    return block


def _face_nodes(points, face):
    z = points[:, 2]
    tol = 1e-6 * float(np.ptp(points, axis=0).max())
    return np.flatnonzero(z <= z.min() + tol) if face == "bottom" else np.flatnonzero(z >= z.max() - tol)


def _cone_block(frames, sel, info):
    face = "bottom" if info.side == 1 else "top"
    idx = _face_nodes(sel.points, face)
    s, th = sector_polar(sel.points[idx], info.angle)
    series = {"time_s": [], "height_centre_mm": [], "height_edge_mm": [], "alpha_fit_rad": []}
    for i in _subsample(len(frames)):
        fr = frames[i]
        m = frustum_measures(fr.deformed[idx], s, th, info.angle)
        series["time_s"].append(fr.time)
        series["height_centre_mm"].append(m.height_centre)
        series["height_edge_mm"].append(m.height_edge)
        series["alpha_fit_rad"].append(m.cone.alpha)
    m = frustum_measures(sel.deformed[idx], s, th, info.angle)
    return {"time_s": sel.time, "face": face, "measures": m.to_dict(), "series": series}


def _surface_block(sel, info, outdir):
    tet = sel.cells["tetra"]
    z_mid = None
    if info.thickness and info.grooves:
        lo, hi = info.max_depth["bottom"], info.thickness - info.max_depth["top"]
        if hi > lo:
            z_mid = float(sel.points[:, 2].min()) + 0.5 * (lo + hi)
    ms = mid_surface(sel.points, sel.displacement, tet, z_mid=z_mid)
    c = surface_curvatures(ms.points, ms.triangles)
    w = vertex_areas(ms.points, ms.triangles)
    block = {"time_s": sel.time, "z_mid_mm": ms.z_mid, "face": ms.face, "vertices": len(ms.points),
             "gaussian_curvature_per_mm2": curvature_stats(c.K, w),
             "mean_curvature_per_mm": curvature_stats(c.H, w),
             "note": "H sign: normals towards the as-made top face, H < 0 where the top face is concave"}
    if outdir is not None:
        import meshio

        f = Path(outdir) / "analysis_surface.vtu"
        try:
            meshio.write(f, meshio.Mesh(ms.points, [("triangle", ms.triangles)],
                                        point_data={"gaussian_curvature": c.K, "mean_curvature": c.H,
                                                    "reference": ms.reference}))
            block["file"] = f.name
        except OSError as exc:   # a full disk: the measures stand, the file is not written (nor half of it)
            block["file_error"] = f"{f.name}: {exc.strerror or exc}"
            try:
                f.unlink(missing_ok=True)
            except OSError:
                pass
    return block


def _disk_block(frames, info):
    c = info.disk_centre
    out = {"time_s": [], "R_over_R0": []}
    for fr in frames:
        R0, R = disk_radii(fr.points, fr.displacement, c)
        out["time_s"].append(fr.time)
        out["R_over_R0"].append(R / R0)
    if info.thickness and info.diffusivity:
        tau = diffusion_time(info.thickness, info.diffusivity)
        out["tau_s"] = tau
        out["t_over_tau"] = [t / tau for t in out["time_s"]]
    return out


def _regions_block(frames, info, dim):
    f0 = frames[0]
    cells = _cells(f0)[1]
    side = "bottom" if info.side == -1 else "top"
    depth = max(info.max_depth.values()) if info.grooves else 0.0
    pts = f0.points[:, :2] if dim == 2 else f0.points
    plane = info.length / 2.0 if info.symmetry_x and info.length else None
    regions = strip_regions(pts, cells, groove_depth=depth if depth > 0 else 1e-9, side=side, symmetry_x=plane)
    if depth <= 0 or info.inclined:   # protrusions are x-intervals only for grooves across x
        regions.pop("protrusion_centre", None)
    out = {"time_s": [fr.time for fr in frames]}
    for field in ("polymer_fraction", "swelling_ratio"):
        if field not in f0.point_data:
            continue
        vals = {name: [] for name in regions}
        for fr in frames:
            avg = region_averages(pts, np.asarray(fr.point_data[field], dtype=float).ravel(), regions, cells)
            for name, v in avg.items():
                vals[name].append(v)
        out[field] = vals
    return out if len(out) > 1 else None


def analyze_results(res: Results, time: float | None = None, outdir=None) -> dict:
    """All measures that apply to the design of the opened results folder ``res``:
    strips (2D, or 3D rectangles without inclined grooves): curvature vs time and its peak;
    3D strips with inclined grooves on one face: helix fit (at the selected frame) and vs time
    (at most 40 frames); annulus sectors (3D): cone heights; any 3D: K/H statistics of the mid-surface
    (written to ``outdir``/analysis_surface.vtu if outdir is given); disks: R/R0 vs t and
    t/tau; strips with grooves: polymer fraction in the Fig. 1E regions.

    The selected frame (``selected_frame``, ``selected_time_s``) is the one at ``time`` [s]
    (the nearest one, with a note, between frames; ResultsError outside the frames' time
    range) or the last; the single-frame measures are taken there and the series hold it at
    index ``selected_frame``. ``res`` may also be the folder's path (opened with open_results)."""
    if not isinstance(res, Results):
        from .results import open_results

        res = open_results(res)   # a path: one ResultsError if it is no results folder
    if not res.frames:
        raise ResultsError(f"{res.path}: no frames (fields.pvd missing or empty)")
    info = describe(res.design)
    frames = _Frames(res)
    index = res.frame_index(time)
    sel = frames[index]
    dim = res.dim or _cells(frames[0])[0]
    notes = list(res.notes)
    out = {"results": str(res.path), "dim": dim, "frames": len(frames), "selected_time_s": sel.time,
           "selected_frame": index, "requested_time_s": time,
           "design": {"outline": info.outline, "grooves": len(info.grooves), "side": info.side,
                      "inclined": info.inclined, "double_sided": info.double_sided},
           "measures": {}, "notes": notes, "version": __version__}
    if time is not None and abs(sel.time - time) > 1e-8 * max(1.0, abs(time)):
        out["selection_note"] = f"no frame at t = {time:.6g} s: the nearest one, t = {sel.time:.6g} s"
    status = (res.summary or {}).get("status")
    if status in ("failed", "interrupted"):
        notes.append(f"simulation {status}: {res.summary.get('error')}; analysing the frames written")
    elif not res.summary:   # a process killed outright writes none
        notes.append("no summary.json: the run may not have finished (killed?); analysing the frames written")
    meas = out["measures"]
    is_strip = info.outline in ("rectangle", "unknown") and not info.is_disk
    if is_strip and (dim == 2 or not info.inclined):
        meas["strip_curvature"] = _strip_series(res, frames, dim, info, notes)
    if dim == 3 and info.outline == "rectangle" and info.inclined and not info.double_sided:
        meas["helix"] = _helix_block(frames, sel, info)
    if dim == 3 and info.outline == "annulus_sector" and info.angle and not info.is_disk:
        meas["cone"] = _cone_block(frames, sel, info)
    if info.is_disk and dim == 3:
        meas["disk_swelling"] = _disk_block(frames, info)
    if is_strip and info.grooves:
        reg = _regions_block(frames, info, dim)
        if reg:
            meas["regions"] = reg
    if dim == 3:
        meas["surface"] = _surface_block(sel, info, outdir)
        if "file_error" in meas["surface"]:
            notes.append(f"the mid-surface file could not be written ({meas['surface']['file_error']})")
    return json_safe(out)


#: every PNG write_plots may write (a new analysis removes the earlier one's first)
PLOT_FILES = ("curvature_vs_time.png", "helix_pitch_vs_time.png", "cone_height_vs_time.png", "disk_swelling.png",
              "regions_polymer_fraction.png")
#: helix_pitch_vs_time.png leaves out frames with fewer loops (a nearly flat strip's pitch diverges)
HELIX_PLOT_MIN_LOOPS = 0.02


def write_plots(report: dict, outdir) -> list[str]:
    """PNG plots of the time series in ``report`` into ``outdir``; returns the file names."""
    from ..viz.figure import subplots

    outdir = Path(outdir)
    files = []
    meas = report.get("measures", {})

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(outdir / name, dpi=110)
        files.append(name)

    sc = meas.get("strip_curvature")
    if sc:
        fig, ax = subplots(figsize=(5.5, 3.6))
        ax.plot(sc["time_s"], sc["curvature_per_mm"], "o-", ms=3, label="end tangents (paper)")
        ax.plot(sc["time_s"], sc["curvature_fit_per_mm"], "--", label="circle fit")
        ax.axhline(0, color="0.7", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(r"$\kappa_b$ [1/mm] (> 0: grooved face concave)")
        ax.legend()
        save(fig, "curvature_vs_time.png")
    hx = meas.get("helix")
    if hx and hx["series"]["time_s"]:
        # frames that barely coil (the flat strip at t = 0: a pitch of ~1e5 mm) are left out
        ser = hx["series"]
        keep = [(t, p) for t, p, n in zip(ser["time_s"], ser["pitch_mm"], ser["loops"])
                if p is not None and n is not None and math.isfinite(p) and abs(n) >= HELIX_PLOT_MIN_LOOPS]
        fig, ax = subplots(figsize=(5.5, 3.6))
        if keep:
            ax.plot([t for t, _ in keep], [p for _, p in keep], "o-", ms=3, label="centre-line fit")
            size = sorted(abs(p) for _, p in keep if p)
            if size and size[-1] > 10 * abs(keep[-1][1] or size[-1]):   # early frames far above the last
                ax.set_yscale("symlog", linthresh=max(abs(keep[-1][1]), 1e-3))   # linear up to the last pitch
        eq1 = (hx.get("eq1") or {}).get("pitch_eq1_gamma_fit_mm")
        if eq1 is not None and math.isfinite(eq1):
            ax.axhline(eq1, ls="--", color="0.4", label=f"Eq. 1 at t = {hx['time_s']:.0f} s (fitted kappa_b, gamma)")
        ax.axhline(0, color="0.8", lw=0.6)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("helix pitch p [mm]")
        ax.set_title(f"helix pitch (frames with at least {HELIX_PLOT_MIN_LOOPS:g} loops)", fontsize=9)
        ax.legend(fontsize=8)
        save(fig, "helix_pitch_vs_time.png")
    cn = meas.get("cone")
    if cn:
        fig, ax = subplots(figsize=(5.5, 3.6))
        ax.plot(cn["series"]["time_s"], cn["series"]["height_centre_mm"], "o-", ms=3, label=r"centre $\theta_a/2$")
        ax.plot(cn["series"]["time_s"], cn["series"]["height_edge_mm"], "s-", ms=3, label=r"edge $\theta=0$")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("frustum height [mm]")
        ax.legend()
        save(fig, "cone_height_vs_time.png")
    dk = meas.get("disk_swelling")
    if dk:
        fig, ax = subplots(figsize=(5.5, 3.6))
        x = dk.get("t_over_tau") or dk["time_s"]
        ax.plot(x, dk["R_over_R0"], "o-", ms=3)
        ax.set_xlabel(r"$t/\tau$" if "t_over_tau" in dk else "t [s]")
        ax.set_ylabel(r"$R/R_0$")
        save(fig, "disk_swelling.png")
    rg = meas.get("regions")
    if rg and "polymer_fraction" in rg:
        fig, ax = subplots(figsize=(5.5, 3.6))
        for name, vals in rg["polymer_fraction"].items():
            ax.plot(rg["time_s"], vals, label=name.replace("_", " "))
        ax.set_xlabel("t [s]")
        ax.set_ylabel(r"polymer fraction $\phi$")
        ax.legend()
        save(fig, "regions_polymer_fraction.png")
    return files
