"""Reduced-order transient solver: modal truncation with residual flexibility.

The beam is linear everywhere but at the contact pairs.  Its response to the
forces f = P phi that act on it -- the pair forces lambda (3 per pair, on the
upper twin, opposite on the lower), the load F(t) along its direction and the
constant loads f_0 -- is written (docs/reduced.md)::

    u(t) = Phi q(t) + R_full f(t),     R_full = K^-1 - Phi Omega^-2 Phi^T

with Phi the mass-normalised modes of the open interface (debonded twins
free) below the cut-off ``mode_cutoff_hz`` and R_full the residual (static)
flexibility of the modes left out.  Each kept mode obeys

    q_i'' + c_i q_i' + omega_i^2 q_i = phi_i^T f,    c_i = alpha + beta omega_i^2

integrated by Newmark's average acceleration (trapezoidal rule: unconditionally
stable, no numerical damping, and its discrete energy balance is exact).  Only
the quantities the contact law and the record need are kept: the outputs
y = O u = [g (3 per pair); u_load; f_0 . u; u_out] with O = [P^T; e_out^T],
so the whole linear structure is

    y_n+1 = Phi_Y q_hat + D_Y phi_n+1,    D_Y = Phi_Y H Phi_P^T + O R_full P

(H = diag(h_i), h_i the Newmark compliance of mode i, q_hat the part of q_n+1
known from step n).  The relative displacements of the pairs then satisfy
g = g_hat + W lambda(g), W the dense interface block of D_Y, which
solver/interface_solve.py solves by Newton each step of the time loop
(solver/reduced_kernel.py); the rest is matrix-vector products with a few
hundred rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.signal as sig
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh, splu
from threadpoolctl import threadpool_limits

from ..config.schema import Config
from ..contact.law import tangent_basis
from ..contact.parameters import ContactParameters, contact_parameters
from ..errors import RunError
from ..excitation import Excitation, excitation_from_config
from ..model import Model
from . import reduced_kernel as rk
from .explicit import FILTER_ORDER, Records, kernel_force0, static_loads
from .stability import courant_increment

#: default mode cut-off as a fraction of the record's sample rate: 0.75 fs = 3 f_end
#: at the default fs = 4 f_end (the convergence study of docs/reduced.md)
CUTOFF_PER_SAMPLE_RATE = 0.75

#: the length solver.newton_tolerance multiplies: the elastic slip gamma_crit
#: (the tangential rows' scale: a stick force mu p_N g_T / gamma_crit is then
#: exact to that fraction of mu p_N), but at most this (m). The normal rows'
#: scale is the penalty's penetration, which a larger elastic slip does not
#: enlarge; the tolerance study (docs/reduced.md) was made at gamma_crit =
#: 10 nm, and the paper's 25 um (tolerance 7.5e-8 m) failed the energy
#: balance at 16 steps per sample.
NEWTON_LENGTH_MAX_M = 1.0e-8


@dataclass(frozen=True)
class ReducedProblem:
    """Plain arrays and scalars of one reduced-order run (SI units)."""

    n_dofs: int
    frequencies_hz: np.ndarray  # kept modes
    omega2: np.ndarray
    cdamp: np.ndarray
    h: np.ndarray  # Newmark compliance of each mode
    s: np.ndarray  # 1 / (1 + c dt / 2 + omega^2 dt^2 / 4)
    phi_y: np.ndarray  # (n_y, n_modes) modes at the outputs
    d_y: np.ndarray  # (n_y, n_f) dynamic flexibility of one step
    r_y: np.ndarray  # (n_y, n_f) residual flexibility
    u_modes: np.ndarray  # (n_dofs, n_modes) modes on every dof, for field snapshots
    u_static: np.ndarray  # (n_dofs, n_f) residual flexibility on every dof (pair frames)
    exc: Excitation
    lower: np.ndarray
    upper: np.ndarray
    area: np.ndarray
    normal: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    contact: ContactParameters
    dt: float
    dt_courant: float
    steps_per_sample: int
    sample_rate: float
    n_samples: int
    antialias_hz: float
    sos: np.ndarray
    cutoff_hz: float
    newton_tol: float
    newton_max_iter: int
    has_static: bool

    @property
    def n_pairs(self) -> int:
        return int(self.area.size)

    @property
    def n_modes(self) -> int:
        return int(self.omega2.size)

    @property
    def n_channels(self) -> int:
        return 3 + 5 * self.n_pairs

    @property
    def n_steps(self) -> int:
        return self.n_samples * self.steps_per_sample

    # the explicit solver's stability figures do not apply (unconditionally stable)
    dt_stable = None
    omega_max = None


@dataclass
class ReducedState:
    """Everything that evolves: modal state, pair history, accumulators."""

    step: int
    sample: int
    q: np.ndarray
    qd: np.ndarray
    phi: np.ndarray  # generalised forces [lambda (3 per pair, pair frame); F; 1]
    y: np.ndarray  # outputs [g (3 per pair, pair frame); u_load; f_0 . u; u_out]
    g_e: np.ndarray
    speed: np.ndarray  # |v_T| of the last increment (m/s)
    c_prev: np.ndarray  # g_N, g_T1, g_T2, A p_N, A tau_1, A tau_2, A tau . g_e / 2
    pstate: np.ndarray
    dphi: np.ndarray  # change of the pair forces between the last two midpoints
    fde_pair: np.ndarray
    zi: np.ndarray
    acc: np.ndarray
    stats: np.ndarray  # Newton: iterations, factorizations, unconverged steps, max residual


#: the state type of this solver (checkpoints)
STATE = ReducedState


def force_basis(model: Model, f_static: np.ndarray) -> sp.csc_matrix:
    """P (n_dofs, 3 n_pairs + 2): pair forces (upper +, lower -), the load direction, f_0."""
    n, lo, up = model.n_dofs, model.pairs.lower, model.pairs.upper
    k = np.arange(3 * lo.size)
    rows = np.concatenate([3 * np.repeat(up, 3) + k % 3, 3 * np.repeat(lo, 3) + k % 3])
    cols = np.concatenate([k, k])
    vals = np.concatenate([np.ones(k.size), -np.ones(k.size)])
    load = 3 * model.load_node + np.arange(3)
    nz = np.flatnonzero(f_static)
    rows = np.concatenate([rows, load, nz])
    cols = np.concatenate([cols, np.full(3, k.size), np.full(nz.size, k.size + 1)])
    vals = np.concatenate([vals, model.load_direction, f_static[nz]])
    return sp.csc_matrix((vals, (rows, cols)), shape=(n, k.size + 2))


def open_modes(model: Model, cutoff_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """(omega^2, Phi) of the open-interface model below ``cutoff_hz``, mass-normalised."""
    free = model.free_dofs
    K = model.K[free][:, free].tocsc()
    M = sp.diags(model.mass[free]).tocsc()
    k = min(40, K.shape[0] - 2)
    w_cut = (2 * np.pi * cutoff_hz) ** 2
    while True:
        # a fixed start vector: ARPACK's random one would make runs differ in the last bits
        v0 = np.ones(K.shape[0])
        w2, q = eigsh(K, k=k, M=M, sigma=-((2 * np.pi) ** 2), which="LM", v0=v0)
        order = np.argsort(w2)
        w2, q = w2[order], q[:, order]
        if w2[-1] > w_cut or k >= K.shape[0] - 2:
            break
        k = min(2 * k, K.shape[0] - 2)
    keep = w2 <= w_cut
    phi = np.zeros((model.n_dofs, int(keep.sum())))
    q = q[:, keep]
    q /= np.sqrt(np.einsum("ij,i,ij->j", q, model.mass[free], q))
    phi[free] = q
    return w2[keep], phi


def prepare(cfg: Config, model: Model) -> ReducedProblem:
    """Modes, residual flexibility and one-step flexibility of ``model`` for ``cfg``."""
    cp = contact_parameters(cfg, model)
    s = cfg.solver
    fs = cfg.sample_rate_hz
    cutoff = s.mode_cutoff_hz or CUTOFF_PER_SAMPLE_RATE * fs
    sps = s.reduced_steps_per_sample
    dt = 1.0 / (fs * sps)
    n_samples = int(round(cfg.excitation.duration_s * fs)) + 1
    fc = cfg.output.antialias_hz if cfg.output.antialias_hz else 0.35 * fs
    if fc >= 0.5 / dt:
        raise RunError(
            f"output.antialias_hz {fc:g} is above the Nyquist frequency of the reduced "
            f"solver's step ({0.5 / dt:g} Hz); raise solver.reduced_steps_per_sample"
        )
    sos = sig.butter(FILTER_ORDER, fc, btype="low", fs=1.0 / dt, output="sos")

    f_static = static_loads(cfg, model, cp)
    w2, phi = open_modes(model, cutoff)
    P = force_basis(model, f_static)
    # residual flexibility O (K^-1 - Phi Omega^-2 Phi^T) P on the free dofs
    free = model.free_dofs
    lu = splu(model.K[free][:, free].tocsc())
    Pf = P[free].toarray()
    X = np.zeros((model.n_dofs, P.shape[1]))
    X[free] = lu.solve(Pf)
    phi_p = P.T @ phi  # (n_f, n_modes)
    phi_y = np.vstack([phi_p, phi[model.output_dof][None, :]])
    Y = np.vstack([P.T @ X, X[model.output_dof][None, :]])
    r_y = Y - (phi_y / w2) @ phi_p.T
    # pair rows and columns in the pair frames (n, t1, t2): the law's own coordinates
    t1, t2 = tangent_basis(model.pairs.normal)
    n3 = 3 * model.pairs.n_pairs
    rot = sp.block_diag(
        [np.vstack([a, b, c]) for a, b, c in zip(model.pairs.normal, t1, t2, strict=True)]
        + [sp.identity(3)],
        format="csr",
    ) if n3 else sp.identity(3, format="csr")
    rot_f = rot[: n3 + 2, : n3 + 2]
    u_static = np.ascontiguousarray((rot_f @ (X - (phi / w2) @ phi_p.T).T).T)
    phi_y = rot @ phi_y
    phi_p = rot_f @ phi_p
    r_y = np.asarray(rot @ (rot_f @ r_y.T).T)
    cdamp = s.rayleigh_alpha_per_s + s.rayleigh_beta_s * w2

    def step_matrices(dt):
        sv = 1.0 / (1.0 + 0.5 * cdamp * dt + 0.25 * w2 * dt * dt)
        h = 0.25 * dt * dt * sv
        return h, sv, np.ascontiguousarray((phi_y * h) @ phi_p.T + r_y)

    h, sv, d_y = step_matrices(dt)
    return ReducedProblem(
        n_dofs=model.n_dofs,
        frequencies_hz=np.sqrt(w2) / (2 * np.pi),
        omega2=w2,
        cdamp=cdamp,
        h=h,
        s=sv,
        phi_y=np.ascontiguousarray(phi_y),
        d_y=d_y,
        r_y=np.ascontiguousarray(r_y),
        u_modes=phi,
        u_static=u_static,
        exc=excitation_from_config(cfg),
        lower=model.pairs.lower.astype(np.int64),
        upper=model.pairs.upper.astype(np.int64),
        area=model.pairs.area.copy(),
        normal=model.pairs.normal.copy(),
        t1=t1,
        t2=t2,
        contact=cp,
        dt=dt,
        dt_courant=courant_increment(model),
        steps_per_sample=sps,
        sample_rate=fs,
        n_samples=n_samples,
        antialias_hz=fc,
        sos=np.ascontiguousarray(sos),
        cutoff_hz=float(cutoff),
        newton_tol=s.newton_tolerance * min(cp.gamma_crit, NEWTON_LENGTH_MAX_M),
        newton_max_iter=s.newton_max_iterations,
        has_static=bool(np.any(f_static)),
    )


def initial_state(model: Model, p: ReducedProblem) -> ReducedState:
    """At rest in static equilibrium under f_0 (the interface law solved statically)."""
    n, n_f = p.n_pairs, 3 * p.n_pairs + 2
    phi = np.zeros(n_f)
    phi[3 * n] = kernel_force0(p)
    phi[3 * n + 1] = 1.0 if p.has_static else 0.0
    state = ReducedState(
        step=0,
        sample=0,
        q=np.zeros(p.n_modes),
        qd=np.zeros(p.n_modes),
        phi=phi,
        y=np.zeros(n_f + 1),
        g_e=np.zeros((n, 2)),
        speed=np.zeros(n),
        c_prev=np.zeros((n, 7)),
        pstate=np.zeros(n, dtype=np.int8),
        dphi=np.zeros(3 * n),
        fde_pair=np.zeros(n),
        zi=np.zeros((p.n_channels, p.sos.shape[0], 2)),
        acc=np.zeros(12),
        stats=np.zeros(4),
    )
    # static equilibrium: q = Omega^-2 Phi_P^T phi, y = (Phi_Y Omega^-2 Phi_P^T + R_Y) phi
    d_static = (p.phi_y / p.omega2) @ p.phi_y[:n_f].T + p.r_y
    with threadpool_limits(1, user_api="blas"):  # see advance()
        rk.static_solve(
            d_static,
            p.area,
            p.contact.eps_n,
            p.contact.eps_t_max,
            p.contact.law(),
            p.newton_tol,
            p.newton_max_iter,
            state.phi,
            state.y,
            state.g_e,
            state.c_prev,
            state.pstate,
        )
    state.q[:] = (p.phi_y[:n_f].T @ state.phi) / p.omega2
    x0 = rk.channels(p.area, state.phi, state.y, state.c_prev)
    x0[0] = kernel_force0(p)
    state.zi[:] = sig.sosfilt_zi(p.sos)[None, :, :] * x0[:, None, None]
    acc = state.acc
    # static parts (outputs minus the modal part) of u_load, u_out, f_0 . u at t = 0
    static = state.y - p.phi_y @ state.q
    acc[5], acc[6], acc[7] = static[3 * n], static[3 * n + 2], static[3 * n + 1]
    acc[8] = state.y[3 * n + 1]  # f_0 . u_0 (the reference of the external work)
    return state


def advance(problem: ReducedProblem, state: ReducedState, n_samples: int) -> Records:
    """Advance ``n_samples`` output samples from ``state`` (updated in place)."""
    n_samples = min(n_samples, problem.n_samples - state.sample)
    p, np_ = problem, problem.n_pairs
    rec = Records(
        filtered=np.zeros((n_samples, p.n_channels)),
        energy=np.zeros((n_samples, 8)),
        state=np.zeros((n_samples, np_), dtype=np.int8),
        fde_pair=np.zeros((n_samples, np_)),
        counts=np.zeros((n_samples, 3), dtype=np.int64),
    )
    # the kernel's LAPACK calls factorise a few hundred unknowns at most: more
    # threads only oversubscribe the cores (study workers are processes of their
    # own), which slowed the interface solves several times with a second job running
    with threadpool_limits(1, user_api="blas"):
        status, done = rk.run_chunk(
            n_samples,
            p.steps_per_sample,
            p.dt,
            state.step,
            p.exc.params(),
            p.omega2,
            p.cdamp,
            p.phi_y,
            p.r_y,
            p.h,
            p.s,
            p.d_y,
            p.area,
            p.contact.eps_n,
            p.contact.eps_t_max,
            p.contact.law(),
            p.newton_tol,
            p.newton_max_iter,
            p.sos,
            state.q,
            state.qd,
            state.phi,
            state.y,
            state.g_e,
            state.speed,
            state.c_prev,
            state.pstate,
            state.dphi,
            state.fde_pair,
            state.zi,
            state.acc,
            state.stats,
            rec.filtered,
            rec.energy,
            rec.state,
            rec.fde_pair,
            rec.counts,
        )
    if status != rk.OK:
        t = (state.step + done * p.steps_per_sample) * p.dt
        raise RunError(f"reduced solver: the solution became not finite at t = {t:.6g} s")
    state.step += n_samples * p.steps_per_sample
    state.sample += n_samples
    return rec


def field_snapshot(p: ReducedProblem, state: ReducedState) -> tuple[np.ndarray, np.ndarray]:
    """Displacement and velocity of all dofs: Phi q + R_full P phi, Phi q' (the static
    part taken at the last midpoint, dt/2 before)."""
    return p.u_modes @ state.q + p.u_static @ state.phi, p.u_modes @ state.qd


def describe(p: ReducedProblem, state: ReducedState) -> dict:
    """The reduced solver's parameters and Newton statistics, for the summary."""
    n_steps = max(1, state.step)
    return {
        "capped_pair_steps": int(state.acc[3]),
        "n_modes": p.n_modes,
        "mode_cutoff_hz": p.cutoff_hz,
        "highest_mode_hz": float(p.frequencies_hz[-1]) if p.n_modes else None,
        "steps_per_sample": p.steps_per_sample,
        "newton_tolerance_m": p.newton_tol,
        "newton_max_iterations": p.newton_max_iter,
        "newton_iterations_per_step": float(state.stats[0]) / n_steps,
        "factorizations": int(state.stats[1]),
        "unconverged_steps": int(state.stats[2]),
        "max_unconverged_residual_m": float(state.stats[3]),
        "omega_dt_highest_mode": float(math.sqrt(p.omega2[-1]) * p.dt) if p.n_modes else None,
    }
