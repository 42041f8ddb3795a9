"""Newton's method with a reused factorisation and a backtracking line search,
for the harmonic-balance residuals (dense Jacobians of a few thousand unknowns).

The Jacobian is factorised, then reused (the chord method) as long as each step
reduces the residual by CONTRACTION at least; otherwise it is refreshed at the
current point, and a step that fails with a fresh Jacobian is halved until the
residual falls.  A residual evaluation without its Jacobian costs a fraction of
one with it (the AFT's history chain and the factorisation are skipped).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import scipy.linalg as sla

#: relative residual at which a harmonic-balance solve is converged
TOLERANCE = 1e-9
#: Newton iterations (steps taken) before giving up
MAX_ITERATIONS = 40
#: step halvings of the line search before the last step is taken anyway
MAX_HALVINGS = 8
#: a step with a reused factorisation must cut the residual by this factor
CONTRACTION = 0.5
#: a solve whose Newton step has shrunk below STEP_TOLERANCE (relative to the
#: unknowns' largest magnitude, at least 1) is converged if its residual is below
#: FLOOR_TOLERANCE: the residual has reached its round-off floor (large static
#: forces, penalty stiffnesses) or the kinks of the hysteretic forces, where
#: TOLERANCE itself may be out of reach; so is a solve whose fresh Newton step
#: cannot lower a residual below FLOOR_TOLERANCE (the corner of a sample
#: switching between stick, slip and open: the force imbalance is then 1e-5 of
#: the largest force, below the AFT's own sampling error, docs/nonlinear.md)
STEP_TOLERANCE = 1e-10
FLOOR_TOLERANCE = 1e-5


class Solution(NamedTuple):
    z: np.ndarray
    residual: float  #: final relative residual
    iterations: int
    converged: bool
    jacobian: np.ndarray  #: at the solution


Residual = Callable[[np.ndarray, bool], tuple[np.ndarray, np.ndarray | None]]


def solve(
    fun: Residual,
    z0: np.ndarray,
    scale: np.ndarray | float = 1.0,
    tol: float = TOLERANCE,
    max_iter: int = MAX_ITERATIONS,
) -> Solution:
    """Solve r(z) = 0 from z0; ``fun(z, jacobian)`` returns (r, dr/dz or None).

    ``scale`` divides r in the norm.  The returned Jacobian is the one at the
    solution.
    """
    z = np.array(z0, dtype=float)
    r, J = fun(z, True)
    fresh = True  # J is the Jacobian at z
    lu = None
    norm = np.linalg.norm(r / scale)

    def done(converged, it):
        Jz = J if fresh else fun(z, True)[1]
        return Solution(z, norm, it, converged, Jz)

    it = 0
    while it < max_iter:
        if norm <= tol:
            return done(True, it)
        if lu is None:
            try:
                lu = sla.lu_factor(J, check_finite=False)
            except (ValueError, sla.LinAlgError):
                break
        dz = -sla.lu_solve(lu, r, check_finite=False)
        if not np.all(np.isfinite(dz)):
            break
        if fresh and norm <= FLOOR_TOLERANCE and (
            np.abs(dz).max() <= STEP_TOLERANCE * max(1.0, np.abs(z).max())
        ):
            return done(True, it)
        r_new, _ = fun(z + dz, False)
        n_new = np.linalg.norm(r_new / scale)
        if n_new <= CONTRACTION * norm:
            z, r, norm, fresh = z + dz, r_new, n_new, False
            it += 1
            continue
        if not fresh:  # a stale factorisation: refresh it here and retry
            _, J = fun(z, True)
            fresh, lu = True, None
            continue
        step = 1.0
        for _ in range(MAX_HALVINGS):
            if n_new < norm:
                break
            if norm <= FLOOR_TOLERANCE:  # at the floor: a line search cannot help
                return done(True, it)
            step *= 0.5
            r_new, _ = fun(z + step * dz, False)
            n_new = np.linalg.norm(r_new / scale)
        z = z + step * dz
        r, J = fun(z, True)
        norm = np.linalg.norm(r / scale)
        fresh, lu = True, None
        it += 1
    if norm <= tol:
        return done(True, it)
    return done(False, max_iter)
