"""The compiled time loop of the explicit central-difference solver.

One call advances ``n_samples * steps_per_sample`` steps and returns to
Python only for output, progress and checkpoints.  Step n (t = n dt), lumped
mass M, Rayleigh damping alpha M + beta K, numerical damping beta_num K of the
velocity's high-frequency part (solver/numerical_damping.py), contact
forces f_c::

    f_d       = (alpha M + beta K) v_n-1/2 + beta_num K (v_n-1/2 - vbar_n-1/2)
    a_n       = M^-1 (F(t_n) + f_0 + f_c(u_n, v_n-1/2) - K u_n - f_d)
    v_n+1/2   = v_n-1/2 + dt a_n
    u_n+1     = u_n + dt v_n+1/2

(f_0: constant loads -- clamping pressure, gravity).  The stiffness product
runs over the 3 x 3 blocks of K row by row (BSR); a structured mesh has only
a few hundred distinct blocks, so each stored block is a column index and the
id of its value in a small table (``table``, a few kB, stays in L1 cache):
the product then streams 8 bytes per block instead of 80.  The result is
written to a second buffer (double buffering) so parallel rows never read a
half-updated u.

Energies (J) at step n::

    KE_n   = 1/2 v_n-1/2 . M v_n+1/2         kinetic
    SE_n   = 1/2 u_n . K u_n                 strain
    W_ext  = sum_j 1/2 (F_j-1 + F_j) . (u_j - u_j-1) + f_0 . (u_n - u_0)
    E_v    = sum_j 1/2 dt f_d,j . (v_j-1/2 + v_j+1/2)   (trapezoid, see _advance)
    FDE    = sum_j sum_p [1/2 A (tau_j-1 + tau_j) . (g_T,j - g_T,j-1) - d(A tau . g_e / 2)]
             friction work: the work of the friction forces on the structure that
             is not stored in the elastic slip, in steps that end in slip
             (= sum A tau . dg_slip when resolved); the same work in stick steps
             is the stick loss of the pressure-dependent stick stiffness

With these definitions central difference satisfies the balance
W_ext = KE + SE + (contact work) + E_v exactly for the linear part (the
"shadow" energy 1/2 v_n-1/2 . M v_n+1/2 + 1/2 u_n . K u_n of central
difference is conserved to round-off by a free undamped system); the
contact work is booked as penalty energy + FDE, so the remaining balance
error measures the contact law's own time discretisation.

Anti-aliasing: every recorded signal is passed, at every explicit step,
through the same low-pass filter (second-order sections, transposed direct
form II) and then sampled every ``steps_per_sample`` steps.  Energies and
states are sampled directly (they are for the balance and for counts).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from ..contact.law import OPEN, SLIP, STICK, book_work, contact_step, penalty_energy
from ..excitation.signals import force

# status codes returned by run_chunk
OK, NOT_FINITE, EXPLODED = 0, 1, 2


@numba.njit(cache=True, inline="always")
def _row_product(indptr, indices, block_id, table, x, i):
    """Block row i of K times x: (K x)_3i..3i+2 with ``table`` flat (n_distinct * 9)."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    for jj in range(indptr[i], indptr[i + 1]):
        j = 3 * indices[jj]
        b = 9 * block_id[jj]
        x0 = x[j]
        x1 = x[j + 1]
        x2 = x[j + 2]
        f0 += table[b] * x0 + table[b + 1] * x1 + table[b + 2] * x2
        f1 += table[b + 3] * x0 + table[b + 4] * x1 + table[b + 5] * x2
        f2 += table[b + 6] * x0 + table[b + 7] * x1 + table[b + 8] * x2
    return f0, f1, f2


@numba.njit(cache=True, inline="always")
def _row_products(indptr, indices, block_id, table, u, v, vbar, c_v, c_bar, i):
    """Block row i of K u and of K (c_v v - c_bar vbar) in one pass over the row's blocks."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    g0 = 0.0
    g1 = 0.0
    g2 = 0.0
    for jj in range(indptr[i], indptr[i + 1]):
        j = 3 * indices[jj]
        b = 9 * block_id[jj]
        k0, k1, k2 = table[b], table[b + 1], table[b + 2]
        k3, k4, k5 = table[b + 3], table[b + 4], table[b + 5]
        k6, k7, k8 = table[b + 6], table[b + 7], table[b + 8]
        x0, x1, x2 = u[j], u[j + 1], u[j + 2]
        y0 = c_v * v[j] - c_bar * vbar[j]
        y1 = c_v * v[j + 1] - c_bar * vbar[j + 1]
        y2 = c_v * v[j + 2] - c_bar * vbar[j + 2]
        f0 += k0 * x0 + k1 * x1 + k2 * x2
        f1 += k3 * x0 + k4 * x1 + k5 * x2
        f2 += k6 * x0 + k7 * x1 + k8 * x2
        g0 += k0 * y0 + k1 * y1 + k2 * y2
        g1 += k3 * y0 + k4 * y1 + k5 * y2
        g2 += k6 * y0 + k7 * y1 + k8 * y2
    return f0, f1, f2, g0, g1, g2


@numba.njit(parallel=True, cache=True)
def _advance(
    indptr, indices, block_id, table, u, v, u_new, v_new, minv, mass, rhs, alpha, beta,
    beta_num, vbar, a_lp, dt
):
    """One central-difference update of all nodes.

    Damping force f_d = alpha M v + beta K v + beta_num K (v - vbar): Rayleigh
    damping and the numerical damping of the velocity above its low-passed
    part vbar, which is then advanced, vbar += a_lp (v_n+1/2 - vbar).
    Returns SE_n, KE_n, the viscous work dt f_d . v_n of this step and its
    second half 1/2 dt f_d . v_n+1/2 (to end the trapezoid sum at t_n).
    """
    n_nodes = indptr.shape[0] - 1
    se = 0.0
    ke = 0.0
    e_visc = 0.0
    e_half = 0.0
    stiff = beta > 0.0 or beta_num > 0.0
    damped = alpha > 0.0 or stiff
    c_v = beta + beta_num
    for i in prange(n_nodes):
        if stiff:
            f0, f1, f2, g0, g1, g2 = _row_products(
                indptr, indices, block_id, table, u, v, vbar, c_v, beta_num, i
            )
        else:
            f0, f1, f2 = _row_product(indptr, indices, block_id, table, u, i)
            g0, g1, g2 = 0.0, 0.0, 0.0
        f = (f0, f1, f2)
        g = (g0, g1, g2)
        for c in range(3):
            d = 3 * i + c
            fd = 0.0
            if damped:
                fd = alpha * mass[d] * v[d] + g[c]
            vn = v[d] + dt * minv[d] * (rhs[d] - f[c] - fd)
            v_new[d] = vn
            u_new[d] = u[d] + dt * vn
            se += 0.5 * u[d] * f[c]
            ke += 0.5 * mass[d] * v[d] * vn
            if damped:
                e_visc += dt * fd * 0.5 * (v[d] + vn)
                e_half += 0.5 * dt * fd * vn
    if a_lp > 0.0:
        for d in prange(vbar.shape[0]):
            vbar[d] += a_lp * (v_new[d] - vbar[d])
    return se, ke, e_visc, e_half


@numba.njit(cache=True)
def _filter(x, sos, zi, y):
    """y = filtered x for every channel, one sample; zi (n_channels, n_sections, 2).

    States below 1e-200 are set to zero: the flush changes the output by less
    than 1e-200 of the signal scale and avoids subnormal arithmetic.
    """
    n_sec = sos.shape[0]
    for ch in range(x.shape[0]):
        s = x[ch]
        for k in range(n_sec):
            b0, b1, b2 = sos[k, 0], sos[k, 1], sos[k, 2]
            a1, a2 = sos[k, 4], sos[k, 5]
            out = b0 * s + zi[ch, k, 0]
            zi[ch, k, 0] = b1 * s - a1 * out + zi[ch, k, 1]
            zi[ch, k, 1] = b2 * s - a2 * out
            # a channel fed zeros (an open pair's force) decays into subnormal
            # numbers, which are ~100x slower on x86: flush them to zero
            if abs(zi[ch, k, 0]) < 1e-200:
                zi[ch, k, 0] = 0.0
            if abs(zi[ch, k, 1]) < 1e-200:
                zi[ch, k, 1] = 0.0
            s = out
        y[ch] = s


@numba.njit(cache=True)
def run_chunk(
    n_samples,
    steps_per_sample,
    dt,
    step0,
    # structure
    indptr,
    indices,
    block_id,
    table,
    minv,
    mass,
    f_static,
    load_dofs,
    load_dir,
    out_dof,
    exc,
    alpha,
    beta,
    beta_num,
    a_lp,
    # contact
    lower,
    upper,
    area,
    normal,
    t1,
    t2,
    eps_n,
    eps_t_max,
    law,
    # filter
    sos,
    # state (in/out)
    u,
    v,
    u2,
    v2,
    g_e,
    g_t_prev,
    c_prev,
    fde_pair,
    zi,
    acc,
    vbar,
    # records (out), one row per sample
    rec_filtered,
    rec_energy,
    rec_state,
    rec_fde_pair,
    rec_counts,
    e_initial,
):
    """Advance ``n_samples`` output samples; return (status, samples done).

    ``acc`` holds the accumulated scalars [W_load, E_visc, FDE, capped pair-steps,
    F_prev, u_load_prev (3), f_0 . u_0]; ``e_initial`` is the stored energy at t = 0.
    Filtered channels, in order: force, u_out, v_out, g_t (2 per pair),
    friction force A tau (2 per pair), pressure p_N (1 per pair).
    Energy row: KE, SE, penalty, FDE, W_ext, E_visc, the work absorbed by the
    normal contact forces (its difference to the normal penalty energy is the
    open/close discretisation error, the only non-zero part of the balance) and
    the stick loss.
    Counts row: pair-steps open, stick, slip during the sample interval.
    """
    n_pairs = lower.shape[0]
    n_dofs = u.shape[0]
    f_c = np.zeros(n_dofs)
    rhs = np.empty(n_dofs)
    g_t = np.zeros((n_pairs, 2))
    g_n = np.zeros(n_pairs)
    tau = np.zeros((n_pairs, 2))
    p_n = np.zeros(n_pairs)
    state = np.zeros(n_pairs, dtype=np.int8)
    diss = np.zeros(n_pairs)
    x = np.zeros(rec_filtered.shape[1])
    y = np.zeros(rec_filtered.shape[1])
    cu, cv, nu, nv = u, v, u2, v2
    flipped = False
    step = step0
    for s in range(n_samples):
        n_open = 0
        n_stick = 0
        n_slip = 0
        for k in range(steps_per_sample):
            t = step * dt
            capped = contact_step(
                cu,
                cv,
                lower,
                upper,
                area,
                normal,
                t1,
                t2,
                eps_n,
                eps_t_max,
                law,
                g_e,
                g_t_prev,
                f_c,
                g_n,
                g_t,
                tau,
                p_n,
                state,
                diss,
            )
            acc[3] += capped
            for p in range(n_pairs):
                st = state[p]
                book_work(p, g_n[p], g_t[p, 0], g_t[p, 1], p_n[p], tau[p, 0], tau[p, 1],
                          g_e[p, 0], g_e[p, 1], area[p], st, c_prev, acc, fde_pair)
                if st == OPEN:
                    n_open += 1
                elif st == STICK:
                    n_stick += 1
                elif st == SLIP:
                    n_slip += 1
            F = force(t, exc)
            for d in range(n_dofs):
                rhs[d] = f_static[d] + f_c[d]
            du = 0.0
            for c in range(3):
                rhs[load_dofs[c]] += F * load_dir[c]
                du += load_dir[c] * (cu[load_dofs[c]] - acc[5 + c])
                acc[5 + c] = cu[load_dofs[c]]
            acc[0] += 0.5 * (F + acc[4]) * du
            acc[4] = F
            se, ke, e_visc, e_half = _advance(
                indptr, indices, block_id, table, cu, cv, nu, nv, minv, mass, rhs, alpha, beta,
                beta_num, vbar, a_lp, dt
            )
            acc[1] += e_visc

            # anti-alias filter of the recorded signals at u_n, v_n
            x[0] = F
            x[1] = cu[out_dof]
            x[2] = 0.5 * (cv[out_dof] + nv[out_dof])
            for p in range(n_pairs):
                x[3 + 2 * p] = g_t[p, 0]
                x[4 + 2 * p] = g_t[p, 1]
                x[3 + 2 * n_pairs + 2 * p] = area[p] * tau[p, 0]
                x[4 + 2 * n_pairs + 2 * p] = area[p] * tau[p, 1]
                x[3 + 4 * n_pairs + p] = p_n[p]
            _filter(x, sos, zi, y)

            if k == 0:
                w0 = 0.0
                for d in range(n_dofs):
                    w0 += f_static[d] * cu[d]
                rec_filtered[s, :] = y
                rec_energy[s, 0] = ke
                rec_energy[s, 1] = se
                rec_energy[s, 2] = penalty_energy(tau, p_n, g_e, area, eps_n)
                rec_energy[s, 3] = acc[2]
                rec_energy[s, 4] = acc[0] + w0 - acc[8]
                rec_energy[s, 5] = acc[1] - e_half
                rec_energy[s, 6] = acc[10]
                rec_energy[s, 7] = acc[11]
                rec_state[s, :] = state
                rec_fde_pair[s, :] = fde_pair
                total = ke + se
                if not (np.isfinite(total) and np.isfinite(acc[0])):
                    return NOT_FINITE, s
                # with dissipation >= 0 the stored energy cannot exceed the work put in
                # plus the initial energy: 10x that (plus 1 nJ) can only be an instability
                if total > 10.0 * (abs(rec_energy[s, 4]) + e_initial) + 1e-9:
                    return EXPLODED, s
            cu, nu = nu, cu
            cv, nv = nv, cv
            flipped = not flipped
            step += 1
        rec_counts[s, 0] = n_open
        rec_counts[s, 1] = n_stick
        rec_counts[s, 2] = n_slip
    if flipped:
        u[:] = cu
        v[:] = cv
    return OK, n_samples
