"""Newton's quasi-Newton (chord) steps on a kept factorization (solve/newton.py, _chord_steps:
QNERR, Deuflhard 2004, Sec. 2.1.4), on a small algebraic system whose root is known."""
import dataclasses

import numpy as np
import pytest

from groovemorph.solve.newton import MAX_CHORD_STEPS, NewtonSettings, _chord_steps

#: a mildly nonlinear 3x3 system F(x) = A x + c x^3 - b with the root ROOT (b follows from it)
A = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 0.5], [0.0, 0.5, 2.0]])
C = 0.8
ROOT = np.array([0.9, -0.6, 1.2])
B = A @ ROOT + C * ROOT ** 3
SCALES = np.array([1.0, 2.0, 0.5])  # the increment test is on |dx| / scales


def residual(x):
    return A @ x + C * x ** 3 - B


def jacobian(x):
    return A + np.diag(3.0 * C * x ** 2)


def _steps(settings, x0):
    """One exact Newton step from x0, then _chord_steps on J(x0): (x, steps taken, done, history)."""
    j0 = jacobian(x0)
    dx = np.linalg.solve(j0, residual(x0))
    x1 = x0 - dx
    res = np.empty(3)

    def residual_norm(xv):
        res[:] = residual(xv)
        return float(np.linalg.norm(res))

    residual_norm(x1)
    history = []
    x, taken, done = _chord_steps(x1, dx, res, SCALES, np.ones(3, dtype=bool), settings,
                                  lambda r: np.linalg.solve(j0, r), residual_norm, history)
    return x, taken, done, history


@pytest.mark.parametrize("broyden", [True, False])
def test_chord_steps_reach_the_root(broyden):
    """Reference: the known root of F. From a start 0.15 away (componentwise) both the
    Broyden-updated and the plain chord steps converge on J(x0) alone, and the accepted state is
    within Newton's tolerance (1e-7 of the scales; the last step is below it and the steps
    contract) of the root; ``res`` holds R(x) of the returned x."""
    settings = NewtonSettings(broyden=broyden)
    x, taken, done, history = _steps(settings, ROOT + np.array([0.15, -0.15, 0.15]))
    assert done and 0 < taken <= MAX_CHORD_STEPS
    assert np.max(np.abs(x - ROOT) / SCALES) < 10 * settings.tol
    assert len(history) == taken and all(b < a for a, b in zip(history, history[1:]))


def test_broyden_updates_converge_faster_than_plain_chord_steps():
    """Cross-check of the two step rules on the same factorization: the secant updates make the
    contraction superlinear, so Broyden's steps reach the tolerance in fewer steps than the
    plain chord steps (which contract linearly, at |I - J(x0)^-1 J(x*)|), with the same root."""
    x0 = ROOT + np.array([0.15, -0.15, 0.15])
    xb, nb, db, _ = _steps(NewtonSettings(broyden=True), x0)
    xc, nc, dc, _ = _steps(NewtonSettings(broyden=False), x0)
    assert db and dc and nb < nc
    np.testing.assert_allclose(xb, xc, atol=1e-6)


@pytest.mark.parametrize("broyden", [True, False])
def test_chord_steps_stop_when_they_do_not_contract(broyden):
    """Far from the root (a start 5 away, where J(x0) is a poor model) the steps stop at the
    contraction bound (theta >= chord_contraction) before MAX_CHORD_STEPS, not accepted, with
    ``res`` = R(x) of the returned x; with chord_contraction = 0 none are taken (the simplified
    check alone)."""
    x0 = ROOT + 5.0 * np.array([1.0, -1.0, 1.0])
    settings = NewtonSettings(broyden=broyden)
    x, taken, done, history = _steps(settings, x0)
    assert not done and 0 < taken < MAX_CHORD_STEPS and np.max(np.abs(x - ROOT)) > 0.1
    assert history[-1] == pytest.approx(np.linalg.norm(residual(x)), rel=1e-12)
    _, taken, done, _ = _steps(dataclasses.replace(settings, chord_contraction=0.0), x0)
    assert taken == 0 and not done


@pytest.mark.parametrize("theta", [0.3, 0.7])
def test_accepted_chord_state_is_within_the_tolerance(theta):
    """Reference: a linear system A x = B with the approximate inverse M = (1 - theta) A^-1, on
    which plain chord steps contract by exactly theta (e_j+1 = (I - M A) e_j = theta e_j). The
    acceptance test |d| < tol (1 - theta) bounds the error left, theta |d| / (1 - theta), by
    theta tol: the accepted state must be within tol of the root in the scaled max norm (an
    acceptance at |d| < tol alone leaves up to 2.3 tol at theta = 0.7), after as many steps as
    the contraction needs, and the contraction estimate must read theta."""
    settings = NewtonSettings(broyden=False)
    x = ROOT + np.array([1.0, -0.5, 0.25]) * 2e-6
    dx = (1.0 - theta) / theta * (x - ROOT)     # the step that brought e/theta to e
    res = A @ x - A @ ROOT
    a_inv = np.linalg.inv(A)
    seen = []

    def simplified(r):
        v = (1.0 - theta) * (a_inv @ r)
        seen.append(np.sqrt(np.sum((v / SCALES) ** 2)))
        return v

    def residual_norm(xv):
        res[:] = A @ xv - A @ ROOT
        return float(np.linalg.norm(res))

    history = []
    out, taken, done = _chord_steps(x, dx, res, SCALES, np.ones(3, dtype=bool), settings, simplified,
                                    residual_norm, history)
    error = np.max(np.abs(out - ROOT) / SCALES)
    assert done and error < theta * settings.tol * (1 + 1e-9)
    # steps taken until |d_j| = (1 - theta) |e_j| < tol (1 - theta), i.e. |e_j| < tol, from |e_0|
    e0 = np.max(np.abs(x - ROOT) / SCALES)
    assert taken == int(np.ceil(np.log(settings.tol / e0) / np.log(theta)))
    ratios = np.array(seen[1:]) / np.array(seen[:-1])
    np.testing.assert_allclose(ratios, theta, rtol=1e-6)
