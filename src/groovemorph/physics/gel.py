"""The polymeric gel model (Methods Eqs. 3 and 5, Table S3) as pure functions of a Material.

One free energy per unit reference (as-made) volume, in MPa:

    psi(F, J^s) = G/2 (I1 - 3 - 2 ln J)                         neo-Hookean network
                + K/2 (ln J^e)^2,   J^e = J / J^s                 elastic volume change
                + (R theta/Omega) (J^s - phi0) [ln(1 - phi) + chi phi]   Flory-Huggins mixing

with J^s = (lambda^s)^3 = 1 + Omega (c_R - c_R0) the swelling ratio, phi = phi0 / J^s the polymer
fraction and Omega c_R = J^s - phi0 the solvent volume per reference volume. Its derivatives give

    P   = d psi/dF   = G (F - F^-T) + K ln(J^e) F^-T     (Cauchy T = P F^T / J: Eq. 3)
    mu~ = d psi/dJ^s = (R theta/Omega)[ln(1-phi) + phi + chi phi^2] - K ln(J^e)/J^s   (Eq. 5)

where mu~ = (mu - mu0)/Omega is the chemical potential per solvent volume (MPa). The same
``free_energy`` builds both numpy values and NGSolve coefficient functions (pass ``log``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..materials import Material, preset


def network_energy(mat: Material, I1, J, log=np.log):
    """Neo-Hookean network part of psi [MPa]: G/2 (I1 - 3 - 2 ln J)."""
    return 0.5 * mat.shear_modulus * (I1 - 3.0 - 2.0 * log(J))


def elastic_energy(mat: Material, I1, J, js, log=np.log):
    """Network + elastic volume part of psi [MPa]: G/2 (I1 - 3 - 2 ln J) + K/2 (ln J^e)^2."""
    return network_energy(mat, I1, J, log) + 0.5 * mat.bulk_modulus * log(J / js) ** 2


def mixing_energy(mat: Material, js, log=np.log):
    """Flory-Huggins part of psi [MPa]: (R theta / Omega)(J^s - phi0)[ln(1 - phi) + chi phi]."""
    phi = mat.phi0 / js
    return mat.rt_over_omega * (js - mat.phi0) * (log(1.0 - phi) + mat.chi * phi)


def free_energy(mat: Material, I1, J, js, log=np.log):
    """psi [MPa] from I1 = tr(F^T F) (3D; plane strain adds 1 for F33), J = det F, js = J^s."""
    return elastic_energy(mat, I1, J, js, log) + mixing_energy(mat, js, log)


def free_energy_F(mat: Material, F, js):
    """psi for a full 3x3 deformation gradient (numpy)."""
    F = np.asarray(F, dtype=float)
    return free_energy(mat, np.trace(F.T @ F), np.linalg.det(F), js)


def piola_from(mat: Material, F, FinvT, J, js, log=np.log):
    """P = G (F - F^-T) + K ln(J/J^s) F^-T [MPa] from F, F^-T and J = det F: the one formula
    behind :func:`first_piola` (numpy) and the NGSolve forms (pass ``log=ngs.log``). In plane
    strain the 2 x 2 blocks are exact (F33 = 1)."""
    return mat.shear_modulus * (F - FinvT) + mat.bulk_modulus * log(J / js) * FinvT


def first_piola(mat: Material, F, js):
    """P = d psi / dF [MPa] (numpy, 3x3)."""
    F = np.asarray(F, dtype=float)
    return piola_from(mat, F, np.linalg.inv(F).T, np.linalg.det(F), js)


def cauchy_stress(mat: Material, F, js):
    """T = J^-1 [G (B - I) + K ln(J^e) I]  (Eq. 3) [MPa]."""
    F = np.asarray(F, dtype=float)
    J = np.linalg.det(F)
    B = F @ F.T
    return (mat.shear_modulus * (B - np.eye(3)) + mat.bulk_modulus * np.log(J / js) * np.eye(3)) / J


def mixing_potential(mat: Material, js, log=np.log):
    """Flory-Huggins part of mu~: (R theta/Omega)[ln(1 - phi) + phi + chi phi^2] [MPa]."""
    phi = mat.phi0 / js
    return mat.rt_over_omega * (log(1.0 - phi) + phi + mat.chi * phi * phi)


def mixing_potential_slope(mat: Material, js):
    """d mu_mix / d J^s [MPa]: (R theta/Omega)(-1/(1 - phi) + 1 + 2 chi phi)(-phi / J^s), the
    vertex term of the compiled Jacobian (solve/assembly.py)."""
    phi = mat.phi0 / js
    return mat.rt_over_omega * (-1.0 / (1.0 - phi) + 1.0 + 2.0 * mat.chi * phi) * (-phi / js)


def elastic_potential(mat: Material, J, js, log=np.log):
    """Elastic part of mu~: -K ln(J^e)/J^s [MPa]."""
    return -mat.bulk_modulus * log(J / js) / js


def chemical_potential(mat: Material, J, js, log=np.log):
    """mu~ = (mu - mu0)/Omega = d psi / d J^s [MPa] (Eq. 5): mixing + elastic part."""
    return mixing_potential(mat, js, log) + elastic_potential(mat, J, js, log)


def as_made_potential(mat: Material) -> float:
    """mu~ of the stress-free as-made sheet (F = I, J^s = 1, phi = phi0): the initial state and
    the 'dry' value a deswell stage returns to; mu_0 of Eq. 6 is this value."""
    return float(chemical_potential(mat, 1.0, 1.0))


def polymer_fraction(mat: Material, js):
    """phi = phi0 / J^s (Table S3)."""
    return mat.phi0 / js


@dataclass(frozen=True)
class Equilibrium:
    """Stress-free homogeneous state at a given chemical potential."""

    stretch: float           #: lambda = J^(1/3) relative to the as-made sheet
    volume_ratio: float      #: J
    swelling_ratio: float    #: J^s
    polymer_fraction: float  #: phi
    chemical_potential: float  #: mu~ [MPa]

    def as_dict(self):
        return {"stretch": self.stretch, "volume_ratio": self.volume_ratio,
                "swelling_ratio": self.swelling_ratio, "polymer_fraction": self.polymer_fraction,
                "chemical_potential_MPa": self.chemical_potential}


def free_swelling(mat: Material | str, mu: float = 0.0) -> Equilibrium:
    """Free swelling equilibrium: T = 0 and mu~ = ``mu`` (0 = pure solvent, mu = mu0).
    ``mat``: a Material (checked: MaterialError if a parameter is out of range) or a preset's name.

    T = 0 with F = lambda I gives G (lambda^2 - 1) + K ln(lambda^3 / J^s) = 0, solved for lambda
    at each J^s; then mu~(J^s) = mu is solved in the variable ln(J^s - phi0) (monotone).
    """
    from scipy.optimize import brentq

    mat = preset(mat) if isinstance(mat, str) else mat.check()
    G, K, phi0 = mat.shear_modulus, mat.bulk_modulus, mat.phi0

    def lam_of(js):
        f = lambda ll: G * (np.exp(2 * ll) - 1.0) + K * (3 * ll - np.log(js))
        try:
            return float(np.exp(brentq(f, -5.0, 5.0, xtol=1e-16, rtol=1e-15)))
        except ValueError:   # no stretch within e^-5..e^5 (or NaN): an extreme parameter set
            raise ValueError(f"no free-swelling equilibrium for mu = {mu} MPa: material {mat.name!r} "
                             f"(chi = {mat.chi:g}, phi0 = {mat.phi0:g}) swells beyond a stretch of e^5") from None

    def residual(x):
        js = phi0 + np.exp(x)
        return chemical_potential(mat, lam_of(js) ** 3, js) - mu

    lo, hi = np.log(1e-12), np.log(1.0 - phi0) + 1.0
    while residual(hi) < 0.0:
        hi += 1.0
        if hi > 10.0:
            raise ValueError(f"no free-swelling equilibrium for mu = {mu} MPa")
    if residual(lo) > 0.0:
        raise ValueError(f"no free-swelling equilibrium for mu = {mu} MPa (drier than phi -> 1)")
    x = brentq(residual, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
    js = float(phi0 + np.exp(x))
    lam = lam_of(js)
    return Equilibrium(lam, lam ** 3, js, phi0 / js, float(mu))
