"""Rendered snapshots of the morphed shape coloured by polymer fraction (from a results folder).

2D sections are drawn as deformed triangle meshes; 3D results as their deformed boundary
(surface triangles seen from a fixed camera). Frames come from DIR/fields.pvd.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import meshio  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.tri import Triangulation  # noqa: E402

from ..io.frames import read_pvd  # noqa: E402


#: a quadratic triangle (corners 0-2, midpoints 3: 01, 4: 12, 5: 20) drawn as 4 flat ones
_SPLIT6 = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])


def _frame(out, name):
    """The frame and its triangles to draw (quadratic ones split in 4, so curved edges show)."""
    m = meshio.read(Path(out) / name)
    tris = [c.data for c in m.cells if c.type == "triangle"]
    tris += [c.data[:, _SPLIT6].reshape(-1, 3) for c in m.cells if c.type == "triangle6"]
    return m, (np.vstack(tris) if tris else None)


def pick_frames(frames, times):
    """The frames closest to each requested time."""
    ft = np.array([t for t, _ in frames])
    return [frames[int(np.argmin(np.abs(ft - t)))] for t in times]


def snapshot_sheet(out, times=None, path=None, zoom=None, field="polymer_fraction"):
    """A row of deformed 2D sections at ``times`` (default: start, peak, end), coloured by
    ``field``; ``zoom`` = (xmin, xmax, zmin, zmax) in reference mm draws a close-up instead."""
    import json

    frames = read_pvd(Path(out) / "fields.pvd")
    s = json.loads((Path(out) / "summary.json").read_text())
    half_x = bool(s.get("design", {}).get("symmetry", {}).get("x"))
    if times is None:
        times = [t for t in (s.get("time_of_peak_s"), s.get("time_of_min_s"), frames[-1][0]) if t is not None]
        times = sorted(set(round(t, 6) for t in times))
    chosen = pick_frames(frames, times)
    n = len(chosen)
    fig, axes = plt.subplots(n, 1, figsize=(7.0, (2.4 if zoom else 1.6) * n + 0.6), dpi=130, squeeze=False)
    vmin, vmax = None, None
    data = []
    for t, name in chosen:
        m, tri = _frame(out, name)
        if tri is None:
            raise ValueError("snapshot_sheet draws 2D sections; this results folder is 3D")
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
    for ax, (t, ref, p, tri, v) in zip(axes[:, 0], data):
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
        ax.set_title(f"t = {t:.1f} s", fontsize=8)
        ax.tick_params(labelsize=6)
    fig.colorbar(pc, ax=axes[:, 0].tolist(), shrink=0.8, label={"polymer_fraction": "polymer fraction φ"}.get(field, field))
    if path is not None:
        fig.savefig(path)
        plt.close(fig)
    return fig
