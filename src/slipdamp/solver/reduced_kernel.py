"""The compiled time loop of the reduced-order solver (solver/reduced.py, docs/reduced.md).

Step t_n -> t_n+1 (dt) by the implicit midpoint rule: everything is solved
at t_n+1/2.  Every kept mode i::

    r_i     = c_i q'_i,n + omega_i^2 (q_i,n + dt/2 q'_i,n)
    a_i     = s_i (p_i - r_i),   s_i = 1 / (1 + c_i dt/2 + omega_i^2 dt^2/4)
    q_mid   = q_n + dt/2 q'_n + dt^2/4 a_i = q_hat + h_i p_i,   h_i = s_i dt^2 / 4
    q_n+1   = 2 q_mid - q_n,   q'_n+1 = 2 (q'_n + dt/2 a_i) - q'_n,   p = Phi_P^T phi_mid

and the outputs y_mid = y_hat + D_Y[:, pairs] lambda.  The pair forces solve
the interface equation (3 unknowns per pair, relative displacement g in the
pair frame)::

    r(g) = g - g_hat - W lambda(g) = 0,      W = D_Y[pairs, pairs]

by semismooth Newton on the pair unknowns only (solver/interface_solve.py).
The iteration stops when max |r| < newton_tol (m); steps that reach
newton_max_iter are counted, not hidden.

Energies (J) at t_n::

    KE = 1/2 sum q'^2       SE = 1/2 sum omega^2 q^2 + 1/2 phi^T R_f phi
    E_visc = sum c_i q'_mid (q_n+1 - q_n)      (modal parts exact)
    W_ext, FDE, normal work, stick loss: trapezoid sums over the midpoints,
    as in solver/kernel.py

so W_ext = KE + SE + penalty + FDE + E_visc + stick loss up to the
open/close error of the contact law, the static part's mean between
midpoints and the Newton tolerance.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..contact.law import OPEN, STICK, book_work
from ..excitation.signals import force
from .interface_solve import invalidate, new_factors, newton
from .kernel import _filter

OK, NOT_FINITE = 0, 1

@numba.njit(cache=True)
def _commit(loc, st, y, area, g_e, c_prev, speed, pstate, dt, fde_pair, acc, counts):
    """Accept the pair states of a converged step and book their work (contact/law.py).

    An open pair's relative displacement is taken from the outputs ``y`` (the
    Newton iteration only tracks its normal gap)."""
    for p in range(area.shape[0]):
        if st[p] == OPEN:
            loc[p, 0] = y[3 * p]
            loc[p, 1] = y[3 * p + 1]
            loc[p, 2] = y[3 * p + 2]
        s = st[p]
        d1 = loc[p, 1] - c_prev[p, 1]
        d2 = loc[p, 2] - c_prev[p, 2]
        speed[p] = math.sqrt(d1 * d1 + d2 * d2) / dt
        book_work(p, loc[p, 0], loc[p, 1], loc[p, 2], loc[p, 3], loc[p, 4], loc[p, 5],
                  loc[p, 6], loc[p, 7], area[p], s, c_prev, acc, fde_pair)
        if s == OPEN:
            counts[0] += 1
        elif s == STICK:
            counts[1] += 1
        else:
            counts[2] += 1
        acc[3] += loc[p, 9]
        g_e[p, 0] = loc[p, 6]
        g_e[p, 1] = loc[p, 7]
        pstate[p] = s


@numba.njit(cache=True)
def static_solve(d_static, area, eps_n, eps_t_max, law, tol, max_iter,
                 phi, y, g_e, c_prev, pstate):
    """Static equilibrium y = D_static phi with the pair forces from the law (in place)."""
    n = area.shape[0]
    m = 3 * n
    n_y = y.shape[0]
    g_hat = np.zeros(m)
    for i in range(m):
        g_hat[i] = d_static[i, m] * phi[m] + d_static[i, m + 1] * phi[m + 1]
    g = g_hat.copy()
    lam = np.zeros(m)
    D = np.zeros((n, 3, 3))
    loc = np.zeros((n, 10))
    st = np.zeros(n, dtype=np.int8)
    idx = np.zeros(n, dtype=np.int64)
    stats = np.zeros(4)
    speed = np.zeros(n)
    W = np.ascontiguousarray(d_static[:m, :m])
    newton(W, g_hat, g, lam, g_e, c_prev, speed, area, eps_n, eps_t_max,
           law, tol, max_iter, D, loc, st, idx, stats, np.zeros((5, m)), new_factors(n))
    if stats[2] > 0:
        return False
    for i in range(m):
        phi[i] = lam[i]
    for i in range(n_y):
        v = 0.0
        for j in range(phi.shape[0]):
            v += d_static[i, j] * phi[j]
        y[i] = v
    acc = np.zeros(12)
    counts = np.zeros(3, dtype=np.int64)
    fde = np.zeros(n)
    _commit(loc, st, y, area, g_e, c_prev, speed, pstate, 1.0, fde, acc, counts)
    return True


@numba.njit(cache=True)
def channels(area, phi, y, c_prev):
    """Recorded signals at one step: F, u_out, v_out, g_T (2/pair), A tau (2/pair), p_N."""
    n = area.shape[0]
    x = np.empty(3 + 5 * n)
    _channels(area, phi, y, c_prev, x)
    return x


@numba.njit(cache=True, inline="always")
def _channels(area, phi, y, c_prev, x):
    n = area.shape[0]
    x[0] = phi[3 * n]
    x[1] = y[3 * n + 2]
    x[2] = 0.0  # the output velocity: set by the caller
    for p in range(n):
        x[3 + 2 * p] = c_prev[p, 1]
        x[4 + 2 * p] = c_prev[p, 2]
        x[3 + 2 * n + 2 * p] = c_prev[p, 4]
        x[4 + 2 * n + 2 * p] = c_prev[p, 5]
        x[3 + 4 * n + p] = c_prev[p, 3] / area[p]


@numba.njit(cache=True)
def penalty_energy_c(c_prev, area, eps_n):
    """Energy in the penalty springs from the committed pair values (J)."""
    e = 0.0
    for p in range(area.shape[0]):
        if c_prev[p, 3] > 0.0:
            pn = c_prev[p, 3] / area[p]
            e += 0.5 * c_prev[p, 3] * pn / eps_n[p] + c_prev[p, 6]
    return e


@numba.njit(cache=True)
def _static_energy(r_y, phi, n_f):
    """1/2 phi^T R_f phi over the non-zero forces (J)."""
    e = 0.0
    for i in range(n_f):
        if phi[i] == 0.0:
            continue
        v = 0.0
        for j in range(n_f):
            if phi[j] != 0.0:
                v += r_y[i, j] * phi[j]
        e += 0.5 * phi[i] * v
    return e


@numba.njit(cache=True)
def _midpoint(dt, t_mid, exc, q, qd, phi, pstate, omega2, cdamp, h, phi_yT, d_yT, W, m,
              n_m,
              g_e, speed, c_prev, area, eps_n, eps_t_max, law, tol, max_iter,
              qhat, r, y_new, g_hat, g, lam, dphi, D, loc, st, idx, stats, work, fac, cw):
    """Predictor and interface solve of one step of length ``dt`` (nothing committed).

    Leaves q_hat, r' (modes), y_new (outputs without pair forces), lam (pair
    forces at the midpoint), st/loc (the law there), idx the closed pairs;
    returns F(t_mid) and their number.
    cw (2, 3 n): W phi at the last two midpoints (:func:`_contact_displacements`).
    """
    n = area.shape[0]
    n_y = y_new.shape[0]
    F = force(t_mid, exc)
    for i in range(n_m):
        r[i] = cdamp[i] * qd[i] + omega2[i] * (q[i] + 0.5 * dt * qd[i])
        qhat[i] = q[i] + 0.5 * dt * qd[i] - h[i] * r[i]
    # y_new = D_Y[:, load and f_0] [F, 1] + Phi_Y q_hat, by columns (contiguous rows of
    # their transposes): the long loops then run over the outputs
    f0 = phi[m + 1]
    for i in range(n_y):
        y_new[i] = d_yT[m, i] * F + d_yT[m + 1, i] * f0
    for j in range(n_m):
        c = qhat[j]
        for i in range(n_y):
            y_new[i] += phi_yT[j, i] * c
    if n == 0:
        return F, 0
    # initial guess: the forces of the pairs closed at the last midpoint extrapolated
    # from the last two, g = g_hat + W_.was (phi + dphi) = g_hat + 2 W phi - W phi_prev
    # + W_.opened phi_prev (a pair open at the last midpoint contributes nothing)
    w1 = cw[0]
    w0 = cw[1]
    for i in range(m):
        g_hat[i] = y_new[i]
        g[i] = y_new[i] + 2.0 * w1[i] - w0[i]
    for p in range(n):
        if pstate[p] != OPEN:
            continue
        for j in range(3):
            f = -dphi[3 * p + j]  # phi_prev, phi being 0
            if f != 0.0:
                wrow = W[3 * p + j]
                for i in range(m):
                    g[i] += wrow[i] * f
    closed = newton(W, g_hat, g, lam, g_e, c_prev, speed, area, eps_n, eps_t_max, law,
                    tol, max_iter, D, loc, st, idx, stats, work, fac)
    return F, closed


@numba.njit(cache=True)
def _accept(F, phi, y, h, phi_y, d_y, m, n_m, qhat, y_new, lam, dphi, now, n_now, pm, qmid,
            acc, wl, cw):
    """Take the midpoint solution: forces, outputs, external work of the static part.

    The pair rows are y = y_new + W lambda, with W lambda (``wl``) from the
    Newton iteration's last residual; the load and output rows
    y = y_new + D_Y[:, closed] lambda.  cw takes W lambda of this midpoint.
    ``now`` lists the ``n_now`` closed pairs (the Newton iteration's).
    Returns the static parts (outputs minus modal parts) of u_load, f_0 . u, u_out.
    """
    n_y = y.shape[0]
    F_prev = phi[m]
    for i in range(m):
        dphi[i] = lam[i] - phi[i]
        phi[i] = lam[i]
    phi[m] = F
    for i in range(n_m):
        pm[i] = phi_y[m, i] * F + phi_y[m + 1, i] * phi[m + 1]
    for kk in range(n_now):
        q3 = 3 * now[kk]
        for j in range(3):
            f = phi[q3 + j]
            for i in range(n_m):
                pm[i] += phi_y[q3 + j, i] * f
    w1 = cw[0]
    w0 = cw[1]
    for i in range(m):
        y[i] = y_new[i] + wl[i]
        w0[i] = w1[i]
        w1[i] = wl[i]
    for i in range(m, n_y):
        _row_with_forces(d_y, y_new, phi, now, n_now, i, y)
    s_load = y[m]
    s_f0 = y[m + 1]
    s_out = y[m + 2]
    for i in range(n_m):
        qmid[i] = qhat[i] + h[i] * pm[i]
        s_load -= phi_y[m, i] * qmid[i]
        s_f0 -= phi_y[m + 1, i] * qmid[i]
        s_out -= phi_y[m + 2, i] * qmid[i]
    acc[9] += 0.5 * (F_prev + F) * (s_load - acc[5]) + phi[m + 1] * (s_f0 - acc[7])
    return s_load, s_f0, s_out


@numba.njit(cache=True, inline="always")
def _row_with_forces(d_y, y_new, phi, now, n_now, i, y):
    """y[i] = y_new[i] + D_Y[i, closed pairs] phi."""
    row = d_y[i]
    v = y_new[i]
    for kk in range(n_now):
        q = 3 * now[kk]
        v += row[q] * phi[q] + row[q + 1] * phi[q + 1] + row[q + 2] * phi[q + 2]
    y[i] = v


@numba.njit(cache=True)
def _contact_displacements(W, phi, dphi, cw):
    """cw = (W phi, W (phi - dphi)): the pair forces' share of g at the last two midpoints."""
    m = W.shape[0]
    for i in range(m):
        cw[0, i] = 0.0
        cw[1, i] = 0.0
    for j in range(m):
        f1 = phi[j]
        f0 = phi[j] - dphi[j]
        if f1 == 0.0 and f0 == 0.0:
            continue
        wrow = W[j]
        for i in range(m):
            cw[0, i] += wrow[i] * f1
            cw[1, i] += wrow[i] * f0


@numba.njit(cache=True)
def _modes_to_end(dt, q, qd, phi, cdamp, sv, phi_y, m, n_m, pm, qmid, r, acc):
    """q_n+1 = 2 q_mid - q_n, q'_n+1 = 2 q'_mid - q'_n; modal external and viscous work."""
    for i in range(n_m):
        a_mid = sv[i] * (pm[i] - r[i])
        v_mid = qd[i] + 0.5 * dt * a_mid
        dq = 2.0 * (qmid[i] - q[i])
        acc[1] += cdamp[i] * v_mid * dq
        acc[0] += (phi_y[m, i] * phi[m] + phi_y[m + 1, i] * phi[m + 1]) * dq
        q[i] += dq
        qd[i] = 2.0 * v_mid - qd[i]


@numba.njit(cache=True)
def run_chunk(
    n_samples,
    steps_per_sample,
    dt,
    step0,
    exc,
    omega2,
    cdamp,
    phi_y,
    r_y,
    h,
    sv,
    d_y,
    area,
    eps_n,
    eps_t_max,
    law,
    tol,
    max_iter,
    sos,
    # state (in/out)
    q,
    qd,
    phi,
    y,
    g_e,
    speed,
    c_prev,
    pstate,
    dphi,
    fde_pair,
    zi,
    acc,
    stats,
    # records (out)
    rec_filtered,
    rec_energy,
    rec_state,
    rec_fde_pair,
    rec_counts,
):
    """Advance ``n_samples`` output samples; return (status, samples done).

    A step solves the interface at its midpoint (implicit midpoint rule).

    State: q, q' at the step t_n; phi, y and the pair history at the last
    midpoint; dphi the change of the pair forces between the last two
    midpoints.  ``acc``: [modal external work to t_n, E_visc to t_n, FDE,
    capped pair-steps, -, static parts of u_load, u_out and f_0 . u at the
    last midpoint, -, static external work to the last midpoint, normal
    work, stick loss].  The record at t_n: modal parts exact, static and
    contact parts (and their work sums) the
    mean of the midpoints on either side of t_n.
    """
    n = area.shape[0]
    m = 3 * n
    n_f = m + 2
    n_y = n_f + 1
    n_m = q.shape[0]
    W = np.ascontiguousarray(d_y[:m, :m])
    d_yT = np.ascontiguousarray(d_y.T)  # columns of D_Y as contiguous rows
    phi_yT = np.ascontiguousarray(phi_y.T)
    pm = np.zeros(n_m)
    g_hat = np.zeros(m)
    g = np.zeros(m)
    lam = np.zeros(m)
    D = np.zeros((n, 3, 3))
    loc = np.zeros((n, 10))
    st = np.zeros(n, dtype=np.int8)
    idx = np.zeros(max(n, 1), dtype=np.int64)
    work = np.zeros((5, m))
    fac = new_factors(n)
    cw = np.zeros((2, m))
    qhat = np.zeros(n_m)
    qmid = np.zeros(n_m)
    r = np.zeros(n_m)
    y_new = np.zeros(n_y)
    x = np.zeros(rec_filtered.shape[1])
    x_old = np.zeros(rec_filtered.shape[1])
    yf = np.zeros(rec_filtered.shape[1])
    counts = np.zeros(3, dtype=np.int64)
    step = step0
    for s in range(n_samples):
        counts[:] = 0
        # factors and the carried W phi live within a sample, so a run resumed at any
        # sample repeats it exactly
        invalidate(fac)
        _contact_displacements(W, phi, dphi, cw)
        for k in range(steps_per_sample):
            t_n = step * dt
            # values at the last midpoint, for the record at t_n
            if k == 0:
                e_s_old = _static_energy(r_y, phi, n_f)
                pen_old = penalty_energy_c(c_prev, area, eps_n)
            fde_old = acc[2]
            nw_old = acc[10]
            stick_old = acc[11]
            w_static_old = acc[9]
            s_out_old = acc[6]
            _channels(area, phi, y, c_prev, x_old)
            F, closed = _midpoint(
                dt, t_n + 0.5 * dt, exc, q, qd, phi, pstate, omega2, cdamp, h, phi_yT, d_yT, W, m,
                n_m, g_e, speed, c_prev, area, eps_n, eps_t_max, law, tol, max_iter, qhat, r,
                y_new, g_hat, g, lam, dphi, D, loc, st, idx, stats, work, fac, cw
            )
            s_load, s_f0, s_out = _accept(
                F, phi, y, h, phi_y, d_y, m, n_m, qhat, y_new, lam, dphi, idx, closed, pm, qmid,
                acc, work[4], cw
            )
            if n > 0:
                _commit(loc, st, y, area, g_e, c_prev, speed, pstate, dt, fde_pair, acc, counts)
            # ---- the record at t_n
            _channels(area, phi, y, c_prev, x)
            for i in range(3, x.shape[0]):
                x[i] = 0.5 * (x[i] + x_old[i])
            u_mod = 0.0
            v_mod = 0.0
            for i in range(n_m):
                u_mod += phi_y[m + 2, i] * q[i]
                v_mod += phi_y[m + 2, i] * qd[i]
            x[0] = force(t_n, exc)
            x[1] = u_mod + 0.5 * (s_out + s_out_old)
            x[2] = v_mod + (s_out - s_out_old) / dt
            _filter(x, sos, zi, yf)
            if k == 0:
                ke = 0.0
                se = 0.0
                for i in range(n_m):
                    ke += 0.5 * qd[i] * qd[i]
                    se += 0.5 * omega2[i] * q[i] * q[i]
                se += 0.5 * (e_s_old + _static_energy(r_y, phi, n_f))
                rec_filtered[s, :] = yf
                rec_energy[s, 0] = ke
                rec_energy[s, 1] = se
                rec_energy[s, 2] = 0.5 * (pen_old + penalty_energy_c(c_prev, area, eps_n))
                rec_energy[s, 3] = 0.5 * (fde_old + acc[2])
                rec_energy[s, 4] = acc[0] + 0.5 * (w_static_old + acc[9])
                rec_energy[s, 5] = acc[1]
                rec_energy[s, 6] = 0.5 * (nw_old + acc[10])
                rec_energy[s, 7] = 0.5 * (stick_old + acc[11])
                rec_state[s, :] = pstate
                rec_fde_pair[s, :] = fde_pair
                if not (np.isfinite(ke + se) and np.isfinite(acc[0])):
                    return NOT_FINITE, s
            acc[5] = s_load
            acc[6] = s_out
            acc[7] = s_f0
            _modes_to_end(dt, q, qd, phi, cdamp, sv, phi_y, m, n_m, pm, qmid, r, acc)
            step += 1
        rec_counts[s, 0] = counts[0]
        rec_counts[s, 1] = counts[1]
        rec_counts[s, 2] = counts[2]
    return OK, n_samples
