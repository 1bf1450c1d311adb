"""The plain step equations (forms.py) assembled by a compiled element loop, 2D and 3D.

NGSolve evaluates the forms of forms.py point by point through its expression trees; on the
P2/P1/P1 triangles of a 2D section that costs ~17 us per element for a Jacobian (the 16k-dof
half strip: 52 ms of NGSolve assembly against 45 ms for Pardiso's factorization of it,
benchmarks/README.md, "Session 13"), so assembly, not the linear algebra, dominated a 2D
Newton iteration. Here the same residual and exact Jacobian come from one loop over the
elements in closed form (kernel2d.py, kernel3d.py, compiled by numba), added into NGSolve's own sparse
matrix, whose pattern and factorization stay as they are: 13 instead of 83-140 ms for that
Jacobian, 2.8 instead of 15-28 ms for a residual (benchmarks/README.md, "Session 20"). Same
equations, same quadrature (NGSolve's default degree-4 rule, 6 points per triangle, for
mechanics and flux, 14 per tetrahedron; the vertex rule for storage and the constitutive
law), same dofs and shape functions (NGSolve's, evaluated on the reference element) and the
element maps NGSolve computes at those points (curved elements included): the results equal
NGSolve's to round-off (tests/test_solve_assembly.py). Used for the plain problem in plane
strain and 3D (Discretization.assembly); axisymmetric, mixed, free-width and the retries'
damped forms stay NGSolve's.

With F = I + Grad u (plane strain: F33 = 1), J = det F, J^s = phi0 + e^w, F^-T = H, ln J^e = ln(J / J^s) (physics.gel):

  mechanics    P = G (F - H) + K ln J^e H,
               dP/dF_kL = G d_ik d_JL + (G - K ln J^e) H_iL H_kJ + K H_iJ H_kL,  dP/dJ^s = -K/J^s H
  flux         M (H Grad mu~) . (H Grad q),  M = D e^w / (R theta / Omega); with a = H Grad mu~,
               b = H Grad q:  d(a . b)/dF_kL = -a_k (F^-1 b)_L - b_k (F^-1 a)_L
  storage      m_k (c0 (J^s - J^s_n) - c2 (J^s_n - J^s_n-1)) / dt  at vertex k (its lumped mass)
  constitutive (mu~ - mu_mix(J^s) - mu_el(J, J^s)) at the vertices of each element, J there
               from the element's P2 u; mu_el = -K ln J^e / J^s, dmu_el/dJ = -K / (J J^s),
               dmu_el/dJ^s = K (1 + ln J^e) / J^s^2.
"""
from __future__ import annotations

import ngsolve as ngs
import numpy as np

from ..materials import Material
from ..physics.gel import mixing_potential, mixing_potential_slope

#: per dimension: element type, P2 and P1 shape functions per element, the vertex (lumped)
#: rule's points and weight (forms.lumped)
_ELEMENT = {2: (ngs.ET.TRIG, 6, 3, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 0.0)), 1 / 6),
            3: (ngs.ET.TET, 10, 4, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, 0.0)), 1 / 24)}


#: the element loop's ``vals`` when only the residual is asked for (never written)
_NO_VALUES = np.empty(0)


class AssemblyError(RuntimeError):
    """The mesh or space does not fit this assembler (use NGSolve's)."""


def _reference_shapes(fe, points, dim):
    """Values (n, ndof) and reference gradients (n, ndof, dim) of ``fe`` at ``points``."""
    vals = np.array([np.array(fe.CalcShape(*p)) for p in points])
    grads = np.array([np.array(fe.CalcDShape(*p)) for p in points]).reshape(len(points), -1, dim)
    return vals, grads


def _maps(mesh, rule, dim):
    """Inverse Jacobians (E, n, dim, dim) and |det| (E, n) of the element maps at ``rule``'s
    points, as NGSolve computes them (curved elements included)."""
    jac = np.asarray(ngs.specialcf.JacobianMatrix(dim)(mesh.MapToAllElements(rule, ngs.VOL)))
    jac = jac.reshape(mesh.ne, len(rule.weights), dim, dim)
    det = np.linalg.det(jac)
    if np.any(det == 0) or not np.all(np.isfinite(det)):
        raise AssemblyError("a degenerate element")
    return np.linalg.inv(jac), np.abs(det)


class ElementAssembly:
    """Element data of a P2/P1/P1 problem (plane strain or 3D) and the evaluation of its step
    residual and Jacobian (module docstring)."""

    def __init__(self, X: ngs.FESpace, material: Material, masses: np.ndarray, matrix):
        mesh = X.mesh
        dim = mesh.dim
        if dim not in _ELEMENT:
            raise AssemblyError(f"a {dim}D mesh")
        etype, nu, n_p, vertex_points, vertex_weight = _ELEMENT[dim]
        U = X.components[0]
        if U.globalorder != 2:
            raise AssemblyError("P2 displacements are needed")
        self.material = material
        els = list(mesh.Elements(ngs.VOL))
        if any(el.type != etype for el in els):
            raise AssemblyError("triangles only" if dim == 2 else "tetrahedra only")
        dofs = np.array([X.GetDofNrs(el) for el in els], dtype=np.int64)
        if dofs.shape[1] != dim * nu + 2 * n_p:
            raise AssemblyError(f"{dofs.shape[1]} dofs per element, expected {dim * nu + 2 * n_p}")
        self.dofs = dofs
        # NGSolve's second-order H1 basis is the same on every element in its local vertex order
        # (vertex functions lambda_i, edge functions -lambda_i lambda_j / 2: symmetric, so no
        # edge orientation enters), so one element's reference shapes serve all
        first = ngs.ElementId(ngs.VOL, 0)
        fe2, fe1 = U.components[0].GetFE(first), X.components[1].GetFE(first)
        rule = ngs.IntegrationRule(etype, 4)
        points = [tuple(p) + (0.0,) * (3 - len(p)) for p in rule.points]
        inv, det = _maps(mesh, rule, dim)
        self.weights = det * np.array(rule.weights)[None, :]                 # (E, Q)
        _, dref = _reference_shapes(fe2, points, dim)                        # (Q, nu, dim)
        self.lam, dlam = _reference_shapes(fe1, points, dim)                 # (Q, n_p), (Q, n_p, dim)
        self.grad_u = np.ascontiguousarray(np.einsum("qaj,eqjk->eqak", dref, inv))   # dN_a/dX_k
        self.grad_p = np.ascontiguousarray(np.einsum("qaj,eqjk->eqak", dlam, inv))
        vrule = ngs.IntegrationRule([p[:dim] for p in vertex_points], [vertex_weight] * len(vertex_points))
        inv_v, det_v = _maps(mesh, vrule, dim)
        _, dref_v = _reference_shapes(fe2, vertex_points, dim)
        self.grad_u_vertex = np.ascontiguousarray(np.einsum("vaj,evjk->evak", dref_v, inv_v))
        self.vertex_weights = det_v * vertex_weight                          # (E, vertices)
        self.masses = masses
        mu_range, w_range = X.Range(1), X.Range(2)
        self.mu_dofs = np.arange(mu_range.start, mu_range.stop)
        self.w_dofs = np.arange(w_range.start, w_range.stop)
        self._positions(matrix)
        if dim == 2:
            from .kernel2d import element_loop
        else:
            from .kernel3d import element_loop
        self._loop = element_loop

    def _positions(self, matrix):
        """Where each element matrix entry and each vertex entry goes in the CSR values of
        ``matrix`` (NGSolve's pattern: every pair of dofs of an element; a pair it lacks, or
        columns out of order, is an AssemblyError, never a misplaced entry)."""
        from .scatter import csr_positions

        _, cols, ptr = matrix.CSR()
        cols, ptr = np.asarray(cols).astype(np.int64), np.asarray(ptr).astype(np.int64)
        index = np.int32 if len(cols) < 2 ** 31 else np.int64   # 245 instead of 490 MB at 252k 3D dofs
        E, n = self.dofs.shape
        self.element_positions = np.empty((E, n, n), dtype=index)
        csr_positions(self.dofs, ptr, cols, self.element_positions)
        mu, w = self.mu_dofs, self.w_dofs
        #: vertex entries: storage d/dw (mu~ row), Eq. 5's d/dmu~ and d/dw (w row)
        pairs = np.concatenate([np.stack([mu, w], 1), np.stack([w, mu], 1), np.stack([w, w], 1)])
        found = np.empty((len(pairs), 2, 2), dtype=np.int64)
        csr_positions(pairs, ptr, cols, found)
        self.vertex_positions = found[:, 0, 1]
        if self.element_positions.min() < 0 or self.vertex_positions.min() < 0:
            raise AssemblyError("an element coupling is missing from the matrix pattern")
        # one entry per vertex pair (mu~ and w are different dofs): evaluate adds them by index
        if len(np.unique(self.vertex_positions)) != len(self.vertex_positions):
            raise AssemblyError("two vertex entries share a matrix position")

    def evaluate(self, x, x_old, x_old2, dt, c0, c2, r, vals=None):
        """Into ``r`` (numpy, all dofs) the residual and, given ``vals`` (the CSR values of the
        matrix, written in place), the Jacobian, at the state ``x`` of one step from ``x_old``
        (and ``x_old2``) over ``dt`` with rate coefficients c0, c2 (forms.py)."""
        mat = self.material
        jacobian = vals is not None
        r[:] = 0.0
        if jacobian:
            vals[:] = 0.0
        self._loop(self.dofs, x, self.grad_u, self.lam, self.grad_p, self.grad_u_vertex, self.weights,
                     self.vertex_weights, mat.shear_modulus, mat.bulk_modulus, mat.phi0,
                     mat.diffusivity / mat.rt_over_omega, self.element_positions, r,
                     vals if jacobian else _NO_VALUES, jacobian)
        # vertex terms: storage (mu~ rows, Eq. 4) and the mixing part of Eq. 5 (w rows); a trial
        # state of the line search may be unphysical (J^s -> phi0): inf/nan then, as NGSolve's
        # forms give, which Newton's line search rejects
        m = self.masses
        with np.errstate(all="ignore"):
            ew = np.exp(x[self.w_dofs])
            js, js_n = mat.phi0 + ew, mat.phi0 + np.exp(x_old[self.w_dofs])
            rate = c0 * (js - js_n)
            if c2:
                rate -= c2 * (js_n - (mat.phi0 + np.exp(x_old2[self.w_dofs])))
            r[self.mu_dofs] += m * rate / dt
            r[self.w_dofs] += m * (x[self.mu_dofs] - mixing_potential(mat, js))
            if jacobian:   # positions distinct (_positions): a plain indexed add
                vals[self.vertex_positions] += np.concatenate([m * c0 * ew / dt, m,
                                                               -m * mixing_potential_slope(mat, js) * ew])


class KernelForm:
    """Stands in for the NGSolve BilinearForm of the plain step equations where Newton and the
    balance check use it: ``Apply`` (the residual), ``AssembleLinearization`` (the Jacobian into
    ``mat``) and ``mat``, an NGSolve sparse matrix of ``problem.X`` (the pattern of every pair of
    an element's dofs, from a mass-type form assembled once), which the factorizations take as
    they took the NGSolve form's. The step's levels come from ``problem`` (gf_old, gf_old2, dt,
    rate_c0, rate_c2: GelProblem.set_levels)."""

    def __init__(self, problem):
        self.problem = problem
        X = problem.X
        (u, mu, w), (v, q, r) = X.TnT()
        pattern = ngs.BilinearForm(X)
        pattern += (ngs.InnerProduct(u, v) + mu * q + w * r) * ngs.dx
        pattern.Assemble()
        self.mat = pattern.mat
        self.assembly = ElementAssembly(X, problem.material, problem.masses, self.mat)
        self._values = np.asarray(self.mat.CSR()[0])   # a view: the Jacobian is written into mat
        self._residual = np.empty(X.ndof)              # AssembleLinearization's by-product

    def _evaluate(self, vec, r, vals=None):
        p = self.problem
        self.assembly.evaluate(vec.FV().NumPy(), p.gf_old.vec.FV().NumPy(), p.gf_old2.vec.FV().NumPy(),
                               p.dt.Get(), p.rate_c0.Get(), p.rate_c2.Get(), r, vals)

    def Apply(self, vec, res):  # noqa: N802 (NGSolve's name)
        """R(vec) into ``res`` (NGSolve vectors)."""
        self._evaluate(vec, res.FV().NumPy())

    def AssembleLinearization(self, vec):  # noqa: N802
        """The Jacobian at ``vec`` into ``mat``, in place (the residual there is dropped)."""
        self._evaluate(vec, self._residual, self._values)
