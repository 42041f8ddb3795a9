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
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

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


def evaluate(system: System, H: Harmonics, X: np.ndarray, jacobian: bool = True) -> AFTResult:
    """Harmonics of the elements' forces for the motion X (n_coeff, n)."""
    n, nc = system.n, H.n_coeff
    E, Ei = H.synthesis, H.analysis
    F = np.zeros((nc, n))
    J = np.zeros((nc, n, nc, n)) if jacobian else None
    x = E @ X  # (N, n)
    cycles = []
    for e in system.elements:
        m, w = e.count, e.width
        U = (x @ e.Q.T).reshape(H.n_time, m, w)
        f, JF = march(e, U, jacobian)
        cycles.append(ElementCycle(u=U, f=f, dissipation=_cycle_work(U, f, H)))
        F += (Ei @ f.reshape(H.n_time, m * w)) @ e.Q
        if jacobian:
            J += _global_jacobian(e.Q, JF, E, Ei, n)
    return AFTResult(F=F, J=None if J is None else J.reshape(nc * n, nc * n), cycles=cycles)
