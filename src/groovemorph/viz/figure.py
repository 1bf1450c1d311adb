"""Figures that leave pyplot alone.

The plotting functions draw on :class:`matplotlib.figure.Figure` objects of their own instead
of pyplot's figures, so importing or calling them neither switches the session's backend
(a notebook keeps its inline or widget backend and its open figures) nor needs a display:
``Figure.savefig`` renders through Agg. The figures a function returns show in a notebook.
"""
from __future__ import annotations


def subplots(nrows: int = 1, ncols: int = 1, *, squeeze: bool = True, subplot_kw=None, gridspec_kw=None, **fig_kw):
    """(figure, axes) as ``pyplot.subplots`` gives them, without pyplot."""
    from matplotlib.figure import Figure

    fig = Figure(**fig_kw)
    return fig, fig.subplots(nrows, ncols, squeeze=squeeze, subplot_kw=subplot_kw, gridspec_kw=gridspec_kw)


def figure(**fig_kw):
    """A figure as ``pyplot.figure`` gives it, without pyplot."""
    from matplotlib.figure import Figure

    return Figure(**fig_kw)
