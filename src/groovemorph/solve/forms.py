"""Weak forms of the gel model (Eqs. 2, 4, 5) in NGSolve, reference (as-made) configuration.

Fields: u (P2 vector, mm), mu~ = (mu - mu0)/Omega (P1, MPa), w = ln(Omega c_R) = ln(J^s - phi0)
(P1, log of the solvent volume per reference volume: J^s = phi0 + e^w stays > phi0 by
construction, and mu~ is nearly linear in w near the dry state, which Newton likes).

One implicit step from (u_n, w_n) (and w_n-1) to (u, mu~, w) over dt; test functions (v, q, r):

  mechanics (Eq. 2)       int P(F, J^s) : Grad v                                     = 0
  solvent balance (Eq. 4) int D_t J^s q  [lumped]  +  int M Grad mu~ . Grad q  = 0
  constitutive (Eq. 5)    int (mu~ - dpsi/dJ^s(F, J^s)) r   [lumped]                  = 0

with the rate D_t J^s = (c0 (J^s - J^s_n) - c2 (J^s_n - J^s_n-1)) / dt: backward Euler for
c0 = 1, c2 = 0; the variable-step BDF2 (the derivative of the quadratic through the last
three levels) for c0 = (1 + 2 om)/(1 + om), c2 = om^2/(1 + om), om = dt/dt_n-1
(bdf2_coefficients). Only the fluid balance has a time derivative: the mechanics is
quasi-static, a constraint that any implicit scheme meets at every level.

with P = dpsi/dF and dpsi/dJ^s of the one free energy of physics.gel: in closed form
(physics.gel.piola_from, mixing_potential, elastic_potential: checked against finite differences of the energy
there, and against NGSolve's symbolic differentiation of it here, tests/test_solve_forms.py),
or, for the axisymmetric and mixed variants, by symbolic differentiation of the energy. The
closed form gives the same residual and Jacobian to round-off and assembles the Jacobian
17-22 % faster (docs/convergence.md): its expression tree is smaller for NGSolve's automatic
linearization. The Piola mobility (Omega J_R = -M Grad mu~)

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
from ..physics.gel import (elastic_energy, elastic_potential, mixing_energy, mixing_potential, network_energy,
                           piola_from)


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


def gauss(degree: int | None) -> ngs.comp.DifferentialSymbol:
    """dx with Gauss rules of ``degree`` on every element type (None: NGSolve's default, which
    is degree 4 for these P2 integrands)."""
    if degree is None:
        return ngs.dx
    return ngs.dx(intrules={et: ngs.IntegrationRule(et, degree)
                            for et in (ngs.TRIG, ngs.QUAD, ngs.TET, ngs.PRISM, ngs.HEX)})


def kinematics(u, dim: int):
    """F, I1 (3D invariant; plane strain adds F33 = 1) and J for a displacement (trial or CF)."""
    F = ngs.Id(dim) + ngs.Grad(u)
    I1 = ngs.InnerProduct(F, F) + (1.0 if dim == 2 else 0.0)
    return F, I1, ngs.Det(F)


def bdf2_coefficients(dt: float, dt_old: float) -> tuple[float, float]:
    """(c0, c2) of the variable-step BDF2 rate (module docstring) for the steps dt, dt_old."""
    om = dt / dt_old
    return (1.0 + 2.0 * om) / (1.0 + om), om * om / (1.0 + om)


def swelling_ratio(material: Material, w):
    """J^s = phi0 + exp(w)."""
    return material.phi0 + ngs.exp(w)


def section_mid_height(mesh) -> float:
    """z_c [mm] of a 2D section (x, z): halfway between its lowest and highest vertex, the
    height about which a free width bends (F33 = 1 + e + k (z - z_c))."""
    zs = [vx.point[1] for vx in mesh.vertices]
    return 0.5 * (min(zs) + max(zs))


def gel_forms(X, material: Material, gf_old, dt: ngs.Parameter, dim: int, compile_cf: bool = False,
              axisymmetric: bool = False, lumped_coupling: bool = True, mixed: bool = False,
              damping=None, closed_form: bool = True, quadrature_degree: int | None = None,
              history=None, free_width: bool = False):
    """The nonlinear BilinearForm of one implicit step (residual + exact linearization).

    ``history``: (gf_old2, c0, c2) -- the level before ``gf_old`` and the two rate coefficients
    (ngs.Parameter) of the module docstring; None = backward Euler only.

    ``closed_form``: P and mu~ from their closed forms (module docstring; plane strain and 3D
    without the mixed pressure); False: by NGSolve's symbolic differentiation of psi.

    ``axisymmetric``: a 2D mesh in (r, z) = (x, y) of a body of revolution; the hoop stretch
    F_thth = 1 + u_r / r joins the kinematics and every integral is weighted by r (per radian).
    The lumped terms use the element's centroid radius, so vertices on the axis keep a weight.

    ``mixed``: a fourth field, the pressure p (P1, Taylor-Hood with the P2 u), carries the
    elastic volume response: K/2 (ln J^e)^2 is replaced by its Legendre form
    p ln J^e - p^2/(2K), whose stationarity in p gives back p = K ln J^e (Eq. 3's K ln J^e),
    while the constraint J ~ J^s is enforced only at the P1 nodes, which frees the P2 u from
    volumetric locking (K/G = 100).

    ``free_width``: generalized plane strain of a 2D section (Discretization.width = "free"):
    two more unknowns, e and k (NumberSpaces, last in X), give the stretch across the width
    F33 = 1 + e + k (z - z_c) (z_c the mid-thickness), so the section swells and bends across
    the width like a free strip instead of being held at F33 = 1; their equations are zero net
    force and moment across the width, int P33 (de + dk (z - z_c)) = 0. P and mu~ then come
    from the symbolic differentiation of psi with F33 in I1 and J, as the axisymmetric hoop.

    ``damping`` [MPa s/mm^2] (a number or an ngs.Parameter): viscous stabilization of the
    quasi-static mechanics, a force damping * (u - u_n)/dt per volume (the "stabilize" of
    commercial codes): it carries the solver through points where the equilibrium Jacobian is
    singular and vanishes at rest."""
    mesh = X.mesh
    if free_width and (mixed or axisymmetric or dim != 2):
        raise ValueError("free_width is a 2D plane section's option, without mixed pressure")
    if mixed:
        (u, mu, w, p), (v, q, r, s) = X.TnT()
    elif free_width:
        (u, mu, w, e, k), (v, q, r, de, dk) = X.TnT()
        across = ngs.y - section_mid_height(mesh)        # z - z_c (the section is (x, z) = (x, y))
        width_stretch = 1.0 + e + k * across
    else:
        (u, mu, w), (v, q, r) = X.TnT()
    u_old, w_old = gf_old.components[0], gf_old.components[2]
    F, _, J = kinematics(u, dim)
    js = swelling_ratio(material, w)
    weight = lumped_weight = 1.0
    if free_width:
        P, mu_mix, mu_el, extra = _differentiated(material, F, js, dim, mesh, u, False, None, width_stretch)
    elif closed_form and not (axisymmetric or mixed):
        P = piola_from(material, F, ngs.Inv(F).trans, J, js, log=ngs.log)
        mu_mix = mixing_potential(material, js, log=ngs.log)            # Eq. 5, two parts
        mu_el = elastic_potential(material, J, js, log=ngs.log)
    else:
        P, mu_mix, mu_el, extra = _differentiated(material, F, js, dim, mesh, u, axisymmetric,
                                                  p if mixed else None)
    if axisymmetric:
        weight, lumped_weight = extra["weight"], extra["lumped_weight"]
    C = F.trans * F
    mobility = material.diffusivity * (js - material.phi0) / material.rt_over_omega
    flux_term = mobility * ngs.InnerProduct(ngs.Inv(C) * ngs.Grad(mu), ngs.Grad(q))

    def c(cf, real=True):
        """``cf`` compiled as asked; ``real=False`` keeps NGSolve's Compile for terms that hold
        Parameters or old levels: their C++ code embeds this process's pointers, so ccache could
        never reuse it, while the pointer-free terms (mechanics, flux, constitutive law; the
        material's numbers are literals) compile to the same code in every process and are
        cache hits after the first run on a machine."""
        if not compile_cf:
            return cf
        # wait=True would also wait for the C++ compilations started before this one
        return cf.Compile(realcompile=compile_cf in ("real", "background") and real,
                          wait=compile_cf != "background")

    a = ngs.BilinearForm(X)
    dxl = lumped(mesh)
    dxg = gauss(quadrature_degree)
    mech = ngs.InnerProduct(P, ngs.Grad(v))
    if axisymmetric:
        mech = mech + extra["hoop_stress"] * v[0] / extra["safe_r"]
    a += c(mech * weight) * dxg
    js_old = swelling_ratio(material, w_old)
    rate = js - js_old
    if history is not None:
        gf_old2, c0, c2 = history
        rate = c0 * rate - c2 * (js_old - swelling_ratio(material, gf_old2.components[2]))
    a += c(rate / dt * q * lumped_weight, real=False) * dxl   # lumped: few points, cheap
    a += c(flux_term * weight) * dxg
    if lumped_coupling or axisymmetric:
        # (axisymmetric: the lumped and Gauss weights of a vertex differ when r varies, so the
        # split would not reproduce the homogeneous equilibrium exactly)
        a += c((mu - mu_mix - mu_el) * r * lumped_weight) * dxl
    else:  # mass-type part at vertices, the elastic coupling -K ln(J^e)/J^s at Gauss points
        a += c((mu - mu_mix) * r * lumped_weight) * dxl
        a += c(-mu_el * r * weight) * dxg
    if damping is not None:
        a += c(damping / dt * ngs.InnerProduct(u - u_old, v) * weight, real=False) * dxg
    if free_width:  # zero net force and moment across the width (Gauss points)
        a += c(extra["width_stress"] * (de + dk * across)) * dxg
    if mixed:  # p = K ln J^e, weakly (Gauss points)
        a += c(extra["pressure_equation"] * s * weight) * dxg
    return a


def _differentiated(material, F, js, dim, mesh, u, axisymmetric, p, width_stretch=None):
    """P, the mixing and elastic parts of mu~ (and what the axisymmetric/mixed/free-width terms
    need) by NGSolve's symbolic differentiation of psi (physics.gel) with respect to F and J^s
    (and the out-of-plane stretch: the hoop F_thth, or ``width_stretch`` F33)."""
    Fv = F.MakeVariable()
    jsv = js.MakeVariable()
    extra = {}
    if axisymmetric:
        radius = ngs.x
        # hoop stretch; on the axis (lumped terms are evaluated at vertices) its limit F_rr
        eps = 1e-9 * max(abs(pt[0]) for pt in (v.point for v in mesh.vertices)) or 1e-12
        safe_r = ngs.IfPos(radius - eps, radius, 1.0)
        hoop = ngs.IfPos(radius - eps, 1.0 + u[0] / safe_r, 1.0 + ngs.Grad(u)[0, 0]).MakeVariable()
        I1 = ngs.InnerProduct(Fv, Fv) + hoop * hoop
        jac = ngs.Det(Fv) * hoop
        centroid_r = ngs.GridFunction(ngs.L2(mesh, order=0))
        centroid_r.Set(ngs.x)
        extra.update(weight=radius, lumped_weight=centroid_r, safe_r=safe_r)
    elif width_stretch is not None:
        f33 = width_stretch.MakeVariable()
        I1 = ngs.InnerProduct(Fv, Fv) + f33 * f33
        jac = ngs.Det(Fv) * f33
    else:
        I1 = ngs.InnerProduct(Fv, Fv) + (1.0 if dim == 2 else 0.0)
        jac = ngs.Det(Fv)
    if p is not None:
        pv = p.MakeVariable()
        psi_el = (network_energy(material, I1, jac, log=ngs.log)
                  + pv * ngs.log(jac / jsv) - pv * pv / (2.0 * material.bulk_modulus))
        extra["pressure_equation"] = psi_el.Diff(pv)
    else:
        psi_el = elastic_energy(material, I1, jac, jsv, log=ngs.log)
    if axisymmetric:
        extra["hoop_stress"] = psi_el.Diff(hoop)
    if width_stretch is not None:
        extra["width_stress"] = psi_el.Diff(f33)
    psi_mix = mixing_energy(material, jsv, log=ngs.log)
    return psi_el.Diff(Fv), psi_mix.Diff(jsv), psi_el.Diff(jsv), extra


def vertex_masses(X, axisymmetric: bool = False):
    """Lumped mass of each P1 vertex, int phi_i dX [mm^3, mm^2 or mm^3/rad]: the weights of the
    storage term."""
    import numpy as np

    q = ngs.H1(X.mesh, order=1).TestFunction()
    weight = 1.0
    if axisymmetric:
        weight = ngs.GridFunction(ngs.L2(X.mesh, order=0))
        weight.Set(ngs.x)
    f = ngs.LinearForm(q * weight * lumped(X.mesh)).Assemble()
    return np.array(f.vec)
