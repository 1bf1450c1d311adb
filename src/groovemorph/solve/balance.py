"""Solvent balance of a step: uptake (change of lumped int J^s) versus the boundary inflow.

The inflow through the exposed faces is the consistent (reaction) flux: the solvent-balance
residual summed over the exposed vertices, where mu~ is prescribed and the balance is not
imposed. Interior rows vanish at convergence, so uptake = dt * inflow holds to solver
tolerance if and only if storage and flux are discretised consistently.
"""
from __future__ import annotations

import numpy as np


def step_balance(problem, x_old: np.ndarray, x_new: np.ndarray, dt: float) -> tuple[float, float]:
    """(uptake [mm^3], dt * inflow [mm^3]) for the step x_old -> x_new."""
    uptake = problem.solvent_volume(x_new) - problem.solvent_volume(x_old)
    problem.gf_old.vec.FV().NumPy()[:] = x_old
    problem.dt.Set(dt)
    g = problem.gf.vec
    g.FV().NumPy()[:] = x_new
    res = g.CreateVector()
    problem.form.Apply(g, res)
    r = res.FV().NumPy()[problem.range_mu.start:problem.range_mu.stop]
    return float(uptake), float(dt * r[problem.exposed_vertices].sum())
