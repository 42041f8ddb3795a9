"""The contact law of one explicit step, compiled, vectorised over all pairs.

For pair p with lower node a, upper node b, unit normal n and tangent basis
(t1, t2), relative displacement d = u_b - u_a:

* normal gap g_N = d . n (paper Eq. 4); pressure p_N = eps_N max(0, -g_N)
  (Eqs 9-10); open when g_N >= 0;
* tangential relative displacement g_T = (d . t1, d . t2), split into an
  elastic part g_e and the slip: the trial elastic slip is
  g_e* = g_e + (g_T - g_T,prev), the trial traction tau* = eps_T g_e*;
* stick if |tau*| <= mu p_N (Eqs 12-13): tau = tau*, g_e = g_e*;
* slip otherwise (Coulomb, Eq. 15, by return mapping): tau = mu p_N tau*/|tau*|,
  g_e = tau / eps_T, slip increment dg_s = g_e* - g_e along tau, frictional
  work dW = A tau . dg_s >= 0 (the elastic slip is excluded, as ABAQUS's ALLFD);
* mu = mu_D + (mu_S - mu_D) exp(-d_C |v_T|) (Eq. 16), v_T the relative
  tangential velocity of the twins at the previous half step;
* eps_T = min(mu p_N / gamma_crit, eps_T_max) (see parameters.py);
* opening resets the elastic slip to zero.

Forces (N) act on the upper node as  A (p_N n - tau_1 t1 - tau_2 t2) and
opposite on the lower node.  The traction tau is the friction stress that
the lower body exerts against the relative motion of the upper one.
"""

from __future__ import annotations

import math

import numba
import numpy as np

OPEN, STICK, SLIP = 0, 1, 2


@numba.njit(cache=True, inline="always")
def pair_law(gn, gt1, gt2, ge1, ge2, gtp1, gtp2, speed, eps_n, eps_t_max, law):
    """The law of one pair in its local frame (see the module docstring).

    Inputs: normal gap ``gn`` and tangential relative displacement (gt1, gt2)
    (m) now; elastic slip (ge1, ge2) and (gtp1, gtp2) of the previous
    increment (m); relative tangential speed (m/s); eps_N, eps_T_max (Pa/m).
    Returns (p_N, tau_1, tau_2, g_e1, g_e2, state, capped, w) with w the
    frictional work per unit area of the increment (J/m^2, > 0 only in slip).
    """
    gamma, mu_s, mu_d, decay = law[0], law[1], law[2], law[3]
    if gn >= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, OPEN, 0, 0.0
    e1 = ge1 + gt1 - gtp1
    e2 = ge2 + gt2 - gtp2
    pn = -eps_n * gn
    mu = mu_d + (mu_s - mu_d) * math.exp(-decay * speed)
    limit = mu * pn
    if limit <= 0.0:  # frictionless contact: free sliding, nothing stored
        return pn, 0.0, 0.0, 0.0, 0.0, SLIP, 0, 0.0
    kt = limit / gamma
    capped = 0
    if kt > eps_t_max:
        kt = eps_t_max
        capped = 1
    s1 = kt * e1
    s2 = kt * e2
    norm = math.sqrt(s1 * s1 + s2 * s2)
    if norm <= limit:
        return pn, s1, s2, e1, e2, STICK, capped, 0.0
    s1 *= limit / norm
    s2 *= limit / norm
    g1 = s1 / kt
    g2 = s2 / kt
    return pn, s1, s2, g1, g2, SLIP, capped, s1 * (e1 - g1) + s2 * (e2 - g2)


@numba.njit(cache=True, inline="always")
def pair_tangent(gn, gt1, gt2, ge1, ge2, gtp1, gtp2, speed, eps_n, eps_t_max, law, out):
    """Derivatives of (p_N, tau_1, tau_2) of :func:`pair_law` by (g_N, g_T1, g_T2).

    ``out`` (3, 3) receives d(p_N, tau_1, tau_2) / d(g_N, g_T1, g_T2) (Pa/m),
    the consistent tangent of the return mapping:

    * open: 0;  p_N = -eps_N g_N: dp_N/dg_N = -eps_N;
    * stick: tau = k_T e with k_T = mu p_N / gamma (or eps_T_max when capped):
      dtau/de = k_T I, dtau/dg_N = -(mu eps_N / gamma) e when not capped;
    * slip: tau = mu p_N e / |e|: dtau/de = (mu p_N / |e|)(I - e e^T / |e|^2),
      dtau/dg_N = -mu eps_N e / |e|.

    mu(|v_T|) is taken at the previous increment's speed (not differentiated).
    """
    gamma, mu_s, mu_d, decay = law[0], law[1], law[2], law[3]
    for i in range(3):
        for j in range(3):
            out[i, j] = 0.0
    if gn >= 0.0:
        return
    out[0, 0] = -eps_n
    e1 = ge1 + gt1 - gtp1
    e2 = ge2 + gt2 - gtp2
    pn = -eps_n * gn
    mu = mu_d + (mu_s - mu_d) * math.exp(-decay * speed)
    limit = mu * pn
    if limit <= 0.0:
        return
    kt = limit / gamma
    dkt = -mu * eps_n / gamma
    if kt > eps_t_max:
        kt = eps_t_max
        dkt = 0.0
    norm = kt * math.sqrt(e1 * e1 + e2 * e2)
    if norm <= limit:
        out[1, 0] = dkt * e1
        out[2, 0] = dkt * e2
        out[1, 1] = kt
        out[2, 2] = kt
        return
    r = math.sqrt(e1 * e1 + e2 * e2)
    n1 = e1 / r
    n2 = e2 / r
    c = limit / r
    out[1, 0] = -mu * eps_n * n1
    out[2, 0] = -mu * eps_n * n2
    out[1, 1] = c * (1.0 - n1 * n1)
    out[1, 2] = -c * n1 * n2
    out[2, 1] = -c * n1 * n2
    out[2, 2] = c * (1.0 - n2 * n2)


@numba.njit(cache=True)
def contact_step(
    u,
    v,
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
    f,
    g_n,
    g_t,
    tau,
    p_n,
    state,
    dissipation,
):
    """Update every pair for the displacements ``u`` (and half-step velocities ``v``).

    In/out state: ``g_e`` (n, 2) elastic slip, ``g_t_prev`` (n, 2).  Outputs:
    ``f`` contact force on the dofs (only pair dofs are written: they are
    overwritten, not accumulated), ``g_t`` (n, 2) tangential relative
    displacement, ``g_n`` (n,) normal gap, ``tau`` (n, 2) friction traction (Pa),
    ``p_n`` pressure (Pa),
    ``state`` OPEN/STICK/SLIP, ``dissipation`` (n,) frictional work of this
    step (J).  Returns the number of pairs whose stick stiffness was capped.
    """
    n_pairs = lower.shape[0]
    for p in range(n_pairs):
        a = 3 * lower[p]
        b = 3 * upper[p]
        for c in range(3):
            f[a + c] = 0.0
            f[b + c] = 0.0
    capped = 0
    for p in range(n_pairs):
        a = 3 * lower[p]
        b = 3 * upper[p]
        gn = 0.0
        gt1 = 0.0
        gt2 = 0.0
        vt1 = 0.0
        vt2 = 0.0
        for c in range(3):
            d = u[b + c] - u[a + c]
            dv = v[b + c] - v[a + c]
            gn += d * normal[p, c]
            gt1 += d * t1[p, c]
            gt2 += d * t2[p, c]
            vt1 += dv * t1[p, c]
            vt2 += dv * t2[p, c]
        pn, s1, s2, e1, e2, st, cap, w = pair_law(
            gn,
            gt1,
            gt2,
            g_e[p, 0],
            g_e[p, 1],
            g_t_prev[p, 0],
            g_t_prev[p, 1],
            math.sqrt(vt1 * vt1 + vt2 * vt2),
            eps_n[p],
            eps_t_max[p],
            law,
        )
        capped += cap
        g_t_prev[p, 0] = gt1
        g_t_prev[p, 1] = gt2
        g_t[p, 0] = gt1
        g_t[p, 1] = gt2
        g_n[p] = gn
        p_n[p] = pn
        tau[p, 0] = s1
        tau[p, 1] = s2
        g_e[p, 0] = e1
        g_e[p, 1] = e2
        state[p] = st
        dissipation[p] = area[p] * w
        if st == OPEN:
            continue
        A = area[p]
        for c in range(3):
            fc = A * (pn * normal[p, c] - s1 * t1[p, c] - s2 * t2[p, c])
            f[b + c] += fc
            f[a + c] -= fc
    return capped


@numba.njit(cache=True, inline="always")
def book_work(p, gn, gt1, gt2, pn, s1, s2, ge1, ge2, area, state, c_prev, acc, fde_pair):
    """Book the work of pair ``p``'s contact forces over one increment (J).

    Trapezoidal, like the integrators' own energy.  ``c_prev[p]`` holds the
    last increment's g_N, g_T1, g_T2, A p_N, A tau_1, A tau_2 and elastic-slip
    energy A tau . g_e / 2, and is updated.  Normal: the absorbed work goes to
    ``acc[10]`` (its difference to the stored normal penalty energy is the
    open/close discretisation error).  Tangential: the absorbed work not
    stored in the elastic slip is the FDE in slip increments (``acc[2]``,
    ``fde_pair[p]``) and the stick loss of the pressure-dependent stick
    stiffness otherwise (``acc[11]``).
    """
    fn = area * pn
    f1 = area * s1
    f2 = area * s2
    e_el = 0.5 * (f1 * ge1 + f2 * ge2)
    acc[10] -= 0.5 * (c_prev[p, 3] + fn) * (gn - c_prev[p, 0])
    w_t = 0.5 * (c_prev[p, 4] + f1) * (gt1 - c_prev[p, 1]) + 0.5 * (c_prev[p, 5] + f2) * (
        gt2 - c_prev[p, 2]
    )
    d_w = w_t - (e_el - c_prev[p, 6])
    if state == SLIP:
        acc[2] += d_w
        fde_pair[p] += d_w
    else:
        acc[11] += d_w
    c_prev[p, 0] = gn
    c_prev[p, 1] = gt1
    c_prev[p, 2] = gt2
    c_prev[p, 3] = fn
    c_prev[p, 4] = f1
    c_prev[p, 5] = f2
    c_prev[p, 6] = e_el


@numba.njit(cache=True)
def penalty_energy(tau, p_n, g_e, area, eps_n):
    """Energy stored in the penalty springs (J): sum A (p_N^2 / (2 eps_N) + tau . g_e / 2)."""
    e = 0.0
    for p in range(area.shape[0]):
        if p_n[p] > 0.0:
            e += area[p] * (
                0.5 * p_n[p] * p_n[p] / eps_n[p]
                + 0.5 * (tau[p, 0] * g_e[p, 0] + tau[p, 1] * g_e[p, 1])
            )
    return e


def tangent_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal tangents (t1, t2) of each normal; for n = +z they are +x and +y."""
    n = np.asarray(normal, dtype=float)
    ref = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = ref - (ref * n).sum(axis=1, keepdims=True) * n
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(n, t1)
    return t1, t2
