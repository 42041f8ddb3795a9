"""Quasi-static modal analysis (QSMA, Lacayo & Allen 2019).

The structure, at rest in static equilibrium x_0 under its static load, is
loaded quasi-statically in the inertia pattern of a linear mode,

    K x + f_nl(x) = f_static + alpha M phi,

with the modal displacement q = phi^T M (x - x_0) increased monotonically
(displacement control: alpha is an unknown).  The virgin curve alpha(q) is the
backbone; Masing's rules give the dissipation of a cycle of amplitude q_a

    D(q_a) = 8 [ int_0^q_a alpha dq - q_a alpha(q_a) / 2 ],

and the secant frequency and damping ratio are

    omega^2 = alpha(q_a) / q_a,   zeta = D / (2 pi q_a^2 omega^2).

For a Jenkins element (stiffness kt, slip force fs) on a unit-mass spring k,
omega^2 = k + fs / q_a past slip and D = 4 fs (q_a - fs / kt).  The law's
history is carried from increment to increment.
"""

from __future__ import annotations

import numpy as np

from .epmc import Backbone, _check_amplitudes
from .newton import solve
from .system import System

#: load increments per amplitude level, so that the history follows the loading path
SUBSTEPS = 4


def qsma(system: System, mode: int = 0, amplitudes=(1e-6,), substeps: int = SUBSTEPS) -> Backbone:
    """The QSMA backbone of stuck mode ``mode`` at ``amplitudes`` (module doc)."""
    a_all = _check_amplitudes(amplitudes)
    modes = system.stuck_modes()
    if not 0 <= mode < modes.omega.size:
        raise ValueError(f"qsma: mode {mode} is not among the {modes.omega.size} modes")
    phi, w_l = modes.shapes[:, mode], float(modes.omega[mode])
    n = system.n
    Mphi = system.M @ phi
    x0, states, _ = system.static_equilibrium()
    # the load path: substeps between 0 and the first level, and between levels
    path = [np.linspace(0.0, a_all[0], substeps + 1)[1:]]
    for lo, hi in zip(a_all[:-1], a_all[1:], strict=True):
        path.append(np.geomspace(lo, hi, substeps + 1)[1:])
    path = np.concatenate(path)
    f_ref = max(np.abs(system.static_force).max(), w_l**2 * a_all[-1] * np.abs(Mphi).max())

    x, alpha = x0.copy(), 0.0
    q_hist, a_hist, shapes = [0.0], [0.0], {}
    for q in path:
        def residual(z, jacobian, q=q, st=states):
            xz, al = z[:n], z[n]
            f, J, _ = system.internal_force(xz, st)
            r = np.empty(n + 1)
            r[:n] = system.K @ xz + f - system.static_force - al * Mphi
            r[n] = (Mphi @ (xz - x0) - q) / max(q, 1e-300)
            Jz = np.zeros((n + 1, n + 1))
            Jz[:n, :n] = system.K + J
            Jz[:n, n] = -Mphi
            Jz[n, :n] = Mphi / max(q, 1e-300)
            return r, Jz

        scale = np.concatenate([np.full(n, f_ref), [1.0]])
        z0 = np.concatenate([x + (q - q_hist[-1]) * phi, [alpha]])
        sol = solve(residual, z0, scale)
        if not sol.converged:
            raise RuntimeError(f"qsma: the static solve did not converge at q = {q:.4g}")
        x, alpha = sol.z[:n], sol.z[n]
        _, _, steps = system.internal_force(x, states)
        states = [s.state for s in steps]
        q_hist.append(q)
        a_hist.append(alpha)
        shapes[q] = x - x0
    q_h, al_h = np.array(q_hist), np.array(a_hist)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (al_h[1:] + al_h[:-1]) * np.diff(q_h))])
    idx = np.searchsorted(q_h, a_all)
    alpha_a = al_h[idx]
    D = 8.0 * (work[idx] - 0.5 * a_all * alpha_a)
    w2 = alpha_a / a_all
    return Backbone(
        method="qsma", mode=mode, amplitude=a_all, omega=np.sqrt(w2),
        zeta=D / (2.0 * np.pi * a_all**2 * w2), dissipation=D,
        converged=np.ones(a_all.size, bool), stuck_omega=w_l,
        shapes=np.array([shapes[q] for q in q_h[idx]]),
    )
