"""The debonded FE model reduced to a :class:`~slipdamp.nonlinear.system.System`.

The beam is linear everywhere but at its contact pairs, so it is reduced onto
the open-interface modes and the residual flexibility of the forces that act
on it (the basis of the reduced transient solver, solver/reduced/problem.py)::

    u = Phi q + Psi eta,    Psi = R_full P,    R_full = K^-1 - Phi Omega^-2 Phi^T

with Phi (n_dofs, n_m) the mass-normalised modes of the open interface below
the cut-off, Omega^2 their eigenvalues and P the force basis (the pair forces,
upper twin + and lower -, three per pair rotated into the pair frame
(n, t1, t2); the unit load along the load direction; the static load f_0 when
it is not already a combination of the others).  Phi and Psi are M- and
K-orthogonal (Phi^T M R_full = Phi^T K R_full = 0), so in (q, eta)

    M_eta = blockdiag(I, Psi^T M Psi),    K_eta = blockdiag(Omega^2, R_PP),
    R_PP = P^T R_full P .

The coordinates of the system are the hybrid x = [q; y] with
y = P^T u = Phi_P^T q + R_PP eta the outputs of P: per pair its relative
displacement (g_N, g_T1, g_T2) in its frame (m), then the load-point
displacement along the load direction (m), then f_0 . u (J) when f_0 has a
column.  Solving for eta,

    [q; eta] = S [q; y],    S = [[I, 0], [-R_PP^-1 Phi_P^T, R_PP^-1]],

    M_r = S^T M_eta S,    K_r = S^T K_eta S    (dense, symmetrised),

    u = T x,    T = [Phi, Psi] S,    and P^T T = [0, I] (y is exact).

The reduction is exact for the kept open modes: they are eigenpairs of
(K_r, M_r), and every other eigenvalue of the pencil lies above the cut-off
(Psi is M-orthogonal to the kept modes, so its Rayleigh quotients exceed the
first mode left out).  Statically it is exact for every load in the span of
P.  The material damping is the transient solvers' (solver/damping.py):
C_r = T^T C T with C = sum_l (a_l M_l + b_l K_l), the layer coefficients
a_l = solver.rayleigh_alpha_per_s + material.rayleigh_alpha_per_s[l] (b_l
likewise), which is a M_r + b K_r when every layer has the same a and b; plus
the modal damping ratios (solver.modal_damping_ratio) on the kept modes,
2 zeta_i omega_i on q_i (the q block of the hybrid coordinates is the modal
one: S maps q to itself), as the reduced solver damps its modes.  C is None
when there is no damping.  The static force is
f_r = T^T f_0 (clamping pressure, gravity).  The pairs become one
:class:`~slipdamp.nonlinear.elements.ContactPairs` element whose Q picks the
(g_N, g_T1, g_T2) rows of y, with the areas, penalties and friction law of
contact/parameters.py.

Static equilibrium.  Under a clamping pressure the pairs' static tangential
displacements come close to the elastic slip gamma_crit (0.8 gamma_crit on
the 100-mm test beam at 0.01 MPa and the default 10 nm), and the stick
stiffness mu p_N / gamma_crit moves with the penetration, so a plain Newton
iteration from the unloaded state overshoots into slip and cycles between
stick and slip sets.  :meth:`System.static_equilibrium` solves it
with the line-searched Newton of newton.py (it reaches the reduced transient
solver's initial state), and linearises it with the stick tangent at every
closed pair: a pair that slipped to its static state sits at the slip limit
|e| = gamma_crit, and the vibration about that state reverses the slip, so
it sticks (the small-amplitude limit the periodic march of aft.py reaches).

Cut-off.  :data:`DEFAULT_CUTOFF_HZ` = 5 kHz, the top of the default analysis
band (excitation.f_end_hz).  The modes a nonlinear mode of interest (B1 to T1,
below 1 kHz on the 300-mm beam) couples to through the interface are kept;
what is left out enters through the residual flexibility and its mass, which
make the reduction exact statically, so the stuck modes converge fast with
the cut-off.  On transverse-20 under a clamping pressure of 0.01 MPa the stuck
B1, B2, T1, B3 of the reduced system agree with those of the full FE model with
the linearised pair springs to 1e-5 at 5 kHz (and to 2e-4 at 2 kHz); the kept
modes (15 at 5 kHz) add little to the 3 n_pairs + 1 interface coordinates.
The stuck modes differ from slipdamp's bonded limit (modes/eigen.py) by the
finite penalties: B1 lies 0.03 % below it on transverse-20 and 0.6 % on the
100-mm test beam of tests/helpers.py (both at 0.01 MPa).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from ..config.schema import Config
from ..contact.normal import opening_overclosure
from ..contact.parameters import ContactParameters, contact_parameters
from ..model import Model, build_model
from ..modes.eigen import LABELLED_MODES, solve_modes
from ..modes.labels import label_modes
from ..solver.common import static_loads
from ..solver.damping import damping_matrix, layer_rayleigh, modal_ratios, model_layers
from ..solver.reduced.problem import force_basis, open_modes, pair_frames
from .elements import ContactPairs
from .system import System

#: default cut-off of the open-interface modes kept (Hz); module docstring
DEFAULT_CUTOFF_HZ = 5000.0
#: f_0 gets a coordinate of its own only when its part outside the span of the
#: pair and load columns exceeds this fraction of it (a clamping pressure alone is
#: a combination of the pair forces: its coordinate would make R_PP singular)
STATIC_INDEPENDENCE = 1e-8


@dataclass(frozen=True)
class FESystem:
    """A debonded FE model reduced to a System (module docstring; SI units)."""

    system: System  #: M_r, K_r, C, f_r and the ContactPairs element
    T: np.ndarray  #: (n_dofs, n) u = T x: the FE displacements of the coordinates
    n_modes: int  #: open modes kept, the first n_modes coordinates
    n_pairs: int  #: pairs, coordinates n_modes + 3 p + (0, 1, 2) = (g_N, g_T1, g_T2)
    load_index: int  #: coordinate of the load-point displacement along the load direction
    static_index: int | None  #: coordinate f_0 . u (J), if f_0 has a column of its own
    labels: list[str]  #: names of the coordinates
    cutoff_hz: float  #: the mode cut-off
    open_frequencies_hz: np.ndarray  #: the kept open-interface modes
    open_labels: list[str]  #: their labels (modes/labels.py)
    bonded_limit_hz: dict[str, float]  #: slipdamp's stuck (bonded) limit, label -> Hz
    contact: ContactParameters  #: penalties and friction law of the pairs

    @property
    def n(self) -> int:
        return self.system.n

    @property
    def open_limit_hz(self) -> dict[str, float]:
        """The open-interface limit, label -> Hz (the kept modes)."""
        return dict(zip(self.open_labels, self.open_frequencies_hz.tolist(), strict=True))

    def pair_coordinates(self) -> np.ndarray:
        """(n_pairs, 3) indices of (g_N, g_T1, g_T2) of each pair."""
        return self.n_modes + np.arange(3 * self.n_pairs).reshape(-1, 3)

    def displacement(self, x: np.ndarray) -> np.ndarray:
        """FE displacements u = T x (n_dofs,) or (n_dofs, k) of coordinates x."""
        return self.T @ x


@dataclass(frozen=True)
class _Basis:
    """The open modes, the force basis in the pair frames and its residual flexibility."""

    w2: np.ndarray  #: (n_m,) Omega^2 (rad^2/s^2)
    phi: np.ndarray  #: (n_dofs, n_m) mass-normalised open modes
    P: sp.csc_matrix  #: (n_dofs, n_f) force basis, pair columns in the pair frames
    psi: np.ndarray  #: (n_dofs, n_f) Psi = R_full P
    phi_p: np.ndarray  #: (n_f, n_m) Phi_P^T = P^T Phi
    r_pp: np.ndarray  #: (n_f, n_f) R_PP = P^T R_full P, symmetrised


def _force_columns(model: Model, cp: ContactParameters, f0: np.ndarray) -> sp.csc_matrix:
    """P in the pair frames: 3 columns per pair, the load, and f_0 if independent."""
    P = force_basis(model, f0)
    n3 = 3 * model.pairs.n_pairs
    rot = pair_frames(model, cp.interface(model))[: n3 + 2, : n3 + 2]
    P = (P @ rot.T).tocsc()
    if not np.any(f0):
        return P[:, : n3 + 1]
    A = P[:, : n3 + 1]
    c = np.linalg.solve((A.T @ A).toarray(), A.T @ f0)
    if np.linalg.norm(f0 - A @ c) <= STATIC_INDEPENDENCE * np.linalg.norm(f0):
        return A
    return P


def _basis(model: Model, cp: ContactParameters, f0: np.ndarray, cutoff_hz: float) -> _Basis:
    w2, phi = open_modes(model, cutoff_hz)
    P = _force_columns(model, cp, f0)
    free = model.free_dofs
    lu = splu(model.K[free][:, free].tocsc())
    phi_p = np.asarray(P.T @ phi)
    psi = np.zeros((model.n_dofs, P.shape[1]))
    psi[free] = lu.solve(P[free].toarray())
    psi -= (phi / w2) @ phi_p.T
    r_pp = np.asarray(P.T @ psi)
    return _Basis(w2, phi, P, psi, phi_p, 0.5 * (r_pp + r_pp.T))


def _sym(a: np.ndarray) -> np.ndarray:
    return 0.5 * (a + a.T)


def _hybrid(b: _Basis, mass: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M_r, K_r (symmetrised) and T = [Phi, Psi] S of the hybrid coordinates [q; y]."""
    n_m = b.w2.size
    R_inv = _sym(np.linalg.inv(b.r_pp))
    S2 = np.hstack([-R_inv @ b.phi_p, R_inv])  # eta = S2 [q; y], the lower rows of S
    m_eta = _sym(b.psi.T @ (mass[:, None] * b.psi))
    M = S2.T @ m_eta @ S2
    M[:n_m, :n_m] += np.eye(n_m)
    K = S2.T @ b.r_pp @ S2
    K[:n_m, :n_m] += np.diag(b.w2)
    T = b.psi @ S2
    T[:, :n_m] += b.phi
    return _sym(M), _sym(K), T


def _damping(cfg: Config, model: Model, b: _Basis, M: np.ndarray, K: np.ndarray,
             T: np.ndarray, cutoff_hz: float) -> np.ndarray | None:
    """C_r of the hybrid coordinates (module docstring), None without damping.

    Raises InputError (a ValueError) naming ``solver.modal_damping_ratio`` when its list
    is longer than the modes kept below ``cutoff_hz``.
    """
    lr = layer_rayleigh(cfg, model_layers(model))
    C = None
    if lr.any and lr.uniform_alpha and lr.uniform_beta:
        C = lr.alpha[0] * M + lr.beta[0] * K
    elif lr.any:
        C = _sym(T.T @ np.asarray(damping_matrix(model, lr) @ T))
    zeta = modal_ratios(cfg, b.w2.size, f"the cut-off {cutoff_hz:g} Hz (--cutoff-hz)")
    if np.any(zeta):
        C = np.zeros_like(M) if C is None else C
        n_m = b.w2.size
        C[np.arange(n_m), np.arange(n_m)] += 2.0 * zeta * np.sqrt(b.w2)
    return C


def _contact_element(model: Model, cp: ContactParameters, n_m: int, n: int) -> ContactPairs:
    """The pairs as one element on the coordinates (g_N, g_T1, g_T2) that follow the modes."""
    iface = cp.interface(model)
    n3 = 3 * model.pairs.n_pairs
    Q = np.zeros((n3, n))
    Q[np.arange(n3), n_m + np.arange(n3)] = 1.0
    return ContactPairs(
        Q, area=iface.area, eps_n=iface.eps_n, eps_t_max=iface.eps_t_max,
        law=cp.law(), gap=iface.gap, normal_law=iface.normal_law,
    )


def _coordinate_labels(n_modes: int, n_pairs: int, has_static: bool) -> list[str]:
    labels = [f"q{i + 1}" for i in range(n_modes)]
    for p in range(n_pairs):
        labels += [f"pair{p}.g_n", f"pair{p}.g_t1", f"pair{p}.g_t2"]
    labels.append("u_load")
    if has_static:
        labels.append("f0.u")
    return labels


def fe_system(
    cfg: Config,
    model: Model | None = None,
    cutoff_hz: float = DEFAULT_CUTOFF_HZ,
    references: bool = True,
) -> FESystem:
    """Reduce the debonded model of ``cfg`` to a System (module docstring).

    Parameters
    ----------
    cfg : Config
        The configuration (contact parameters, static loads, material damping).
    model : Model, optional
        Its model, when already built.
    cutoff_hz : float
        Open-interface modes up to this frequency are kept (Hz).
    references : bool
        Also solve slipdamp's bonded (stuck) limit for :attr:`FESystem.bonded_limit_hz`
        (one more eigen-solution of the full model); otherwise that dict is empty.

    Returns
    -------
    FESystem
        The System on x = [q; y] (n = n_modes + 3 n_pairs + 1, + 1 with an f_0
        coordinate), the map u = T x, the coordinates' indices and labels, and
        the open and bonded limits by label.

    Raises
    ------
    ValueError
        The model has no contact pairs (a pristine beam has no friction), or the
        cut-off keeps no mode, or fewer modes than ``solver.modal_damping_ratio``
        lists (an InputError naming that key).
    """
    model = build_model(cfg) if model is None else model
    n_pairs = model.pairs.n_pairs
    if not n_pairs:
        raise ValueError(
            "the model has no contact pairs (a pristine beam): nothing to reduce to "
            "a nonlinear system; give a [[debond]]"
        )
    if not cutoff_hz > 0:
        raise ValueError(f"cutoff_hz must be positive, got {cutoff_hz}")
    cp = contact_parameters(cfg, model)
    f0 = static_loads(cfg, model, cp)
    b = _basis(model, cp, f0, cutoff_hz)
    n_m, n_f = b.w2.size, b.P.shape[1]
    if n_m == 0:
        raise ValueError(f"no open-interface mode below the cut-off {cutoff_hz:g} Hz")
    M, K, T = _hybrid(b, model.mass)
    C = _damping(cfg, model, b, M, K, T, cutoff_hz)
    pairs = _contact_element(model, cp, n_m, K.shape[0])
    has_static = n_f == 3 * n_pairs + 2
    labels = _coordinate_labels(n_m, n_pairs, has_static)
    system = System(M=M, K=K, C=C, static_force=T.T @ f0, elements=[pairs], labels=labels)
    open_labels, _ = label_modes(model, b.phi)
    bonded = solve_modes(model, LABELLED_MODES, "stuck").by_label() if references else {}
    return FESystem(
        system=system,
        T=T,
        n_modes=n_m,
        n_pairs=n_pairs,
        load_index=n_m + 3 * n_pairs,
        static_index=K.shape[0] - 1 if has_static else None,
        labels=labels,
        cutoff_hz=float(cutoff_hz),
        open_frequencies_hz=np.sqrt(b.w2) / (2 * np.pi),
        open_labels=open_labels,
        bonded_limit_hz=bonded,
        contact=cp,
    )


def stuck_mode_labels(fe: FESystem, model: Model) -> list[str]:
    """Labels (B1, T1, ...) of the System's stuck modes below the cut-off, ascending.

    Entry i names :meth:`System.stuck_modes` mode i: its shape expanded to the FE
    dofs (u = T phi) and labelled by modes/labels.py.
    """
    modes = fe.system.stuck_modes()
    k = int(np.sum(modes.omega <= 2 * np.pi * fe.cutoff_hz))
    labels, _ = label_modes(model, fe.T @ modes.shapes[:, :k])
    return labels


def mode_index(fe: FESystem, model: Model, label: str) -> int:
    """Index among the System's stuck modes of the mode labelled ``label`` (e.g. "B1").

    Raises ValueError naming the labels there are.
    """
    labels = stuck_mode_labels(fe, model)
    if label not in labels:
        raise ValueError(
            f"no stuck mode labelled {label!r} below the cut-off {fe.cutoff_hz:g} Hz; "
            f"there are {', '.join(labels)}"
        )
    return labels.index(label)


#: automatic amplitudes (:func:`default_amplitudes`) run from the modal amplitude at
#: which the largest tangential displacement of a pair is SLIP_LOW x gamma_crit (well
#: inside the elastic slip: the stuck limit) to SLIP_HIGH x gamma_crit (gross slip)
SLIP_LOW = 0.01
SLIP_HIGH = 100.0
#: automatic amplitude levels
DEFAULT_LEVELS = 30
#: the automatic range spans at least this ratio, even when pairs open early
MIN_SPAN = 100.0


@dataclass(frozen=True)
class AmplitudeRange:
    """Modal amplitudes (kg^0.5 m) that bound a mode's micro-slip (:func:`amplitude_range`)."""

    low: float  #: the largest pair tangential displacement is SLIP_LOW x gamma_crit
    slip: float  #: ... SLIP_HIGH x gamma_crit
    opening: float  #: the first closed pair's normal amplitude reaches its static penetration

    @property
    def high(self) -> float:
        """min(slip, opening), at least MIN_SPAN x low."""
        return max(min(self.slip, self.opening), MIN_SPAN * self.low)


def amplitude_range(fe: FESystem, mode: int) -> AmplitudeRange:
    """Where stuck mode ``mode`` of ``fe`` sticks, slips and opens, from its linear shape.

    With x = x_0 + a phi (phi mass-normalised), pair p moves tangentially by
    a |phi_T,p| and normally by a |phi_N,p|; it opens once a |phi_N,p| exceeds
    its static overclosure beyond the opening, h_p - h_open with
    h_p = -(g_N,p(x_0) + g_0,p) (g_0 its initial gap; h_open = 0, or -c0 of the
    exponential law; an estimate: the shape changes as the pairs slip).  A pair
    open at x_0 (held open by its gap) takes no part.  Raises ValueError if the
    mode does not move the pairs tangentially.
    """
    system = fe.system
    phi = system.stuck_modes().shapes[:, mode]
    x0, _, _ = system.static_equilibrium()
    pc = fe.pair_coordinates()
    t_max = float(np.hypot(phi[pc[:, 1]], phi[pc[:, 2]]).max())
    if not t_max > 0:
        raise ValueError(f"stuck mode {mode} does not move the contact pairs tangentially")
    gamma = fe.contact.gamma_crit
    pairs = system.elements[0]
    depth = -(x0[pc[:, 0]] + pairs.gap) - opening_overclosure(pairs.normal_law)
    gn = np.abs(phi[pc[:, 0]])
    closed = (depth > 0) & (gn > 0)
    opening = float(np.min(depth[closed] / gn[closed])) if np.any(closed) else np.inf
    return AmplitudeRange(SLIP_LOW * gamma / t_max, SLIP_HIGH * gamma / t_max, opening)


def default_amplitudes(fe: FESystem, mode: int, levels: int = DEFAULT_LEVELS) -> np.ndarray:
    """``levels`` log-spaced modal amplitudes (kg^0.5 m) over :func:`amplitude_range`."""
    r = amplitude_range(fe, mode)
    return np.geomspace(r.low, r.high, levels)
