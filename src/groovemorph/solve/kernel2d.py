"""The element loop of the plane-strain step equations (assembly.py), compiled by numba.

One pass over the P2/P1/P1 triangles: at each of the element's Gauss points (the degree-4
rule, 6 points) the mechanics (Eq. 2) and flux (Eq. 4) integrands and, with ``jac``, their
exact linearization; at its vertices the elastic part of the constitutive law (Eq. 5); then
the element vector is added into ``r`` and the element matrix into ``vals`` (the CSR values
of NGSolve's matrix, at the precomputed positions ``pos``). Formulas: assembly.py's
docstring. Local dof order [u_x (6), u_y (6), mu~ (3), w (3)]; hu = F^-T Grad N (P2), hq =
F^-T Grad q (P1), a = F^-T Grad mu~.
"""
import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def _deformation(u, g):  # pragma: no cover
    """F = I + Grad u as (F00, F01, F10, F11) from u (2, 6) and the P2 gradients g (6, 2) at a point."""
    f00, f01, f10, f11 = 1.0, 0.0, 0.0, 1.0
    for a in range(6):
        f00 += u[0, a] * g[a, 0]
        f01 += u[0, a] * g[a, 1]
        f10 += u[1, a] * g[a, 0]
        f11 += u[1, a] * g[a, 1]
    return f00, f01, f10, f11


@njit(cache=True, error_model="numpy")
def _element(e, dofs, x, grad_u, lam, grad_p, grad_v, wq, vw, G, K, phi0, mob, pos, r, vals, jac,
             ke, re, u, mu, w, hu, hq):  # pragma: no cover
    """Element e's residual into ``r`` and (``jac``) Jacobian into ``vals``; the arrays after
    ``jac`` are scratch (``_scratch``)."""
    Q = wq.shape[1]
    for a in range(6):
        u[0, a] = x[dofs[e, a]]
        u[1, a] = x[dofs[e, 6 + a]]
    for b in range(3):
        mu[b] = x[dofs[e, 12 + b]]
        w[b] = x[dofs[e, 15 + b]]
    re[:] = 0.0
    if jac:
        ke[:, :] = 0.0
    for q in range(Q):
        f00, f01, f10, f11 = _deformation(u, grad_u[e, q])
        J = f00 * f11 - f01 * f10
        h00 = f11 / J
        h01 = -f10 / J
        h10 = -f01 / J
        h11 = f00 / J
        wv = 0.0
        for b in range(3):
            wv += w[b] * lam[q, b]
        ew = math.exp(wv)
        js = phi0 + ew
        lnje = math.log(J / js)
        wt = wq[e, q]
        p00 = G * (f00 - h00) + K * lnje * h00
        p01 = G * (f01 - h01) + K * lnje * h01
        p10 = G * (f10 - h10) + K * lnje * h10
        p11 = G * (f11 - h11) + K * lnje * h11
        for a in range(6):
            g0 = grad_u[e, q, a, 0]
            g1 = grad_u[e, q, a, 1]
            re[a] += wt * (p00 * g0 + p01 * g1)
            re[6 + a] += wt * (p10 * g0 + p11 * g1)
            hu[a, 0] = h00 * g0 + h01 * g1
            hu[a, 1] = h10 * g0 + h11 * g1
        gm0 = 0.0
        gm1 = 0.0
        for b in range(3):
            gm0 += mu[b] * grad_p[e, q, b, 0]
            gm1 += mu[b] * grad_p[e, q, b, 1]
        a0 = h00 * gm0 + h01 * gm1
        a1 = h10 * gm0 + h11 * gm1
        wm = wt * mob * ew
        for b in range(3):
            g0 = grad_p[e, q, b, 0]
            g1 = grad_p[e, q, b, 1]
            hq[b, 0] = h00 * g0 + h01 * g1
            hq[b, 1] = h10 * g0 + h11 * g1
            re[12 + b] += wm * (a0 * hq[b, 0] + a1 * hq[b, 1])
        if not jac:
            continue
        # dP/dF_kl = G d_ik d_jl + (G - K ln J^e) H_il H_kj + K H_ij H_kl
        cm = wt * (G - K * lnje)
        ck = wt * K
        cg = wt * G
        for i in range(2):
            for a in range(6):
                ra = 6 * i + a
                for k in range(2):
                    for b in range(6):
                        v = cm * hu[a, k] * hu[b, i] + ck * hu[a, i] * hu[b, k]
                        if i == k:
                            v += cg * (grad_u[e, q, a, 0] * grad_u[e, q, b, 0] + grad_u[e, q, a, 1] * grad_u[e, q, b, 1])
                        ke[ra, 6 * k + b] += v
                cw = -wt * K * ew / js * hu[a, i]
                for b in range(3):
                    ke[ra, 15 + b] += cw * lam[q, b]
        # flux rows: M (dM/dw = M), and d(a . b)/dF_kl = -a_k (F^-1 b)_l - b_k (F^-1 a)_l
        for a in range(3):
            sa = a0 * hq[a, 0] + a1 * hq[a, 1]
            for b in range(3):
                ke[12 + a, 12 + b] += wm * (hq[a, 0] * hq[b, 0] + hq[a, 1] * hq[b, 1])
                ke[12 + a, 15 + b] += wm * sa * lam[q, b]
            for c in range(6):
                bh = hq[a, 0] * hu[c, 0] + hq[a, 1] * hu[c, 1]
                ah = a0 * hu[c, 0] + a1 * hu[c, 1]
                ke[12 + a, c] -= wm * (a0 * bh + hq[a, 0] * ah)
                ke[12 + a, 6 + c] -= wm * (a1 * bh + hq[a, 1] * ah)
    # element vertices: -mu_el = K ln J^e / J^s
    for v in range(3):
        f00, f01, f10, f11 = _deformation(u, grad_v[e, v])
        J = f00 * f11 - f01 * f10
        ew = math.exp(w[v])
        js = phi0 + ew
        lnje = math.log(J / js)
        re[15 + v] += vw[e, v] * K * lnje / js
        if jac:
            h00 = f11 / J
            h01 = -f10 / J
            h10 = -f01 / J
            h11 = f00 / J
            c = vw[e, v] * K / js
            for a in range(6):
                g0 = grad_v[e, v, a, 0]
                g1 = grad_v[e, v, a, 1]
                ke[15 + v, a] += c * (h00 * g0 + h01 * g1)
                ke[15 + v, 6 + a] += c * (h10 * g0 + h11 * g1)
            ke[15 + v, 15 + v] += -vw[e, v] * K * (1.0 + lnje) / (js * js) * ew
    for i in range(18):
        r[dofs[e, i]] += re[i]
    if jac:
        for i in range(18):
            for j in range(18):
                vals[pos[e, i, j]] += ke[i, j]


@njit(cache=True, error_model="numpy")
def _scratch():  # pragma: no cover
    """ke, re, u, mu, w, hu, hq of ``_element``."""
    return np.zeros((18, 18)), np.zeros(18), np.empty((2, 6)), np.empty(3), np.empty(3), np.empty((6, 2)), np.empty((3, 2))


@njit(cache=True, error_model="numpy")
def element_loop(dofs, x, grad_u, lam, grad_p, grad_v, wq, vw, G, K, phi0, mob, pos, r, vals, jac):  # pragma: no cover
    """Add the elements' residual into ``r`` and, with ``jac``, their Jacobian into ``vals``
    (one thread, in mesh order).
    grad_u (E, Q, 6, 2), grad_p (E, Q, 3, 2), grad_v (E, 3, 6, 2): physical gradients of the P2
    shapes at the points, of the P1 shapes there, of the P2 shapes at the vertices; lam (Q, 3):
    P1 values at the points; wq (E, Q), vw (E, 3): point and vertex weights; mob = D / (R theta
    / Omega) (M = mob e^w)."""
    ke, re, u, mu, w, hu, hq = _scratch()
    for e in range(dofs.shape[0]):
        _element(e, dofs, x, grad_u, lam, grad_p, grad_v, wq, vw, G, K, phi0, mob, pos, r, vals, jac,
                 ke, re, u, mu, w, hu, hq)
