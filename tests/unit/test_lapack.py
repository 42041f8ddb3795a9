"""The LAPACK binding of the reduced kernel (solver/reduced/lapack.py) against numpy."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from slipdamp.solver.reduced import lapack


@numba.njit(cache=True)
def _factor_and_solve(buffer, n, rhs_list):
    """Factor the leading n x n block of the column-major ``buffer`` once, then solve
    for each row of ``rhs_list`` with the same factors (as the chord steps do)."""
    ipiv = np.zeros(buffer.shape[0] + 4, dtype=np.int32)
    chars = np.zeros(1, dtype=np.int8)
    m = buffer.shape[0]
    info = lapack.factor(buffer, n, ipiv, ipiv[m:])
    out = rhs_list.copy()
    for k in range(rhs_list.shape[0]):
        lapack.solve(buffer, n, ipiv, out[k], ipiv[m:], chars)
    return info, out


@pytest.mark.parametrize("n", [1, 3, 21, 54, 120])
def test_solves_the_column_major_block_of_a_larger_buffer(n):
    rng = np.random.default_rng(n)
    m = 150
    a = np.eye(m) + 0.4 * rng.standard_normal((m, m))  # non-symmetric: catches a transpose
    rhs = rng.standard_normal((3, m))
    info, x = _factor_and_solve(a.T.copy(), n, rhs)  # row c of the buffer: column c of a
    assert info == 0
    for k in range(3):
        expected = np.linalg.solve(a[:n, :n], rhs[k, :n])
        np.testing.assert_allclose(x[k, :n], expected, rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(x[k, n:], rhs[k, n:])  # rows past n untouched


def test_reports_an_exactly_singular_block():
    a = np.eye(6)
    a[2, :] = 0.0  # column 2 of the matrix LAPACK sees
    info, _ = _factor_and_solve(a, 4, np.ones((1, 6)))
    assert info == 3  # LAPACK: U[2, 2] is exactly zero (1-based index 3)
