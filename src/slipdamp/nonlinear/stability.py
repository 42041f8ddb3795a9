"""Stability of a periodic solution by Hill's method.

A perturbation y of the periodic solution x(t) obeys the linearised equation
M y'' + C y' + K y + J(t) y = 0, J(t) the elements' tangent along the cycle.
Writing y = exp(lambda t) sum_h Y_h (cos, sin) and balancing harmonics gives
the quadratic eigenproblem

    (Delta_2 lambda^2 + Delta_1 lambda + Delta_0) Y = 0,
    Delta_2 = I (x) M,  Delta_1 = I (x) C + 2 Nabla (x) M,  Delta_0 = dR/dX,

with Delta_0 the harmonic-balance Jacobian (the AFT Jacobian of the
hysteretic elements included) and Nabla the derivative of the harmonics
(harmonics.py).  Of its 2 n n_coeff eigenvalues, the 2 n with the smallest
|Im lambda| approximate the Floquet exponents (Hill's sorting criterion);
the solution is unstable when one with |Im lambda| <= omega has a positive
real part above :data:`TOLERANCE` x omega (:data:`RESOLVED`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

from .harmonics import Harmonics

#: only exponents with |Im lambda| <= RESOLVED omega decide: further out lie the
#: modes far above the harmonics, which a truncated Hill matrix cannot resolve
#: (spurious positive real parts from modes many times omega)
RESOLVED = 1.0
#: Floquet exponents with Re(lambda) below this times omega count as stable
#: (undamped directions sit on the imaginary axis up to round-off)
TOLERANCE = 1e-6


class Stability(NamedTuple):
    stable: bool
    exponents: np.ndarray  #: (2 n,) the sorted Floquet exponents (1/s)


def hill(M: np.ndarray, C: np.ndarray | None, H: Harmonics, omega: float,
         jacobian: np.ndarray) -> Stability:
    """Floquet exponents of a harmonic-balance solution with Jacobian ``jacobian``."""
    n = M.shape[0]
    nc = H.n_coeff
    N = nc * n
    # B^-1 A with B = diag(I, I (x) M): the lower block rows times I (x) M^-1
    cho = sla.cho_factor(M)
    D1 = 2.0 * np.kron(H.derivative(omega), M)
    if C is not None:
        D1 += np.kron(np.eye(nc), C)

    def m_inv(rows):  # (I (x) M^-1) rows, rows (N, k)
        k = rows.shape[1]
        return sla.cho_solve(cho, rows.reshape(nc, n, k).transpose(1, 0, 2).reshape(n, -1)) \
            .reshape(n, nc, k).transpose(1, 0, 2).reshape(N, k)

    A = np.zeros((2 * N, 2 * N))
    A[:N, N:] = np.eye(N)
    A[N:, :N] = -m_inv(jacobian)
    A[N:, N:] = -m_inv(D1)
    lam = sla.eigvals(A, overwrite_a=True, check_finite=False)
    keep = np.argsort(np.abs(lam.imag), kind="stable")[: 2 * n]
    exps = lam[keep]
    resolved = exps[np.abs(exps.imag) <= RESOLVED * omega]
    return Stability(bool(np.all(resolved.real <= TOLERANCE * omega)), exps)
