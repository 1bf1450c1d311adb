"""Adaptive implicit time stepping (backward Euler, variable-step BDF2) as a generator of (t, State).

Each step starts Newton from the extrapolation of the last states (the predictor) and
estimates the local error from the predictor-corrector difference (Milne's device):

- backward Euler (``scheme="euler"``, the default ``"auto"``'s on 2D meshes, and the first two
  steps of every stage under BDF2):
  e ~ dt / (dt + dt_1) (x - x_lin), x_lin the linear extrapolation of the last two levels.
  The Taylor weight is dt / (2 dt + dt_1) (x_Euler - x ~ dt^2/2 x'', x_lin - x ~
  -dt (dt + dt_1)/2 x''), so this one reads the local error (2 w + 1)/(w + 1) times high,
  w = dt / dt_1 (1.2 after a cut by four, 1.5 for equal steps, 1.67 after a doubling): a
  deliberate safety factor, measured in 0.8.5 on the Movie S2 strip (2D default mesh, 0-200 s):
  the Taylor weight took 92 steps, 223 Newton iterations, 13 rejected, peak 0.06337 /mm; this
  one 100 steps, 194 iterations, 5 rejected, peak 0.06342 /mm (docs/model.md, "Time stepping");
- BDF2 (``scheme="bdf2"``, the default ``"auto"``'s on 3D meshes, once three levels are known): the rate of the fluid
  balance is the derivative of the quadratic through the last three levels (forms.py) and
  e ~ B / (B + P) (x - x_quad), x_quad the quadratic extrapolation through the last three,
  P = dt (dt + dt_1) (dt + dt_1 + dt_2) / 6 its error constant and B the scheme's
  (bdf2_error_constant); for equal steps B / (B + P) = 2/11.

A step is accepted when the largest displacement error is below ``u_tol`` (mm) and the
largest error of the swelling ratio J^s below ``js_tol``; the next step is scaled by
0.9 err^(-1/(p+1)) (p = 1 or 2, the order), bounded by ``grow_max`` (2: variable-step BDF2 is
zero-stable for step ratios below 1 + sqrt 2). Newton failures cut the step by four. Steps
never cross a stage switch or the end time.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterator

import numpy as np

from ..errors import ConvergenceError
from .forms import bdf2_coefficients
from .newton import NewtonSettings, newton

SCHEMES = ("euler", "bdf2")
#: the scheme StepSettings.scheme = "auto" (the default since 0.5) stands for, by mesh
#: dimension. Measured with 0.4.2's Newton, one thread, default tolerances (docs/model.md,
#: "Time stepping"): in 3D BDF2 takes half the steps and 27-45 % less time (quarter strip 6k
#: dofs 37.9 vs 69.3 s, 24k 164.3 vs 225.2 s); in 2D its larger steps meet the strip's local
#: events and are rejected more often, so it costs 2-26 % more than Euler (Movie S2 strip, 4
#: runs) for a peak 0.2-0.45 % closer to the time-converged one
AUTO_SCHEME = {2: "euler", 3: "bdf2"}
#: default local-error tolerances per scheme: (u as a fraction of the thickness, J^s). BDF2's
#: are half of backward Euler's: on the Movie S2 half strip (2D, 0-200 s) BDF2 took 216 Newton
#: iterations at these, 378 at Euler's (its larger steps run into the fast local events near
#: 63 s and 101 s and are rejected in cascades), against 276 for Euler; the peak is
#: time-converged to 2e-4 at either (docs/model.md, "Time stepping")
DEFAULT_TOLERANCES = {"euler": (2e-3, 1e-2), "bdf2": (1e-3, 5e-3)}


@dataclass(frozen=True)
class StepSettings:
    """Error-controlled time stepping: local-error tolerances, first, smallest and largest step
    [s], the scheme ("auto": BDF2 in 3D, backward Euler in 2D) and Newton's settings."""

    u_tol: float | None = None     #: local error per step in u [mm]; None: DEFAULT_TOLERANCES x thickness
    js_tol: float | None = None    #: local error per step in J^s [-]; None: DEFAULT_TOLERANCES
    dt_initial: float | None = None  #: first step [s] of each stage; None = the stage's t_d / 50
    dt_min: float = 1e-6           #: give up below this step [s]
    dt_max: float | None = None    #: None = end time / 40
    grow_max: float = 2.0
    max_rejections: int = 12
    newton: NewtonSettings = NewtonSettings()
    #: start Newton from the quadratic extrapolation of the last three states (the error
    #: estimate still uses the linear one)
    quadratic_start: bool = True
    #: "euler" (backward Euler), "bdf2" (variable-step BDF2 once three levels are known) or
    #: "auto" (the default since 0.5; before: "euler"): AUTO_SCHEME by the mesh dimension, BDF2
    #: in 3D, Euler in 2D; docs/model.md, "Time stepping"
    scheme: str = "auto"

    def __post_init__(self):
        if self.scheme not in SCHEMES + ("auto",):
            raise ValueError(f"unknown time scheme {self.scheme!r}: use one of {', '.join(SCHEMES)} or auto")

    def resolved(self, dim: int) -> "StepSettings":
        """These settings with scheme "auto" replaced by AUTO_SCHEME[dim]."""
        return replace(self, scheme=AUTO_SCHEME[dim]) if self.scheme == "auto" else self

    def tolerances(self, thickness: float) -> tuple[float, float]:
        """(u_tol [mm], js_tol) with the scheme's defaults filled in (resolved settings only)."""
        if self.scheme == "auto":
            raise ValueError("StepSettings.tolerances: resolve scheme 'auto' first (StepSettings.resolved)")
        u, js = DEFAULT_TOLERANCES[self.scheme]
        return (self.u_tol if self.u_tol is not None else u * thickness,
                self.js_tol if self.js_tol is not None else js)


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
    order: int = 1                   #: 1: the step was backward Euler; 2: BDF2 (from the two levels before)
    chord_iterations: int = 0        #: chord steps of the accepted step (NewtonSettings.chord_contraction)
    total_chord_iterations: int = 0  #: all chord steps so far, rejected steps included


def _quadratic(s0: State, s1: State, s2: State, t: float) -> np.ndarray:
    """Lagrange extrapolation through three states to time t."""
    t0, t1, t2 = s0.t, s1.t, s2.t
    l0 = (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2))
    l1 = (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2))
    l2 = (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1))
    return l0 * s0.x + l1 * s1.x + l2 * s2.x


def bdf2_error_constant(dt: float, dt1: float) -> float:
    """B with x_BDF2 - x_exact ~ B d3x/dt3 [s^3] for the steps dt, dt1 (Taylor expansion of
    the variable-step formula, forms.bdf2_coefficients; equal steps: 2 dt^3 / 9)."""
    c0, c2 = bdf2_coefficients(dt, dt1)
    return (-(c0 + c2) * dt ** 3 + c2 * (dt + dt1) ** 3) / (6.0 * c0)


def _local_error(problem, x_new, x_ref, weight, u_tol, js_tol) -> float:
    """max over u and J^s of weight |x_new - x_ref| / tolerance."""
    e = weight * (x_new - x_ref)
    eu = np.max(np.abs(e[problem.range_u.start:problem.range_u.stop])) / u_tol
    ejs = weight * np.max(np.abs(problem.swelling_ratio(x_new) - problem.swelling_ratio(x_ref))) / js_tol
    return max(eu, ejs)


def _step_factor(err: float, order: int) -> float:
    """The controller's step factor 0.9 err^(-1/(order+1)), at least 0.2."""
    return max(0.2, 0.9 * max(err, 1e-12) ** (-1.0 / (order + 1)))


def initial_state(problem, bc) -> State:
    """The as-made state at t = 0 (phi = phi0, no displacement) with the boundary potential's
    value at t = 0 on the exposed faces."""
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
    if getattr(problem, "range_width", None) is not None:   # a strain and a strain per thickness
        s[problem.range_width.start] = 1.0
        s[problem.range_width.start + 1] = 1.0 / length
    return s


def _first_step(settings: StepSettings, bc, t: float) -> float:
    """The first step [s] of the stage that starts at ``t`` (a run's start or a stage switch):
    ``settings.dt_initial``, else that stage's t_d / 50 (Eq. 6's ramp resolved by ~50 steps;
    a stage with its own t_d restarts at its own scale, not the first stage's)."""
    if settings.dt_initial:
        return settings.dt_initial
    law = [law for law in bc.laws if law.start <= t * (1 + 1e-12) + 1e-9][-1]
    return law.t_d / 50.0


def run(problem, bc, end_time: float, settings: StepSettings = StepSettings(), start: State | None = None,
        previous: State | None = None, previous2: State | None = None, stops=(),
        thickness: float = 1.0) -> Iterator[tuple[float, State]]:
    """Yield (t, State) from ``start`` (default: the as-made state at t = 0, yielded first)
    to ``end_time``. To continue a run exactly (checkpoint/resume), pass the last three states
    as ``start``, ``previous`` and ``previous2``: the step sequence is then the same as without
    the break. ``stops``: times [s] the steps land on exactly (the protocol's stage switches:
    ``bc.stage_starts()[1:]``). ``thickness`` [mm]: the sheet's, the length scale of the
    displacement tolerance (``StepSettings.tolerances``: the default u_tol is a fraction of it)
    and of the dofs' scaling -- pass the design's (``design.sheet.thickness``); the default 1 mm
    suits a 1 mm sheet only.
    Raises ConvergenceError (with .time and .reason) if it gives up; every state yielded
    before stays valid."""
    settings = settings.resolved(problem.dim)
    u_tol, js_tol = settings.tolerances(thickness)
    dt_max = settings.dt_max or end_time / 40.0
    dt = _first_step(settings, bc, 0.0)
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
    total_chords = state.total_chord_iterations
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
            x_quad = None
            if prev is not None and prev2 is not None and prev.dt > 0 and state.dt > 0:
                x_quad = _quadratic(prev2, prev, state, t_new)
            bdf2 = settings.scheme == "bdf2" and x_quad is not None
            x_start = x_quad if (x_quad is not None and (settings.quadratic_start or bdf2)) else x_pred
            for xv in (x_pred, x_quad):  # x_start is one of them
                if xv is not None:
                    problem.set_boundary_potential(xv, bc(t_new))
            if bdf2:
                problem.set_levels(state.x, dt, prev.x, state.dt)
            else:
                problem.set_levels(state.x, dt)
            stabilize = getattr(problem, "stabilize", None)
            if stabilize is not None:
                stabilize(stabilized)
            x_new, rep = newton(problem, x_start, scales, settings.newton)
            total_its += rep.iterations
            total_chords += rep.chord_iterations
            err, order = 0.0, 2 if bdf2 else 1
            if rep.converged and bdf2:
                b = bdf2_error_constant(dt, state.dt)
                p = dt * (dt + state.dt) * (dt + state.dt + prev.dt) / 6.0
                err = _local_error(problem, x_new, x_quad, abs(b / (b + p)), u_tol, js_tol)
            elif rep.converged and prev is not None and state.dt > 0:
                err = _local_error(problem, x_new, x_pred, dt / (dt + state.dt), u_tol, js_tol)
            if rep.converged and err <= 1.0:
                break
            attempts += 1
            rejected += 1
            if rep.converged:
                dt *= _step_factor(err, order)
            else:
                dt *= 0.25
                stabilized = True
            if dt < settings.dt_min or attempts > settings.max_rejections:
                reason = rep.reason if not rep.converged else f"local error {err:.3g} x tolerance"
                locate = getattr(problem, "locate_dof", None)
                point = None
                if not rep.converged and rep.worst_dof >= 0 and locate is not None:
                    where, point = locate(rep.worst_dof)
                    reason += f"; the last Newton increment was largest in {where}"
                # (times to 10 digits: a failure on a sub-microsecond step read "at t = 40.001 s
                # trying to reach 40.001 s")
                raise ConvergenceError(
                    f"solver gave up at t = {state.t:.10g} s on step {state.step + 1}, trying to reach "
                    f"{t_new:.10g} s (the last attempt's dt {t_new - state.t:.3g} s; {attempts} attempts): {reason}",
                    time=state.t, reason=reason, point=point)
        # next step size from the error estimate (grow at most grow_max)
        grow = settings.grow_max if err == 0.0 else min(settings.grow_max, _step_factor(err, order))
        if rep.iterations > 6:
            grow = min(grow, 1.0)
        dt_next = dt * grow
        prev2, prev = prev, state
        if any(abs(t_new - s) < 1e-9 for s in stops) and t_new < end_time:
            dt_next = _first_step(settings, bc, t_new)  # a stage switch: restart small
            prev = prev2 = None
        state = State(t_new, dt, state.step + 1, x_new, rep.iterations, total_its, rejected, err, dt_next,
                      history=prev is not None, order=order, chord_iterations=rep.chord_iterations,
                      total_chord_iterations=total_chords)
        yield state.t, state
        dt = dt_next
