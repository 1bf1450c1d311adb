"""Plots of results: curvature versus time (curvature.png)."""
from __future__ import annotations

from pathlib import Path

from .figure import subplots


def plot_curvature(times, curvature, curvature_fit=None, path=None, title=None, stage_starts=()):
    """Bending curvature vs time; stage switches as dotted lines. Returns the figure."""
    fig, ax = subplots(figsize=(6.4, 3.6), dpi=120)
    ax.plot(times, curvature, lw=2, label="end tangents / length (paper)")
    if curvature_fit is not None:
        ax.plot(times, curvature_fit, lw=1.2, ls="--", label="circle fit")
    for t in stage_starts:
        ax.axvline(t, color="0.5", ls=":", lw=1)
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(r"bending curvature $\kappa_b$ [1/mm]")
    if title:
        ax.set_title(title)
    ax.legend(frameon=False, fontsize=8)
    fig.tight_layout()
    if path is not None:
        fig.savefig(Path(path))
    return fig
