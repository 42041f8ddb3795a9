"""Nonlinear elements of a :class:`~slipdamp.nonlinear.system.System`.

Each element acts on a local relative displacement u = Q x (Q an n-vector for
a 1-D element, a 3 x n map for a contact pair, the Q/T convention of NLvib and
tmdsimpy) and returns its internal force f(u, history) through Q^T, so that
the equation of motion reads

    M x'' + C x' + K x + sum_e Q_e^T f_e = f_ext .

An element object holds ``count`` instances of ``width`` components each; Q
stacks their rows instance by instance.  The history of each instance is a
small state vector; :meth:`step` is one increment of the law (a quasi-static
load step, or one time sample of the AFT march) with the derivatives of the
force and of the new state by u and by the old state, which the AFT
(aft.py) chains into the exact Jacobian of the periodic forces.

The three laws are also compiled, one instance at a time (:func:`jenkins_law`,
:func:`unilateral_law`, :func:`pair_law`, the same arithmetic as the
vectorised :meth:`step`), for the AFT's compiled march; :meth:`compiled`
gives an element's law and its parameters per instance.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

import numba
import numpy as np

from ..contact.law import FrictionLaw
from ..contact.normal import LINEAR_LAW, NormalLaw, normal_arrays, normal_response

#: :meth:`stick_state` moves a history this fraction inside the slip limit
STICK_MARGIN = 1e-9


class Step(NamedTuple):
    """One increment of an element's law for all its instances."""

    f: np.ndarray  #: (count, width) forces
    state: np.ndarray  #: (count, n_state) new history
    f_u: np.ndarray  #: (count, width, width) df/du
    f_s: np.ndarray  #: (count, width, n_state) df/d(old state)
    s_u: np.ndarray  #: (count, n_state, width) d(new state)/du
    s_s: np.ndarray  #: (count, n_state, n_state) d(new state)/d(old state)


class Element(Protocol):
    """What the AFT, the Newton solvers and QSMA ask of an element."""

    Q: np.ndarray  #: (count x width, n) local displacement map
    width: int  #: components per instance
    n_state: int  #: history values per instance

    @property
    def count(self) -> int: ...

    def initial_state(self) -> np.ndarray:
        """(count, n_state) history of the unloaded element."""
        ...

    def step(self, u: np.ndarray, state: np.ndarray) -> Step:
        """The law at local displacements ``u`` (count, width) from ``state``."""
        ...

    def stick_state(self, u: np.ndarray, state: np.ndarray) -> np.ndarray:
        """A history from which ``u`` is reached in stick: the converged state
        of an instance that slipped to ``u`` sits exactly at the slip limit,
        where a vibration about it reverses the slip (the stuck tangent)."""
        ...


class CompiledLaw(NamedTuple):
    """An element's law as the compiled AFT march takes it (aft.py)."""

    law: object  #: a compiled law (jenkins_law, unilateral_law or pair_law)
    params: np.ndarray  #: (count, n_params) parameters of each instance
    normal_law: NormalLaw  #: the normal law (only pair_law reads it)


@numba.njit(cache=True, error_model="numpy")
def jenkins_law(u, s, p, nl, f, s_new, f_u, f_s, s_u, s_s):
    """One Jenkins instance: u (1,) from state s (1,), p = (kt, fs).

    Fills f (1,), s_new (1,) and the derivatives f_u (1, 1), f_s (1, 1),
    s_u (1, 1), s_s (1, 1) (:class:`Jenkins`).
    """
    kt, fs = p[0], p[1]
    trial = kt * (u[0] - s[0])
    if abs(trial) <= fs:
        f[0] = trial
        s_new[0] = s[0]
        f_u[0, 0] = kt
        f_s[0, 0] = -kt
        s_u[0, 0] = 0.0
        s_s[0, 0] = 1.0
    else:
        sg = 1.0 if trial > 0.0 else (-1.0 if trial < 0.0 else 0.0)
        f[0] = sg * fs
        s_new[0] = u[0] - f[0] / kt
        f_u[0, 0] = 0.0
        f_s[0, 0] = -0.0
        s_u[0, 0] = 1.0
        s_s[0, 0] = 0.0


@numba.njit(cache=True, error_model="numpy")
def unilateral_law(u, s, p, nl, f, s_new, f_u, f_s, s_u, s_s):
    """One unilateral spring: f = k (u - gap) for u > gap, p = (k, gap); no state."""
    k, gap = p[0], p[1]
    if u[0] > gap:
        f[0] = k * (u[0] - gap)
        f_u[0, 0] = k
    else:
        f[0] = 0.0
        f_u[0, 0] = 0.0


@numba.njit(cache=True, error_model="numpy")
def pair_law(u, s, p, nl, f, s_new, f_u, f_s, s_u, s_s):
    """One contact pair (:class:`ContactPairs`): u = (g_N, g_T1, g_T2), s = the slip w (2,),
    p = (A, eps_N, eps_T,max, gap, mu, gamma, stick_ratio), ``nl`` the normal law.

    Fills f (3,) = A (-p_N, tau_1, tau_2), the new slip s_new (2,) and f_u (3, 3),
    f_s (3, 2), s_u (2, 3), s_s (2, 2).
    """
    A, eps_n, eps_t_max, gap, mu, gamma, ratio = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    g = u[0] + gap
    closed, pn, kn, cn = normal_response(-g, eps_n, nl)
    limit = mu * pn
    if ratio > 0.0:
        kt_free = ratio * kn
        dkt_free = -ratio * cn
    else:
        kt_free = limit / gamma
        dkt_free = -mu * kn / gamma
    capped = kt_free > eps_t_max
    kt = eps_t_max if capped else kt_free
    dkt = 0.0 if (capped or not closed) else dkt_free
    e0 = u[1] - s[0]
    e1 = u[2] - s[1]
    r = math.sqrt(e0 * e0 + e1 * e1)
    stick = closed and (kt * r <= limit) and (limit > 0.0)
    sl = closed and (not stick) and (r > 0.0) and (limit > 0.0)
    t0 = t1 = 0.0
    tg0 = tg1 = 0.0
    te00 = te01 = te10 = te11 = 0.0
    # the slip state: w = g_T - g_e (g_e = e in stick, tau / k_T in slip, 0 open)
    s_new[0] = u[1]
    s_new[1] = u[2]
    for i in range(2):
        for j in range(3):
            s_u[i, j] = 0.0
        s_s[i, 0] = 0.0
        s_s[i, 1] = 0.0
    s_u[0, 1] = 1.0
    s_u[1, 2] = 1.0
    if stick:
        t0, t1 = kt * e0, kt * e1
        tg0, tg1 = dkt * e0, dkt * e1
        te00 = te11 = kt
        s_new[0] = s[0]
        s_new[1] = s[1]
        s_u[0, 1] = 0.0
        s_u[1, 2] = 0.0
        s_s[0, 0] = 1.0
        s_s[1, 1] = 1.0
    elif sl:
        n0, n1 = e0 / r, e1 / r
        t0, t1 = limit * n0, limit * n1
        tg0, tg1 = -mu * kn * n0, -mu * kn * n1
        q = limit / r
        te00 = q * (1.0 - n0 * n0)
        te01 = q * (0.0 - n0 * n1)
        te10 = q * (0.0 - n1 * n0)
        te11 = q * (1.0 - n1 * n1)
        inv = 1.0 / kt
        s_new[0] = u[1] - t0 * inv
        s_new[1] = u[2] - t1 * inv
        s_u[0, 1] = 1.0 - te00 * inv
        s_u[0, 2] = 0.0 - te01 * inv
        s_u[1, 1] = 0.0 - te10 * inv
        s_u[1, 2] = 1.0 - te11 * inv
        s_u[0, 0] = -tg0 * inv + t0 * (dkt * inv * inv)
        s_u[1, 0] = -tg1 * inv + t1 * (dkt * inv * inv)
        s_s[0, 0] = te00 * inv
        s_s[0, 1] = te01 * inv
        s_s[1, 0] = te10 * inv
        s_s[1, 1] = te11 * inv
    f[0] = -A * pn
    f[1] = A * t0
    f[2] = A * t1
    f_u[0, 0] = A * kn if closed else 0.0
    f_u[0, 1] = 0.0
    f_u[0, 2] = 0.0
    f_u[1, 0] = A * tg0
    f_u[2, 0] = A * tg1
    f_u[1, 1] = A * te00
    f_u[1, 2] = A * te01
    f_u[2, 1] = A * te10
    f_u[2, 2] = A * te11
    f_s[0, 0] = 0.0
    f_s[0, 1] = 0.0
    f_s[1, 0] = -A * te00
    f_s[1, 1] = -A * te01
    f_s[2, 0] = -A * te10
    f_s[2, 1] = -A * te11


def _rows(q, n_rows_per: int) -> np.ndarray:
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if q.shape[0] % n_rows_per:
        raise ValueError(f"Q has {q.shape[0]} rows, not a multiple of {n_rows_per}")
    return q


class Jenkins:
    """Spring kt (N/m) in series with a Coulomb slider of slip force fs (N).

    State w, the slider's position: f = kt (u - w) while |kt (u - w)| <= fs
    (stick), f = fs sign(kt (u - w)) and w = u - f / kt otherwise (slip).
    ``q`` is an n-vector, or an (m, n) array for m elements; kt and fs are
    scalars or m-vectors.
    """

    width = 1
    n_state = 1

    def __init__(self, q, kt, fs):
        self.Q = _rows(q, 1)
        m = self.Q.shape[0]
        self.kt = np.broadcast_to(np.asarray(kt, dtype=float), (m,)).copy()
        self.fs = np.broadcast_to(np.asarray(fs, dtype=float), (m,)).copy()
        if np.any(self.kt <= 0) or np.any(self.fs < 0):
            raise ValueError("Jenkins: kt must be positive and fs non-negative")

    @property
    def count(self) -> int:
        return self.Q.shape[0]

    def initial_state(self) -> np.ndarray:
        return np.zeros((self.count, 1))

    def stick_state(self, u, state):
        return u - (1.0 - STICK_MARGIN) * (u - state)

    def compiled(self) -> CompiledLaw:
        """The compiled law and (kt, fs) per instance."""
        return CompiledLaw(jenkins_law, np.column_stack([self.kt, self.fs]), LINEAR_LAW)

    def step(self, u, state) -> Step:
        u, w = u[:, 0], state[:, 0]
        trial = self.kt * (u - w)
        stick = np.abs(trial) <= self.fs
        f = np.where(stick, trial, np.sign(trial) * self.fs)
        w_new = np.where(stick, w, u - f / self.kt)
        one = np.ones_like(u)
        kt_st = np.where(stick, self.kt, 0.0)
        return Step(
            f=f[:, None],
            state=w_new[:, None],
            f_u=kt_st[:, None, None],
            f_s=-kt_st[:, None, None],
            s_u=np.where(stick, 0.0, one)[:, None, None],
            s_s=np.where(stick, one, 0.0)[:, None, None],
        )


class UnilateralSpring:
    """Spring k (N/m) that engages past a gap (m): f = k (u - gap) when u > gap,
    else 0.  A negative gap is a preloaded spring.  ``q`` as for :class:`Jenkins`."""

    width = 1
    n_state = 0

    def __init__(self, q, k, gap=0.0):
        self.Q = _rows(q, 1)
        m = self.Q.shape[0]
        self.k = np.broadcast_to(np.asarray(k, dtype=float), (m,)).copy()
        self.gap = np.broadcast_to(np.asarray(gap, dtype=float), (m,)).copy()
        if np.any(self.k <= 0):
            raise ValueError("UnilateralSpring: k must be positive")

    @property
    def count(self) -> int:
        return self.Q.shape[0]

    def initial_state(self) -> np.ndarray:
        return np.zeros((self.count, 0))

    def stick_state(self, u, state):
        return state

    def compiled(self) -> CompiledLaw:
        """The compiled law and (k, gap) per instance."""
        return CompiledLaw(unilateral_law, np.column_stack([self.k, self.gap]), LINEAR_LAW)

    def step(self, u, state) -> Step:
        on = u[:, 0] > self.gap
        m = self.count
        return Step(
            f=np.where(on, self.k * (u[:, 0] - self.gap), 0.0)[:, None],
            state=state,
            f_u=np.where(on, self.k, 0.0)[:, None, None],
            f_s=np.zeros((m, 1, 0)),
            s_u=np.zeros((m, 0, 1)),
            s_s=np.zeros((m, 0, 0)),
        )


class ContactPairs:
    """Node-to-node contact pairs with slipdamp's penalty and Coulomb law.

    Local displacement per pair: (g_N, g_T1, g_T2), the relative displacement of
    the upper twin to the lower in the pair frame (m); the normal gap is
    g = g_N + ``gap`` (an opening gap is positive).  The law is that of
    contact/law.py with a constant mu (mu_S = mu_D): p_N = p(-g) of
    ``normal_law`` (contact/normal.py; by default eps_N max(0, -g)), the stick
    stiffness k_T = min(mu p_N / gamma, eps_T,max), or min(r dp_N/dh, eps_T,max)
    with Mindlin's ratio r = ``law.stick_ratio`` > 0, stick while
    |k_T e| <= mu p_N with e = g_T - w, Coulomb slip otherwise (return
    mapping), opening resets the elastic slip.  The state w (2 per pair) is the
    slip, g_T minus the elastic slip.  Forces (N) conjugate to (g_N, g_T):
    A (-p_N, tau_1, tau_2), A the tributary area (m^2).

    ``Q`` is (3 n_pairs, n), rows (n, t1, t2) of each pair; ``area``,
    ``eps_n``, ``eps_t_max`` and ``gap`` are per pair or scalars.
    """

    width = 3
    n_state = 2

    def __init__(self, Q, area, eps_n, eps_t_max, law: FrictionLaw, gap=0.0,
                 normal_law: NormalLaw = LINEAR_LAW):
        self.Q = _rows(Q, 3)
        m = self.Q.shape[0] // 3
        if law.mu_static != law.mu_dynamic and law.decay > 0:
            raise ValueError(
                "contact pairs in the frequency domain: a velocity-dependent mu "
                "(contact.decay_s_per_m > 0 with mu_static != mu_dynamic) is not supported"
            )
        self.law = law
        self.normal_law = normal_law
        # mu_D + (mu_S - mu_D) exp(-d_C |v|): mu_S at every speed when d_C = 0, and
        # mu_S = mu_D otherwise (the check above)
        self.mu = float(law.mu_static)

        def per_pair(v):
            return np.broadcast_to(np.asarray(v, dtype=float), (m,)).copy()

        self.area, self.eps_n = per_pair(area), per_pair(eps_n)
        self.eps_t_max, self.gap = per_pair(eps_t_max), per_pair(gap)

    @property
    def count(self) -> int:
        return self.Q.shape[0] // 3

    def initial_state(self) -> np.ndarray:
        return np.zeros((self.count, 2))

    def stick_state(self, u, state):
        gt = u[:, 1:3]
        return gt - (1.0 - STICK_MARGIN) * (gt - state)

    def compiled(self) -> CompiledLaw:
        """The compiled law and (A, eps_N, eps_T,max, gap, mu, gamma, stick_ratio) per pair."""
        m = self.count
        p = np.column_stack([self.area, self.eps_n, self.eps_t_max, self.gap,
                             np.full(m, self.mu), np.full(m, self.law.gamma),
                             np.full(m, self.law.stick_ratio)])
        return CompiledLaw(pair_law, p, self.normal_law)

    def step(self, u, state) -> Step:
        m = self.count
        A, eps_n, mu, gamma = self.area, self.eps_n, self.mu, self.law.gamma
        g = u[:, 0] + self.gap
        gt = u[:, 1:3]
        # p_N, k_N = dp_N/dh, c_N = dk_N/dh at the overclosure h = -g (0 where open)
        closed, pn, kn, cn, _ = normal_arrays(np.ascontiguousarray(g), eps_n, self.normal_law)
        limit = mu * pn
        ratio = self.law.stick_ratio
        if ratio > 0.0:  # Mindlin: k_T = r k_N
            kt_free, dkt_free = ratio * kn, -ratio * cn
        else:
            kt_free, dkt_free = limit / gamma, -mu * kn / gamma
        capped = kt_free > self.eps_t_max
        kt = np.where(capped, self.eps_t_max, kt_free)
        dkt = np.where(capped | ~closed, 0.0, dkt_free)  # dk_T / dg_N
        e = gt - state
        r = np.sqrt((e * e).sum(axis=1))
        stick = closed & (kt * r <= limit) & (limit > 0.0)
        slip = closed & ~stick
        eye2 = np.eye(2)
        # stick: tau = k_T e, w unchanged
        tau = np.zeros((m, 2))
        tau_gn = np.zeros((m, 2))
        tau_e = np.zeros((m, 2, 2))
        tau[stick] = (kt[stick, None] * e[stick])
        tau_gn[stick] = dkt[stick, None] * e[stick]
        tau_e[stick] = kt[stick, None, None] * eye2
        # slip: tau = mu p_N e / |e| (zero for a frictionless contact)
        sl = slip & (r > 0.0) & (limit > 0.0)
        nvec = np.zeros((m, 2))
        nvec[sl] = e[sl] / r[sl, None]
        tau[sl] = limit[sl, None] * nvec[sl]
        tau_gn[sl] = -mu * kn[sl, None] * nvec[sl]
        tau_e[sl] = (limit[sl] / r[sl])[:, None, None] * (
            eye2 - nvec[sl, :, None] * nvec[sl, None, :]
        )
        # new slip state: w = g_T - g_e, g_e = e (stick), tau / k_T (slip), 0 (open)
        w_new = gt.copy()
        w_u = np.zeros((m, 2, 3))
        w_s = np.zeros((m, 2, 2))
        w_u[:, :, 1:3] = eye2
        w_new[stick] = state[stick]
        w_u[stick] = 0.0
        w_s[stick] = eye2
        if np.any(sl):
            inv = 1.0 / kt[sl]
            w_new[sl] = gt[sl] - tau[sl] * inv[:, None]
            w_u[sl, :, 1:3] = eye2 - tau_e[sl] * inv[:, None, None]
            w_u[sl, :, 0] = -tau_gn[sl] * inv[:, None] + tau[sl] * (dkt[sl] * inv * inv)[:, None]
            w_s[sl] = tau_e[sl] * inv[:, None, None]
        f = np.empty((m, 3))
        f[:, 0] = -A * pn
        f[:, 1:3] = A[:, None] * tau
        f_u = np.zeros((m, 3, 3))
        f_u[:, 0, 0] = np.where(closed, A * kn, 0.0)
        f_u[:, 1:3, 0] = A[:, None] * tau_gn
        f_u[:, 1:3, 1:3] = A[:, None, None] * tau_e
        f_s = np.zeros((m, 3, 2))
        f_s[:, 1:3, :] = -A[:, None, None] * tau_e
        return Step(f=f, state=w_new, f_u=f_u, f_s=f_s, s_u=w_u, s_s=w_s)
