"""Explicit central-difference solver: set-up in Python, time loop in solver/kernel.py.

:func:`prepare` turns a model and config into plain arrays (:class:`ExplicitProblem`),
:func:`initial_state` gives the state at t = 0 (static equilibrium under the
constant loads), and :func:`advance` runs a number of output samples through
the compiled kernel, returning the records of those samples.  Everything a
resumed run needs is in :class:`State` (plain arrays), so a run split into
chunks, or killed and resumed from a checkpoint, computes the same numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.signal as sig
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from ..config.schema import Config
from ..contact.law import tangent_basis
from ..contact.parameters import ContactParameters, contact_parameters
from ..errors import RunError
from ..excitation import Excitation, excitation_from_config
from ..model import Model
from . import kernel
from .numerical_damping import corner_hz, lowpass_coefficient, numerical_beta
from .stability import contact_springs, courant_increment, omega_max, stable_increment

#: order of the Butterworth anti-alias filter applied at every explicit step
FILTER_ORDER = 8


@dataclass(frozen=True)
class ExplicitProblem:
    """Plain arrays and scalars of one explicit run (SI units)."""

    n_dofs: int
    indptr: np.ndarray
    indices: np.ndarray
    block_id: np.ndarray
    table: np.ndarray
    mass: np.ndarray
    minv: np.ndarray
    f_static: np.ndarray
    load_dofs: np.ndarray
    load_dir: np.ndarray
    out_dof: int
    exc: Excitation
    alpha: float
    beta: float
    beta_numerical: float  # numerical damping beta_num K (v - vbar)
    lowpass_a: float  # vbar += lowpass_a (v - vbar) each step
    numerical_corner_hz: float
    lower: np.ndarray
    upper: np.ndarray
    area: np.ndarray
    normal: np.ndarray
    t1: np.ndarray
    t2: np.ndarray
    contact: ContactParameters
    dt: float
    dt_stable: float
    dt_courant: float
    omega_max: float
    steps_per_sample: int
    sample_rate: float
    n_samples: int
    antialias_hz: float
    sos: np.ndarray

    @property
    def n_pairs(self) -> int:
        return int(self.lower.size)

    @property
    def n_channels(self) -> int:
        return 3 + 5 * self.n_pairs

    @property
    def n_steps(self) -> int:
        return self.n_samples * self.steps_per_sample


@dataclass
class State:
    """Everything that evolves: the solution at step ``step`` and the accumulators."""

    step: int
    sample: int
    u: np.ndarray
    v: np.ndarray
    g_e: np.ndarray
    g_t_prev: np.ndarray
    c_prev: np.ndarray
    fde_pair: np.ndarray
    zi: np.ndarray
    acc: np.ndarray
    vbar: np.ndarray  # low-passed velocity of the numerical damping


#: the state type of this solver (checkpoints)
STATE = State


def field_snapshot(problem: ExplicitProblem, state: State) -> tuple[np.ndarray, np.ndarray]:
    """Displacement at step n and velocity at the half step before (all dofs)."""
    return state.u, state.v


def describe(problem: ExplicitProblem, state: State) -> dict:
    """Solver-specific figures for the summary (the stability figures are top-level)."""
    return {
        "capped_pair_steps": int(state.acc[3]),
        "numerical_damping_beta_s": problem.beta_numerical,
        "numerical_damping_above_hz": problem.numerical_corner_hz,
    }


def block_table(K: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """K as 3 x 3 block rows: (indptr, column indices, block ids, table of distinct blocks).

    Blocks are deduplicated bit for bit, so the product is exactly the BSR one.
    """
    B = K.tobsr(blocksize=(3, 3))
    B.sort_indices()
    data = np.ascontiguousarray(B.data).reshape(len(B.data), 9)
    table, block_id = np.unique(data, axis=0, return_inverse=True)
    return (
        B.indptr.astype(np.int64),
        B.indices.astype(np.int32),
        block_id.ravel().astype(np.int32),
        np.ascontiguousarray(table.ravel()),
    )


def static_loads(cfg: Config, model: Model, cp: ContactParameters) -> np.ndarray:
    """Constant forces f_0 (N): clamping pressure on every pair, gravity along -z."""
    f = np.zeros(model.n_dofs)
    if cp.clamping_pressure > 0 and model.pairs.n_pairs:
        fp = cp.clamping_pressure * model.pairs.area[:, None] * model.pairs.normal
        for c in range(3):
            np.add.at(f, 3 * model.pairs.lower + c, fp[:, c])
            np.add.at(f, 3 * model.pairs.upper + c, -fp[:, c])
    g = cfg.excitation.gravity_m_s2
    if g > 0:
        f[2::3] -= g * model.mass[2::3]
    f[model.fixed_dofs] = 0.0
    return f


def prepare(cfg: Config, model: Model) -> ExplicitProblem:
    """Assemble the explicit problem: BSR stiffness, stable dt, filter, load, contact arrays."""
    cp = contact_parameters(cfg, model)
    pairs = model.pairs
    w_max = omega_max(model, cp)
    s = cfg.solver
    beta_num = numerical_beta(s.numerical_damping_ratio, w_max)
    # at omega_max the high-pass lets all of beta_num through
    dt_stable = stable_increment(w_max, s.rayleigh_alpha_per_s, s.rayleigh_beta_s + beta_num)
    fs = cfg.sample_rate_hz
    steps_per_sample = max(1, math.ceil(1.0 / (fs * s.time_step_safety * dt_stable)))
    dt = 1.0 / (fs * steps_per_sample)  # at most safety x dt_stable, sampling exact
    n_samples = int(round(cfg.excitation.duration_s * fs)) + 1
    fc = cfg.output.antialias_hz if cfg.output.antialias_hz else 0.35 * fs
    sos = sig.butter(FILTER_ORDER, fc, btype="low", fs=1.0 / dt, output="sos")
    f_c = corner_hz(s.numerical_damping_above_hz, cfg.excitation.f_end_hz)

    minv = 1.0 / model.mass
    minv[model.fixed_dofs] = 0.0
    t1, t2 = tangent_basis(pairs.normal)
    indptr, indices, block_id, table = block_table(model.K)
    return ExplicitProblem(
        n_dofs=model.n_dofs,
        indptr=indptr,
        indices=indices,
        block_id=block_id,
        table=table,
        mass=model.mass.copy(),
        minv=minv,
        f_static=static_loads(cfg, model, cp),
        load_dofs=3 * model.load_node + np.arange(3),
        load_dir=model.load_direction.copy(),
        out_dof=model.output_dof,
        exc=excitation_from_config(cfg),
        alpha=s.rayleigh_alpha_per_s,
        beta=s.rayleigh_beta_s,
        beta_numerical=beta_num,
        # without numerical damping vbar is unused: no low-pass to advance each step
        lowpass_a=lowpass_coefficient(f_c, dt) if beta_num > 0 else 0.0,
        numerical_corner_hz=f_c,
        lower=pairs.lower.astype(np.int64),
        upper=pairs.upper.astype(np.int64),
        area=pairs.area.copy(),
        normal=pairs.normal.copy(),
        t1=t1,
        t2=t2,
        contact=cp,
        dt=dt,
        dt_stable=dt_stable,
        dt_courant=courant_increment(model),
        omega_max=w_max,
        steps_per_sample=steps_per_sample,
        sample_rate=fs,
        n_samples=n_samples,
        antialias_hz=fc,
        sos=np.ascontiguousarray(sos),
    )


def static_equilibrium(model: Model, problem: ExplicitProblem) -> np.ndarray:
    """u_0 under the constant loads, interface closed and stuck (bilateral penalty springs)."""
    if not np.any(problem.f_static):
        return np.zeros(model.n_dofs)
    K = model.K
    if model.pairs.n_pairs:
        K = K + contact_springs(model, problem.contact)
    free = model.free_dofs
    u = np.zeros(model.n_dofs)
    u[free] = spsolve(K[free][:, free].tocsc(), problem.f_static[free])
    return u


def initial_state(model: Model, problem: ExplicitProblem) -> State:
    """State at t = 0: at rest in static equilibrium, filters settled on the initial values."""
    u0 = static_equilibrium(model, problem)
    n = problem.n_pairs
    d = (
        u0[3 * problem.upper[:, None] + np.arange(3)]
        - u0[3 * problem.lower[:, None] + np.arange(3)]
    )
    g_t = (
        np.column_stack([(d * problem.t1).sum(1), (d * problem.t2).sum(1)])
        if n
        else np.zeros((0, 2))
    )
    gn = (d * problem.normal).sum(1) if n else np.zeros(0)
    x0 = np.concatenate(
        [
            [kernel_force0(problem), u0[problem.out_dof], 0.0],
            g_t.ravel(),
            np.zeros(2 * n),
            problem.contact.eps_n * np.maximum(0.0, -gn),
        ]
    )
    zi = sig.sosfilt_zi(problem.sos)[None, :, :] * x0[:, None, None]
    acc = np.zeros(12)
    acc[4] = kernel_force0(problem)
    acc[5:8] = u0[problem.load_dofs]
    acc[8] = float(problem.f_static @ u0)
    acc[9] = 0.5 * float(u0 @ (model.K @ u0)) + initial_penalty_energy(problem, gn)
    return State(
        step=0,
        sample=0,
        u=u0,
        v=np.zeros(model.n_dofs),
        g_e=np.zeros((n, 2)),
        g_t_prev=g_t.copy(),
        c_prev=np.column_stack(
            [gn, g_t, problem.area * problem.contact.eps_n * np.maximum(0.0, -gn), np.zeros((n, 3))]
        )
        if n
        else np.zeros((0, 7)),
        fde_pair=np.zeros(n),
        zi=np.ascontiguousarray(zi),
        acc=acc,
        vbar=np.zeros(model.n_dofs),
    )


def initial_penalty_energy(problem: ExplicitProblem, gn: np.ndarray) -> float:
    """Normal penalty energy sum A eps_N g_N^2 / 2 of the initial penetrations (J)."""
    closed = np.minimum(gn, 0.0)
    return float(0.5 * (problem.area * problem.contact.eps_n * closed**2).sum())


def kernel_force0(problem: ExplicitProblem) -> float:
    from ..excitation.signals import force

    return float(force(0.0, problem.exc.params()))


@dataclass(frozen=True)
class Records:
    """Records of a run of samples (rows = samples)."""

    filtered: np.ndarray  # (n, n_channels)
    energy: np.ndarray  # (n, 8) KE, SE, penalty, FDE, W_ext, E_visc, normal work, stick loss
    state: np.ndarray  # (n, n_pairs) int8
    fde_pair: np.ndarray  # (n, n_pairs)
    counts: np.ndarray  # (n, 3) open / stick / slip pair-steps in each sample interval


def advance(problem: ExplicitProblem, state: State, n_samples: int) -> Records:
    """Advance ``n_samples`` output samples from ``state`` (updated in place).

    Raises :class:`RunError` if the solution stops being finite or its stored
    energy exceeds ten times the work put in plus the initial energy (which,
    friction being dissipative, only an instability can do); ``state`` is then
    unusable and the
    caller falls back on its last checkpoint.
    """
    n_samples = min(n_samples, problem.n_samples - state.sample)
    p, np_ = problem, problem.n_pairs
    rec = Records(
        filtered=np.zeros((n_samples, p.n_channels)),
        energy=np.zeros((n_samples, 8)),
        state=np.zeros((n_samples, np_), dtype=np.int8),
        fde_pair=np.zeros((n_samples, np_)),
        counts=np.zeros((n_samples, 3), dtype=np.int64),
    )
    u2 = np.empty_like(state.u)
    v2 = np.empty_like(state.v)
    status, done = kernel.run_chunk(
        n_samples,
        p.steps_per_sample,
        p.dt,
        state.step,
        p.indptr,
        p.indices,
        p.block_id,
        p.table,
        p.minv,
        p.mass,
        p.f_static,
        p.load_dofs,
        p.load_dir,
        p.out_dof,
        p.exc.params(),
        p.alpha,
        p.beta,
        p.beta_numerical,
        p.lowpass_a,
        p.lower,
        p.upper,
        p.area,
        p.normal,
        p.t1,
        p.t2,
        p.contact.eps_n,
        p.contact.eps_t_max,
        p.contact.law(),
        p.sos,
        state.u,
        state.v,
        u2,
        v2,
        state.g_e,
        state.g_t_prev,
        state.c_prev,
        state.fde_pair,
        state.zi,
        state.acc,
        state.vbar,
        rec.filtered,
        rec.energy,
        rec.state,
        rec.fde_pair,
        rec.counts,
        state.acc[9],
    )
    if status != kernel.OK:
        t = (state.step + done * p.steps_per_sample) * p.dt
        what = "not finite" if status == kernel.NOT_FINITE else "exploding"
        raise RunError(
            f"unstable: the solution became {what} at t = {t:.6g} s (dt = {p.dt:.4g} s, "
            f"stable limit {p.dt_stable:.4g} s); reduce solver.time_step_safety"
        )
    state.step += n_samples * p.steps_per_sample
    state.sample += n_samples
    return rec
