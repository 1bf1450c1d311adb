"""The transport of the coupled FE against an independent 1D computation.

A column of height H, its sides symmetry planes (u_x = 0, no flux), its bottom free and sealed,
its top exposed (Eq. 6), swells in uniaxial strain: F = diag(1, 1, lambda) (plane strain holds
the third direction). Equilibrium makes P_zz = 0 everywhere, so lambda and mu~ are local
functions of J^s (physics.gel, checked against finite differences elsewhere), and the fluid
balance reduces to one nonlinear diffusion equation in the reference height Z,

    dJ^s/dt = d/dZ ( D (J^s - phi0) / (R theta / Omega) lambda^-2  d mu~(J^s)/dZ ),

with the mobility m = D c / (R theta) of the paper (Methods) pulled back (C^-1_zz = lambda^-2),
J^s = mu~^-1(mu~_b(t)) at the top and no flux at the bottom. It is solved here by finite
volumes on 300 cells and scipy's BDF (method of lines; 800 cells change the uptake by 1e-4
relative), and the FE run's solvent uptake per unit width is compared with it. This checks the
mobility (its phi0, R theta / Omega and C^-1 factors), the storage term, the coupling and the
time stepping together: a factor 2 in D alone moves the early uptake by ~sqrt(2).
"""
import ngsolve as ngs
import numpy as np
import pytest
from netgen.geom2d import SplineGeometry
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.sparse import diags

from groovemorph.design.model import Protocol, Stage
from groovemorph.materials import PRESETS
from groovemorph.physics.gel import chemical_potential, first_piola
from groovemorph.physics.protocol import boundary_potential
from groovemorph.solve.problem import GelProblem
from groovemorph.solve.stepping import StepSettings, run

H = 1.0   # mm
TIMES = (0.25, 0.5)   # t / tau, tau = H^2 / D


def fe_uptake(mat, bc, end, nz, times=TIMES, states=None):
    """Solvent taken up per unit width [mm] at ``times`` (t / tau), FE column of nz x 1 cells
    (h = H/nz); the steps also land on the protocol's stage switches. ``states``: a list the
    run's states are appended to."""
    a = H / nz
    geo = SplineGeometry()
    geo.AddRectangle((0, 0), (a, H), bcs=["bottom", "symmetry_x", "exposed", "symmetry_x"])
    prob = GelProblem(ngs.Mesh(geo.GenerateMesh(maxh=a)), mat)
    stops = [f * end / times[-1] for f in times]
    out, v0 = {}, None
    for t, st in run(prob, bc, end, StepSettings(dt_max=end / 200), stops=stops + bc.stage_starts()[1:],
                     thickness=H):
        v0 = prob.solvent_volume(st.x) if v0 is None else v0
        if states is not None:
            states.append(st)
        for s in stops:
            if abs(t - s) < 1e-9:
                out[s] = (prob.solvent_volume(st.x) - v0) / a
    return [out[s] for s in stops]


def column_1d_uptake(mat, bc, end, cells=300, times=TIMES):
    """The same uptake from the 1D reduction (module docstring) at ``times`` (t / tau)."""
    def lam_of(js):   # P_zz(diag(1, 1, lambda), J^s) = 0
        return brentq(lambda l: first_piola(mat, np.diag([1.0, 1.0, l]), js)[2, 2], 0.2, 20.0, xtol=1e-15)

    js_eq = brentq(lambda js: chemical_potential(mat, lam_of(js), js), 1.0 + 1e-9, 50.0)
    grid = np.linspace(1.0 - 1e-3, js_eq + 1e-3, 4001)
    lam = np.array([lam_of(j) for j in grid])
    mu = chemical_potential(mat, lam, grid)
    assert np.all(np.diff(mu) > 0)
    dz = H / cells

    def rhs(t, js):
        j = np.append(js, np.interp(bc(t), mu, grid))   # node `cells`: the exposed top
        m = mat.diffusivity * (j - mat.phi0) / mat.rt_over_omega / np.interp(j, grid, lam) ** 2
        flux = -0.5 * (m[1:] + m[:-1]) * np.diff(np.interp(j, grid, mu)) / dz
        return -np.diff(np.concatenate([[0.0], flux])) / np.append(dz / 2, np.full(cells - 1, dz))

    stops = [f * end / times[-1] for f in times]
    sol = solve_ivp(rhs, (0, end), np.ones(cells), method="BDF", t_eval=stops, rtol=1e-8, atol=1e-11,
                    jac_sparsity=diags([1, 1, 1], [-1, 0, 1], shape=(cells, cells), dtype=float))
    assert sol.status == 0
    weights = np.full(cells + 1, dz)
    weights[0] = weights[-1] = dz / 2
    return [float(weights @ (np.append(sol.y[:, k], np.interp(bc(s), mu, grid)) - 1.0)) for k, s in enumerate(stops)]


@pytest.mark.parametrize("name,nz,tol", [("pdms", 40, 2e-3), ("pasta", 80, 6e-3)])
def test_column_uptake_matches_the_1d_reduction(name, nz, tol):
    """Reference: the 1D reduction above. Tolerance: the FE's spatial error, measured (2026-12-25)
    PDMS h = H/40: -6e-4 / -9e-4 at t = tau/4 / tau/2 (h = H/80: +4e-4 / -1e-4); pasta h = H/80:
    +3.7e-3 / +4.1e-3 (h = H/40: +6.7e-3 / +1.3e-2): it shrinks with h, the 1D solution does not
    move (earlier times, before the front spans a few elements, differ by ~2 %); steps of at
    most t/200 (t/100: pasta +6.3e-3 at tau/4, the time error showing)."""
    mat = PRESETS[name]
    end = TIMES[-1] * H * H / mat.diffusivity
    bc = boundary_potential(mat, Protocol((Stage("swell", end),)))
    fe = fe_uptake(mat, bc, end, nz)
    ref = column_1d_uptake(mat, bc, end)
    assert ref[0] > 0.05 and ref[1] > ref[0]     # well into the transient, not near equilibrium
    np.testing.assert_allclose(fe, ref, rtol=tol)


def test_column_through_a_swell_deswell_switch():
    """The same column swollen to tau/4 and then dried (the Fermi-Dirac switch of Eq. 6 and its
    drop of the boundary potential to the as-made value) to tau/2. Reference: the 1D reduction
    under the same boundary potential, the uptake after the switch at tau/3 and tau/2 to 5e-3.
    Measured (2026-12-25), h = H/40: -3.2e-3 / -1.9e-3 (H/80: -1.8e-3 / -1.1e-3, H/160: -1.5e-3
    / -0.9e-3; the 1D solution moves by 8e-5 from 300 to 800 cells). At the switch itself the
    freshly dried skin is thinner than an element: -1.5 % at H/40, -0.6 % at H/80, so it is
    not compared. The stepping's restart at a stage switch (stepping.run): a step lands on
    the switch exactly, the next one is backward Euler from t_d / 50 without history (an
    extrapolation across the switch would predict more swelling)."""
    mat = PRESETS["pdms"]
    tau = H * H / mat.diffusivity
    bc = boundary_potential(mat, Protocol((Stage("swell", tau / 4), Stage("deswell", tau / 4))))
    times = (1 / 3, 0.5)
    states = []
    fe = fe_uptake(mat, bc, tau / 2, 40, times=times, states=states)
    ref = column_1d_uptake(mat, bc, tau / 2, times=times)
    assert 0.05 < ref[1] < ref[0] < 0.2   # drying: the uptake (0.23 at the switch) falls
    np.testing.assert_allclose(fe, ref, rtol=5e-3)
    k = next(i for i, st in enumerate(states) if abs(st.t - tau / 4) < 1e-9)
    switch, after = states[k], states[k + 1]
    assert not switch.history and states[k - 1].history
    assert after.dt == pytest.approx(mat.t_d / 50, rel=1e-12) and after.order == 1


def test_axisymmetric_column_uptake_matches_the_1d_reduction():
    """The same column as a body of revolution: the (r, z) section of a cylinder of radius
    H/40, its axis and its rim held at u_r = 0 and sealed ("axis"), so the hoop stretch u_r/r is
    0 and the strain uniaxial again: the 1D reduction holds unchanged, and the uptake per unit
    area (solvent volume per radian over r^2/2) is the 1D uptake. This checks the axisymmetric
    storage and flux weights (the storage taken at each element's centre radius, so that the
    axis vertices keep theirs). Tolerance 1.5e-3: measured -1.0e-4 / -9.8e-4 at tau/4 / tau/2
    (2026-12-25; the plane column -6e-4 / -9e-4), and the storage weighted by each vertex's
    radius instead reads -2.2e-3 / -1.6e-3."""
    mat = PRESETS["pdms"]
    end = TIMES[-1] * H * H / mat.diffusivity
    bc = boundary_potential(mat, Protocol((Stage("swell", end),)))
    a = H / 40
    geo = SplineGeometry()
    geo.AddRectangle((0, 0), (a, H), bcs=["bottom", "axis", "exposed", "axis"])
    prob = GelProblem(ngs.Mesh(geo.GenerateMesh(maxh=a)), mat, axisymmetric=True)
    stops = [f * end / TIMES[-1] for f in TIMES]
    fe, v0 = {}, None
    for t, st in run(prob, bc, end, StepSettings(dt_max=end / 200), stops=stops, thickness=H):
        v0 = prob.solvent_volume(st.x) if v0 is None else v0
        fe.update({s: (prob.solvent_volume(st.x) - v0) / (a * a / 2) for s in stops if abs(t - s) < 1e-9})
    np.testing.assert_allclose([fe[s] for s in stops], column_1d_uptake(mat, bc, end), rtol=1.5e-3)


def test_a_stage_with_its_own_time_scale_restarts_at_its_own_t_d_over_50():
    """Eq. 6 per stage: a deswell stage with t_d a quarter of the material's ramps four times
    faster, so the stepping's restart at the switch is that stage's t_d / 50 (before 0.8.6 the
    first stage's t_d / 50 for every stage: four times too large a first step here); the run's
    first step is the first stage's t_d / 50. Exact: the step sizes are set, not computed."""
    mat = PRESETS["pdms"]
    tau = H * H / mat.diffusivity
    fast = mat.t_d / 4
    bc = boundary_potential(mat, Protocol((Stage("swell", tau / 8), Stage("deswell", tau / 8, t_d=fast))))
    states = []
    fe_uptake(mat, bc, tau / 4, 8, times=(1.0,), states=states)
    k = next(i for i, st in enumerate(states) if abs(st.t - tau / 8) < 1e-9)
    assert states[1].dt == pytest.approx(mat.t_d / 50, rel=1e-12)
    assert states[k + 1].dt == pytest.approx(fast / 50, rel=1e-12) and states[k + 1].order == 1
