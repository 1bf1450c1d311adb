"""Solvent balance of a step: uptake (change of lumped int J^s) versus the boundary inflow.

For a BDF2 step (forms.py) the uptake is the scheme's rate times dt,
c0 (V_n+1 - V_n) - c2 (V_n - V_n-1) with V the lumped solvent volume: the balance the
discrete equations hold per step (summed over a run it telescopes to the total uptake up to
the first and last steps' c2 terms).

The inflow through the exposed faces is the consistent (reaction) flux: the solvent-balance
residual summed over the exposed vertices, where mu~ is prescribed and the balance is not
imposed. Interior rows vanish at convergence, so uptake = dt * inflow holds to solver
tolerance if and only if storage and flux are discretised consistently.
"""
from __future__ import annotations

import numpy as np

from .forms import bdf2_coefficients


def step_balance(problem, x_old: np.ndarray, x_new: np.ndarray, dt: float, x_old2: np.ndarray | None = None,
                 dt_old: float | None = None) -> tuple[float, float]:
    """(uptake [mm^3], dt * inflow [mm^3]) for the step x_old -> x_new; with ``x_old2`` (the
    level ``dt_old`` before x_old) for a BDF2 step (State.order == 2)."""
    volume = problem.solvent_volume
    uptake = volume(x_new) - volume(x_old)
    if x_old2 is not None:
        c0, c2 = bdf2_coefficients(dt, dt_old)
        uptake = c0 * uptake - c2 * (volume(x_old) - volume(x_old2))
    problem.set_levels(x_old, dt, x_old2, dt_old)
    g = problem.gf.vec
    g.FV().NumPy()[:] = x_new
    res = g.CreateVector()
    problem.form.Apply(g, res)
    r = res.FV().NumPy()[problem.range_mu.start:problem.range_mu.stop]
    return float(uptake), float(dt * r[problem.exposed_vertices].sum())
