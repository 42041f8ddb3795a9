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

A viscous damping matrix C (material damping, the same as the transient
solvers') adds its cycle's dissipation pi omega s^T C s along the level's
shape s = x - x_0, so that zeta = alpha / (2 omega) + beta omega / 2 at stick
for Rayleigh damping, as EPMC gives.

The work int_0^q_a alpha dq is not a quadrature of the sampled curve
alpha(q) (whose kinks, one per instance reaching its slip limit, fall between
the samples) but the sum over the load steps of the linear part's work in
closed form and each element's work along the step (masing.py: closed form
for Jenkins elements and unilateral springs, adaptive sub-stepping with an
error estimate for the contact pairs), so that D is exact for piecewise-linear
elements at any number of load steps.  Friction dissipates only by slip: D is
0 exactly at the levels reached before any instance has slipped (an elastic
but nonlinear curve, such as the contact pairs' pressure-dependent stick
stiffness, would otherwise give 8 [int alpha dq - q_a alpha / 2] != 0).

For a Jenkins element (stiffness kt, slip force fs) on a unit-mass spring k,
omega^2 = k + fs / q_a past slip and D = 4 fs (q_a - fs / kt).  The law's
history is carried from increment to increment.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .epmc import Backbone, _check_amplitudes
from .masing import step_work
from .newton import solve
from .system import System

#: load increments per amplitude level, so that the history follows the loading path
#: (the work of each increment is exact for piecewise-linear elements, masing.py)
SUBSTEPS = 4


class MasingWork(NamedTuple):
    """The virgin curve's work at the backbone's levels (qsma.py module docstring)."""

    work: np.ndarray  #: (n_a,) J, int_0^q_a alpha dq
    error: np.ndarray  #: (n_a,) J, its estimated error (0 for piecewise-linear elements)
    slipped: np.ndarray  #: (n_a,) bool, some instance slipped on the way to the level


def qsma(system: System, mode: int = 0, amplitudes=(1e-6,), substeps: int = SUBSTEPS) -> Backbone:
    """The QSMA backbone of stuck mode ``mode`` at ``amplitudes`` (module doc).

    Parameters
    ----------
    system : System
        The structure; its static load and elements' histories set x_0.
    mode : int
        Index of the stuck linear mode whose inertia pattern M phi loads it.
    amplitudes : sequence of float
        Ascending modal displacements q_a (kg^0.5 m) of the levels.
    substeps : int
        Load steps from 0 to the first level and between levels.

    Returns
    -------
    Backbone
        omega (rad/s) = sqrt(alpha / q_a), zeta = D / (2 pi q_a^2 omega^2),
        dissipation D (J per cycle, Masing), the static shapes x - x_0 (m).
    """
    return qsma_with_work(system, mode, amplitudes, substeps)[0]


def qsma_with_work(system: System, mode: int = 0, amplitudes=(1e-6,),
                   substeps: int = SUBSTEPS) -> tuple[Backbone, MasingWork]:
    """:func:`qsma` and the virgin curve's work at the levels (its error estimate,
    where an instance first slipped)."""
    if isinstance(substeps, bool) or not (isinstance(substeps, int | np.integer) and substeps >= 1):
        raise ValueError(f"qsma: substeps must be an integer >= 1, got {substeps}")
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
    work, error, slipped = [0.0], [0.0], [False]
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
        x_new, alpha = sol.z[:n], sol.z[n]
        _, _, steps = system.internal_force(x_new, states)
        new_states = [s.state for s in steps]
        sw = step_work(system, x, x_new, states, new_states)
        work.append(work[-1] + sw.work)
        error.append(error[-1] + sw.error)
        slipped.append(slipped[-1] or sw.slipped)
        x, states = x_new, new_states
        q_hist.append(q)
        a_hist.append(alpha)
        shapes[q] = x - x0
    q_h, al_h = np.array(q_hist), np.array(a_hist)
    idx = np.searchsorted(q_h, a_all)
    alpha_a = al_h[idx]
    W, err, slip = np.array(work)[idx], np.array(error)[idx], np.array(slipped)[idx]
    # no slip on the way: an elastic (if nonlinear) virgin curve, no hysteresis
    D = np.where(slip, 8.0 * (W - 0.5 * a_all * alpha_a), 0.0)
    w2 = alpha_a / a_all
    s_a = np.array([shapes[q] for q in q_h[idx]])
    if system.C is not None:  # the viscous part of a cycle at the level: pi omega s^T C s
        D = D + np.pi * np.sqrt(w2) * np.einsum("ai,ij,aj->a", s_a, system.C, s_a)
    backbone = Backbone(
        method="qsma", mode=mode, amplitude=a_all, omega=np.sqrt(w2),
        zeta=D / (2.0 * np.pi * a_all**2 * w2), dissipation=D,
        converged=np.ones(a_all.size, bool), stuck_omega=w_l,
        shapes=s_a,
    )
    return backbone, MasingWork(work=W, error=err, slipped=slip)
