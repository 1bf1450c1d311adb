"""Rendered snapshots of the morphed shape coloured by polymer fraction (from a results folder).

2D sections are drawn as deformed triangle meshes; 3D results as their deformed boundary
(surface triangles seen from a fixed camera, since 0.8). Frames come from DIR/fields.pvd.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.tri import Triangulation

from ..io.frames import read_vtu
from .figure import figure, subplots


#: a quadratic triangle (corners 0-2, midpoints 3: 01, 4: 12, 5: 20) drawn as 4 flat ones
_SPLIT6 = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])


def _frame(out, name):
    """The frame and its triangles to draw (quadratic ones split in 4, so curved edges show)."""
    m = read_vtu(Path(out) / name)
    tris = [c.data for c in m.cells if c.type == "triangle"]
    tris += [c.data[:, _SPLIT6].reshape(-1, 3) for c in m.cells if c.type == "triangle6"]
    return m, (np.vstack(tris) if tris else None)


def pick_frames(frames, times):
    """The frames closest to each requested time."""
    ft = np.array([t for t, _ in frames])
    return [frames[int(np.argmin(np.abs(ft - t)))] for t in times]


def _default_times(s, frames):
    """(time, label) of the frames to draw by default: the peak, the most negative curvature
    (when the bending reversed: analysis.results.bending_reversed) and the end."""
    picks = []
    if s.get("time_of_peak_s") is not None:
        picks.append((s["time_of_peak_s"], "peak curvature"))
    from ..analysis.results import bending_reversed

    if s.get("time_of_min_s") is not None and bending_reversed(s):
        picks.append((s["time_of_min_s"], "most negative curvature"))
    picks.append((frames[-1][0], "end"))
    out = {}
    for t, label in picks:
        out.setdefault(round(t, 6), label)
    return sorted(out.items())


def _title(t_frame, want, label):
    parts = [label] if label else []
    if abs(t_frame - want) > 1e-6 * max(1.0, abs(want)):   # between frames: say which time was asked
        parts.append(f"the frame nearest {want:.6g} s")
    return f"t = {t_frame:.1f} s" + (f" ({', '.join(parts)})" if parts else "")


def _checked(out, times, field):
    """The results folder's frames and summary, with ``times`` inside the frames' range and
    ``field`` among the frames' fields (a ResultsError naming what there is otherwise)."""
    import os

    from ..analysis.results import ResultsError, open_results

    res = open_results(out)   # a missing folder or fields.pvd: one line
    if not res.frames:
        raise ResultsError(f"{out}: no frames to draw (fields.pvd missing or empty)")
    if not res.summary:
        raise ResultsError(f"{out}: no summary.json (the run may not have finished)")
    for t in times or ():
        res.frame_index(t)    # outside the frames: ResultsError naming their range
    fields = list(res.frame(0).point_data)
    if field not in fields:
        raise ResultsError(f"snapshot field {field!r} is not in the frames: {', '.join(fields)}")
    frames = [(t, os.path.relpath(p, out)) for t, p in res.frames]   # names in the folder, as _frame joins them
    return frames, res.summary


def snapshot_sheet(out, times=None, path=None, zoom=None, field="polymer_fraction"):
    """Deformed snapshots at ``times`` (default: peak, most negative curvature, end), coloured
    by ``field``: 2D sections as a column of deformed meshes; 3D results (see
    :func:`snapshot_3d`) as their deformed boundary. ``zoom`` = (xmin, xmax, zmin, zmax) in
    reference mm draws a close-up of a 2D section instead. A time between frames draws the
    nearest frame and says so in its title; a time outside the frames, an unknown field or a
    folder that is no results folder is a ResultsError."""
    frames, s = _checked(out, times, field)
    sym = s.get("design", {}).get("symmetry", {})
    half_x = bool(sym.get("x"))
    picks = _default_times(s, frames) if times is None else [(t, "") for t in times]
    chosen = pick_frames(frames, [t for t, _ in picks])
    if s.get("dim") == 3:
        return snapshot_3d(out, chosen, picks, path, field, sym)
    n = len(chosen)
    fig, axes = subplots(n, 1, figsize=(7.0, (2.4 if zoom else 1.7) * n + 0.8), dpi=130, squeeze=False,
                             layout="constrained")
    vmin, vmax = None, None
    data = []
    for t, name in chosen:
        m, tri = _frame(out, name)
        if tri is None:
            raise ValueError("snapshot_sheet: no triangles in this frame (a 3D results folder without dim in summary.json?)")
        ref = m.points
        p = ref[:, :2] + m.point_data["displacement"][:, :2]
        v = m.point_data[field]
        if half_x:  # mirror the half model about its symmetry plane x = max reference x
            xs = ref[:, 0].max()
            n0 = len(p)
            ref = np.vstack([ref, ref * [-1, 1, 1] + [2 * xs, 0, 0]])
            p = np.vstack([p, p * [-1, 1] + [2 * xs, 0]])
            v = np.concatenate([v, v])
            tri = np.vstack([tri, tri[:, ::-1] + n0])
        data.append((t, ref, p, tri, v))
        vmin = v.min() if vmin is None else min(vmin, v.min())
        vmax = v.max() if vmax is None else max(vmax, v.max())
    for k, (ax, (t, ref, p, tri, v), (want, label)) in enumerate(zip(axes[:, 0], data, picks)):
        keep = np.ones(len(tri), bool)
        if zoom is not None:
            c = ref[tri, :2]  # elements whose three vertices lie in the zoom box
            keep = np.all((c[..., 0] >= zoom[0]) & (c[..., 0] <= zoom[1]) & (c[..., 1] >= zoom[2]) & (c[..., 1] <= zoom[3]),
                          axis=1)
        tr = Triangulation(p[:, 0], p[:, 1], tri[keep])
        pc = ax.tripcolor(tr, v, shading="gouraud", cmap="viridis", vmin=vmin, vmax=vmax)
        if zoom is not None:
            ax.triplot(tr, lw=0.15, color="w", alpha=0.5)
            used = np.unique(tri[keep])
            pad = 0.05 * np.ptp(p[used], axis=0).max()
            ax.set_xlim(p[used, 0].min() - pad, p[used, 0].max() + pad)
            ax.set_ylim(p[used, 1].min() - pad, p[used, 1].max() + pad)
        ax.set_aspect("equal")
        ax.set_title(_title(t, want, label), fontsize=8)
        ax.set_ylabel("z [mm]", fontsize=7)
        if k == n - 1:
            ax.set_xlabel("x [mm]", fontsize=7)
        ax.tick_params(labelsize=6)
    fig.colorbar(pc, ax=axes[:, 0].tolist(), shrink=0.8, label=_LABELS.get(field, field))
    if path is not None:
        fig.savefig(path, bbox_inches="tight", pad_inches=0.05)   # no axis label cut at the edge
    return fig


_LABELS = {"polymer_fraction": "polymer fraction φ"}


def _boundary_faces(tets):
    """The boundary triangles (faces of one tetrahedron only) of corner-node tetrahedra (n, 4)."""
    faces = np.vstack([tets[:, [0, 2, 1]], tets[:, [0, 1, 3]], tets[:, [0, 3, 2]], tets[:, [1, 2, 3]]])
    key = np.sort(faces, axis=1)
    _, index, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[index[counts == 1]]


def _mirrored(p, v, faces, axis, plane):
    n0 = len(p)
    q = p.copy()
    q[:, axis] = 2.0 * plane - q[:, axis]
    return np.vstack([p, q]), np.concatenate([v, v]), np.vstack([faces, faces[:, ::-1] + n0])


def snapshot_3d(out, chosen, picks, path=None, field="polymer_fraction", symmetry=None):
    """3D results: the deformed boundary of each chosen frame, its triangles coloured by the
    mean of ``field`` at their corners and shaded by their tilt to a light, seen from one
    camera (elevation 25 deg, azimuth -60 deg), equal axes in mm; half and quarter models
    mirrored about their symmetry planes (the reference maximum x / y)."""
    from matplotlib import cm, colormaps, colors
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    symmetry = symmetry or {}
    shapes, vmin, vmax = [], None, None
    for _, name in chosen:
        m = read_vtu(Path(out) / name)
        tets = [c.data[:, :4] for c in m.cells if c.type in ("tetra", "tetra10")]
        if not tets:
            raise ValueError(f"snapshot_3d: {name} has no tetrahedra")
        faces = _boundary_faces(np.vstack(tets))
        ref = np.asarray(m.points, float)
        p = ref + np.asarray(m.point_data["displacement"], float)[:, :3]
        v = np.asarray(m.point_data[field], float)
        for axis, key in ((0, "x"), (1, "y")):
            if symmetry.get(key):
                plane = ref[:, axis].max()
                on_plane = np.abs(ref[:, axis] - plane) <= 1e-9 * max(1.0, abs(plane))
                faces = faces[~on_plane[faces].all(axis=1)]   # the cut face: inside once mirrored
                ref = np.vstack([ref, ref])
                p, v, faces = _mirrored(p, v, faces, axis, plane)   # the plane stays in place
        shapes.append((p, v, faces))
        drawn = v[np.unique(faces)]   # the colour scale of what is seen: the boundary's values, not the core's
        vmin = drawn.min() if vmin is None else min(vmin, drawn.min())
        vmax = drawn.max() if vmax is None else max(vmax, drawn.max())
    n = len(shapes)
    fig = figure(figsize=(4.2 * n + 1.0, 3.8), dpi=130, layout="constrained")
    norm = colors.Normalize(vmin, vmax)
    cmap = colormaps["viridis"]
    light = np.array([-0.4, -0.5, 0.77])
    light /= np.linalg.norm(light)
    axes = []
    for k, ((p, v, faces), (t, _), (want, label)) in enumerate(zip(shapes, chosen, picks)):
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        tri = p[faces]
        nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-300)
        shade = 0.55 + 0.45 * np.abs(nrm @ light)
        rgba = cmap(norm(v[faces].mean(axis=1)))
        rgba[:, :3] *= shade[:, None]
        ax.add_collection3d(Poly3DCollection(tri, facecolors=rgba, edgecolors="none"))
        lo, hi = p.min(axis=0), p.max(axis=0)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(np.maximum(hi - lo, 1e-3 * (hi - lo).max()))
        ax.view_init(elev=25, azim=-60)
        for axis, ticks in ((ax.xaxis, 6), (ax.yaxis, 3), (ax.zaxis, 3)):   # the thin axes: few ticks, no overlap
            axis.set_major_locator(MaxNLocator(ticks))
        ax.set_xlabel("x [mm]", fontsize=6, labelpad=2)
        ax.set_ylabel("y [mm]", fontsize=6, labelpad=2)
        ax.set_zlabel("z [mm]", fontsize=6, labelpad=2)
        ax.tick_params(labelsize=5, pad=0)
        ax.set_title(_title(t, want, label), fontsize=8)
        axes.append(ax)
    fig.colorbar(cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.6, pad=0.14, label=_LABELS.get(field, field))
    if path is not None:
        fig.savefig(path, bbox_inches="tight", pad_inches=0.05)
    return fig
