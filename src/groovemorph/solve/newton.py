"""Damped Newton for one time step, with an exact (automatically differentiated) Jacobian.

Convergence is judged on a full (undamped) step whose largest scaled increment is below
``tol`` (dofs scaled by their typical magnitude: sheet thickness, R theta/Omega, 1), or whose
residual dropped below ``rtol`` times the first one; with quadratic convergence the error
left is then far below either. It may also stop one iteration earlier, on the simplified
Newton correction J(x_k)^-1 R(x_k+1) (Deuflhard 2004, Sec. 2.1), one triangular solve with
the factorization the last increment was made with: when that is below ``tol`` it estimates
the next increment, so x_k+1 minus it is accepted, and the last Jacobian assembly and
factorization, which the increment test spends only to confirm convergence, are saved
(``simplified_check``; docs/model.md, "Newton's stopping test"). The strip's steps near the
dt cap took 3 iterations whose last increment was 1e-9..1e-10 of the dofs' scales: they now
take 2. After a full step, Newton goes on with quasi-Newton steps on the same factorization
(Deuflhard's QNERR, Sec. 2.1.4: chord steps with Broyden's secant updates, a residual and a
triangular solve each) while they contract (``chord_contraction``): 17 % (PDMS) and 9 %
(pasta) fewer exact iterations on the 2D strip than session 12's plain chord steps, which had
saved 20-22 % (docs/model.md, "Newton's stopping test"). The update is damped by
backtracking whenever the residual is not finite or grows by more than ``growth_allowed``.
The residual the line search computed at the accepted iterate is the right-hand side of the
next iteration (one residual evaluation per iteration instead of two). After a lagged GMRES
increment (3D) the simplified correction is estimated with the kept factorization of an older
Jacobian and accepted only below a fraction of ``tol`` (``lagged_check_margin``), without
chord steps after it.

The increment comes from ``problem.newton_increment``: a fresh factorization, or on large
problems GMRES preconditioned with a kept (lagged) factorization
(Discretization.reuse_factorization) on the exact Jacobian or on differenced residuals
(Discretization.jacobian_products, then the Jacobian is assembled only to refactorize):
exact up to the GMRES tolerance, so Newton's iterations barely change (19 = 19 at 252k dofs;
125 vs 123 on the demo's first 60 s). In 3D the factorizations are in single precision
(Discretization.precision) and GMRES refines every increment on the double Jacobian.

Measured and not adopted: Deuflhard's natural-monotonicity damping (NLEQ-ERR) instead of
the residual test: 702 instead of 195 iterations on the 2D half strip, full steps that fail
the test still converge here (benchmarks/README.md, "Session 12"); a chord start on the last
step's factorization: 6 of 108 contracted. Also (docs/convergence.md, "The demo"): reusing factorized Jacobians
in place of the Jacobian (modified Newton): 590 instead of 835 factorizations but 1827
instead of 835 iterations on the demo, 238 s instead of 221 s (3D, 73k dofs: 52 instead of 29
iterations, 167 instead of 152 s). Also stopping on the
contraction estimate theta/(1 - theta)|dx_k| < tol (Deuflhard; Hairer & Wanner II, IV.8),
theta = |dx_k|/|dx_k-1|: on the demo mesh, default stepping, 0-300 s swell, 278 -> 277
iterations at tol 1e-7 (the second increment is rarely 1e-2 of the first: the start is
already close and the first two iterations contract only ~0.1), 263 at tol 1e-6 (-5 %,
balance error 1.5e-10), 240 at 1e-5 (balance error 3e-7, beyond the 1e-8 the tests hold).
"""
from __future__ import annotations

import contextlib
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class NewtonSettings:
    """Newton's stopping test, iteration limits, backtracking and its chord / Broyden steps on
    kept factorizations (docs/model.md, "Newton's stopping test")."""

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
    #: also accept an iterate whose simplified Newton correction J(x_k)^-1 R(x_k+1) (one solve
    #: with the factorization at hand) is below ``tol``, and add that correction: this saves the
    #: assembly and factorization of the last iteration, which the increment test spends only to
    #: confirm convergence (module docstring)
    simplified_check: bool = True
    #: after a full step, go on with quasi-Newton steps on the factorization at hand while they
    #: contract: each a residual and a triangular solve (~15 ms against ~120 ms for an assembly
    #: and factorization on the 16k-dof half strip), the step J_k^-1 R(x) with J_k the
    #: factorized Jacobian plus Broyden's rank-one secant updates (``broyden``), at most
    #: MAX_CHORD_STEPS; continued while the contraction estimate theta = |v| / |d| (scaled
    #: 2-norm; d the step before, v the next one before its Broyden division; _chord_steps)
    #: stays below this bound, accepted on a step below ``tol`` (1 - theta) (the simplified
    #: check is the first of them), else the next exact iteration starts where they got.
    #: 0 = off. Measured (docs/model.md, "Newton's stopping test"): 0.8 with Broyden saved 17 %
    #: (PDMS) and 9 % (pasta) of the exact iterations against session 12's plain chord steps at
    #: 0.3, with peaks equal to 8 digits
    chord_contraction: float = 0.8
    #: Broyden's update of the chord steps (Deuflhard's QNERR, 2004, Sec. 2.1.4: the "good"
    #: Broyden update in the scaled, error-oriented inner product, applied as a product of
    #: rank-one factors on the kept factorization); False = plain chord steps x - J(x_k)^-1 R(x)
    #: (session 12's, judged by theta instead of its ratio of maximum norms)
    broyden: bool = True
    #: after a lagged GMRES increment (3D: the kept factorization P is of an older Jacobian, in
    #: single precision), the simplified correction is estimated with P, P^-1 R(x_k+1) (one
    #: triangular solve, no GMRES), and accepted only below this fraction of ``tol``: P^-1
    #: differs from J(x_k)^-1 by the factor that GMRES's few iterations (at most
    #: REUSE_REFRESH[_LARGE]) correct; no chord steps follow it (steps on P: 173 instead of 161
    #: iterations on the 24k-dof quarter strip, 2 rejected steps). 0 = no check after lagged
    #: increments (before 0.6.4). Measured (benchmarks/README.md, "Session 19"): 164 instead of
    #: 171 iterations there; 0.25, 0.5 and 1 gave the same counts (161 when stale P were used too)
    lagged_check_margin: float = 0.25


@dataclass(frozen=True)
class NewtonReport:
    """What one step's Newton did: converged or not, its iterations and residuals, and why it
    stopped."""

    converged: bool
    iterations: int
    residuals: tuple[float, ...] = field(default=())
    reason: str = ""
    #: accepted on the simplified Newton correction (NewtonSettings.simplified_check)
    simplified: bool = False
    #: chord steps taken on kept factorizations (NewtonSettings.chord_contraction), not counted
    #: in ``iterations`` (which count Jacobians assembled and factorized or GMRES-solved)
    chord_iterations: int = 0
    #: the free dof with the largest scaled increment of the last full Newton step (-1: none):
    #: where a failed Newton did not settle (GelProblem.locate_dof names it)
    worst_dof: int = -1


#: quasi-Newton (chord) steps at most after one exact iteration (NewtonSettings.chord_contraction);
#: the half-strip runs of session 13 took at most 8
MAX_CHORD_STEPS = 10


class NewtonFailed(Exception):
    """Newton gave up on a step (the stepper retries it smaller)."""


@contextlib.contextmanager
def task_manager(threads: int):
    """NGSolve's task manager with ``threads`` threads around a block (nothing for 1)."""
    if threads <= 1:
        yield
        return
    import ngsolve as ngs

    ngs.SetNumThreads(threads)
    with ngs.TaskManager():
        yield


def newton(problem, x: np.ndarray, scales: np.ndarray, settings: NewtonSettings = NewtonSettings()):
    """Solve the step equations starting from ``x`` (boundary values already set).

    Returns (x_new, NewtonReport); ``scales`` holds a typical magnitude per dof for the
    increment test. ``x`` is not modified. Runs on ``problem.disc.threads`` threads.
    """
    with task_manager(problem.disc.threads):
        return _newton(problem, x, scales, settings)


def _stagnated(r_new: float, r_old: float, floor: float) -> bool:
    """Newton has reached round-off: the residual is below the floor (NewtonSettings.atol) and
    fell by less than half in the last iteration. Both are needed: a residual below the floor
    that still halves is converging, one above it that stalls is not converged."""
    return r_new <= floor and r_new > 0.5 * r_old


def _newton(problem, x, scales, settings):
    form = problem.form
    gvec = problem.gf.vec
    res = gvec.CreateVector()
    free = problem.free_mask
    x = x.copy()
    simplified = getattr(problem, "simplified_increment", None)

    def residual_norm(xv):
        """|R(xv)| over the free dofs; leaves R(xv) in ``res``."""
        gvec.FV().NumPy()[:] = xv
        form.Apply(gvec, res)
        r = res.FV().NumPy()[free]
        return float(np.linalg.norm(r)) if np.all(np.isfinite(r)) else np.inf

    length = float(scales[problem.range_u.start])
    floor = settings.atol * problem.material.bulk_modulus * length ** (problem.dim - 1)
    r0 = residual_norm(x)
    if not np.isfinite(r0):
        return x, NewtonReport(False, 0, (r0,), "residual of the initial guess is not finite")
    history = [r0]
    chords = 0
    worst = -1

    def report(converged, it, reason="", simplified=False):
        return NewtonReport(converged, it, tuple(history), reason, simplified, chords, worst)

    for it in range(1, settings.max_iterations + 1):
        try:
            dx = problem.newton_increment(x, res, scales)
        except Exception as exc:  # factorization breakdown
            return x, report(False, it, f"linear solver failed: {exc}")
        if not np.all(np.isfinite(dx)):
            return x, report(False, it, "Newton increment is not finite (singular Jacobian)")
        scaled = np.abs(dx) / scales
        size = np.max(scaled)  # the full step's largest scaled increment
        worst = int(np.argmax(scaled * free))
        alpha, r_new, exhausted = 1.0, np.inf, False
        for _ in range(settings.max_backtracks + 1):
            r_new = residual_norm(x - alpha * dx)
            if np.isfinite(r_new) and (r_new < settings.growth_allowed * history[-1]
                                       or alpha * size < settings.tol * 10):
                break
            alpha *= 0.5
        else:
            exhausted = True  # backtracking ran out: the last residual was evaluated at 2 alpha
        if not np.isfinite(r_new):
            return x, report(False, it, "line search found no finite residual")
        x = x - alpha * dx
        if exhausted:
            residual_norm(x)  # ``res`` must hold R(x), the right-hand side of the next iteration
        history.append(r_new)
        inc = alpha * size
        stagnated = _stagnated(r_new, history[-2], floor)
        if alpha == 1.0 and (inc < settings.tol or r_new <= settings.rtol * r0 or stagnated):
            return x, report(True, it)
        exact = getattr(problem, "simplified_exact", True)   # else estimated with a lagged factorization
        if (alpha == 1.0 and settings.simplified_check and simplified is not None
                and (exact or settings.lagged_check_margin > 0)):
            x, steps, done = _chord_steps(x, dx, res, scales, free, settings, simplified, residual_norm, history,
                                          margin=1.0 if exact else settings.lagged_check_margin,
                                          budget=MAX_CHORD_STEPS if exact else 0)
            chords += steps
            if done:
                return x, report(True, it, simplified=True)
    return x, report(False, settings.max_iterations,
                     f"no convergence in {settings.max_iterations} iterations (residual {history[-1]:.3g}, started {r0:.3g})")


def _chord_steps(x, dx, res, scales, free, settings, simplified, residual_norm, history, margin=1.0,
                 budget=MAX_CHORD_STEPS):
    """Quasi-Newton steps after the full Newton step x = x_k - dx, on the factorization of
    J(x_k) (``simplified``: R -> J(x_k)^-1 R, one triangular solve; ``res`` holds R(x)).

    QNERR (Deuflhard 2004, Sec. 2.1.4): with the applied steps d_0 = -dx, d_1, ... and the
    scaled inner product <a, b> = sum a b / scales^2 over free dofs, the Broyden ("good")
    secant updates of J(x_k) give the next step from one solve,
        v = -J(x_k)^-1 R(x_j+1);  v += d_i <d_i-1, v> / <d_i-1, d_i-1>  (i = 1..j)
        d_j+1 = v / (1 - <d_j, v> / <d_j, d_j>),
    and theta_j = |v| / |d_j| estimates the contraction. Without ``settings.broyden`` the step
    is v (plain chord steps). The first v is the simplified Newton correction: a step below
    ``tol`` (1 - theta) there or later is added and accepted (``done``: the error left is about
    |d| / (1 - theta), as for a contraction with rate theta); the steps stop when theta reaches
    ``chord_contraction`` or after ``budget`` steps. ``margin`` < 1 tightens the acceptance
    where ``simplified`` only estimates J(x_k)^-1 (a lagged factorization:
    NewtonSettings.lagged_check_margin). Returns (x, steps taken, done); ``res`` holds R(x) on
    return."""
    weight = free / (scales * scales)

    def dot(a, b):
        return float(np.dot(a * weight, b))

    steps, norms = [-dx], [dot(dx, dx)]
    taken = 0
    while True:
        v = simplified(res)
        if v is None or not np.all(np.isfinite(v)) or norms[-1] <= 0.0:
            return x, taken, False
        v = -v
        if settings.broyden:
            for prev, step, norm in zip(steps, steps[1:], norms):
                v += step * (dot(prev, v) / norm)
            a = dot(steps[-1], v) / norms[-1]
            d = v / (1.0 - a) if abs(a) < 1.0 else v  # |a| <= theta: the steps stop at |a| >= 1
        else:
            d = v
        theta = np.sqrt(dot(v, v) / norms[-1])
        if np.max(np.abs(d) / scales) < settings.tol * (1.0 - theta) * margin:  # the error left ~ |d| / (1 - theta)
            return x + d, taken, True
        if not (theta < settings.chord_contraction and taken < budget):
            return x, taken, False
        r_new = residual_norm(x + d)
        taken += 1
        if not np.isfinite(r_new):
            residual_norm(x)  # back to R(x) in ``res``
            return x, taken, False
        x = x + d
        history.append(r_new)
        steps.append(d)
        norms.append(dot(d, d))
