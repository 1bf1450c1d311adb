"""The element loop of the 3D step equations (assembly.py), compiled by numba.

kernel2d.py's loop on P2/P1/P1 tetrahedra: local dof order [u_x (10), u_y (10), u_z (10),
mu~ (4), w (4)]; at each of the element's Gauss points (the degree-4 rule, 14 points) the
mechanics (Eq. 2) and flux (Eq. 4) integrands and, with ``jac``, their exact linearization;
at its vertices the elastic part of Eq. 5; the element vector into ``r``, the element matrix
into ``vals`` (CSR values of NGSolve's matrix at the positions ``pos``). Formulas:
assembly.py's docstring. hu = F^-T Grad N (P2), hq = F^-T Grad q (P1), a = F^-T Grad mu~.
"""
import math

import numpy as np
from numba import njit

NU, NP = 10, 4          # P2 and P1 shape functions per tetrahedron
NE = 3 * NU + 2 * NP    # element dofs


@njit(cache=True, error_model="numpy")
def _deformation(u, g, F):  # pragma: no cover
    """F = I + sum_a u[:, a] (x) g[a, :] into F; returns det F."""
    for i in range(3):
        for j in range(3):
            s = 1.0 if i == j else 0.0
            for a in range(NU):
                s += u[i, a] * g[a, j]
            F[i, j] = s
    return (F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
            - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
            + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]))


@njit(cache=True, error_model="numpy")
def _inverse_transpose(F, J, H):  # pragma: no cover
    """H = F^-T = cof(F) / J."""
    H[0, 0] = (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1]) / J
    H[0, 1] = (F[1, 2] * F[2, 0] - F[1, 0] * F[2, 2]) / J
    H[0, 2] = (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0]) / J
    H[1, 0] = (F[0, 2] * F[2, 1] - F[0, 1] * F[2, 2]) / J
    H[1, 1] = (F[0, 0] * F[2, 2] - F[0, 2] * F[2, 0]) / J
    H[1, 2] = (F[0, 1] * F[2, 0] - F[0, 0] * F[2, 1]) / J
    H[2, 0] = (F[0, 1] * F[1, 2] - F[0, 2] * F[1, 1]) / J
    H[2, 1] = (F[0, 2] * F[1, 0] - F[0, 0] * F[1, 2]) / J
    H[2, 2] = (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]) / J


@njit(cache=True, error_model="numpy")
def _element(e, dofs, x, grad_u, lam, grad_p, grad_v, wq, vw, G, K, phi0, mob, pos, r, vals, jac,
             ke, re, u, mu, w, F, H, P, hu, hq, a, gm):  # pragma: no cover
    """Element e's residual into ``r`` and (``jac``) Jacobian into ``vals``; the arrays after
    ``jac`` are scratch (``_scratch``). A function per element: its Jacobians 17-33 % faster
    than the same body inline in the loop (measured at 24k and 45k dofs)."""
    Q = wq.shape[1]
    for i in range(3):
        for b in range(NU):
            u[i, b] = x[dofs[e, NU * i + b]]
    for b in range(NP):
        mu[b] = x[dofs[e, 3 * NU + b]]
        w[b] = x[dofs[e, 3 * NU + NP + b]]
    re[:] = 0.0
    if jac:
        ke[:, :] = 0.0
    for q in range(Q):
        g = grad_u[e, q]
        gp = grad_p[e, q]
        J = _deformation(u, g, F)
        _inverse_transpose(F, J, H)
        wv = 0.0
        for b in range(NP):
            wv += w[b] * lam[q, b]
        ew = math.exp(wv)
        js = phi0 + ew
        lnje = math.log(J / js)
        wt = wq[e, q]
        for i in range(3):   # the stress P = G (F - H) + K ln J^e H, once per point
            for j in range(3):
                P[i, j] = G * (F[i, j] - H[i, j]) + K * lnje * H[i, j]
        for b in range(NU):
            for i in range(3):
                s = 0.0
                for j in range(3):
                    s += P[i, j] * g[b, j]
                re[NU * i + b] += wt * s
                if jac:
                    hu[b, i] = H[i, 0] * g[b, 0] + H[i, 1] * g[b, 1] + H[i, 2] * g[b, 2]
        for k in range(3):
            s = 0.0
            for b in range(NP):
                s += mu[b] * gp[b, k]
            gm[k] = s
        for i in range(3):
            a[i] = H[i, 0] * gm[0] + H[i, 1] * gm[1] + H[i, 2] * gm[2]
        wm = wt * mob * ew
        for b in range(NP):
            for i in range(3):
                hq[b, i] = H[i, 0] * gp[b, 0] + H[i, 1] * gp[b, 1] + H[i, 2] * gp[b, 2]
            re[3 * NU + b] += wm * (a[0] * hq[b, 0] + a[1] * hq[b, 1] + a[2] * hq[b, 2])
        if not jac:
            continue
        # dP/dF_kl = G d_ik d_jl + (G - K ln J^e) H_il H_kj + K H_ij H_kl
        cm = wt * (G - K * lnje)
        ck = wt * K
        cg = wt * G
        cw = -wt * K * ew / js
        for a_ in range(NU):
            for b in range(NU):
                gg = cg * (g[a_, 0] * g[b, 0] + g[a_, 1] * g[b, 1] + g[a_, 2] * g[b, 2])
                for i in range(3):
                    ra = NU * i + a_
                    for k in range(3):
                        v = cm * hu[a_, k] * hu[b, i] + ck * hu[a_, i] * hu[b, k]
                        if i == k:
                            v += gg
                        ke[ra, NU * k + b] += v
            for i in range(3):
                c = cw * hu[a_, i]
                for b in range(NP):
                    ke[NU * i + a_, 3 * NU + NP + b] += c * lam[q, b]
        # flux rows: M (dM/dw = M), and d(a . b)/dF_kl = -a_k (F^-1 b)_l - b_k (F^-1 a)_l
        for a_ in range(NP):
            ra = 3 * NU + a_
            sa = a[0] * hq[a_, 0] + a[1] * hq[a_, 1] + a[2] * hq[a_, 2]
            for b in range(NP):
                ke[ra, 3 * NU + b] += wm * (hq[a_, 0] * hq[b, 0] + hq[a_, 1] * hq[b, 1] + hq[a_, 2] * hq[b, 2])
                ke[ra, 3 * NU + NP + b] += wm * sa * lam[q, b]
            for c in range(NU):
                bh = hq[a_, 0] * hu[c, 0] + hq[a_, 1] * hu[c, 1] + hq[a_, 2] * hu[c, 2]
                ah = a[0] * hu[c, 0] + a[1] * hu[c, 1] + a[2] * hu[c, 2]
                for k in range(3):
                    ke[ra, NU * k + c] -= wm * (a[k] * bh + hq[a_, k] * ah)
    # element vertices: -mu_el = K ln J^e / J^s
    for v in range(NP):
        gv = grad_v[e, v]
        J = _deformation(u, gv, F)
        ew = math.exp(w[v])
        js = phi0 + ew
        lnje = math.log(J / js)
        ra = 3 * NU + NP + v
        re[ra] += vw[e, v] * K * lnje / js
        if jac:
            _inverse_transpose(F, J, H)
            c = vw[e, v] * K / js
            for b in range(NU):
                for k in range(3):
                    ke[ra, NU * k + b] += c * (H[k, 0] * gv[b, 0] + H[k, 1] * gv[b, 1] + H[k, 2] * gv[b, 2])
            ke[ra, ra] += -vw[e, v] * K * (1.0 + lnje) / (js * js) * ew
    for i in range(NE):
        r[dofs[e, i]] += re[i]
    if jac:
        for i in range(NE):
            for j in range(NE):
                vals[pos[e, i, j]] += ke[i, j]


@njit(cache=True, error_model="numpy")
def _scratch():  # pragma: no cover
    """ke, re, u, mu, w, F, H, P, hu, hq, a, gm of ``_element``."""
    return (np.zeros((NE, NE)), np.zeros(NE), np.empty((3, NU)), np.empty(NP), np.empty(NP), np.empty((3, 3)),
            np.empty((3, 3)), np.empty((3, 3)), np.empty((NU, 3)), np.empty((NP, 3)), np.empty(3), np.empty(3))


@njit(cache=True, error_model="numpy")
def element_loop(dofs, x, grad_u, lam, grad_p, grad_v, wq, vw, G, K, phi0, mob, pos, r, vals, jac):  # pragma: no cover
    """Add the elements' residual into ``r`` and, with ``jac``, their Jacobian into ``vals``
    (one thread, in mesh order).
    grad_u (E, Q, 10, 3), grad_p (E, Q, 4, 3), grad_v (E, 4, 10, 3): physical gradients of the
    P2 shapes at the points, of the P1 shapes there, of the P2 shapes at the vertices; lam
    (Q, 4): P1 values at the points; wq (E, Q), vw (E, 4): point and vertex weights; mob = D /
    (R theta / Omega) (M = mob e^w)."""
    ke, re, u, mu, w, F, H, P, hu, hq, a, gm = _scratch()
    for e in range(dofs.shape[0]):
        _element(e, dofs, x, grad_u, lam, grad_p, grad_v, wq, vw, G, K, phi0, mob, pos, r, vals, jac,
                 ke, re, u, mu, w, F, H, P, hu, hq, a, gm)
