"""Forced response by harmonic balance with arc-length continuation.

For the force f cos(omega t) (plus the system's static load in harmonic 0),
the harmonics X of the periodic response satisfy

    R(X, omega) = S(omega) X + F_nl(X) - F_ext = 0

(S the dynamic stiffness, harmonics.py; F_nl by AFT, aft.py).  The branch is
followed in z = (X / x_ref, omega / |omega_1 - omega_0|) by pseudo-arc-length
continuation: tangent predictor, corrector on R = 0 and t . (z - z_pred) = 0,
the step grown after easy corrections and halved after failed ones.  The
tangent keeps the sign of det [dR; t^T] along the branch, and folds are
where its frequency component changes sign; the branch ends past omega_1, or
where it turns back past omega_0; each point's
stability is Hill's method (stability.py).  x_ref is the largest linear
(stuck) response over the range, so that the scaled branch has unit size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from . import aft
from .harmonics import Harmonics
from .newton import solve
from .stability import TOLERANCE, hill
from .system import System

#: first arc-length step, in units of the scaled branch (X / x_ref, omega / |omega_1 -
#: omega_0|: the band and the largest linear response have unit length)
STEP_INITIAL = 0.02
#: the largest step
STEP_MAX = 0.1
#: the smallest step before the continuation gives up
STEP_MIN = 1e-6
#: correctors this quick grow the next step by STEP_GROWTH
EASY_ITERATIONS = 8
STEP_GROWTH = 1.5
#: frequencies at which the linear response sets the scale x_ref
SCALE_SAMPLES = 400
#: Hill problems above this many unknowns (2 n n_coeff) use the few exponents
#: nearest 0 (shift-invert ARPACK, HILL_SPARSE_EXPONENTS of them): these
#: reveal the fold (saddle-node) instabilities of forced responses
HILL_DENSE_MAX = 2000
HILL_SPARSE_EXPONENTS = 6


@dataclass(frozen=True)
class Branch:
    """A forced-response curve: points along the branch, in order."""

    omega: np.ndarray  #: (n_p,) rad/s
    X: np.ndarray  #: (n_p, n_coeff, n) harmonics
    stable: np.ndarray  #: (n_p,) bool
    folds: np.ndarray  #: indices of the points next to a fold
    harmonics: Harmonics
    force: np.ndarray  #: (n,) amplitude of the force f cos(omega t) (N)

    def amplitude(self, dof: int, harmonic: int = 1) -> np.ndarray:
        """|X_h| of coordinate ``dof`` along the branch."""
        return self.harmonics.amplitude(self.X[:, :, dof].T, harmonic)


def _stable(system: System, H: Harmonics, omega: float, Jz: np.ndarray, x_ref: float,
            bordered) -> bool:
    """Hill stability of a branch point.

    ``Jz`` is dR/dz at the point (z = (X / x_ref, omega / omega_0)), so
    dR/dX = Jz[:, :N] / x_ref; ``bordered`` the LU of [Jz; t], which the
    tangent needs anyway and from which the large problems' solves come.
    """
    n, nc = system.n, H.n_coeff
    N = n * nc
    if 2 * N <= HILL_DENSE_MAX:
        return hill(system.M, system.C, H, omega, Jz[:, :N] / x_ref).stable
    # the exponents nearest 0 of the pencil A - lambda B, A = [[0, I], [-J, -D1]],
    # B = diag(I, D2) (stability.py): the largest mu = 1 / lambda of A^-1 B, with
    # A^-1 [b1; b2] = [-J^-1 (b2 + D1 b1); b1]
    M, C = system.M, system.C
    nabla2 = 2.0 * H.derivative(omega)
    j_inv = _bordered_inverse(bordered, Jz[:, N])

    def a_inv_b(v):
        b1 = v[:N].reshape(nc, n)
        rhs = (v[N:].reshape(nc, n) + nabla2 @ b1) @ M  # D2 v2 + 2 (Nabla (x) M) v1
        if C is not None:
            rhs += b1 @ C
        return np.concatenate([-x_ref * j_inv(rhs.ravel()), v[:N]])

    op = spla.LinearOperator((2 * N, 2 * N), matvec=a_inv_b, dtype=float)
    mu = spla.eigs(op, k=HILL_SPARSE_EXPONENTS, which="LM", return_eigenvectors=False)
    lam = 1.0 / mu[np.abs(mu) > 0]
    return bool(np.all(lam.real <= TOLERANCE * omega))


def _bordered_inverse(lu, j_w: np.ndarray):
    """b -> J_X^-1 b from the LU of the bordered B = [[J_X, j_w], [t_X, t_w]].

    With B [y; eta] = [b; 0]: J_X y = b - j_w eta, so J_X^-1 b = y + eta c with
    c = J_X^-1 j_w = y_w / (1 - eta_w), B [y_w; eta_w] = [j_w; 0].
    """
    def bsolve(b):
        yb = sla.lu_solve(lu, np.append(b, 0.0), check_finite=False)
        return yb[:-1], yb[-1]

    y_w, eta_w = bsolve(j_w)
    c = y_w / (1.0 - eta_w)  # eta_w = 1 only where J_X is singular (a fold)

    def j_inv(b):
        y, eta = bsolve(b)
        return y + eta * c

    return j_inv


def _det_sign(lu) -> float:
    """Sign of the determinant from scipy's LU factors."""
    d, piv = lu
    swaps = np.count_nonzero(piv != np.arange(piv.size))
    return float(np.prod(np.sign(np.diag(d))) * (-1.0) ** swaps)


def hbm_frf(system: System, force, omega_range, harmonics=3, n_time: int | None = None,
            max_points: int = 2000, stability: bool = True, progress=None) -> Branch:
    """The forced response to ``force`` cos(omega t) over ``omega_range`` (rad/s)."""
    H = harmonics if isinstance(harmonics, Harmonics) else Harmonics.of(harmonics, n_time)
    if 1 not in H.orders:
        raise ValueError("hbm_frf: harmonic 1 must be in the harmonic set")
    n, nc = system.n, H.n_coeff
    fvec = np.asarray(force, dtype=float)
    if fvec.shape != (n,):
        raise ValueError(f"hbm_frf: force must be an {n}-vector")
    w0, w1 = (float(w) for w in omega_range)
    if not (w0 > 0 and w1 > 0 and w0 != w1):
        raise ValueError("hbm_frf: omega_range must be two different positive frequencies")
    M, K, C = system.M, system.K, system.C
    x_st, _, KT = system.static_equilibrium()
    if not H.has_zero and np.any(x_st):
        raise ValueError("hbm_frf: the system has a static load; include harmonic 0")
    c1, s1 = H.index(1)
    F_ext = np.zeros((nc, n))
    F_ext[c1] = fvec
    if H.has_zero:
        F_ext[0] = system.static_force

    # scale: the largest stuck linear response over the range
    Cl = C if C is not None else np.zeros_like(M)
    x_ref = 0.0
    for w in np.linspace(min(w0, w1), max(w0, w1), SCALE_SAMPLES):
        Z = KT - w * w * M + 1j * w * Cl
        x_ref = max(x_ref, np.abs(np.linalg.solve(Z, fvec)).max())
    x_ref = max(x_ref, 1e-300)
    f_ref = max(np.abs(fvec).max(), np.abs(system.static_force).max(), 1e-300)
    N = nc * n

    w_scale = abs(w1 - w0)  # z_N = omega / w_scale: the band has unit length

    def residual(z, jacobian=True):
        X = z[:N].reshape(nc, n) * x_ref
        w = z[N] * w_scale
        S = H.dynamic_stiffness(M, C, K, w)
        r_nl = aft.evaluate(system, H, X, jacobian)
        r = S @ X.ravel() + r_nl.F.ravel() - F_ext.ravel()
        if not jacobian:
            return r, None
        Jz = np.empty((N, N + 1))
        Jz[:, :N] = (S + r_nl.J) * x_ref
        Jz[:, N] = (H.dynamic_stiffness_domega(M, C, K, w) @ X.ravel()) * w_scale
        return r, Jz

    def at_frequency(w, y0):
        """The solution at the fixed frequency w from the scaled harmonics y0."""
        zw = w / w_scale

        def fixed(y, jacobian):
            r, Jz = residual(np.append(y, zw), jacobian)
            return r, (None if Jz is None else Jz[:, :N])

        sol = solve(fixed, y0, f_ref)
        return np.append(sol.z, zw), sol.converged

    # first point at omega_0 from the stuck linear response
    Z = KT - w0 * w0 * M + 1j * w0 * Cl
    xl = np.linalg.solve(Z, fvec)
    X0 = np.zeros((nc, n))
    if H.has_zero:
        X0[0] = x_st
    X0[c1], X0[s1] = xl.real, -xl.imag
    z, ok = at_frequency(w0, X0.ravel() / x_ref)
    if not ok:
        raise RuntimeError(f"hbm_frf: no solution at the first frequency {w0:.6g} rad/s")
    direction = np.sign(w1 - w0)
    t = None
    ds = STEP_INITIAL
    pts, stab, folds = [], [], []
    at_end = False

    def tangent(J, t_prev):
        """Unit null vector of J, with sign(det [J; t]) kept along the branch.

        det [J; v] is linear in v and its cofactor vector lies along the null
        vector, so sign(det [J; t]) = sign(det [J; t_prev]) sign(t_prev . t):
        keeping it constant follows the branch through folds, where t_prev . t
        alone can flip the direction after a step across a sharp fold.
        """
        prev = t_prev if t_prev is not None else np.eye(N + 1)[N] * direction
        lu = sla.lu_factor(np.vstack([J, prev]), check_finite=False)
        rhs = np.zeros(N + 1)
        rhs[-1] = 1.0
        tv = sla.lu_solve(lu, rhs, check_finite=False)  # prev . tv = 1
        return tv / np.linalg.norm(tv), _det_sign(lu), lu

    r0, J0 = residual(z)
    while len(pts) < max_points:
        X = z[:N].reshape(nc, n) * x_ref
        w = z[N] * w_scale
        pts.append((w, X))
        t_new, sign, lu = tangent(J0, t)
        stab.append(_stable(system, H, w, J0, x_ref, lu) if stability else True)
        if progress is not None:
            progress(w, len(pts))
        if at_end or (len(pts) > 1 and (w - w0) * direction < 0):
            break  # at the end, or turned back past the start
        if t is None:
            orientation = sign
        elif sign != orientation:
            t_new = -t_new
        if t is not None and np.sign(t_new[N]) != np.sign(t[N]):
            folds.append(len(pts) - 1)
        t = t_new
        while True:
            z_pred = z + ds * t

            def corrector(y, jacobian, z_pred=z_pred, t=t):
                r, J = residual(y, jacobian)
                return np.append(r, t @ (y - z_pred)), (None if J is None else np.vstack([J, t]))

            scale = np.append(np.full(N, f_ref), 1.0)
            sol = solve(corrector, z_pred, scale)
            if sol.converged:
                break
            ds *= 0.5
            if ds < STEP_MIN:
                raise RuntimeError(f"hbm_frf: continuation stalled at {w:.6g} rad/s")
        z, J0 = sol.z, sol.jacobian[:N]
        if (z[N] * w_scale - w1) * direction >= 0:  # past the end: the point at omega_1
            frac = (w1 / w_scale - pts[-1][0] / w_scale) / (z[N] - pts[-1][0] / w_scale)
            y0 = pts[-1][1].ravel() / x_ref + frac * (z[:N] - pts[-1][1].ravel() / x_ref)
            z_end, ok = at_frequency(w1, y0)
            if ok:
                z, J0 = z_end, residual(z_end)[1]
            at_end = True
        if sol.iterations <= EASY_ITERATIONS:
            ds = min(ds * STEP_GROWTH, STEP_MAX)
    return Branch(
        omega=np.array([p[0] for p in pts]),
        X=np.array([p[1] for p in pts]),
        stable=np.array(stab, dtype=bool),
        folds=np.array(folds, dtype=int),
        harmonics=H,
        force=fvec,
    )
