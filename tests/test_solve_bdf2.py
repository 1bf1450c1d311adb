"""The variable-step BDF2 time scheme (solve/forms.py, solve/stepping.py).

References: the exactness of the BDF2 rate on quadratics and its Taylor error constant
(polynomials evaluated directly), and the observed order of the time discretization on a
free-swelling block with fixed steps (a refinement study against a fine BDF2 run): order 1
for backward Euler, 2 for BDF2.
"""
import numpy as np
import ngsolve as ngs
import pytest
from netgen.occ import Box, OCCGeometry, Pnt

from groovemorph.design.model import Protocol, Stage
from groovemorph.materials import PRESETS
from groovemorph.physics.protocol import boundary_potential
from groovemorph.solve.forms import bdf2_coefficients
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.stepping import StepSettings, bdf2_error_constant, run

RNG = np.random.default_rng(7)
STEP_PAIRS = [(1.0, 1.0), (2.0, 1.0), (0.5, 1.0), *zip(RNG.uniform(0.2, 3, 5), RNG.uniform(0.2, 3, 5))]


def _rate(y, t_new, dt, dt_old):
    """BDF2 rate of the function y at t_new from the levels t_new - dt, t_new - dt - dt_old."""
    c0, c2 = bdf2_coefficients(dt, dt_old)
    y1, y0, ym = y(t_new), y(t_new - dt), y(t_new - dt - dt_old)
    return (c0 * (y1 - y0) - c2 * (y0 - ym)) / dt


@pytest.mark.parametrize("dt,dt_old", STEP_PAIRS)
def test_bdf2_rate_is_exact_on_quadratics(dt, dt_old):
    """Reference: d/dt (a + b t + c t^2) = b + 2 c t, to 1e-12; equal steps give the textbook
    (3/2, -2, 1/2)."""
    a, b, c, t = 0.3, -1.7, 2.2, 4.1
    assert _rate(lambda s: a + b * s + c * s * s, t, dt, dt_old) == pytest.approx(b + 2 * c * t, rel=1e-12)
    assert bdf2_coefficients(1.0, 1.0) == pytest.approx((1.5, 0.5), abs=1e-15)


@pytest.mark.parametrize("dt,dt_old", STEP_PAIRS)
def test_bdf2_error_constant_matches_a_cubic(dt, dt_old):
    """Reference: on y = t^3 (y''' = 6) the rate's defect dt (rate - y') divided by c0 is the
    local error B y''' of stepping.bdf2_error_constant (Taylor: exact for a cubic), to 1e-10;
    equal steps: B = 2/9 dt^3 (Hairer, Norsett & Wanner I, III.2)."""
    t = 1.3
    defect = dt * (_rate(lambda s: s ** 3, t, dt, dt_old) - 3 * t * t)
    c0, _ = bdf2_coefficients(dt, dt_old)
    assert -defect / c0 == pytest.approx(bdf2_error_constant(dt, dt_old) * 6.0, rel=1e-10)
    assert bdf2_error_constant(2.0, 2.0) == pytest.approx(2 / 9 * 8, rel=1e-14)


def test_unknown_scheme_is_refused():
    with pytest.raises(ValueError, match="unknown time scheme 'rk4'"):
        StepSettings(scheme="rk4")


def test_auto_scheme_is_bdf2_in_3d_and_euler_in_2d():
    """The default scheme "auto" stands for BDF2 on 3D meshes and backward Euler on 2D ones
    (stepping.AUTO_SCHEME, measured: docs/model.md, "Time stepping"); explicit ones stay, and
    tolerances need a resolved scheme (each scheme has its own defaults)."""
    auto = StepSettings()
    assert auto.scheme == "auto"
    assert auto.resolved(3).scheme == "bdf2" and auto.resolved(2).scheme == "euler"
    assert StepSettings(scheme="bdf2").resolved(2).scheme == "bdf2"
    assert auto.resolved(3).tolerances(2.0) == pytest.approx((2e-3, 5e-3))
    assert auto.resolved(2).tolerances(2.0) == pytest.approx((4e-3, 1e-2))
    with pytest.raises(ValueError, match="resolve"):
        auto.tolerances(2.0)


@pytest.fixture(scope="module")
def block():
    box = Box(Pnt(0, 0, 0), Pnt(1, 1, 1))
    box.faces.name = "exposed"
    mesh = ngs.Mesh(OCCGeometry(box).GenerateMesh(maxh=0.6))
    mat = PRESETS["pdms"]
    return GelProblem(mesh, mat, Discretization()), mat


#: a slow surface ramp (t_d = 100 s instead of PDMS's 16 s) resolved by every step size
#: below, so the errors are in the asymptotic range (with t_d = 16 s the coarse BDF2 runs are
#: pre-asymptotic: observed "orders" 3.7 and 5.1)
END, T_D = 200.0, 100.0


def _fixed_step_run(problem, mat, scheme, n):
    """The block's state at END after n equal steps (tolerances out of the way)."""
    bc = boundary_potential(mat, Protocol((Stage("swell", END, t_d=T_D),)))
    dt = END / n
    settings = StepSettings(scheme=scheme, dt_initial=dt, dt_max=dt, u_tol=1e9, js_tol=1e9)
    states = [st for _, st in run(problem, bc, END, settings, thickness=1.0)]
    assert states[-1].step == n
    return states


def test_observed_orders_of_euler_and_bdf2(block):
    """Free swelling of a unit PDMS block (H^2/D = 500 s) over 0-200 s with 12, 24, 48 equal
    steps against BDF2 with 384: the error of the solvent volume halves per halving of dt for
    backward Euler (observed order 1 +- 0.1; measured 1.01, 1.01) and quarters for BDF2 (2 +-
    0.25; measured 1.83, 1.95: its first two steps are Euler, an O(dt^2) start), and BDF2's
    error at 24 steps is below 1/20 of Euler's (measured 1/38)."""
    problem, mat = block
    ref = problem.solvent_volume(_fixed_step_run(problem, mat, "bdf2", 384)[-1].x)
    errors, orders = {}, {}
    for scheme in ("euler", "bdf2"):
        runs = [_fixed_step_run(problem, mat, scheme, n) for n in (12, 24, 48)]
        errors[scheme] = np.array([abs(problem.solvent_volume(r[-1].x) - ref) for r in runs])
        orders[scheme] = np.log2(errors[scheme][:-1] / errors[scheme][1:])
    assert np.all(np.abs(orders["euler"] - 1.0) < 0.1), orders
    assert np.all(np.abs(orders["bdf2"] - 2.0) < 0.25), orders
    assert errors["bdf2"][1] < errors["euler"][1] / 20, errors
    assert [s.order for s in runs[0][:4]] == [1, 1, 1, 2]  # t = 0, two Euler steps, then BDF2


class _Stub:
    """Four displacement dofs and two of w, whose swelling ratio is 2 w (a linear stand-in)."""
    range_u = range(0, 4)

    @staticmethod
    def swelling_ratio(x):
        return 2.0 * x[4:]


def test_local_error_weighs_u_and_js_by_their_own_tolerances():
    # reference: weight |du| / u_tol and weight |dJ^s| / js_tol, the larger of the two (1e-14)
    from groovemorph.solve.stepping import _local_error

    ref = np.zeros(6)
    only_u, only_w = ref.copy(), ref.copy()
    only_u[2], only_w[5] = 3e-3, 1e-3
    assert _local_error(_Stub, only_u, ref, 0.5, 1e-3, 1e-2) == pytest.approx(0.5 * 3e-3 / 1e-3, rel=1e-14)
    assert _local_error(_Stub, only_w, ref, 0.5, 1e-3, 1e-2) == pytest.approx(0.5 * 2e-3 / 1e-2, rel=1e-14)


def test_step_factor_is_the_controller_of_the_scheme_s_order():
    # reference: 0.9 err^(-1/(p + 1)), at least 0.2: err 4 at order 1 and err 8 at order 2 both give 0.45
    from groovemorph.solve.stepping import _step_factor

    assert _step_factor(4.0, 1) == pytest.approx(0.45, rel=1e-15)
    assert _step_factor(8.0, 2) == pytest.approx(0.45, rel=1e-15)
    assert _step_factor(1e6, 1) == 0.2


def test_the_given_tolerances_reach_the_error_test(block, monkeypatch):
    # invariant: every local-error estimate of a run sees u_tol and js_tol as given (not swapped)
    import groovemorph.solve.stepping as stepping

    problem, mat = block
    seen = []
    real = stepping._local_error

    def spy(problem, x_new, x_ref, weight, u_tol, js_tol):
        seen.append((u_tol, js_tol))
        return real(problem, x_new, x_ref, weight, u_tol, js_tol)

    monkeypatch.setattr(stepping, "_local_error", spy)
    bc = boundary_potential(mat, Protocol((Stage("swell", 20.0),)))
    for scheme in ("euler", "bdf2"):
        seen.clear()
        list(run(problem, bc, 20.0, StepSettings(scheme=scheme, u_tol=3e-3, js_tol=7e-3), thickness=1.0))
        assert seen and set(seen) == {(3e-3, 7e-3)}


def test_quadratic_extrapolation_is_exact_on_quadratics():
    """Reference: the Lagrange extrapolation through three levels (stepping._quadratic, Newton's
    start and BDF2's error reference) reproduces a quadratic in t exactly at any later time
    and unequal spacing, to 1e-12 (its error constant P dt (dt + dt_1)(dt + dt_1 + dt_2)/6 x'''
    vanishes)."""
    from groovemorph.solve.stepping import State, _quadratic
    a, b, c = np.array([0.3, -1.0]), np.array([2.0, 0.5]), np.array([-0.7, 1.1])
    x = lambda t: a + b * t + c * t * t  # noqa: E731
    levels = [State(t, 0.0, k, x(t)) for k, t in enumerate((1.0, 1.4, 2.5))]
    for t in (2.6, 3.9, 7.0):
        np.testing.assert_allclose(_quadratic(*levels, t), x(t), rtol=1e-12)
    cubic = _quadratic(*[State(s.t, 0.0, 0, s.t ** 3 * np.ones(1)) for s in levels], 3.0)
    # x''' = 6: error -(t - t0)(t - t1)(t - t2) of the cubic's interpolant
    assert 27.0 - cubic[0] == pytest.approx((3.0 - 1.0) * (3.0 - 1.4) * (3.0 - 2.5), rel=1e-12)
