"""PNG figures of the validation report (matplotlib, Agg). Each function writes one file
into ``out`` and returns its name."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..viz.figure import figure, subplots


def _save(fig, out, name):
    fig.tight_layout()
    fig.savefig(Path(out) / name, dpi=100)
    return name


def histories(out, name, series, *, xlabel="t [s]", ylabel=r"$\kappa_b$ [1/mm]", title=None, hlines=(),
              vlines=(), xscale=1.0, zero_line=True):
    """Line plot of [(label, x, y)]; hlines/vlines: [(value, label)] reference lines."""
    fig, ax = subplots(figsize=(6, 3.8))
    for label, x, y in series:
        ax.plot(np.asarray(x) * xscale, y, "-", lw=1.5, label=label)
    for v, label in hlines:
        ax.axhline(v, ls="--", color="0.4", lw=1, label=label)
    for v, label in vlines:
        ax.axvline(v, ls=":", color="0.4", lw=1, label=label)
    if zero_line:
        ax.axhline(0, color="0.8", lw=0.6)
    return _finish(fig, ax, xlabel, ylabel, title, out, name)


def trend(out, name, params, values, *, xlabel, ylabel=r"peak $\kappa_b$ [1/mm]", title=None):
    fig, ax = subplots(figsize=(4.5, 3.4))
    order = np.argsort(params)
    ax.plot(np.asarray(params)[order], np.asarray(values)[order], "o-")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    return _save(fig, out, name)


def inverse_period(out, name, gaps, width, kappas, A, r2, *, title=None):
    """kappa_b vs 1/(g + w) with the fitted line kappa = A / (g + w) (Fig. 4B, Eq. 2)."""
    x = 1.0 / (np.asarray(gaps, float) + width)
    fig, ax = subplots(figsize=(5, 3.6))
    ax.plot(x, kappas, "o", label="simulated strips")
    xx = np.linspace(0, x.max() * 1.05, 50)
    ax.plot(xx, A * xx, "-", label=f"fit A/(g+w): A = {A:.4g}, $R^2$ = {r2:.3f}")
    for g, xi, k in zip(gaps, x, kappas):
        ax.annotate(f"g={g:g}", (xi, k), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.set_xlabel(r"$1/(g+w)$ [1/mm]")
    ax.set_ylabel(r"$\kappa_b$ [1/mm]")
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out, name)


def points_vs_model(out, name, sim, model, *, xlabel="t [s]", ylabel, title=None, logy=False):
    """Simulated marks vs model dashed lines (Fig. 3D / 4D style): sim, model = [(label, x, y)];
    ``logy`` for quantities spanning decades (a helix pitch diverges as the strip starts to coil)."""
    fig, ax = subplots(figsize=(5.5, 3.8))
    if logy:
        ax.set_yscale("log")
    for i, (label, x, y) in enumerate(sim):
        ax.plot(x, y, "o", ms=4, color=f"C{i}", label=label)
    for i, (label, x, y) in enumerate(model):
        ax.plot(x, y, "--", color=f"C{i}", label=label)
    return _finish(fig, ax, xlabel, ylabel, title, out, name)


#: under every surface_map: what the colours are and what the verdict uses instead
SURFACE_NOTE = ("colours: K of the discrete mid-surface per triangle, noisy on these coarse meshes; "
                "the row's verdict uses the quadric fitted over the patch")


def surface_map(out, name, points, triangles, values, *, label, title=None, note=SURFACE_NOTE):
    """Deformed surface coloured by ``values`` (3D view, symmetric colour range)."""
    p = np.asarray(points, float)
    v = np.asarray(values, float)
    lim = float(np.nanpercentile(np.abs(v), 95)) or 1.0
    fig = figure(figsize=(5.5, 4.2))
    ax = fig.add_subplot(projection="3d")
    tri = np.asarray(triangles)
    face = np.nanmean(v[tri], axis=1)
    from matplotlib import cm, colors

    norm = colors.Normalize(-lim, lim)
    coll = ax.plot_trisurf(p[:, 0], p[:, 1], p[:, 2], triangles=tri, linewidth=0, antialiased=False)
    coll.set_facecolor(cm.coolwarm(norm(face)))
    span = np.ptp(p, axis=0).max() / 2
    c = p.mean(axis=0)
    ax.set_xlim(c[0] - span, c[0] + span)
    ax.set_ylim(c[1] - span, c[1] + span)
    ax.set_zlim(c[2] - span, c[2] + span)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    m = cm.ScalarMappable(norm=norm, cmap="coolwarm")
    fig.colorbar(m, ax=ax, shrink=0.6, pad=0.16, label=label)   # pad: clear of the z label
    if title:
        ax.set_title(title, fontsize=10)
    if note:
        fig.text(0.5, 0.01, note, ha="center", va="bottom", fontsize=6.5, wrap=True)
    return _save(fig, out, name)


def _finish(fig, ax, xlabel, ylabel, title, out, name):
    """Axis labels, optional title, legend; save as OUT/NAME.png (returns the path)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, out, name)
