"""Alternating frequency-time evaluation of the nonlinear forces, exact hysteresis.

Given the harmonics X (n_coeff, n) of a periodic motion, each element's local
displacement is sampled over one period (u_j = Q E X, harmonics.py), its law is
marched through the samples twice from the unloaded history -- the first
period sets up the hysteresis loop, the second is the periodic one -- and the
second period's forces are transformed back, F = E+ f Q.  The Jacobian
dF/dX is that of this march: the derivative of each sample's force by every
sample's displacement, chained through the history (elements.py Step), then
transformed like the forces.  It is exact wherever the law is differentiable
(no sample exactly at a stick/slip or open/closed switch).

Two implementations of the march give the same forces and Jacobian to
round-off (tests/unit/test_aft_compiled.py):

* compiled (the default for the elements of elements.py, :func:`march_compiled`):
  per instance, the history's derivative is carried by the instance's local
  harmonics, dS/dX_loc (n_state, width, n_coeff), updated at sample j by
  dS' = s_s dS + s_u E_j; the recorded period adds
  dF_h/dX_g += E+_hj (f_s dS + f_u E_j) straight into the harmonic Jacobian,
  which is then scattered through the nonzeros of Q.  Cost per instance
  O(N n_coeff^2 width^2) and no (N x N) array;
* Python (:func:`march`, any element with a vectorised ``step``): the sample
  Jacobian d f_j / d u_k (count, N, width, N, width), transformed with E and
  E+ afterwards; O(N^2) memory per instance.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
import scipy.sparse as sp

from .elements import CompiledLaw, jenkins_law, pair_law, unilateral_law
from .harmonics import Harmonics
from .system import System

#: periods marched: one to set up the loop, one recorded
PERIODS = 2


class ElementCycle(NamedTuple):
    """One element's periodic response."""

    u: np.ndarray  #: (N, count, width) local displacements of the period
    f: np.ndarray  #: (N, count, width) local forces of the recorded period
    dissipation: np.ndarray  #: (count,) work of the cycle, oint f . du per instance (J)


class AFTResult(NamedTuple):
    F: np.ndarray  #: (n_coeff, n) harmonics of sum Q^T f
    J: np.ndarray | None  #: (n_coeff n, n_coeff n) dF/dX, flattened harmonic-major
    cycles: list[ElementCycle]


def march(element, U: np.ndarray, jacobian: bool = True):
    """Forces over the recorded period and d f_j / d u_k.

    ``U`` (N, count, width).  Returns (f, JF) with JF (count, N, width, N, width)
    or None.
    """
    N, m, w = U.shape
    s = element.initial_state()
    ns = s.shape[1]
    f = np.empty((N, m, w))
    JF = np.zeros((m, N, w, N, w)) if jacobian else None
    dS = np.zeros((m, ns, N, w)) if jacobian and ns else None
    for period in range(PERIODS):
        last = period == PERIODS - 1
        for j in range(N):
            st = element.step(U[j], s)
            if jacobian:
                if last:
                    if ns:
                        JF[:, j] = np.einsum("mas,msNb->maNb", st.f_s, dS)
                    JF[:, j, :, j, :] += st.f_u
                if ns:
                    dS = np.einsum("mst,mtNb->msNb", st.s_s, dS)
                    dS[:, :, j, :] += st.s_u
            if last:
                f[j] = st.f
            s = st.state
    return f, JF


def _cycle_work(U: np.ndarray, f: np.ndarray, H: Harmonics) -> np.ndarray:
    """oint f . du per instance (J): (2 pi / N) sum_j f_j . (du/dtau)_j with du/dtau
    from the harmonics of u (exact for the truncated motion, so that EPMC's
    balance D = xi pi omega sum h^2 ||X_h||_M^2 holds to round-off)."""
    N = U.shape[0]
    flat = U.reshape(N, -1)
    du = H.synthesis @ (H.derivative(1.0) @ (H.analysis @ flat))
    return (2.0 * np.pi / N) * (f.reshape(N, -1) * du).reshape(U.shape).sum(axis=(0, 2))


def _global_jacobian(Q, JF, E, Ei, n) -> np.ndarray:
    """sum_i (I (x) Q_i)^T (E+ (x) I) JF_i (E (x) I) (I (x) Q_i): (n_coeff, n, n_coeff, n).

    JF (count, N, width, N, width) is block-diagonal over the instances, so the
    harmonic Jacobian of the local displacements is assembled sparse and mapped
    through Q with sparse products (Q is mostly a selection of coordinates).
    """
    m, N, w = JF.shape[:3]
    nc = E.shape[1]
    d = m * w
    Jh = np.tensordot(Ei, JF, axes=([1], [1]))  # (nc, m, w, N, w)
    Jh = np.tensordot(Jh, E, axes=([3], [0]))  # (nc, m, w, w, nc): h, i, a, b, g
    h, i, a, b, g = np.indices(Jh.shape, sparse=True)
    rows = np.broadcast_to(h * d + i * w + a, Jh.shape)
    cols = np.broadcast_to(g * d + i * w + b, Jh.shape)
    Jloc = sp.csr_matrix((Jh.ravel(), (rows.ravel(), cols.ravel())), shape=(nc * d, nc * d))
    P = sp.kron(sp.identity(nc, format="csr"), sp.csr_matrix(Q), format="csr")
    return (P.T @ (Jloc @ P)).toarray().reshape(nc, n, nc, n)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _march_kernel(law, params, nl, n_state, U, E, Ei, jacobian):
    """The compiled march of :func:`march_compiled` (module docstring)."""
    N, m, w = U.shape
    nc = E.shape[1]
    ns = n_state
    f_out = np.empty((N, m, w))
    Jh = np.zeros((nc, m, w, w, nc) if jacobian else (1, 1, 1, 1, 1))
    f = np.empty(w)
    s_new = np.empty(ns)
    f_u = np.zeros((w, w))
    f_s = np.zeros((w, ns))
    s_u = np.zeros((ns, w))
    s_s = np.zeros((ns, ns))
    G = np.empty((w, w, nc))
    for i in range(m):
        s = np.zeros(ns)
        dS = np.zeros((ns, w, nc))
        dS_new = np.zeros((ns, w, nc))
        p = params[i]
        for period in range(PERIODS):
            last = period == PERIODS - 1
            for j in range(N):
                law(U[j, i], s, p, nl, f, s_new, f_u, f_s, s_u, s_s)
                if jacobian:
                    if last:
                        for a in range(w):
                            for b in range(w):
                                for g in range(nc):
                                    v = f_u[a, b] * E[j, g]
                                    for t in range(ns):
                                        v += f_s[a, t] * dS[t, b, g]
                                    G[a, b, g] = v
                        for h in range(nc):
                            c = Ei[h, j]
                            for a in range(w):
                                for b in range(w):
                                    for g in range(nc):
                                        Jh[h, i, a, b, g] += c * G[a, b, g]
                    if ns:
                        for t in range(ns):
                            for b in range(w):
                                for g in range(nc):
                                    v = s_u[t, b] * E[j, g]
                                    for r in range(ns):
                                        v += s_s[t, r] * dS[r, b, g]
                                    dS_new[t, b, g] = v
                        dS, dS_new = dS_new, dS
                if last:
                    for a in range(w):
                        f_out[j, i, a] = f[a]
                for t in range(ns):
                    s[t] = s_new[t]
    return f_out, Jh


@numba.njit(cache=True, error_model="numpy")
def _march_jenkins(params, nl, U, E, Ei, jacobian):
    return _march_kernel(jenkins_law, params, nl, 1, U, E, Ei, jacobian)


@numba.njit(cache=True, error_model="numpy")
def _march_unilateral(params, nl, U, E, Ei, jacobian):
    return _march_kernel(unilateral_law, params, nl, 0, U, E, Ei, jacobian)


@numba.njit(cache=True, error_model="numpy")
def _march_pairs(params, nl, U, E, Ei, jacobian):
    return _march_kernel(pair_law, params, nl, 2, U, E, Ei, jacobian)


#: the compiled march of each compiled law (one kernel each, so that each is cached)
_KERNELS = {jenkins_law: _march_jenkins, unilateral_law: _march_unilateral,
            pair_law: _march_pairs}


@numba.njit(cache=True, error_model="numpy")
def _scatter(J, Jh, indptr, indices, data):
    """J (n_coeff, n, n_coeff, n) += sum_i (I (x) Q_i)^T Jh_i (I (x) Q_i), Q in CSR form."""
    nc, m, w = Jh.shape[0], Jh.shape[1], Jh.shape[2]
    for i in range(m):
        for a in range(w):
            ra = i * w + a
            for ka in range(indptr[ra], indptr[ra + 1]):
                pa, qa = indices[ka], data[ka]
                for b in range(w):
                    rb = i * w + b
                    for kb in range(indptr[rb], indptr[rb + 1]):
                        pb, c = indices[kb], qa * data[kb]
                        for h in range(nc):
                            for g in range(nc):
                                J[h, pa, g, pb] += c * Jh[h, i, a, b, g]


def march_compiled(law: CompiledLaw, U: np.ndarray, H: Harmonics, jacobian: bool = True):
    """Forces over the recorded period and the local harmonic Jacobian, compiled.

    Parameters
    ----------
    law : CompiledLaw
        The element's compiled law and per-instance parameters
        (``Element.compiled()``).
    U : ndarray (N, count, width)
        Local displacements at the samples (m).
    H : Harmonics
        The harmonic set and its sampling.
    jacobian : bool

    Returns
    -------
    f : ndarray (N, count, width)
        Local forces of the recorded period (N).
    Jh : ndarray (n_coeff, count, width, width, n_coeff) or None
        d F^loc_{h, i, a} / d X^loc_{g, i, b}: the harmonics of each
        instance's force by those of its displacement (N/m),
        Jh = E+ (d f / d u) E chained through the history (module docstring).
    """
    U = np.ascontiguousarray(U, dtype=float)
    kernel = _KERNELS[law.law]
    f, Jh = kernel(np.ascontiguousarray(law.params, dtype=float), law.normal_law, U,
                   H.synthesis, H.analysis, bool(jacobian))
    return f, (Jh if jacobian else None)


def evaluate(system: System, H: Harmonics, X: np.ndarray, jacobian: bool = True,
             compiled: bool = True) -> AFTResult:
    """Harmonics of the elements' forces for the motion X (n_coeff, n).

    Parameters
    ----------
    system : System
    H : Harmonics
    X : ndarray (n_coeff, n)
        Harmonics of the motion (m).
    jacobian : bool
        Also dF/dX.
    compiled : bool
        The compiled march for the elements that have one (``compiled()``),
        else the Python march (module docstring); the two agree to round-off.

    Returns
    -------
    AFTResult
        F (n_coeff, n) harmonics of sum Q^T f (N), J (n_coeff n, n_coeff n)
        (N/m) and each element's cycle.
    """
    n, nc = system.n, H.n_coeff
    E, Ei = H.synthesis, H.analysis
    F = np.zeros((nc, n))
    J = np.zeros((nc, n, nc, n)) if jacobian else None
    x = E @ X  # (N, n)
    cycles = []
    for e in system.elements:
        m, w = e.count, e.width
        U = (x @ e.Q.T).reshape(H.n_time, m, w)
        fast = compiled and callable(getattr(e, "compiled", None))
        if fast:
            f, Jh = march_compiled(e.compiled(), U, H, jacobian)
        else:
            f, JF = march(e, U, jacobian)
        cycles.append(ElementCycle(u=U, f=f, dissipation=_cycle_work(U, f, H)))
        F += (Ei @ f.reshape(H.n_time, m * w)) @ e.Q
        if jacobian:
            if fast:
                Qs = sp.csr_matrix(e.Q)
                _scatter(J, Jh, Qs.indptr.astype(np.int64), Qs.indices.astype(np.int64),
                         Qs.data.astype(float))
            else:
                J += _global_jacobian(e.Q, JF, E, Ei, n)
    return AFTResult(F=F, J=None if J is None else J.reshape(nc * n, nc * n), cycles=cycles)
