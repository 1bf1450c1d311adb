"""The design map: a measure (peak curvature by default) over two swept parameters, the other
grid parameters fixed at their first value (DIR/design_map.png)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def map_axes(spec, table) -> tuple[list[str], dict]:
    """(the table columns on the axes (1 or 2), {column: fixed value} of the other grid keys).

    Axes: [map] x/y, else the first two varied keys with numeric values."""
    from .cases import column_name

    cols = {k: column_name(k, spec.kind(k)) for k in spec.keys}
    numeric = [k for k in spec.keys if _is_numeric(table[cols[k]])]
    chosen = [k for k in (spec.map.x, spec.map.y) if k]
    chosen += [k for k in numeric if k not in chosen][:max(0, 2 - len(chosen))]
    grid = {a.key for a in spec.axes}
    fixed = {cols[k]: table[cols[k]].iloc[0] for k in spec.keys if k not in chosen and k in grid}
    return [cols[k] for k in chosen], fixed


def _is_numeric(series) -> bool:
    return series.map(lambda v: isinstance(v, (int, float, np.number)) and not isinstance(v, bool)).all()


def _fmt_fixed(fixed: dict) -> str:
    return ", ".join(f"{k} = {v:.4g}" if isinstance(v, (float, np.floating)) else f"{k} = {v}"
                     for k, v in fixed.items())


def plot_design_map(spec, table, path) -> Path | None:
    """Write the design map PNG; None when no varied key is numeric."""
    from ..viz.figure import subplots

    axes, fixed = map_axes(spec, table)
    measure = spec.map.measure
    if not axes or measure not in table:
        return None
    sel = table
    for col, val in fixed.items():
        sel = sel[sel[col] == val]
    ok = sel[sel["status"] == "ok"]
    bad = sel[sel["status"] != "ok"]
    fig, ax = subplots(figsize=(6.0, 4.6), dpi=120)
    if len(axes) == 1:
        x = axes[0]
        o = ok.sort_values(x)
        ax.plot(o[x], o[measure], "o-")
        for v in bad[x]:
            ax.axvline(v, color="0.6", ls=":", lw=1)
        ax.set_xlabel(x)
        ax.set_ylabel(measure)
    else:
        x, y = axes
        xs, ys = np.unique(sel[x].to_numpy(float)), np.unique(sel[y].to_numpy(float))
        is_grid = len(xs) * len(ys) == len(sel) and len(xs) > 1 and len(ys) > 1
        if is_grid:   # a product grid: one cell per case
            z = np.full((len(ys), len(xs)), np.nan)
            for _, r in ok.iterrows():
                z[np.searchsorted(ys, r[y]), np.searchsorted(xs, r[x])] = r[measure]
            im = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(z), shading="flat", cmap="viridis")
            for _, r in ok.iterrows():   # the value in each cell, dark on light colours
                shade = im.norm(r[measure]) if np.isfinite(r[measure]) else 0.0
                ax.text(r[x], r[y], f"{r[measure]:.3g}", ha="center", va="center", fontsize=7,
                        color="k" if shade > 0.6 else "w")
        else:         # scattered (Latin hypercube) points
            im = ax.scatter(ok[x], ok[y], c=ok[measure], cmap="viridis", s=60, edgecolors="k", linewidths=0.5)
        fig.colorbar(im, ax=ax, label=measure)
        if len(bad):
            ax.scatter(bad[x], bad[y], marker="x", color="r", s=60, label=f"failed ({len(bad)})")
            ax.legend(loc="best", fontsize=8)
        ax.set_xlabel(x)
        ax.set_ylabel(y)
    title = spec.name + (f"\n{_fmt_fixed(fixed)}" if fixed else "")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    return path


def _edges(v):
    """Cell edges around sorted centres (midpoints; half a spacing beyond the ends)."""
    v = np.asarray(v, float)
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
