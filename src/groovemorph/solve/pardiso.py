"""MKL Pardiso in single precision, for Newton with mixed-precision linear algebra.

A factorization in single precision takes about half the time and half the memory of one in
double (MKL Pardiso, METIS ordering, Jacobians of the 3D Movie S2 quarter strip, 42,651 free
dofs: 0.62 instead of 1.13 s on one thread, 0.42 instead of 0.78 s on two; solves 0.016
instead of 0.021 s; benchmarks/README.md, "Session 15"). Its solves of these ill-conditioned
Jacobians are off by 1e-3..1e-2 (2D: 15-28 %), so it is never the answer itself: it
preconditions GMRES on the double-precision
Jacobian (GMRES-based iterative refinement: Carson and Higham, SIAM J. Sci. Comput. 40,
A817, 2018), which restores the double-precision increment in a few iterations. NGSolve's
own Pardiso interface factorizes in double only, so this module calls MKL's ``pardiso``
through ctypes; MKL is a dependency of the package on x86_64 (``pip install mkl``).

Everything here works on the free block of an NGSolve sparse matrix: `PardisoInverse` is an
NGSolve BaseMatrix whose ``Mult`` solves on the free dofs and returns zero on the others, as
``Inverse(freedofs)`` does, and whose ``Update`` refactorizes after the matrix was assembled
again (same pattern: Pardiso's analysis runs once).
"""
from __future__ import annotations

import ctypes
import ctypes.util
import functools
import glob
import os
import sys

import ngsolve as ngs
import numpy as np

#: Pardiso's matrix type: real unsymmetric (11, NGSolve's too). On the 42,651-dof Jacobian
#: above its single-precision solve was 3x more accurate than the structurally symmetric
#: type's (1: error 4.5e-3 vs 1.3e-2) at the same speed (factorization 0.68 vs 0.66 s)
MATRIX_TYPE = 11
#: iparm entries set (0-based as in C): user values (0), METIS ordering (1), no iterative
#: refinement by Pardiso (7: GMRES does it in double), 0-based indices (34); 27 = precision
_IPARM = {0: 1, 1: 2, 7: 0, 34: 1}

_int_p = ctypes.POINTER(ctypes.c_int32)


class PardisoError(RuntimeError):
    """MKL Pardiso reported an error (its code and the phase in the message)."""


@functools.cache
def mkl_runtime() -> ctypes.CDLL | None:
    """MKL's single dynamic library (``libmkl_rt``) loaded by ctypes, or None when it is not
    installed (the environment's lib folder first, then the system's)."""
    names = sorted(glob.glob(os.path.join(sys.prefix, "lib", "libmkl_rt.so*")), reverse=True)
    names += sorted(glob.glob(os.path.join(sys.prefix, "Library", "bin", "mkl_rt*.dll")), reverse=True)
    found = ctypes.util.find_library("mkl_rt")
    if found:
        names.append(found)
    for name in names:
        try:
            lib = ctypes.CDLL(name)
            lib.pardiso.restype = None
            return lib
        except (OSError, AttributeError):
            continue
    return None


def _ptr(array: np.ndarray, kind=ctypes.c_void_p):
    return array.ctypes.data_as(kind)


class PardisoLU:
    """A sparse LU by MKL Pardiso of one CSR pattern (0-based, sorted columns, diagonal present),
    in ``precision`` "single" or "double". ``factor(values)`` analyses on its first call and
    refactorizes numerically after; ``solve(b)`` returns x in double precision."""

    def __init__(self, indptr: np.ndarray, indices: np.ndarray, precision: str = "single"):
        lib = mkl_runtime()
        if lib is None:
            raise PardisoError("MKL's runtime library (libmkl_rt) was not found: pip install mkl")
        if precision not in ("single", "double"):
            raise ValueError(f"precision {precision!r}: use 'single' or 'double'")
        self._lib = lib
        self.n = len(indptr) - 1
        self.ia = np.ascontiguousarray(indptr, dtype=np.int32)
        self.ja = np.ascontiguousarray(indices, dtype=np.int32)
        self.dtype = np.float32 if precision == "single" else np.float64
        self.a = np.zeros(len(self.ja), dtype=self.dtype)
        self.pt = np.zeros(64, dtype=np.int64)    # Pardiso's internal handle
        self.iparm = np.zeros(64, dtype=np.int32)
        lib.pardisoinit(_ptr(self.pt), ctypes.byref(ctypes.c_int32(MATRIX_TYPE)), _ptr(self.iparm, _int_p))
        for k, v in _IPARM.items():
            self.iparm[k] = v
        self.iparm[27] = 1 if precision == "single" else 0
        self._analysed = False

    def _call(self, phase: int, b: np.ndarray | None = None, x: np.ndarray | None = None) -> None:
        dummy = np.zeros(1, dtype=self.dtype)
        b = dummy if b is None else b
        x = dummy if x is None else x
        perm = np.zeros(1, dtype=np.int32)
        err = ctypes.c_int32(0)
        one = ctypes.c_int32(1)
        self._lib.pardiso(_ptr(self.pt), ctypes.byref(one), ctypes.byref(one),
                          ctypes.byref(ctypes.c_int32(MATRIX_TYPE)), ctypes.byref(ctypes.c_int32(phase)),
                          ctypes.byref(ctypes.c_int32(self.n)), _ptr(self.a), _ptr(self.ia, _int_p),
                          _ptr(self.ja, _int_p), _ptr(perm, _int_p), ctypes.byref(one), _ptr(self.iparm, _int_p),
                          ctypes.byref(ctypes.c_int32(0)), _ptr(b), _ptr(x), ctypes.byref(err))
        if err.value != 0:
            raise PardisoError(f"MKL Pardiso phase {phase}: error {err.value}"
                               + (" (zero pivot: the matrix is singular)" if err.value == -4 else ""))

    def factor(self, values: np.ndarray) -> None:
        if not np.all(np.isfinite(values)):
            raise PardisoError("the matrix has entries that are not finite (NaN or inf)")
        self.a[:] = values
        if not self._analysed:
            self._call(11)
            self._analysed = True
        self._call(22)

    def solve(self, b: np.ndarray) -> np.ndarray:
        bb = np.ascontiguousarray(b, dtype=self.dtype)
        x = np.zeros_like(bb)
        self._call(33, bb, x)
        return x.astype(np.float64)

    def __del__(self):
        if getattr(self, "_analysed", False):
            try:
                self._call(-1)   # release Pardiso's memory
            except Exception:
                pass


class PardisoInverse(ngs.BaseMatrix):
    """The inverse of the free block of an NGSolve sparse matrix ``mat`` (free dofs: the boolean
    numpy ``free``) by `PardisoLU` in ``precision``; zero on the other dofs. ``Update()``
    refactorizes ``mat`` as assembled now (its pattern must not change)."""

    def __init__(self, mat, free: np.ndarray, precision: str = "single"):
        super().__init__()
        self.mat, self.free = mat, np.asarray(free, dtype=bool)
        _, cols, rows = mat.CSR()     # views of mat's arrays (unsigned indices)
        cols, rows = np.asarray(cols).astype(np.int64), np.asarray(rows).astype(np.int64)
        n = len(rows) - 1
        row_of = np.repeat(np.arange(n), np.diff(rows))
        keep = self.free[row_of] & self.free[cols]
        self._entries = np.flatnonzero(keep)              # positions of the free block in mat's values
        renumber = np.cumsum(self.free) - 1
        indptr = np.concatenate([[0], np.cumsum(np.bincount(renumber[row_of[keep]], minlength=int(self.free.sum())))])
        self.lu = PardisoLU(indptr, renumber[cols[keep]], precision)
        self.Update()

    def Update(self):
        vals = np.asarray(self.mat.CSR()[0])
        self.lu.factor(vals[self._entries])

    def Height(self):
        return len(self.free)

    def Width(self):
        return len(self.free)

    def IsComplex(self):
        return False

    def CreateRowVector(self):
        return self.mat.CreateColVector()

    def CreateColVector(self):
        return self.mat.CreateRowVector()

    def Mult(self, x, y):
        out = y.FV().NumPy()
        out[:] = 0.0
        out[self.free] = self.lu.solve(x.FV().NumPy()[self.free])
