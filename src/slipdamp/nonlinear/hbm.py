"""Forced response by harmonic balance with arc-length continuation.

For the force f cos(omega t) (plus the system's static load in harmonic 0),
the harmonics X of the periodic response satisfy

    R(X, omega) = S(omega) X + F_nl(X) - F_ext = 0

(S the dynamic stiffness, harmonics.py; F_nl by AFT, aft.py).  The branch is
followed in z = (X / x_ref, omega / |omega_1 - omega_0|) by pseudo-arc-length
continuation: tangent predictor, corrector on R = 0 and t . (z - z_pred) = 0,
each step solved again at its middle and accepted, refused or resized by its
predictor-corrector distance, the turning of the tangent and the chord
errors of the tracked amplitude (continuation.py).  The tangent keeps the
sign of det [dR; t^T] along the branch, and folds are the points where the
frequency turns back; the branch ends with a point solved at omega_1, or
where it turns back past omega_0; each point's
stability is Hill's method (stability.py).  x_ref is the largest linear
(stuck) response over the range, so that the scaled branch has unit size.

After the continuation, each local maximum of the tracked amplitude
A = |X_1| of one coordinate (dA/ds changes sign from + to - between two
points) is located by Brent's method on dA/ds along the branch, each solve
on the arc-length hyperplane of the point before it, to
:data:`PEAK_TOLERANCE` in frequency, and inserted into the branch.  Each
phase resonance (X_1^c = 0 with X_1^s > 0, the response lagging the force by
90 degrees, crossed with the phase lag growing with frequency) is located
the same way and reported, not inserted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from . import aft
from .continuation import (
    CUT,
    DEFAULT_MAX_STEP,
    DEFAULT_POINTS_PER_PEAK,
    SAFETY,
    StepControl,
    accepted,
    chord_bound,
    chord_error,
    corner_turn,
    hermite_chord_error,
    next_step,
    root_on_interval,
    sign_changes,
    step_factor,
    tangent_angle,
    turning_points,
)
from .harmonics import Harmonics
from .newton import solve
from .stability import TOLERANCE, hill
from .system import System

#: the smallest step before the continuation gives up
STEP_MIN = 1e-6
#: correctors slower than this do not let the next step grow
EASY_ITERATIONS = 8
#: frequencies at which the linear response sets the scale x_ref
SCALE_SAMPLES = 400
#: relative frequency tolerance of the located peaks and phase resonances
PEAK_TOLERANCE = 1e-6
#: amplitudes below this fraction of x_ref count as zero in ln A
AMPLITUDE_FLOOR = 1e-12
#: Hill problems above this many unknowns (2 n n_coeff) use the few exponents
#: nearest 0 (shift-invert ARPACK, HILL_SPARSE_EXPONENTS of them): these
#: reveal the fold (saddle-node) instabilities of forced responses
HILL_DENSE_MAX = 2000
HILL_SPARSE_EXPONENTS = 6


@dataclass(frozen=True)
class Peak:
    """A local maximum of the tracked amplitude along the branch."""

    omega: float  #: rad/s
    amplitude: float  #: |X_1| of the tracked coordinate (its unit, m for the beam)
    stable: bool  #: Hill stability there
    index: int  #: its point in the branch


@dataclass(frozen=True)
class PhaseResonance:
    """A point where the tracked coordinate lags the force by 90 degrees."""

    omega: float  #: rad/s
    amplitude: float  #: |X_1| of the tracked coordinate there


@dataclass(frozen=True)
class Branch:
    """A forced-response curve: points along the branch, in order."""

    omega: np.ndarray  #: (n_p,) rad/s
    X: np.ndarray  #: (n_p, n_coeff, n) harmonics
    stable: np.ndarray  #: (n_p,) bool
    folds: np.ndarray  #: indices of the points next to a fold: where omega turns back
    harmonics: Harmonics
    force: np.ndarray  #: (n,) amplitude of the force f cos(omega t) (N)
    track: int = 0  #: the coordinate whose amplitude steers the steps and gives the peaks
    peaks: tuple[Peak, ...] = ()
    phase_resonances: tuple[PhaseResonance, ...] = ()

    def amplitude(self, dof: int, harmonic: int = 1) -> np.ndarray:
        """|X_h| of coordinate ``dof`` along the branch."""
        return self.harmonics.amplitude(self.X[:, :, dof].T, harmonic)


def _stable(system: System, H: Harmonics, omega: float, Jz: np.ndarray, x_ref: float,
            bordered) -> bool:
    """Hill stability of a branch point.

    ``Jz`` is dR/dz at the point (z = (X / x_ref, omega / omega_0)), so
    dR/dX = Jz[:, :N] / x_ref; ``bordered`` the LU of [Jz; t], which the
    tangent needs anyway and from which the large problems' solves come.
    """
    n, nc = system.n, H.n_coeff
    N = n * nc
    if 2 * N <= HILL_DENSE_MAX:
        return hill(system.M, system.C, H, omega, Jz[:, :N] / x_ref).stable
    # the exponents nearest 0 of the pencil A - lambda B, A = [[0, I], [-J, -D1]],
    # B = diag(I, D2) (stability.py): the largest mu = 1 / lambda of A^-1 B, with
    # A^-1 [b1; b2] = [-J^-1 (b2 + D1 b1); b1]
    M, C = system.M, system.C
    nabla2 = 2.0 * H.derivative(omega)
    j_inv = _bordered_inverse(bordered, Jz[:, N])

    def a_inv_b(v):
        b1 = v[:N].reshape(nc, n)
        rhs = (v[N:].reshape(nc, n) + nabla2 @ b1) @ M  # D2 v2 + 2 (Nabla (x) M) v1
        if C is not None:
            rhs += b1 @ C
        return np.concatenate([-x_ref * j_inv(rhs.ravel()), v[:N]])

    op = spla.LinearOperator((2 * N, 2 * N), matvec=a_inv_b, dtype=float)
    mu = spla.eigs(op, k=HILL_SPARSE_EXPONENTS, which="LM", return_eigenvectors=False)
    lam = 1.0 / mu[np.abs(mu) > 0]
    return bool(np.all(lam.real <= TOLERANCE * omega))


def _bordered_inverse(lu, j_w: np.ndarray):
    """b -> J_X^-1 b from the LU of the bordered B = [[J_X, j_w], [t_X, t_w]].

    With B [y; eta] = [b; 0]: J_X y = b - j_w eta, so J_X^-1 b = y + eta c with
    c = J_X^-1 j_w = y_w / (1 - eta_w), B [y_w; eta_w] = [j_w; 0].
    """
    def bsolve(b):
        yb = sla.lu_solve(lu, np.append(b, 0.0), check_finite=False)
        return yb[:-1], yb[-1]

    y_w, eta_w = bsolve(j_w)
    c = y_w / (1.0 - eta_w)  # eta_w = 1 only where J_X is singular (a fold)

    def j_inv(b):
        y, eta = bsolve(b)
        return y + eta * c

    return j_inv


def _det_sign(lu) -> float:
    """Sign of the determinant from scipy's LU factors."""
    d, piv = lu
    swaps = np.count_nonzero(piv != np.arange(piv.size))
    return float(np.prod(np.sign(np.diag(d))) * (-1.0) ** swaps)


class _NotLocated(Exception):
    """A corrector failed while locating a peak or phase resonance."""


@dataclass
class _Point:
    """A converged point of the continuation."""

    z: np.ndarray  #: scaled unknowns
    J: np.ndarray  #: dR/dz there
    t: np.ndarray  #: unit tangent, oriented along the branch
    lu: tuple  #: LU of [J; t_prev] (the bordered matrix of the tangent)
    stable: bool = True


def hbm_frf(system: System, force, omega_range, harmonics=3, n_time: int | None = None,
            max_points: int = 2000, stability: bool = True, progress=None, *,
            max_step: float = DEFAULT_MAX_STEP,
            points_per_peak: float = DEFAULT_POINTS_PER_PEAK,
            track: int | None = None,
            peak_tolerance: float = PEAK_TOLERANCE,
            step_control: StepControl | None = None) -> Branch:
    """The forced response to ``force`` cos(omega t) over ``omega_range`` (rad/s).

    Solves R(X, omega) = S(omega) X + F_nl(X) - F_ext = 0 along the branch
    (module docstring).

    Parameters
    ----------
    system : System
    force : (n,) array
        Amplitudes f of the force f cos(omega t) (N).
    omega_range : (float, float)
        First and last frequency (rad/s), positive and different; the branch
        runs downwards when the second is below the first.
    harmonics : int or Harmonics
        0..H, or a harmonic set holding 1 (and 0 when there is a static load).
    n_time : int, optional
        AFT samples per period (harmonics.py default).
    max_points : int
        Points before the continuation stops (the branch is then incomplete).
    stability : bool
        Hill stability of every point (else all are marked stable).
    progress : callable, optional
        ``progress(omega, n_points)`` after each point.
    max_step : float
        Largest arc-length step in the scaled unknowns (band and largest
        linear response of unit length); default
        :data:`~slipdamp.nonlinear.continuation.DEFAULT_MAX_STEP` = 0.1.
    points_per_peak : float
        Points across the half-power band of a resonance peak, >= 2: the chord
        of two points stays within 1 / (2 N^2) of the curve in ln A; default
        :data:`~slipdamp.nonlinear.continuation.DEFAULT_POINTS_PER_PEAK` = 12
        (0.35 %).
    track : int, optional
        The coordinate whose first-harmonic amplitude is tracked (chord error,
        peaks, phase resonance); default that of the largest |force|.
    peak_tolerance : float
        Relative frequency tolerance of the located peaks and phase
        resonances (default :data:`PEAK_TOLERANCE`).
    step_control : StepControl, optional
        All the step control's settings (continuation.py), in place of
        ``max_step`` and ``points_per_peak``.

    Returns
    -------
    Branch
        The points, their stability, the folds, the peaks (inserted into the
        points) and the phase resonances.
    """
    H = harmonics if isinstance(harmonics, Harmonics) else Harmonics.of(harmonics, n_time)
    if 1 not in H.orders:
        raise ValueError("hbm_frf: harmonic 1 must be in the harmonic set")
    n, nc = system.n, H.n_coeff
    fvec = np.asarray(force, dtype=float)
    if fvec.shape != (n,):
        raise ValueError(f"hbm_frf: force must be an {n}-vector")
    w0, w1 = (float(w) for w in omega_range)
    if not (w0 > 0 and w1 > 0 and w0 != w1):
        raise ValueError("hbm_frf: omega_range must be two different positive frequencies")
    if step_control is not None:
        control = step_control
    else:
        try:
            control = StepControl(max_step=float(max_step),
                                  points_per_peak=float(points_per_peak))
        except ValueError as exc:
            raise ValueError(f"hbm_frf: {exc}") from None
    track = int(np.argmax(np.abs(fvec))) if track is None else int(track)
    if not 0 <= track < n:
        raise ValueError(f"hbm_frf: track must be a coordinate 0..{n - 1}, got {track}")
    if not (np.isfinite(peak_tolerance) and peak_tolerance > 0):
        raise ValueError(f"hbm_frf: peak_tolerance must be positive, got {peak_tolerance!r}")
    M, K, C = system.M, system.K, system.C
    x_st, _, KT = system.static_equilibrium()
    if not H.has_zero and np.any(x_st):
        raise ValueError("hbm_frf: the system has a static load; include harmonic 0")
    c1, s1 = H.index(1)
    F_ext = np.zeros((nc, n))
    F_ext[c1] = fvec
    if H.has_zero:
        F_ext[0] = system.static_force

    # scale: the largest stuck linear response over the range
    Cl = C if C is not None else np.zeros_like(M)
    x_ref = 0.0
    for w in np.linspace(min(w0, w1), max(w0, w1), SCALE_SAMPLES):
        Z = KT - w * w * M + 1j * w * Cl
        x_ref = max(x_ref, np.abs(np.linalg.solve(Z, fvec)).max())
    x_ref = max(x_ref, 1e-300)
    f_ref = max(np.abs(fvec).max(), np.abs(system.static_force).max(), 1e-300)
    N = nc * n
    scale = np.append(np.full(N, f_ref), 1.0)
    ic, is_ = c1 * n + track, s1 * n + track  # the tracked first harmonic in z

    w_scale = abs(w1 - w0)  # z_N = omega / w_scale: the band has unit length

    def residual(z, jacobian=True):
        X = z[:N].reshape(nc, n) * x_ref
        w = z[N] * w_scale
        S = H.dynamic_stiffness(M, C, K, w)
        r_nl = aft.evaluate(system, H, X, jacobian)
        r = S @ X.ravel() + r_nl.F.ravel() - F_ext.ravel()
        if not jacobian:
            return r, None
        Jz = np.empty((N, N + 1))
        Jz[:, :N] = (S + r_nl.J) * x_ref
        Jz[:, N] = (H.dynamic_stiffness_domega(M, C, K, w) @ X.ravel()) * w_scale
        return r, Jz

    def at_frequency(w, y0):
        """The solution at the fixed frequency w from the scaled harmonics y0."""
        zw = w / w_scale

        def fixed(y, jacobian):
            r, Jz = residual(np.append(y, zw), jacobian)
            return r, (None if Jz is None else Jz[:, :N])

        sol = solve(fixed, y0, f_ref)
        return np.append(sol.z, zw), sol.converged

    def on_plane(anchor, t, sigma, z0):
        """The solution on the hyperplane t . (z - anchor) = sigma, from z0."""

        def corrector(y, jacobian):
            r, J = residual(y, jacobian)
            return (np.append(r, t @ (y - anchor) - sigma),
                    None if J is None else np.vstack([J, t]))

        return solve(corrector, z0, scale)

    direction = np.sign(w1 - w0)
    orientation = [0.0]

    def tangent(J, t_prev):
        """Unit null vector of J, with sign(det [J; t]) kept along the branch.

        det [J; v] is linear in v and its cofactor vector lies along the null
        vector, so sign(det [J; t]) = sign(det [J; t_prev]) sign(t_prev . t):
        keeping it constant follows the branch through folds, where t_prev . t
        alone can flip the direction after a step across a sharp fold.
        """
        prev = t_prev if t_prev is not None else np.eye(N + 1)[N] * direction
        lu = sla.lu_factor(np.vstack([J, prev]), check_finite=False)
        rhs = np.zeros(N + 1)
        rhs[-1] = 1.0
        tv = sla.lu_solve(lu, rhs, check_finite=False)  # prev . tv = 1
        tv /= np.linalg.norm(tv)
        sign = _det_sign(lu)
        if t_prev is None:
            orientation[0] = sign
        elif sign != orientation[0]:
            tv = -tv
        return tv, lu

    a_floor = AMPLITUDE_FLOOR

    def uv(z):
        """(omega, A) of the tracked amplitude (scaled)."""
        return z[N], max(float(np.hypot(z[ic], z[is_])), a_floor)

    def duv(p):
        """(d omega / ds, dA / ds) at a point (scaled)."""
        yc, ys = p.z[ic], p.z[is_]
        return p.t[N], (yc * p.t[ic] + ys * p.t[is_]) / max(float(np.hypot(yc, ys)), a_floor)

    def stable_at(p):
        return _stable(system, H, p.z[N] * w_scale, p.J, x_ref, p.lu) if stability else True

    def point(z, J, t_prev):
        t, lu = tangent(J, t_prev)
        return _Point(z, J, t, lu)

    # first point at omega_0 from the stuck linear response
    Z = KT - w0 * w0 * M + 1j * w0 * Cl
    xl = np.linalg.solve(Z, fvec)
    X0 = np.zeros((nc, n))
    if H.has_zero:
        X0[0] = x_st
    X0[c1], X0[s1] = xl.real, -xl.imag
    z, ok = at_frequency(w0, X0.ravel() / x_ref)
    if not ok:
        raise RuntimeError(f"hbm_frf: no solution at the first frequency {w0:.6g} rad/s")
    p = point(z, residual(z)[1], None)
    p.stable = stable_at(p)
    pts = [p]
    if progress is not None:
        progress(w0, 1)
    ds = control.first_step
    at_end = False
    while len(pts) < max_points and not at_end:
        p = pts[-1]
        w = p.z[N] * w_scale
        if len(pts) > 1 and (w - w0) * direction < 0:
            break  # turned back past the start
        refused = (None, None)  # (turning, step) of the last refused try from p
        while True:
            z_pred = p.z + ds * p.t
            sol = on_plane(p.z, p.t, ds, z_pred)
            mid = None
            if sol.converged and not control.adaptive:
                q, f = point(sol.z, sol.jacobian[:N], p.t), 1.0
                break
            if sol.converged:
                q = point(sol.z, sol.jacobian[:N], p.t)
                z_h = 0.5 * (p.z + q.z) + ds * (p.t - q.t) / 8  # the Hermite midpoint
                sol_m = on_plane(p.z, p.t, 0.5 * ds, z_h)
            if sol.converged and sol_m.converged:
                mid = point(sol_m.z, sol_m.jacobian[:N], p.t)
                p0, pm, p1 = uv(p.z), uv(mid.z), uv(q.z)
                chord = chord_error(p0, pm, p1)
                bound = chord_bound(control, chord, uv(z_h), pm, p0, p1)
                T0, Tm, T1 = (duv(r) for r in (p, mid, q))
                half = max(hermite_chord_error(p0, pm, T0, Tm, 0.5 * ds),
                           hermite_chord_error(pm, p1, Tm, T1, 0.5 * ds))
                turn = tangent_angle(p.t, q.t)
                f = step_factor(control, float(np.linalg.norm(q.z - z_pred)),
                                0.0 if corner_turn(turn, refused[0], ds, refused[1]) else turn,
                                chord, bound, half)
                if accepted(control, f, chord, bound, ds, half):
                    break
                refused = (turn, ds)
                ds /= min(max(f, 1.0 / SAFETY), CUT)
            else:
                ds *= 0.5
            if ds < STEP_MIN:
                raise RuntimeError(f"hbm_frf: continuation stalled at {w:.6g} rad/s")
        new = [q] if mid is None else [mid, q]
        if (q.z[N] * w_scale - w1) * direction >= 0:  # past the end: the point at omega_1
            if mid is not None and (mid.z[N] * w_scale - w1) * direction >= 0:
                new = [mid]  # the midpoint is past the end already
            last = new[-2] if len(new) > 1 else p
            past = new[-1]
            frac = (w1 / w_scale - last.z[N]) / (past.z[N] - last.z[N])
            y0 = last.z[:N] + frac * (past.z[:N] - last.z[:N])
            z_end, ok = at_frequency(w1, y0)
            if ok:
                new[-1] = point(z_end, residual(z_end)[1], last.t)
            at_end = True
        for q in new:
            q.stable = stable_at(q)
            pts.append(q)
        if progress is not None:
            progress(pts[-1].z[N] * w_scale, len(pts))
        ds = next_step(control, ds, f, sol.iterations <= EASY_ITERATIONS)

    # ---- the peaks and phase resonances, located along the branch
    def along(j):
        """sigma -> the point on the hyperplane of point j at sigma, and sigma_hi."""
        a, b = pts[j], pts[j + 1]
        hi = float(a.t @ (b.z - a.z))
        cache = {}

        def at(sigma):
            if sigma not in cache:
                z0 = a.z + (sigma / hi) * (b.z - a.z)
                sol = on_plane(a.z, a.t, sigma, z0)
                if not sol.converged:
                    raise _NotLocated
                cache[sigma] = point(sol.z, sol.jacobian[:N], a.t)
            return cache[sigma]

        return at, hi

    def slope(p):
        """dA/ds of the tracked amplitude (scaled) along the branch."""
        return duv(p)[1]

    def xtol_of(j):
        """sigma tolerance for peak_tolerance in omega: d omega = w_scale t_N d sigma."""
        t_n = max(abs(pts[j].t[N]), abs(pts[j + 1].t[N]), 1e-3)
        return peak_tolerance * pts[j].z[N] / t_n / 4

    g_peak = np.array([slope(p) for p in pts])
    peak_points = []
    for j in sign_changes(g_peak):
        if not g_peak[j] > 0:
            continue  # a minimum
        at, hi = along(j)
        try:
            sigma = root_on_interval(lambda s, at=at: slope(at(s)), hi, xtol_of(j),
                                     g_peak[j], g_peak[j + 1])
        except _NotLocated:  # a corrector failed inside: the larger of the two points
            sigma = 0.0 if uv(pts[j].z)[1] >= uv(pts[j + 1].z)[1] else hi
        if 0.0 < sigma < hi:
            q = at(sigma)
            q.stable = stable_at(q)
            peak_points.append((j, q, True))
        else:  # on a point already there
            peak_points.append((j, pts[j] if sigma == 0.0 else pts[j + 1], False))
    phase = []
    xc = np.array([p.z[ic] for p in pts])
    for j in sign_changes(xc):
        a, b = pts[j], pts[j + 1]
        lagging = (xc[j] - xc[j + 1]) * (b.z[N] - a.z[N]) > 0  # X_c falls as omega grows
        if not (lagging and a.z[is_] > 0 and b.z[is_] > 0):
            continue
        at, hi = along(j)
        try:
            sigma = root_on_interval(lambda s, at=at: at(s).z[ic], hi, xtol_of(j), xc[j],
                                     xc[j + 1])
            q = at(sigma) if 0 < sigma < hi else (a if sigma == 0 else b)
        except _NotLocated:  # a corrector failed inside: the nearer of the two points
            q = a if abs(xc[j]) <= abs(xc[j + 1]) else b
        phase.append(PhaseResonance(float(q.z[N] * w_scale),
                                    float(np.hypot(q.z[ic], q.z[is_]) * x_ref)))
    # insert the peaks, from the last
    for j, q, new in reversed(peak_points):
        if new:
            pts.insert(j + 1, q)
    index = {id(p): i for i, p in enumerate(pts)}
    peaks = [Peak(float(q.z[N] * w_scale), float(np.hypot(q.z[ic], q.z[is_]) * x_ref),
                  bool(q.stable), index[id(q)]) for _, q, _ in peak_points]
    omega = np.array([p.z[N] * w_scale for p in pts])
    return Branch(
        omega=omega,
        X=np.array([p.z[:N].reshape(nc, n) * x_ref for p in pts]),
        stable=np.array([p.stable for p in pts], dtype=bool),
        folds=turning_points(omega),
        harmonics=H,
        force=fvec,
        track=track,
        peaks=tuple(peaks),
        phase_resonances=tuple(phase),
    )
