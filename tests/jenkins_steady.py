"""The periodic steady state of a Jenkins oscillator by time integration (a
reference independent of the harmonic-balance code).

    x'' + c x' + k x + f_J = f cos(omega t),  m = 1,

f_J the force of a spring kt in series with a Coulomb slider of slip force fs:
stick, f_J' = kt x' while |f_J| < fs; slip, f_J = +-fs until the velocity
reverses.  Each phase is integrated by scipy's DOP853 (rtol 1e-10) with event
location of the switch; the steady state is the fixed point of the map over
one period from a phase where the slider sticks (the smallest |f_J| of the
last of a few warm-up periods from rest), found by Newton's method with a
difference Jacobian and least-squares steps (shooting; a slider that sticks
throughout leaves its offset free, a null direction of the Jacobian), and its
first harmonic is the Fourier
projection of the steady period on 1024 samples.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

RTOL, ATOL = 1e-10, 1e-12


class Oscillator(NamedTuple):
    """k (N/m), kt (N/m), fs (N), c (N s/m), f (N); the mass is 1 kg."""

    k: float
    kt: float
    fs: float
    c: float
    f: float


def _one_period(osc, omega, t0, y0):
    """Integrate from t0 over one period from y0 = (x, v, f_J) with |f_J| < fs (stick).

    Returns the state at t0 + T and the pieces (t_a, t_b, dense solution of the state).
    """
    k, kt, fs, c, f = osc
    T = 2 * np.pi / omega
    t_end = t0 + T

    def stick(t, y):
        return [y[1], f * np.cos(omega * t) - c * y[1] - k * y[0] - y[2], kt * y[1]]

    def slip(t, y):
        return [y[1], f * np.cos(omega * t) - c * y[1] - k * y[0] - y[2], 0.0]

    def to_pos(t, y):
        return y[2] - fs

    def to_neg(t, y):
        return y[2] + fs

    def reversal(t, y):
        return y[1]

    to_pos.terminal, to_pos.direction = True, 1
    to_neg.terminal, to_neg.direction = True, -1
    reversal.terminal = True
    t, y, mode, pieces = t0, np.array(y0, dtype=float), 0, []  # mode 0 stick, +-1 slip
    while t < t_end - 1e-14 * T:
        if mode == 0:
            sol = solve_ivp(stick, (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL,
                            events=[to_pos, to_neg], dense_output=True)
        else:
            reversal.direction = -mode
            sol = solve_ivp(slip, (t, t_end), y, method="DOP853", rtol=RTOL, atol=ATOL,
                            events=[reversal], dense_output=True)
        pieces.append((t, sol.t[-1], sol.sol))
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:  # a switch
            if mode == 0:
                mode = 1 if sol.t_events[0].size else -1
                y[2] = mode * fs
            else:
                mode, y[1] = 0, 0.0
    return y, pieces


def _sample(pieces, tt):
    """The state (3, len(tt)) at the times tt from the pieces of _one_period."""
    out = np.empty((3, tt.size))
    for a, b, piece in pieces:
        m = (tt >= a) & (tt <= b)
        if m.any():
            out[:, m] = piece(tt[m])
    return out


def steady_first_harmonic(osc: Oscillator, omega: float, warmup: int = 8,
                          tol: float = 1e-11) -> tuple[float, float]:
    """|X_1| of the periodic steady state at ``omega`` by time integration and shooting.

    ``warmup`` periods from rest, then Newton's method on P(y) - y = 0, P the map
    over one period from the phase of the last warm-up period's smallest |f_J|
    (mid-stick, so that the map is smooth there), its Jacobian by differences and
    the step by least squares.  Returns (|X_1|, the relative fixed-point residual);
    the caller checks the residual.
    """
    T = 2 * np.pi / omega
    y = np.zeros(3)
    t = 0.0
    for _ in range(warmup):
        y, pieces = _one_period(osc, omega, t, y)
        t += T
    # the section: the smallest |f_J| of the last warm-up period (in stick)
    ts = np.linspace(t - T, t, 2001)
    t_s = float(ts[np.argmin(np.abs(_sample(pieces, ts)[2]))])
    y = _sample(pieces, np.array([t_s]))[:, 0]
    if not abs(y[2]) < osc.fs:
        raise RuntimeError(f"steady_first_harmonic: no stick phase at {omega} rad/s")

    def P(y0):
        return _one_period(osc, omega, t_s, y0)[0]

    scale = np.array([max(abs(y[0]), 1e-3), max(abs(y[1]), 1e-3), osc.fs])
    res = np.inf
    for _ in range(20):
        r = P(y) - y
        res = float(np.max(np.abs(r) / scale))
        if res < tol:
            break
        Jm = np.empty((3, 3))
        for k in range(3):
            h = 1e-7 * scale[k]
            yp = y.copy()
            yp[k] += h
            Jm[:, k] = (P(yp) - yp - r) / h
        # least squares: where the slider sticks throughout, its offset is free (a
        # family of periodic solutions), and J has a null direction
        y = y - np.linalg.lstsq(Jm, r, rcond=1e-10)[0]
    _, pieces = _one_period(osc, omega, t_s, y)
    n = 1024
    tt = t_s + np.arange(n) * T / n
    x = _sample(pieces, tt)[0]
    c1 = 2 / n * np.sum(x * np.cos(omega * tt))
    s1 = 2 / n * np.sum(x * np.sin(omega * tt))
    return float(np.hypot(c1, s1)), res
