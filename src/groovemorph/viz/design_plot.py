"""Picture of a design (PNG, matplotlib Agg): top view of the outline with the groove
footprints coloured by side, and the x-z section along the length axis (mm)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..design.layout import footprints, grooves
from ..design.model import Design, Rectangle
from ..design.shapes import chord_intervals, outline_polygon

SIDE_COLOURS = {"top": "tab:blue", "bottom": "tab:orange"}


def _patches(ax, geom, **kw):
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MPath

    from shapely.geometry.polygon import orient

    for poly in getattr(geom, "geoms", [geom]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        poly = orient(poly, 1.0)  # holes clockwise: matplotlib fills by the nonzero rule
        rings = [np.asarray(poly.exterior.coords)] + [np.asarray(r.coords) for r in poly.interiors]
        verts = np.concatenate(rings)
        codes = np.concatenate([[MPath.MOVETO] + [MPath.LINETO] * (len(r) - 2) + [MPath.CLOSEPOLY]
                                for r in rings])
        ax.add_patch(PathPatch(MPath(verts, codes), **kw))


def section_profile(design: Design, y: float, n: int = 2000):
    """Solid of the section y = const: list of (x, z_bottom, z_top) arrays, one per chord of
    the outline [mm]; z_top = thickness - deepest top groove, z_bottom = deepest bottom one."""
    T = design.sheet.thickness
    outline = design.sheet.outline
    grs = grooves(design)
    out = []
    for x0, x1 in chord_intervals(outline, (0.0, y), (1.0, 0.0)):
        xs = list(np.linspace(x0, x1, n))
        for gr in grs:  # exact kinks: where the line crosses the groove's wall lines
            nx, ny = gr.normal
            if abs(nx) < 1e-12:
                continue
            for s in (-gr.width / 2, -gr.bottom_width / 2, gr.bottom_width / 2, gr.width / 2):
                xk = gr.origin[0] + (s - ny * (y - gr.origin[1])) / nx
                if x0 < xk < x1:
                    xs += [xk - 1e-9 * (1 + abs(xk)), xk, xk + 1e-9 * (1 + abs(xk))]
        xs = np.unique(np.array(xs))
        top = np.full(len(xs), T)
        bot = np.zeros(len(xs))
        for gr in grs:
            dx, dy = xs - gr.origin[0], y - gr.origin[1]
            t = gr.direction[0] * dx + gr.direction[1] * dy
            s = gr.normal[0] * dx + gr.normal[1] * dy
            inside = (np.abs(s) < gr.width / 2) & (t >= (gr.t_start if gr.closed_start else -math.inf)) \
                & (t <= (gr.t_end if gr.closed_end else math.inf))
            if gr.region is not None:
                r = gr.region
                inside &= (xs >= r.xmin) & (xs <= r.xmax) & (r.ymin <= y <= r.ymax)
            depth = np.array([gr.depth_at(v) for v in s]) * inside
            if gr.side == "top":
                top = np.minimum(top, T - depth)
            else:
                bot = np.maximum(bot, depth)
        out.append((xs, bot, top))
    return out


def plot_design(design: Design, path, section_y: float | None = None, dpi: int = 150) -> Path:
    """Write a PNG of ``design``: top view (outline grey, top grooves blue, bottom grooves
    orange, symmetry cuts dashed) above the x-z section at ``section_y`` (default: the
    middle of the outline's y-range; the section line is drawn dash-dotted). Returns the path."""
    from matplotlib.patches import Patch

    from .figure import subplots

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    poly = outline_polygon(design.sheet.outline, 1e-3)
    xmin, ymin, xmax, ymax = poly.bounds
    y0 = 0.5 * (ymin + ymax) if section_y is None else section_y
    T = design.sheet.thickness
    span = max(xmax - xmin, 1e-9)
    fig_w = 8.0
    top_h = fig_w * (ymax - ymin) / span
    sec_h = max(1.2, fig_w * T / span * 3)
    fig, (ax1, ax2) = subplots(2, 1, figsize=(fig_w, min(10.0, top_h + sec_h + 2.0)), layout="constrained",
                               gridspec_kw={"height_ratios": [max(top_h, 1.0), sec_h]})
    _patches(ax1, poly, facecolor="0.85", edgecolor="k", lw=0.8)
    for gr, fp in footprints(design):
        _patches(ax1, fp, facecolor=SIDE_COLOURS[gr.side], edgecolor="none",
                 alpha=0.55 if gr.side == "top" else 0.45)
    sym = design.symmetry
    if isinstance(design.sheet.outline, Rectangle):
        o = design.sheet.outline
        if sym.x:
            ax1.axvline(o.length / 2, color="k", ls="--", lw=1)
        if sym.y:
            ax1.axhline(o.width / 2, color="k", ls="--", lw=1)
    ax1.plot([xmin, xmax], [y0, y0], color="0.3", ls="-.", lw=0.8)
    ax1.set_xlim(xmin - 0.03 * span, xmax + 0.03 * span)
    ax1.set_ylim(ymin - 0.03 * span, ymax + 0.03 * span)
    ax1.set_aspect("equal")
    ax1.set_xlabel("x [mm]")
    ax1.set_ylabel("y [mm]")
    sides = sorted({gr.side for gr in grooves(design)})
    # the legend beside the title, above the axes: never over a groove
    ax1.legend(handles=[Patch(color=SIDE_COLOURS[s], alpha=0.55, label=f"{s} grooves") for s in sides],
               loc="lower right", bbox_to_anchor=(1.0, 1.0), ncols=max(len(sides), 1), fontsize=8, frameon=False,
               borderaxespad=0.2)
    ax1.set_title(f"{design.name}: top view", fontsize=10, loc="left")
    for xs, bot, top in section_profile(design, y0):
        ax2.fill_between(xs, bot, top, color="0.75", edgecolor="k", lw=0.6)
    ax2.set_xlim(*ax1.get_xlim())
    ax2.set_ylim(-0.15 * T, 1.15 * T)
    ax2.set_aspect("equal" if T / span > 0.02 else "auto")
    ax2.set_xlabel("x [mm]")
    ax2.set_ylabel("z [mm]")
    ax2.set_yticks([0.0, T])   # the faces: a thin section at equal aspect has room for two ticks only
    ax2.set_title(f"section y = {y0:.4g} mm (thickness {T:.4g} mm)", fontsize=10, loc="left")
    fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.05)   # no empty band of the equal aspect
    return path
