"""Weak forms of the gel model (Eqs. 2, 4, 5) in NGSolve, reference (as-made) configuration.

Fields: u (P2 vector, mm), mu~ = (mu - mu0)/Omega (P1, MPa), w = ln(Omega c_R) = ln(J^s - phi0)
(P1, log of the solvent volume per reference volume: J^s = phi0 + e^w stays > phi0 by
construction, and mu~ is nearly linear in w near the dry state, which Newton likes).

Backward Euler from (u_n, w_n) to (u, mu~, w) over dt; test functions (v, q, r):

  mechanics (Eq. 2)       int P(F, J^s) : Grad v                                     = 0
  solvent balance (Eq. 4) int (J^s - J^s_n)/dt q  [lumped]  +  int M Grad mu~ . Grad q  = 0
  constitutive (Eq. 5)    int (mu~ - dpsi/dJ^s(F, J^s)) r   [lumped]                  = 0

with P = dpsi/dF and dpsi/dJ^s taken from the one free energy of physics.gel by NGSolve's
symbolic differentiation, and the Piola mobility (Omega J_R = -M Grad mu~)

  M = D (J^s - phi0) / (R theta / Omega) C^-1,    from m = D c / (R theta), c = c_R / J.

The solvent balance is tested with q, the test function of mu~, so the Dirichlet condition
on mu~ at exposed faces removes exactly the balance rows there and never the constitutive
rows (the constitutive law holds at every vertex, boundary included). Storage and
constitutive terms use vertex (lumped) quadrature, which keeps mu~ free of oscillations
when dt << h^2/D.
"""
from __future__ import annotations

import ngsolve as ngs

from ..materials import Material
from ..physics.gel import free_energy


def lumped(mesh) -> ngs.comp.DifferentialSymbol:
    """dx with vertex quadrature on every element type of the mesh."""
    rules = {
        ngs.TRIG: ngs.IntegrationRule([(1, 0), (0, 1), (0, 0)], [1 / 6] * 3),
        ngs.QUAD: ngs.IntegrationRule([(0, 0), (1, 0), (1, 1), (0, 1)], [1 / 4] * 4),
        ngs.TET: ngs.IntegrationRule([(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, 0)], [1 / 24] * 4),
        ngs.PRISM: ngs.IntegrationRule([(1, 0, 0), (0, 1, 0), (0, 0, 0), (1, 0, 1), (0, 1, 1), (0, 0, 1)], [1 / 12] * 6),
        ngs.HEX: ngs.IntegrationRule([(i, j, k) for k in (0, 1) for j in (0, 1) for i in (0, 1)], [1 / 8] * 8),
    }
    return ngs.dx(intrules=rules)


def kinematics(u, dim: int):
    """F, I1 (3D invariant; plane strain adds F33 = 1) and J for a displacement (trial or CF)."""
    F = ngs.Id(dim) + ngs.Grad(u)
    I1 = ngs.InnerProduct(F, F) + (1.0 if dim == 2 else 0.0)
    return F, I1, ngs.Det(F)


def swelling_ratio(material: Material, w):
    """J^s = phi0 + exp(w)."""
    return material.phi0 + ngs.exp(w)


def gel_forms(X, material: Material, gf_old, dt: ngs.Parameter, dim: int, compile_cf: bool = False):
    """The nonlinear BilinearForm of one backward-Euler step (residual + exact linearization)."""
    mesh = X.mesh
    (u, mu, w), (v, q, r) = X.TnT()
    _, _, w_old = gf_old.components
    F, _, _ = kinematics(u, dim)
    Fv = F.MakeVariable()
    js = swelling_ratio(material, w)
    jsv = js.MakeVariable()
    I1 = ngs.InnerProduct(Fv, Fv) + (1.0 if dim == 2 else 0.0)
    psi = free_energy(material, I1, ngs.Det(Fv), jsv, log=ngs.log)
    P = psi.Diff(Fv)
    mu_of_state = psi.Diff(jsv)
    C = F.trans * F
    mobility = material.diffusivity * (js - material.phi0) / material.rt_over_omega
    flux_term = mobility * ngs.InnerProduct(ngs.Inv(C) * ngs.Grad(mu), ngs.Grad(q))

    def c(cf):
        return cf.Compile(realcompile=compile_cf == "real", wait=True) if compile_cf else cf

    a = ngs.BilinearForm(X)
    dxl = lumped(mesh)
    a += c(ngs.InnerProduct(P, ngs.Grad(v))) * ngs.dx
    a += c((js - swelling_ratio(material, w_old)) / dt * q) * dxl
    a += c(flux_term) * ngs.dx
    a += c((mu - mu_of_state) * r) * dxl
    return a


def vertex_masses(X) -> "np.ndarray":
    """Lumped mass of each P1 vertex, int phi_i dX [mm^3 or mm^2]: the weights of the storage term."""
    import numpy as np

    q = ngs.H1(X.mesh, order=1).TestFunction()
    f = ngs.LinearForm(q * lumped(X.mesh)).Assemble()
    return np.array(f.vec)
