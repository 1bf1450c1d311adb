"""Damped Newton for one time step, with an exact (automatically differentiated) Jacobian
whose factorization may be reused while it still contracts well (modified Newton).

Convergence is judged on a full (undamped) step whose estimated remaining error (largest
scaled increment, dofs scaled by their typical magnitude: sheet thickness, R theta/Omega, 1)
is below ``tol``, or whose residual dropped below ``rtol`` times the first one. With a fresh
Jacobian the convergence is quadratic and the increment bounds the error; with a reused one it
is linear with the observed rate rho and the error left is about inc rho/(1 - rho).
The update is damped by backtracking whenever the residual is not finite or grows by more
than ``growth_allowed``.

Factorization reuse (``reuse_rate`` > 0): the factorized Jacobian of an earlier iteration,
possibly of an earlier time step, is applied again as long as each iteration reduces the
residual by at least ``reuse_rate``; a reused Jacobian that does worse is dropped (its update
rejected) and the next iteration assembles and factorizes afresh. Off by default, measured
(demo: Movie S2 half model, 2D, 13.9k dofs, swell + deswell, UMFPACK, one core): exact Newton
835 iterations = 835 factorizations, 221 s; reuse_rate 0.2: 590 factorizations but 1827
iterations, 238 s -- a reused Jacobian contracts poorly while the swelling front moves, and a
triangular solve + residual (0.045 s) is a fifth of assembly + factorization (0.23 s) in 2D.
In 3D, where a factorization costs relatively more, it may pay (not measured yet).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class NewtonSettings:
    #: scaled increment tolerance and residual reduction; 1e-7 changed the Movie S2 peak by 1e-10
    #: relative against 1e-9/1e-10 and saved 16 % of the iterations (measured)
    tol: float = 1e-7
    rtol: float = 1e-7
    max_iterations: int = 12
    max_backtracks: int = 6
    #: a full step may raise the residual norm by this factor before it is damped (the norm
    #: mixes forces and fluxes, so a right step can raise it transiently)
    growth_allowed: float = 10.0
    #: stagnation floor, relative to K * length^(dim-1) (a force): a residual below it that no
    #: longer decreases (by half per iteration) counts as converged. Near-singular Jacobians
    #: (the compressed swollen skin at groove corners) let Newton reach ~1e-8 but no further,
    #: which rtol * r0 cannot accept: the step was cut to ~1e-6 s and the run gave up (Movie S2
    #: strip, K L = 200 MPa mm, at 62 s and 575 s). 1e-9 K L is ~1e-6 of a typical nodal force.
    atol: float = 1e-9
    #: reuse a factorized Jacobian while every iteration with it cuts the residual by at least
    #: this factor (0 = exact Newton: assemble and factorize every iteration; see above)
    reuse_rate: float = 0.0
    #: at most this many iterations with one factorization (then refresh)
    reuse_max: int = 8
    #: at most this many iterations in all (``max_iterations`` bounds the factorizations)
    max_total_iterations: int = 40


@dataclass(frozen=True)
class NewtonReport:
    converged: bool
    iterations: int
    residuals: tuple[float, ...] = field(default=())
    reason: str = ""
    factorizations: int = 0   #: Jacobians assembled and factorized in this solve


class NewtonFailed(Exception):
    pass


class Factorization:
    """A factorized Jacobian kept between iterations and steps (owned by the problem)."""

    def __init__(self, inverse):
        self.inverse = inverse
        self.uses = 0


def _factorize(problem, gvec):
    form = problem.form
    form.AssembleLinearization(gvec)
    return Factorization(form.mat.Inverse(problem.freedofs, inverse=problem.disc.linear_solver))


def newton(problem, x: np.ndarray, scales: np.ndarray, settings: NewtonSettings = NewtonSettings()):
    """Solve the step equations starting from ``x`` (boundary values already set).

    Returns (x_new, NewtonReport); ``scales`` holds a typical magnitude per dof for the
    increment test. ``x`` is not modified. With ``settings.reuse_rate`` > 0 the factorization
    is kept in ``problem.factorization`` for the next call; set it to None to force a fresh one.
    """
    form, fd = problem.form, problem.freedofs
    gvec = problem.gf.vec
    res = gvec.CreateVector()
    free = np.array(fd, dtype=bool)
    x = x.copy()
    reuse = settings.reuse_rate > 0
    lu = getattr(problem, "factorization", None) if reuse else None

    def residual_norm(xv):
        """|R(xv)| over the free dofs; leaves R(xv) in ``res``."""
        gvec.FV().NumPy()[:] = xv
        form.Apply(gvec, res)
        r = res.FV().NumPy()[free]
        return float(np.linalg.norm(r)) if np.all(np.isfinite(r)) else np.inf

    def report(ok, it, reason=""):
        if reuse:
            problem.factorization = lu
        return x, NewtonReport(ok, it, tuple(history), reason, factorizations)

    length = float(scales[problem.range_u.start])
    floor = settings.atol * problem.material.bulk_modulus * length ** (problem.dim - 1)
    history = [residual_norm(x)]
    factorizations = 0
    if not np.isfinite(history[0]):
        return report(False, 0, "residual of the initial guess is not finite")
    r0 = history[0]
    r_x = res.FV().NumPy().copy()  # R(x), free and Dirichlet rows
    it = 0
    while factorizations < settings.max_iterations and it < settings.max_total_iterations:
        it += 1
        fresh = not reuse or lu is None or lu.uses >= settings.reuse_max
        if fresh:
            gvec.FV().NumPy()[:] = x
            try:
                lu = _factorize(problem, gvec)
            except Exception as exc:  # factorization breakdown
                lu = None
                return report(False, it, f"linear solver failed: {exc}")
            factorizations += 1
        lu.uses += 1
        res.FV().NumPy()[:] = r_x
        dx = (lu.inverse * res).Evaluate().FV().NumPy().copy()
        if not np.all(np.isfinite(dx)):
            lu = None
            if fresh:
                return report(False, it, "Newton increment is not finite (singular Jacobian)")
            continue
        alpha, r_new = 1.0, np.inf
        for _ in range(settings.max_backtracks + 1 if fresh else 1):
            r_new = residual_norm(x - alpha * dx)
            if np.isfinite(r_new) and (r_new < settings.growth_allowed * history[-1]
                                       or alpha * np.max(np.abs(dx) / scales) < settings.tol * 10):
                break
            alpha *= 0.5
        rate = r_new / history[-1] if history[-1] > 0 else 0.0
        if not fresh and not (np.isfinite(r_new) and rate <= settings.reuse_rate):
            lu = None  # the old Jacobian no longer contracts well: refresh, keep x
            continue
        if not np.isfinite(r_new):
            lu = None
            return report(False, it, "line search found no finite residual")
        x = x - alpha * dx
        r_x = res.FV().NumPy().copy()
        history.append(r_new)
        inc = alpha * np.max(np.abs(dx) / scales)
        if not fresh:  # linear convergence: the error left is about inc rho / (1 - rho)
            inc *= rate / (1.0 - rate)
        stagnated = r_new <= floor and r_new > 0.5 * history[-2]
        if alpha == 1.0 and (inc < settings.tol or r_new <= settings.rtol * r0 or stagnated):
            return report(True, it)
    lu = None
    return report(False, it, f"no convergence in {it} iterations, {factorizations} with a fresh Jacobian "
                             f"(residual {history[-1]:.3g}, started {r0:.3g})")
