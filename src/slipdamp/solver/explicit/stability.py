"""Stable time increment of the explicit central-difference scheme.

Central difference with lumped mass is stable for dt <= 2 / omega_max, with
omega_max the largest eigenvalue of M^-1 (K + K_c).  K_c adds, for every
contact pair, the stiffest springs the contact law can put between the twins:
eps_N A along the normal z (the normal penalty) and eps_T_max A along the
tangents x and y (the stick spring at its cap), so no contact state can make
the step unstable.  With Rayleigh
damping C = alpha M + beta K the limit is (2 / omega_max)(sqrt(1 + xi^2) - xi),
xi = (alpha / omega_max + beta omega_max) / 2.

omega_max^2 is found by Lanczos (scipy ``eigsh``, largest algebraic) on the
symmetric M^-1/2 (K + K_c) M^-1/2 restricted to the free dofs: a global
estimate, less pessimistic than the element-by-element Courant bound
min(l_e) / c_d that is reported beside it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh

from ...contact.parameters import ContactParameters
from ...model import Model


def contact_springs(model: Model, cp: ContactParameters) -> sp.csr_matrix:
    """Springs between each pair's twins (N/m): eps_N A along the normal z, the stick
    cap eps_T_max A along the tangents x and y (the interface normal is +z)."""
    n = model.n_dofs
    pairs = model.pairs
    lo, up = pairs.lower, pairs.upper
    k_n, k_t = cp.eps_n * pairs.area, cp.eps_t_max * pairs.area
    rows, cols, vals = [], [], []
    for c, k in ((0, k_t), (1, k_t), (2, k_n)):
        a, b = 3 * lo + c, 3 * up + c
        rows += [a, b, a, b]
        cols += [a, b, b, a]
        vals += [k, k, -k, -k]
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )


def omega_max(model: Model, cp: ContactParameters) -> float:
    """Largest circular frequency (rad/s) of the clamped model with its contact springs."""
    K = model.K + contact_springs(model, cp) if model.pairs.n_pairs else model.K
    free = model.free_dofs
    s = 1.0 / np.sqrt(model.mass[free])
    A = sp.diags(s) @ K[free][:, free] @ sp.diags(s)
    # a fixed start vector: ARPACK's random one would make omega_max, and with it the
    # numerical damping beta_num = 2 zeta / omega_max, differ between runs in the last bits
    v0 = np.ones(A.shape[0])
    w2 = eigsh(A, k=1, which="LA", tol=1e-8, v0=v0, return_eigenvectors=False, maxiter=5000)[0]
    return float(np.sqrt(w2))


def stable_increment(w_max: float, alpha: float = 0.0, beta: float = 0.0) -> float:
    """Critical dt = (2 / omega_max)(sqrt(1 + xi^2) - xi) of central difference (s)."""
    xi = 0.5 * (alpha / w_max + beta * w_max)
    return 2.0 / w_max * (np.sqrt(1.0 + xi * xi) - xi)
