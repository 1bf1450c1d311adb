"""Adaptive backward-Euler time stepping as a generator of (t, State).

Each step starts Newton from the linear extrapolation of the last two states (the
predictor) and estimates the local error of backward Euler from the predictor-corrector
difference, e ~ dt / (dt + dt_prev) (x - x_pred) (first-order Milne device). A step is
accepted when the largest displacement error is below ``u_tol`` (mm) and the largest error of
the swelling ratio J^s below ``js_tol``; the next step is scaled by 0.9 / sqrt(err), bounded.
Newton failures cut the step by four. Steps never cross a stage switch or the end time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Iterator

import numpy as np

from ..errors import ConvergenceError
from .newton import NewtonSettings, newton


@dataclass(frozen=True)
class StepSettings:
    u_tol: float | None = None     #: local error per step in u [mm]; None = 2e-3 x thickness
    js_tol: float = 1e-2           #: local error per step in J^s [-]
    dt_initial: float | None = None  #: first step [s]; None = t_d / 50
    dt_min: float = 1e-6           #: give up below this step [s]
    dt_max: float | None = None    #: None = end time / 40
    grow_max: float = 2.0
    max_rejections: int = 12
    newton: NewtonSettings = NewtonSettings()
    #: start Newton from the quadratic extrapolation of the last three states (the error
    #: estimate still uses the linear one)
    quadratic_start: bool = True


@dataclass(frozen=True)
class State:
    """One accepted time level. ``x`` is the full dof vector (a private numpy copy)."""

    t: float
    dt: float
    step: int
    x: np.ndarray
    newton_iterations: int = 0       #: iterations of the accepted step
    total_newton_iterations: int = 0  #: all iterations so far, rejected steps included
    rejected: int = 0                #: rejected attempts so far
    error: float = 0.0               #: estimated local error of the step (1 = tolerance)
    dt_next: float = 0.0             #: the step the controller will try next [s]
    history: bool = True             #: the next step extrapolates from this and the previous state


def _quadratic(s0: State, s1: State, s2: State, t: float) -> np.ndarray:
    """Lagrange extrapolation through three states to time t."""
    t0, t1, t2 = s0.t, s1.t, s2.t
    l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2))
    l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2))
    l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1))
    return l0 * s0.x + l1 * s1.x + l2 * s2.x


def initial_state(problem, bc) -> State:
    x = problem.initial_vector()
    problem.set_boundary_potential(x, bc(0.0))
    return State(0.0, 0.0, 0, x)


def _scales(problem, length):
    """Typical magnitude of each dof, for Newton's relative increment test."""
    s = np.empty(problem.ndof)
    s[problem.range_u.start:problem.range_u.stop] = length
    s[problem.range_mu.start:problem.range_mu.stop] = problem.material.rt_over_omega
    s[problem.range_w.start:problem.range_w.stop] = 1.0
    if getattr(problem, "range_p", None) is not None:
        s[problem.range_p.start:problem.range_p.stop] = problem.material.rt_over_omega
    return s


def run(problem, bc, end_time: float, settings: StepSettings = StepSettings(), start: State | None = None,
        previous: State | None = None, previous2: State | None = None, stops=(),
        thickness: float = 1.0) -> Iterator[tuple[float, State]]:
    """Yield (t, State) from ``start`` (default: the as-made state at t = 0, yielded first)
    to ``end_time``. To continue a run exactly (checkpoint/resume), pass the last three states
    as ``start``, ``previous`` and ``previous2``: the step sequence is then the same as without
    the break.
    Raises ConvergenceError (with .time and .reason) if it gives up; every state yielded
    before stays valid."""
    u_tol = settings.u_tol if settings.u_tol is not None else 2e-3 * thickness
    js_tol = settings.js_tol
    dt_max = settings.dt_max or end_time / 40.0
    first_t_d = bc.laws[0].t_d
    dt = settings.dt_initial or first_t_d / 50.0
    scales = _scales(problem, thickness)
    stops = sorted(set([s for s in list(stops) + [end_time] if s > 0]))
    if start is None:
        state = initial_state(problem, bc)
        yield state.t, state
        prev: State | None = None
    else:
        state, prev = start, (previous if start.history else None)
        dt = start.dt_next or start.dt or dt
    total_its, rejected = state.total_newton_iterations, state.rejected
    prev2: State | None = previous2 if (start is not None and prev is not None and previous.history) else None
    while state.t < end_time * (1 - 1e-12):
        next_stop = min(s for s in stops if s > state.t * (1 + 1e-12) + 1e-12)
        dt = min(dt, dt_max, next_stop - state.t)
        if next_stop - (state.t + dt) < 1e-3 * dt:
            dt = next_stop - state.t
        attempts = 0
        stabilized = False  # Newton failed on this step: retry with viscous stabilization
        while True:
            t_new = state.t + dt
            if prev is not None and state.dt > 0:
                x_pred = state.x + (dt / state.dt) * (state.x - prev.x)
            else:
                x_pred = state.x.copy()
            x_start = x_pred
            if settings.quadratic_start and prev is not None and prev2 is not None and prev.dt > 0 and state.dt > 0:
                x_start = _quadratic(prev2, prev, state, t_new)
            problem.set_boundary_potential(x_pred, bc(t_new))
            problem.set_boundary_potential(x_start, bc(t_new))
            problem.gf_old.vec.FV().NumPy()[:] = state.x
            problem.dt.Set(dt)
            stabilize = getattr(problem, "stabilize", None)
            if stabilize is not None:
                stabilize(stabilized)
            x_new, rep = newton(problem, x_start, scales, settings.newton)
            total_its += rep.iterations
            err = 0.0
            if rep.converged and prev is not None and state.dt > 0:
                e = (dt / (dt + state.dt)) * (x_new - x_pred)
                eu = np.max(np.abs(e[problem.range_u.start:problem.range_u.stop])) / u_tol
                js_new = problem.swelling_ratio(x_new)
                js_pred = problem.swelling_ratio(x_pred)
                ejs = (dt / (dt + state.dt)) * np.max(np.abs(js_new - js_pred)) / js_tol
                err = max(eu, ejs)
            if rep.converged and err <= 1.0:
                break
            attempts += 1
            rejected += 1
            if rep.converged:
                dt *= max(0.2, 0.9 / math.sqrt(err))
            else:
                dt *= 0.25
                last_reason = rep.reason
                stabilized = True
            if dt < settings.dt_min or attempts > settings.max_rejections:
                reason = rep.reason if not rep.converged else f"local error {err:.3g} x tolerance"
                raise ConvergenceError(
                    f"solver gave up at t = {state.t:.6g} s trying to reach {t_new:.6g} s "
                    f"(step {dt:.3g} s, {attempts} attempts): {reason}", time=state.t, reason=reason)
        # next step size from the error estimate (grow at most grow_max)
        grow = settings.grow_max if err == 0.0 else min(settings.grow_max, max(0.2, 0.9 / math.sqrt(max(err, 1e-12))))
        if rep.iterations > 6:
            grow = min(grow, 1.0)
        dt_next = dt * grow
        prev2, prev = prev, state
        if any(abs(t_new - s) < 1e-9 for s in stops) and t_new < end_time:
            dt_next = settings.dt_initial or first_t_d / 50.0  # a stage switch: restart small
            prev = prev2 = None
        state = State(t_new, dt, state.step + 1, x_new, rep.iterations, total_its, rejected, err, dt_next,
                      history=prev is not None)
        yield state.t, state
        dt = dt_next
