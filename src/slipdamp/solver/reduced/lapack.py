"""LU factorisation and solve (LAPACK dgetrf / dgetrs) callable from compiled kernels.

The reduced solver's Newton iteration factorises the closed-pair block of
its interface Jacobian (up to a few hundred unknowns) and, while the
contact pattern holds, solves again with the same factors.  scipy ships
LAPACK (``scipy.linalg.cython_lapack``); this module registers its two
routines with LLVM under names of their own and declares them as numba
external functions.  A kernel that calls them refers to the routines by
name, not by address, so numba can still cache it: the names are registered
again whenever this module is imported.

Both routines take column-major (Fortran) matrices: a C-contiguous buffer
``a`` of shape (n, n) whose row c holds column c of A is A, column-major,
with leading dimension n.  :func:`factor` of that buffer followed by
:func:`solve` solves A x = b.
"""

from __future__ import annotations

import llvmlite.binding as llvm
import numba
from numba import types
from numba.extending import get_cython_function_address

_INT = types.intc
_INT_P = types.CPointer(_INT)
_DBL_P = types.CPointer(types.float64)

for _name in ("dgetrf", "dgetrs"):
    llvm.add_symbol(
        f"slipdamp_{_name}", get_cython_function_address("scipy.linalg.cython_lapack", _name)
    )

# dgetrf(m, n, a, lda, ipiv, info): every argument by reference (Fortran)
_dgetrf = types.ExternalFunction(
    "slipdamp_dgetrf", types.void(_INT_P, _INT_P, _DBL_P, _INT_P, _INT_P, _INT_P)
)
# dgetrs(trans, n, nrhs, a, lda, ipiv, b, ldb, info)
_dgetrs = types.ExternalFunction(
    "slipdamp_dgetrs",
    types.void(types.CPointer(types.char), _INT_P, _INT_P, _DBL_P, _INT_P, _INT_P, _DBL_P,
               _INT_P, _INT_P),
)


@numba.njit(cache=True, error_model="numpy")
def factor(a, n, ipiv, ints):
    """LU-factorise (partial pivoting) the leading n x n block of the column-major ``a``.

    ``a`` is a C-contiguous (l, l) float64 buffer (l >= n, usually n) read as
    column-major with leading dimension l; it is overwritten with the
    factors.  ``ipiv``
    (int32, >= n) receives the pivots; ``ints`` (int32, >= 4) is scratch.
    Returns LAPACK's info: 0 on success, k > 0 if U[k-1, k-1] is exactly 0.
    """
    ints[0] = n
    ints[1] = a.shape[1]
    ints[2] = 0
    _dgetrf(ints[0:].ctypes, ints[0:].ctypes, a.ctypes, ints[1:].ctypes, ipiv.ctypes,
            ints[2:].ctypes)
    return ints[2]


@numba.njit(cache=True, error_model="numpy")
def solve(a, n, ipiv, b, ints, chars):
    """Solve with the factors of :func:`factor`: b <- A^-1 b for the column-major A in ``a``.

    ``b`` (float64, >= n) is overwritten; ``chars`` (uint8, >= 1) and
    ``ints`` (int32, >= 4) are scratch.
    """
    chars[0] = 78  # 'N'
    ints[0] = n
    ints[1] = a.shape[1]
    ints[2] = 1
    ints[3] = 0
    _dgetrs(chars.ctypes, ints[0:].ctypes, ints[2:].ctypes, a.ctypes, ints[1:].ctypes,
            ipiv.ctypes, b.ctypes, ints[0:].ctypes, ints[3:].ctypes)
    return ints[3]
