"""Where element matrices go in a CSR matrix (assembly.py), compiled by numba."""
from numba import njit


@njit(cache=True, error_model="numpy")
def csr_positions(dofs, indptr, indices, pos):  # pragma: no cover
    """Into ``pos`` (E, n, n), for each element e and pair (i, j) of its dofs, the index of
    entry (dofs[e, i], dofs[e, j]) in the CSR arrays (``indices`` sorted within each row), by
    bisection; -1 where the pattern lacks it."""
    E, n = dofs.shape
    for e in range(E):
        for i in range(n):
            row = dofs[e, i]
            lo0, hi0 = indptr[row], indptr[row + 1]
            for j in range(n):
                col = dofs[e, j]
                lo, hi = lo0, hi0
                while lo < hi:
                    mid = (lo + hi) // 2
                    if indices[mid] < col:
                        lo = mid + 1
                    else:
                        hi = mid
                pos[e, i, j] = lo if lo < hi0 and indices[lo] == col else -1
