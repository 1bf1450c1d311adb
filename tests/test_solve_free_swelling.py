"""FE free swelling of a block converges to the analytic equilibrium (physics.gel.free_swelling)."""
import dataclasses

import ngsolve as ngs
import numpy as np
import pytest
from netgen.occ import Box, OCCGeometry, Pnt

from groovemorph.design.model import Protocol, Stage
from groovemorph.materials import PRESETS
from groovemorph.physics.gel import free_swelling
from groovemorph.physics.protocol import boundary_potential
from groovemorph.solve.balance import step_balance
from groovemorph.solve.problem import Discretization, GelProblem
from groovemorph.solve.newton import NewtonSettings
from groovemorph.solve.stepping import StepSettings, run


@pytest.fixture(scope="module")
def cube():
    box = Box(Pnt(0, 0, 0), Pnt(1, 1, 1))
    box.faces.name = "exposed"
    return ngs.Mesh(OCCGeometry(box).GenerateMesh(maxh=0.6))


SCHEMES = [("euler", False), ("euler", True), ("bdf2", False)]


def _swell_with_balance(prob, mat, end, settings):
    """Swell ``prob`` from as made for ``end`` seconds; (uptake, inflow) per step (step_balance,
    the scheme each step took) and the last state."""
    bc = boundary_potential(mat, Protocol((Stage("swell", end),)))
    prev = prev2 = None
    balance = []
    for _, st in run(prob, bc, end, settings, thickness=1.0):
        if prev is not None:
            two = st.order == 2
            balance.append(step_balance(prob, prev.x, st.x, st.dt, prev2.x if two else None, prev.dt if two else None))
        prev2, prev = prev, st
    uptake, inflow = np.array(balance).T
    return uptake, inflow, st


@pytest.mark.parametrize("scheme,mixed", SCHEMES, ids=["u-mu-w", "mixed-pressure", "u-mu-w-bdf2"])
@pytest.mark.parametrize("name,end", [("pdms", 2e5), ("pasta", 2e6)])
def test_block_reaches_free_swelling_equilibrium(cube, name, end, scheme, mixed):
    """Reference: analytic free swelling (T = 0, mu = mu0); tolerance 1e-6 relative on J^s and
    on the stretch (the exact field u = (lambda - 1) X lies in the P2 space). Along the way every
    step conserves solvent: uptake = dt * consistent boundary inflow to 1e-8 relative (a BDF2
    step's uptake is the scheme's rate times dt, solve/balance.py)."""
    mat = PRESETS[name]
    prob = GelProblem(cube, mat, Discretization(mixed=mixed))
    settings = StepSettings(dt_max=end / 10, scheme=scheme)
    if scheme == "bdf2":
        # Newton to 1e-10 (the default 1e-7 leaves up to ~2e-8 of a BDF2 step's uptake here):
        # the balance tests the forms' consistency, not Newton's stopping test
        settings = dataclasses.replace(settings, newton=NewtonSettings(tol=1e-10, rtol=1e-10))
    else:
        # Newton's stop on the estimate of a lagged factorization (3D, lagged_check_margin) leaves
        # up to ~3e-8 of a step's uptake here (test_lagged_stop_keeps_the_balance_at_newtons_level):
        # off, where the balance tests the forms' consistency
        settings = dataclasses.replace(settings, newton=NewtonSettings(lagged_check_margin=0.0))
    uptake, inflow, st = _swell_with_balance(prob, mat, end, settings)
    assert (st.order == 2) == (scheme == "bdf2")
    total = uptake.sum()
    # per step, relative to the step's uptake; steps taking < 1e-4 of the total (late, nearly
    # saturated) are held to 1e-12 of the total instead (Euler: their uptake is near
    # round-off), BDF2: to 1e-7 -- on them the residual norm, which mixes forces and fluxes, is
    # at the forces' round-off while the flux rows are ~1e-9, so Newton may stop by its
    # stagnation floor (NewtonSettings.atol) with the balance not yet exact (measured: 3e-8 of
    # the total on one step at 7.6e4 s, the others below 1e-14)
    big = np.abs(uptake) > 1e-4 * total
    worst = np.max(np.abs(uptake - inflow)[big] / np.abs(uptake[big]))
    small = 1e-7 if scheme == "bdf2" else 1e-12
    assert np.all(np.abs(uptake - inflow)[~big] < small * total)
    eq = free_swelling(mat)
    js = prob.swelling_ratio(st.x)
    assert np.abs(js / eq.swelling_ratio - 1).max() < 1e-6
    u, _, _ = prob.split(st.x)
    deformed = prob.vertex_points() + u
    stretch = np.ptp(deformed, axis=0)  # unit cube -> edge lengths
    assert np.abs(stretch / eq.stretch - 1).max() < 1e-6
    assert worst < 1e-8, f"solvent balance violated by {worst:.2e} relative"
    if mixed:  # the pressure field is K ln J^e = -G (lambda^2 - 1) of the free-swelling state
        p = st.x[prob.range_p.start:prob.range_p.stop]
        p_exact = -mat.shear_modulus * (eq.stretch ** 2 - 1)
        assert np.abs(p - p_exact).max() < 1e-6 * mat.shear_modulus


def test_lagged_stop_keeps_the_balance_at_newtons_level(cube):
    """With Newton's defaults in 3D, where it may stop on the simplified correction estimated
    with a lagged factorization (NewtonSettings.lagged_check_margin, since 0.6.4), every step
    still conserves solvent to Newton's level: uptake = dt * consistent boundary inflow to 1e-7
    of the step's uptake (the bound BDF2's steps meet at the default tolerance) and to 1e-9 of
    the total on the nearly saturated steps (measured 3.2e-8 and 3.5e-10; without that stop
    7.9e-10 and 4e-15), and the block reaches the analytic free swelling to 1e-6."""
    mat = PRESETS["pdms"]
    prob = GelProblem(cube, mat, Discretization())
    end = 2e5
    uptake, inflow, st = _swell_with_balance(prob, mat, end, StepSettings(dt_max=end / 10, scheme="euler"))
    total = uptake.sum()
    big = np.abs(uptake) > 1e-4 * total
    assert np.max(np.abs(uptake - inflow)[big] / np.abs(uptake[big])) < 1e-7
    assert np.all(np.abs(uptake - inflow)[~big] < 1e-9 * total)
    assert np.abs(prob.swelling_ratio(st.x) / free_swelling(mat).swelling_ratio - 1).max() < 1e-6


def test_full_ring_swells_freely():
    """A full annulus (no straight bottom edge: the rigid-motion supports fall back to bottom
    vertices apart along x) swells freely: reference the analytic free-swelling state, 1e-6
    relative on J^s, and the deformed ring is the as-made one stretched by lambda and moved
    rigidly to 1e-6 of its outer radius -- supports that constrained the deformation would
    leave stresses and a non-uniform J^s."""
    from netgen.occ import Axes, Cylinder, Z

    ax = Axes((0, 0, 0), Z)
    body = Cylinder(ax, 5.0, 1.0) - Cylinder(ax, 3.0, 1.0)
    body.faces.name = "exposed"
    mesh = ngs.Mesh(OCCGeometry(body).GenerateMesh(maxh=1.5))
    mat = PRESETS["pdms"]
    prob = GelProblem(mesh, mat, Discretization())
    end = 2e5
    bc = boundary_potential(mat, Protocol((Stage("swell", end),)))
    for _, st in run(prob, bc, end, StepSettings(dt_max=end / 10), thickness=1.0):
        pass
    eq = free_swelling(mat)
    assert np.abs(prob.swelling_ratio(st.x) / eq.swelling_ratio - 1).max() < 1e-6
    u, _, _ = prob.split(st.x)
    a = eq.stretch * prob.vertex_points()
    b = prob.vertex_points() + u
    a, b = a - a.mean(axis=0), b - b.mean(axis=0)
    w, _, vt = np.linalg.svd(b.T @ a)
    rot = w @ vt  # best rotation a -> b: the supports may shift and turn the ring rigidly
    assert np.abs(a @ rot.T - b).max() < 1e-6 * eq.stretch * 5.0


def test_free_width_section_reaches_the_3d_free_swelling_equilibrium():
    """Generalized plane strain (Discretization.width = "free"): a 2D square section, every edge
    exposed, swells like a free 3D block -- reference the analytic free swelling (J^s and the
    stretch lambda, in plane and across the width: F33 = 1 + e = lambda, k = 0), 1e-6 relative;
    plane strain (the default) instead holds F33 = 1 and swells more in plane (checked to exceed
    lambda by more than 5 %)."""
    from netgen.occ import WorkPlane

    face = WorkPlane().Rectangle(1, 1).Face()
    face.edges.name = "exposed"
    mesh = ngs.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=0.5))
    mat = PRESETS["pdms"]
    end = 2e5
    bc = boundary_potential(mat, Protocol((Stage("swell", end),)))
    eq = free_swelling(mat)
    stretch = {}
    for width in ("free", "plane_strain"):
        prob = GelProblem(mesh, mat, Discretization(width=width))
        for _, st in run(prob, bc, end, StepSettings(dt_max=end / 10), thickness=1.0):
            pass
        u, _, _ = prob.split(st.x)
        stretch[width] = np.ptp(prob.vertex_points() + u, axis=0)
        if width == "free":
            assert np.abs(prob.swelling_ratio(st.x) / eq.swelling_ratio - 1).max() < 1e-6
            assert np.abs(stretch[width] / eq.stretch - 1).max() < 1e-6
            e, k = st.x[prob.range_width.start:prob.range_width.stop]
            assert abs((1 + e) / eq.stretch - 1) < 1e-6 and abs(k) < 1e-6
    assert np.all(stretch["plane_strain"] / eq.stretch - 1 > 0.05)


@pytest.mark.parametrize("kw,match", [(dict(width="sideways"), "expected one of"),
                                      (dict(width="free", mixed=True), "2D plane sections")])
def test_free_width_refuses_what_it_cannot_do(cube, kw, match):
    """Bad settings get a clear error: an unknown width; free width with the mixed pressure; on a
    3D mesh (the cube)."""
    from groovemorph.errors import GroovemorphError

    with pytest.raises(GroovemorphError, match=match):
        GelProblem(cube, PRESETS["pdms"], Discretization(**kw))
