"""Nonlinear modes by the extended periodic motion concept (EPMC, Krack 2015).

The dissipation of a damped nonlinear mode is balanced by an artificial
mass-proportional negative damping -xi M x', which makes the motion periodic:

    M x'' + (C - xi M) x' + K x + f_nl(x) = f_static .

Harmonic balance over the harmonic set H gives n n_coeff equations in the
harmonics X, the frequency omega and xi; two more close the system:

* amplitude: X_1c^T M X_1c + X_1s^T M X_1s = a^2 (a, the first harmonic's mass
  norm: the amplitude of the mass-normalised modal coordinate when the motion
  is in the mode's shape);
* phase: phi^T M X_1s = 0 (phi the linear mode, elements stuck).

The damping ratio is the energy-based one: the negative damping supplies the
dissipation per cycle D = xi pi omega sum_h h^2 ||X_h||_M^2, so

    zeta = D / (2 pi omega^2 sum_h h^2 ||X_h||_M^2) = xi / (2 omega),

which for one harmonic is D / (2 pi omega^2 a^2).  The amplitude is the
continuation parameter: each level starts from the last two converged ones
extrapolated in log a, and if that fails from the last converged one itself;
a level that still fails is reported (``converged``) and not used as a start.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import aft
from .harmonics import Harmonics
from .newton import solve
from .system import System


@dataclass(frozen=True)
class Backbone:
    """Frequency and damping of one nonlinear mode against amplitude."""

    method: str  #: "epmc" or "qsma"
    mode: int  #: index among the stuck linear modes, ascending
    amplitude: np.ndarray  #: (n_a,) as given (mass-normalised modal amplitude)
    omega: np.ndarray  #: (n_a,) rad/s
    zeta: np.ndarray  #: (n_a,) damping ratio
    dissipation: np.ndarray  #: (n_a,) J per cycle, elements (and C for EPMC)
    converged: np.ndarray  #: (n_a,) bool
    stuck_omega: float  #: the linear mode with elements stuck (rad/s)
    shapes: np.ndarray  #: (n_a, n) first-harmonic (EPMC: cos+sin magnitude) or static shape
    harmonics: Harmonics | None = None
    X: np.ndarray | None = None  #: (n_a, n_coeff, n) EPMC harmonics
    #: (n_a,) the harmonic set each level was solved at (EPMC; ``harmonics`` holds them all)
    level_harmonics: tuple[tuple[int, ...], ...] | None = None
    #: (n_a,) estimated relative truncation error of zeta per level, nan where not
    #: estimated (truncation.py)
    zeta_error: np.ndarray | None = None

    def harmonic_content(self, h: int) -> np.ndarray:
        """||X_h||_M / ||X_1||_M per amplitude (EPMC only)."""
        if self.X is None or self.harmonics is None:
            raise ValueError("harmonic content needs an EPMC backbone")
        c1, s1 = self.harmonics.index(1)
        ch, sh = self.harmonics.index(h)
        X = self.X
        return np.hypot(X[:, ch], X[:, sh]).max(axis=1) / np.hypot(X[:, c1], X[:, s1]).max(axis=1)


def _check_amplitudes(amplitudes) -> np.ndarray:
    a = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    if a.size == 0 or np.any(a <= 0) or np.any(np.diff(a) <= 0):
        raise ValueError("amplitudes must be positive and ascending")
    return a


def map_harmonics(X: np.ndarray, H_from: Harmonics, H_to: Harmonics) -> np.ndarray:
    """Coefficients (n_coeff, n) of ``H_from`` laid onto ``H_to``: the harmonics both
    sets hold are copied, those only ``H_to`` holds are zero (the start of a solve
    at a richer set from a solution at a poorer one)."""
    out = np.zeros((H_to.n_coeff, X.shape[1]))
    if H_from.has_zero and H_to.has_zero:
        out[0] = X[0]
    for h in H_from.positive:
        if h in H_to.positive:
            ct, st = H_to.index(h)
            cf, sf = H_from.index(h)
            out[ct], out[st] = X[cf], X[sf]
    return out


class Start(NamedTuple):
    """A converged EPMC level to start another solve from (:func:`epmc` ``start``)."""

    harmonics: Harmonics
    X: np.ndarray  #: (n_coeff, n) harmonics (m)
    omega: float  #: rad/s
    xi: float  #: the negative mass damping (1/s)


def epmc(system: System, mode: int = 0, amplitudes=(1e-6,), harmonics=3,
         n_time: int | None = None, tol: float | None = None,
         start: Start | None = None) -> Backbone:
    """The EPMC backbone of stuck mode ``mode`` at ``amplitudes`` (see module doc).

    Parameters
    ----------
    system : System
    mode : int
        Index among the stuck linear modes, ascending.
    amplitudes : array
        Modal amplitudes a (kg^0.5 m), positive and ascending.
    harmonics : int, list or Harmonics
        The harmonic set (an int H for 0..H, or a list; harmonic 1 must be in it).
    n_time : int, optional
        AFT samples per period (default harmonics.py).
    tol : float, optional
        Newton's relative residual (default newton.TOLERANCE).
    start : Start, optional
        The first level's initial guess (a converged solution, possibly at
        another harmonic set: :func:`map_harmonics`), scaled to the first
        amplitude; default the linear mode.

    Returns
    -------
    Backbone
    """
    a_all = _check_amplitudes(amplitudes)
    H = harmonics if isinstance(harmonics, Harmonics) else Harmonics.of(harmonics, n_time)
    if 1 not in H.orders:
        raise ValueError("epmc: harmonic 1 must be in the harmonic set")
    n, nc = system.n, H.n_coeff
    modes = system.stuck_modes()
    if not 0 <= mode < modes.omega.size:
        raise ValueError(f"epmc: mode {mode} is not among the {modes.omega.size} modes")
    phi, w_l = modes.shapes[:, mode], float(modes.omega[mode])
    M, K = system.M, system.K
    C = system.C if system.C is not None else np.zeros_like(M)
    Mphi = M @ phi
    x0, _, _ = system.static_equilibrium()
    c1, s1 = H.index(1)
    if not H.has_zero and np.any(x0):
        raise ValueError("epmc: the system has a static load; include harmonic 0")
    m_ref = np.abs(Mphi).max()
    f_st = np.zeros((nc, n))
    if H.has_zero:
        f_st[0] = system.static_force
    Sxi_unit = H.dynamic_stiffness(np.zeros_like(M), -M, np.zeros_like(K), 1.0)  # per omega

    def unpack(z, a):
        X = z[: nc * n].reshape(nc, n) * a
        return X, z[-2] * w_l, z[-1] * w_l

    def residual(z, a, jacobian):
        X, w, xi = unpack(z, a)
        S = H.dynamic_stiffness(M, C - xi * M, K, w)
        r_nl = aft.evaluate(system, H, X, jacobian)
        x = X.ravel()
        X1c, X1s = X[c1], X[s1]
        r = np.empty(nc * n + 2)
        r[: nc * n] = S @ x + r_nl.F.ravel() - f_st.ravel()
        r[-2] = (X1c @ M @ X1c + X1s @ M @ X1s) / a**2 - 1.0
        r[-1] = Mphi @ X1s / a
        if not jacobian:
            return r, None
        dS = H.dynamic_stiffness_domega(M, C - xi * M, K, w)
        J = np.empty((nc * n + 2, nc * n + 2))
        Jxx = J[: nc * n, : nc * n]
        np.add(S, r_nl.J, out=Jxx)
        Jxx *= a
        J[-2:] = 0.0
        J[: nc * n, -2] = (dS @ x) * w_l
        J[: nc * n, -1] = (Sxi_unit @ x) * w * w_l
        J[-2, c1 * n:(c1 + 1) * n] = 2.0 * (M @ X1c) / a
        J[-2, s1 * n:(s1 + 1) * n] = 2.0 * (M @ X1s) / a
        J[-1, s1 * n:(s1 + 1) * n] = Mphi
        return r, J

    scale = np.empty(nc * n + 2)
    scale[-2:] = 1.0
    z_hist: list[tuple[float, np.ndarray]] = []  #: converged levels (a, z)
    out = {k: [] for k in ("omega", "zeta", "D", "ok", "X")}
    for a in a_all:
        if len(z_hist) >= 2:  # extrapolated in log a from the last two converged levels
            (a1, z1), (a2, z2) = z_hist[-2], z_hist[-1]
            t = (np.log(a) - np.log(a2)) / (np.log(a2) - np.log(a1))
            guesses = [z2 + t * (z2 - z1), z2]
        elif z_hist:
            guesses = [z_hist[-1][1].copy()]
        elif start is not None:
            Xs0 = map_harmonics(start.X, start.harmonics, H)
            ratio = a / np.sqrt(Xs0[c1] @ M @ Xs0[c1] + Xs0[s1] @ M @ Xs0[s1])
            Xs0[1 if H.has_zero else 0:] *= ratio  # the static part stays
            guesses = [np.concatenate([Xs0.ravel() / a, [start.omega / w_l, start.xi / w_l]])]
        else:
            X0 = np.zeros((nc, n))
            if H.has_zero:
                X0[0] = x0
            X0[c1] = a * phi
            guesses = [np.concatenate([X0.ravel() / a, [1.0, (phi @ C @ phi) / w_l]])]
        dyn = w_l**2 * a * m_ref
        scale[: nc * n] = dyn
        if H.has_zero:
            scale[:n] = max(dyn, np.abs(system.static_force).max())
        for z0 in guesses:  # the extrapolation, then the last converged level itself
            sol = solve(lambda z, jac, a=a: residual(z, a, jac), z0, scale,
                        **({"tol": tol} if tol else {}))
            if sol.converged:
                z_hist.append((a, sol.z))
                break
        X, w, xi = unpack(sol.z, a)
        cyc = aft.evaluate(system, H, X, jacobian=False).cycles
        d_el = sum(float(c.dissipation.sum()) for c in cyc)
        xd = (H.derivative(w) @ X)  # coefficients of x'
        w_c = H.n_time  # dissipation of C: oint x'^T C x' dt from the samples
        v = H.synthesis @ xd
        d_c = float(np.einsum("ji,ik,jk->", v, C, v)) * (2 * np.pi / w) / w_c
        out["omega"].append(w)
        out["zeta"].append(xi / (2.0 * w))
        out["D"].append(d_el + d_c)
        out["ok"].append(sol.converged)
        out["X"].append(X)
    Xs = np.array(out["X"])
    return Backbone(
        method="epmc", mode=mode, amplitude=a_all, omega=np.array(out["omega"]),
        zeta=np.array(out["zeta"]), dissipation=np.array(out["D"]),
        converged=np.array(out["ok"]), stuck_omega=w_l,
        shapes=np.hypot(Xs[:, c1], Xs[:, s1]), harmonics=H, X=Xs,
        level_harmonics=(H.orders,) * a_all.size,
    )
