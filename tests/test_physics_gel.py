"""The gel model's stress and chemical potential are derivatives of one free energy (Eqs. 3, 5)."""
import numpy as np
import pytest

from groovemorph.materials import PRESETS
from groovemorph.physics.gel import (as_made_potential, cauchy_stress, chemical_potential, elastic_energy,
                                     elastic_potential, first_piola, free_energy, free_energy_F, free_swelling,
                                     mixing_energy, mixing_potential, mixing_potential_slope)

MATERIALS = list(PRESETS.values())


def random_state(rng):
    F = np.eye(3) + 0.2 * rng.standard_normal((3, 3))
    if np.linalg.det(F) < 0.3:
        F = np.eye(3) + 0.05 * rng.standard_normal((3, 3))
    return F, 1.0 + 2.0 * rng.random()


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_first_piola_is_derivative_of_free_energy(mat):
    """Reference: central finite differences of psi(F), O(h^2); tolerance 1e-7 relative."""
    rng = np.random.default_rng(1)
    for _ in range(5):
        F, js = random_state(rng)
        P = first_piola(mat, F, js)
        h = 1e-6
        fd = np.zeros((3, 3))
        for i in range(3):
            for j in range(3):
                E = np.zeros((3, 3))
                E[i, j] = h
                fd[i, j] = (free_energy_F(mat, F + E, js) - free_energy_F(mat, F - E, js)) / (2 * h)
        assert np.allclose(P, fd, rtol=1e-7, atol=1e-7 * np.abs(P).max())


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_chemical_potential_is_derivative_of_free_energy(mat):
    """mu~ = d psi / d J^s (Eq. 5); reference: central differences, tolerance 1e-7 relative."""
    rng = np.random.default_rng(2)
    for _ in range(5):
        F, js = random_state(rng)
        h = 1e-6 * js
        fd = (free_energy_F(mat, F, js + h) - free_energy_F(mat, F, js - h)) / (2 * h)
        mu = chemical_potential(mat, np.linalg.det(F), js)
        assert abs(mu - fd) <= 1e-7 * max(1.0, abs(mu))


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_potential_parts_are_derivatives_of_their_energies(mat):
    """The two parts of Eq. 5 the forms use separately: d(mixing)/dJ^s and d(elastic)/dJ^s;
    reference: central differences, tolerance 1e-7 relative."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        F, js = random_state(rng)
        J, I1, h = np.linalg.det(F), np.trace(F.T @ F), 1e-6 * js
        fd_mix = (mixing_energy(mat, js + h) - mixing_energy(mat, js - h)) / (2 * h)
        fd_el = (elastic_energy(mat, I1, J, js + h) - elastic_energy(mat, I1, J, js - h)) / (2 * h)
        assert abs(mixing_potential(mat, js) - fd_mix) <= 1e-7 * max(1.0, abs(fd_mix))
        assert abs(elastic_potential(mat, J, js) - fd_el) <= 1e-7 * max(1.0, abs(fd_el))


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_mixing_potential_slope_is_its_derivative(mat):
    """d mu_mix / d J^s (the compiled Jacobian's vertex term); reference: central differences of
    mixing_potential, tolerance 1e-7 relative, from near the dry state to well swollen."""
    for js in (1.0005, 1.01, 1.3, 2.0, 3.0):
        h = 1e-6 * (js - mat.phi0)
        fd = (mixing_potential(mat, js + h) - mixing_potential(mat, js - h)) / (2 * h)
        assert abs(mixing_potential_slope(mat, js) - fd) <= 1e-7 * max(1.0, abs(fd))


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_cauchy_stress_matches_eq3(mat):
    """T = P F^T / J equals J^-1 [G (B - I) + K ln(J^e) I] (Eq. 3) to round-off."""
    rng = np.random.default_rng(3)
    F, js = random_state(rng)
    J = np.linalg.det(F)
    assert np.allclose(first_piola(mat, F, js) @ F.T / J, cauchy_stress(mat, F, js), atol=1e-12 * mat.bulk_modulus)


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_as_made_state_is_eq5_at_phi0(mat):
    """At F = I, J^s = 1: mu~ = (R theta / Omega)(ln(1 - phi0) + phi0 + chi phi0^2), exactly."""
    p0 = mat.phi0
    expected = mat.rt_over_omega * (np.log(1 - p0) + p0 + mat.chi * p0 ** 2)
    assert as_made_potential(mat) == pytest.approx(expected, rel=1e-14)
    # and the as-made sheet is stress free
    assert np.allclose(cauchy_stress(mat, np.eye(3), 1.0), 0.0, atol=1e-14)


@pytest.mark.parametrize("mat", MATERIALS, ids=lambda m: m.name)
def test_free_swelling_equilibrium_is_stress_free_at_solvent_potential(mat):
    """Equilibrium (lambda I, J^s): Cauchy stress 0 and mu~ = 0 to 1e-10 MPa."""
    eq = free_swelling(mat)
    F = eq.stretch * np.eye(3)
    assert np.abs(cauchy_stress(mat, F, eq.swelling_ratio)).max() < 1e-10
    assert abs(chemical_potential(mat, eq.volume_ratio, eq.swelling_ratio)) < 1e-10
    assert eq.polymer_fraction == pytest.approx(mat.phi0 / eq.swelling_ratio, rel=1e-14)
    assert eq.volume_ratio == pytest.approx(eq.stretch ** 3, rel=1e-14)
    # swelling: the gel takes up solvent, so the polymer fraction falls below phi0
    assert eq.polymer_fraction < mat.phi0


def test_free_swelling_is_monotone_in_potential():
    """More negative potential (drier environment) -> less swelling; at the as-made potential J = 1."""
    mat = PRESETS["pdms"]
    mus = np.linspace(as_made_potential(mat), 0.0, 6)
    J = [free_swelling(mat, m).volume_ratio for m in mus]
    assert J[0] == pytest.approx(1.0, abs=1e-9)
    assert all(b > a for a, b in zip(J, J[1:]))


def test_free_energy_matches_numpy_and_generic_backend():
    """The same free_energy() serves numpy and symbolic backends: psi(I) = mixing energy of the as-made state."""
    mat = PRESETS["pasta"]
    psi0 = free_energy(mat, 3.0, 1.0, 1.0)
    expected = mat.rt_over_omega * (1 - mat.phi0) * (np.log(1 - mat.phi0) + mat.chi * mat.phi0)
    assert psi0 == pytest.approx(expected, rel=1e-14)
    # the NGSolve backend (log = ngs.log, the forms' way) at a deformed, swollen state equals numpy's
    import ngsolve as ngs
    from netgen.geom2d import unit_square

    mesh = ngs.Mesh(unit_square.GenerateMesh(maxh=1.0))
    I1, J, js = 3.7, 1.9, 2.1
    cf = free_energy(mat, ngs.CoefficientFunction(I1), ngs.CoefficientFunction(J), ngs.CoefficientFunction(js),
                     log=ngs.log)
    assert cf(mesh(0.3, 0.3)) == pytest.approx(free_energy(mat, I1, J, js), rel=1e-14)


def test_free_swelling_drier_than_as_made_and_out_of_reach():
    """Below the as-made potential the gel deswells (J < 1, phi > phi0); the state satisfies its
    definition, T = 0 and mu~(lambda^3, J^s) = mu (1e-9); a potential above the pure solvent's
    reach (mu~ > 0: Flory-Huggins' part is negative) or one drier than phi -> 1 allows is one
    ValueError naming the potential."""
    from groovemorph.physics.gel import cauchy_stress, chemical_potential

    mat = PRESETS["pdms"]
    mu = 1.5 * as_made_potential(mat)
    eq = free_swelling(mat, mu)
    assert eq.volume_ratio < 1.0 and eq.polymer_fraction > mat.phi0
    F = eq.stretch * np.eye(3)
    assert np.abs(cauchy_stress(mat, F, eq.swelling_ratio)).max() < 1e-9 * mat.shear_modulus
    assert chemical_potential(mat, eq.volume_ratio, eq.swelling_ratio) == pytest.approx(mu, rel=1e-9)
    with pytest.raises(ValueError, match="no free-swelling equilibrium for mu = 5.0 MPa"):
        free_swelling(mat, 5.0)
    with pytest.raises(ValueError, match="drier than phi -> 1"):
        free_swelling(mat, -1e6)
