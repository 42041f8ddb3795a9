"""A mechanical system for the frequency-domain solvers: linear part and elements.

    M x'' + C x' + K x + sum_e Q_e^T f_e(Q_e x, history) = f_static + f(t)

M, K and the optional viscous C are n x n (dense or scipy.sparse, SI units);
``static_force`` is a constant load (N) such as the clamping pressure or
gravity.  Its linear modes with the elements in their unloaded, stuck state
(:meth:`System.stuck_modes`) index the nonlinear modes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from .elements import Element
from .newton import solve


def _dense(a) -> np.ndarray:
    return np.asarray(a.toarray() if sp.issparse(a) else a, dtype=float)


@dataclass
class LinearModes:
    """Mass-normalised linear modes in ascending frequency."""

    omega: np.ndarray  #: (n_modes,) rad/s
    shapes: np.ndarray  #: (n, n_modes), phi^T M phi = I


@dataclass
class System:
    """Linear matrices, static load and nonlinear elements (see the module docstring)."""

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray | None = None
    static_force: np.ndarray | None = None
    elements: list[Element] = field(default_factory=list)
    #: optional names of the coordinates (for messages and outputs)
    labels: list[str] | None = None

    def __post_init__(self):
        self.M = _dense(self.M)
        self.K = _dense(self.K)
        n = self.K.shape[0]
        if self.M.shape != (n, n) or self.K.shape != (n, n):
            raise ValueError(f"System: M {self.M.shape} and K {self.K.shape} must be n x n")
        if self.C is not None:
            self.C = _dense(self.C)
            if self.C.shape != (n, n):
                raise ValueError(f"System: C {self.C.shape} must be {n} x {n}")
        self.static_force = (
            np.zeros(n) if self.static_force is None else np.asarray(self.static_force, float)
        )

    @property
    def n(self) -> int:
        return self.K.shape[0]

    def add(self, element: Element) -> System:
        """Add a nonlinear element (its Q must have n columns); returns the system."""
        if element.Q.shape[1] != self.n:
            raise ValueError(
                f"element Q has {element.Q.shape[1]} columns, the system {self.n} dofs"
            )
        self.elements.append(element)
        return self

    def internal_force(self, x: np.ndarray, states: list[np.ndarray]):
        """sum Q^T f, its Jacobian sum Q^T f_u Q and the elements' steps at ``x``."""
        n = self.n
        f = np.zeros(n)
        J = np.zeros((n, n))
        steps = []
        for e, s in zip(self.elements, states, strict=True):
            u = (e.Q @ x).reshape(e.count, e.width)
            st = e.step(u, s)
            steps.append(st)
            f += e.Q.T @ st.f.ravel()
            J += e.Q.T @ (_block_diag(st.f_u) @ e.Q)
        return f, J, steps

    def static_equilibrium(self, tol: float = 1e-10, max_iter: int = 50):
        """x_0 with K x_0 + f_nl(x_0) = f_static from the unloaded histories.

        Returns (x_0, the element states there, the tangent stiffness there with
        every element stuck: its history moved just inside the slip limit,
        :meth:`Element.stick_state`).  Newton's method with a line search (a
        plain one cycles between stick and slip sets when the static tangential
        displacements come close to the elastic slip); raises RuntimeError if
        it does not converge.
        """
        states = [e.initial_state() for e in self.elements]
        x = np.zeros(self.n)
        f_nl0 = self.internal_force(x, states)[0]
        if np.any(self.static_force) or np.any(f_nl0):  # loads, or preloaded elements

            def residual(z, jacobian):
                f, J, _ = self.internal_force(z, states)
                return self.K @ z + f - self.static_force, self.K + J

            scale = max(np.abs(self.static_force).max(), np.abs(f_nl0).max())
            sol = solve(residual, x, scale, tol=tol, max_iter=max_iter)
            if not sol.converged:
                raise RuntimeError(
                    f"static equilibrium: Newton did not converge (relative residual "
                    f"{sol.residual:.3g})"
                )
            x = sol.z
        _, _, steps = self.internal_force(x, states)
        new = [st.state for st in steps]
        stuck = [
            e.stick_state((e.Q @ x).reshape(e.count, e.width), s)
            for e, s in zip(self.elements, new, strict=True)
        ]
        _, J, _ = self.internal_force(x, stuck)
        return x, new, self.K + J

    def stuck_modes(self, n_modes: int | None = None) -> LinearModes:
        """Modes of the system linearised at its static equilibrium, elements stuck
        (the symmetric part of the tangent), ascending."""
        _, _, KT = self.static_equilibrium()
        KT = 0.5 * (KT + KT.T)
        w2, phi = sla.eigh(KT, self.M)
        order = np.argsort(w2)[: n_modes or self.n]
        w2, phi = w2[order], phi[:, order]
        return LinearModes(omega=np.sqrt(np.maximum(w2, 0.0)), shapes=phi)


def _block_diag(blocks: np.ndarray) -> np.ndarray:
    """(m, k, k) blocks -> (m k, m k) block-diagonal array."""
    m, k, _ = blocks.shape
    out = np.zeros((m * k, m * k))
    for i in range(k):
        for j in range(k):
            out[i::k, j::k][np.arange(m), np.arange(m)] = blocks[:, i, j]
    return out
