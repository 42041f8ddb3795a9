"""The number of harmonics chosen by the convergence of the figure a user reads.

A harmonic-balance result is a function of its harmonic set.  The hysteretic
forces of friction have kinks, so their harmonics decay slowly, and one
harmonic of the force near another mode's frequency can move a damping ratio
by several per cent at any H (docs/nonlinear.md, "Convergence in
harmonics").  Instead of a fixed H, the set is raised until the quantity of
interest v (a nonlinear mode's peak damping ratio, a forced response's peak
amplitude) settles:

    sets    H_0 = 0..h_start,  H_k = H_(k-1) + the next H_STEP harmonics,
    e_k     |v(H_k) - v(H_(k-1))| / max(|v(H_k)|, |v(H_(k-1))|),
    stop    e_k <= tol   or   h_max reached,

each solve starting from the previous one (:func:`choose_harmonics`).  The
chosen set is the last one, and the estimated truncation error is the last
relative change e_k.

The even harmonics (2, 4, ...) vanish when the interface stays shut and the
loop is symmetric (the micro-slip of a clamped debond: a Masing loop about
its static offset), and then only cost.  A set is raised by odd harmonics only
(0, 1, 3, 5, ...) when the even harmonics of the solution at the first set
carry less than :data:`EVEN_NEGLIGIBLE` of the mass-norm content of the odd
harmonics above 1 (:func:`even_ratio`): the next sets are then 0, 1, 3, 5,
.. (harmonic 2 of the first set dropped as well), which cost about
(n_coeff ratio)^3 less to factorise: 0, 1, 3, .., 11 has 13 coefficients
against 23 for 0..11, and 0, 1, 3, 5 as many as 0..3.

The ladder does not stop before harmonic :data:`H_MIN`: two sets can agree
by chance when a harmonic neither holds matters.

For a backbone (:func:`adaptive_epmc`): the whole backbone is traced at
0..h_start; the level of largest damping ratio is raised by the ladder
above, which changes its damping ratio by the factor f, and each of its two
neighbours whose damping ratio lies within max(|1 - f|, 2 tol) of the
peak's before the ladder is solved at the set the ladder chose (the peak of
a richer set can lie one level over: a neighbour whose own correction
differs from the peak's by less than the peak's correction cannot overtake
it otherwise).  If the largest damping ratio is then
at a level the ladder has not raised, that level is raised too (at most
``max_refined`` ladders).  Every other level keeps 0..h_start; the backbone
records each level's set and the error estimate of the ladder that set it
(nan for the levels left at 0..h_start).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .epmc import Backbone, Start, epmc, map_harmonics
from .harmonics import Harmonics
from .system import System

#: the first set 0..H_START
H_START = 3
#: harmonics added per rung of the ladder
H_STEP = 2
#: the highest harmonic tried
H_MAX = 15
#: the ladder does not stop below this highest harmonic: two sets can agree by chance
#: (transverse-20's B2 one level below its peak: 0..3 and 0, 1, 3, 5 within 0.16 %,
#: harmonics 0..11 1.3 % lower)
H_MIN = 7
#: relative change of the quantity between two rungs at which it is converged; the
#: measured peak damping ratios then lie within 0.3 % of harmonics 0..11
#: (docs/nonlinear.md)
TOLERANCE = 0.005
#: even harmonics below this fraction of the odd ones' content are left out of the
#: richer sets (module docstring; measured 0.013 at transverse-20's B1 peak, where
#: leaving them out changes zeta by 0.08 %)
EVEN_NEGLIGIBLE = 0.05
#: ladders per backbone at most
MAX_REFINED = 4


class Rung(NamedTuple):
    """One solve of the ladder."""

    harmonics: Harmonics
    value: float  #: the controlled quantity v
    state: object  #: what the next solve starts from (the solver's own type)
    even: float  #: even_ratio of the solution (nan: unknown, keep the even harmonics)


class HarmonicChoice(NamedTuple):
    """The outcome of :func:`choose_harmonics`."""

    harmonics: Harmonics  #: the chosen (last) set
    value: float  #: v there
    error: float  #: the last relative change e_k (module docstring; nan: one rung only)
    converged: bool  #: error <= tol
    rungs: tuple[Rung, ...]  #: every solve, the first set first


def next_set(H: Harmonics, odd: bool, step: int = H_STEP, n_time: int | None = None) -> Harmonics:
    """The set after ``H``: its harmonics and the next ``step`` ones, or when ``odd``
    the odd harmonics up to the new top (the even ones above 0 left out); harmonic
    0 kept if ``H`` has it.

    Parameters
    ----------
    H : Harmonics
        The current set.
    odd : bool
        Add odd harmonics only.
    step : int
        Harmonics added: h_max grows by ``step``.
    n_time : int, optional
        AFT samples of the new set (default harmonics.py).

    Returns
    -------
    Harmonics
    """
    top = H.orders[-1] + step
    if odd:
        orders = [0] * H.has_zero + list(range(1, top + 1, 2))
    else:
        orders = sorted(set(H.orders) | set(range(H.orders[-1] + 1, top + 1)))
    return Harmonics.of(orders, n_time)


def even_ratio(H: Harmonics, X: np.ndarray, M: np.ndarray) -> float:
    """max_(even h >= 2) ||X_h||_M / max_(odd h >= 3) ||X_h||_M of the coefficients X.

    0 when the set has no even harmonic above 0; inf when it has no odd one above 1.
    ||X_h||_M^2 = X_h^c . M X_h^c + X_h^s . M X_h^s.
    """

    def norm(h):
        c, s = H.index(h)
        return float(np.sqrt(X[c] @ M @ X[c] + X[s] @ M @ X[s]))

    even = [norm(h) for h in H.positive if h % 2 == 0]
    odd = [norm(h) for h in H.positive if h % 2 and h > 1]
    if not even:
        return 0.0
    top = max(odd) if odd else 0.0
    return max(even) / top if top > 0 else (0.0 if max(even) == 0 else np.inf)


def _change(v: float, v0: float) -> float:
    if v == v0:
        return 0.0
    return abs(v - v0) / max(abs(v), abs(v0))


def choose_harmonics(solve: Callable[[Harmonics, Rung], Rung | None], first: Rung,
                     tol: float = TOLERANCE, h_max: int = H_MAX,
                     n_time: int | None = None, h_min: int | None = None) -> HarmonicChoice:
    """Raise the harmonic set from ``first`` until the quantity settles (module docstring).

    Parameters
    ----------
    solve : callable
        ``solve(H, previous)`` solves at the set ``H`` starting from the rung
        ``previous`` and returns its :class:`Rung`, or None when the solve fails
        (the ladder stops at the last rung solved).
    first : Rung
        The solution at the first set.
    tol : float
        Relative change at which v is converged.
    h_max : int
        The highest harmonic tried.
    n_time : int, optional
        AFT samples of every new set (default harmonics.py).
    h_min : int, optional
        The ladder does not stop below this highest harmonic (default
        :data:`H_MIN`).

    Returns
    -------
    HarmonicChoice
    """
    h_min = H_MIN if h_min is None else h_min
    if not tol > 0:
        raise ValueError(f"tol must be positive, got {tol}")
    rungs = [first]
    while rungs[-1].harmonics.orders[-1] + H_STEP <= h_max:
        last = rungs[-1]
        odd = bool(np.isfinite(last.even)) and last.even < EVEN_NEGLIGIBLE
        H = next_set(last.harmonics, odd, n_time=n_time)
        r = solve(H, last)
        if r is None:
            break
        rungs.append(r)
        if _change(r.value, last.value) <= tol and H.orders[-1] >= min(h_min, h_max):
            break
    error = _change(rungs[-1].value, rungs[-2].value) if len(rungs) > 1 else float("nan")
    return HarmonicChoice(rungs[-1].harmonics, rungs[-1].value, error,
                          bool(error <= tol), tuple(rungs))


def adaptive_epmc(system: System, mode: int = 0, amplitudes=(1e-6,), h_start: int = H_START,
                  tol: float = TOLERANCE, h_max: int = H_MAX, n_time: int | None = None,
                  max_refined: int = MAX_REFINED) -> Backbone:
    """The EPMC backbone with the harmonics chosen where the damping peaks (module docstring).

    Parameters
    ----------
    system : System
    mode : int
        Index among the stuck linear modes.
    amplitudes : array
        Modal amplitudes (kg^0.5 m), positive and ascending.
    h_start : int
        The scanning set 0..h_start.
    tol : float
        Relative change of the damping ratio at which a level is converged.
    h_max : int
        The highest harmonic tried.
    n_time : int, optional
        AFT samples of every set (default harmonics.py per set).
    max_refined : int
        Ladders at most.

    Returns
    -------
    Backbone
        ``harmonics`` the union of the sets used (X laid onto it, absent
        harmonics zero), ``level_harmonics`` each level's set, ``zeta_error``
        the estimate of the ladder that set each level (nan where 0..h_start).
    """
    if h_max < h_start:
        raise ValueError(f"h_max {h_max} is below h_start {h_start}")
    scan = epmc(system, mode=mode, amplitudes=amplitudes, harmonics=h_start, n_time=n_time)
    n_a = scan.amplitude.size
    M = system.M
    omega, zeta, D = scan.omega.copy(), scan.zeta.copy(), scan.dissipation.copy()
    ok = scan.converged.copy()
    sets: list[Harmonics] = [scan.harmonics] * n_a
    Xs: list[np.ndarray] = list(scan.X)
    err = np.full(n_a, np.nan)
    laddered: set[int] = set()

    def current(k: int) -> Rung:
        """Level k as it stands, as a rung to start from."""
        w = float(omega[k])
        return Rung(sets[k], float(zeta[k]),
                    (Start(sets[k], Xs[k], w, 2.0 * w * float(zeta[k])), None),
                    even_ratio(sets[k], Xs[k], M))

    def solve_level(k: int, H: Harmonics, prev: Rung) -> Rung | None:
        b = epmc(system, mode=mode, amplitudes=scan.amplitude[k : k + 1], harmonics=H,
                 start=prev.state[0])
        if not b.converged[0]:
            return None
        Hb, X, w = b.harmonics, b.X[0], float(b.omega[0])
        return Rung(Hb, float(b.zeta[0]), (Start(Hb, X, w, 2.0 * w * float(b.zeta[0])), b),
                    even_ratio(Hb, X, M))

    def keep(k: int, r: Rung, e: float) -> None:
        b = r.state[1]
        if b is not None:
            sets[k], Xs[k] = b.harmonics, b.X[0]
            omega[k], zeta[k], D[k] = b.omega[0], b.zeta[0], b.dissipation[0]
        err[k] = e

    while len(laddered) < max_refined:
        cand = np.where(ok, zeta, -np.inf)
        k = int(np.argmax(cand))
        if k in laddered or not np.isfinite(cand[k]):
            break
        z_before = float(zeta[k])
        choice = choose_harmonics(lambda H, prev, k=k: solve_level(k, H, prev), current(k),
                                  tol, h_max, n_time)
        laddered.add(k)
        keep(k, choice.rungs[-1], choice.error)
        # the neighbours at the chosen set, where they may overtake: within the peak's own
        # correction |1 - f| (at least 2 tol) of its value before the ladder
        f = float(zeta[k]) / z_before if z_before else 1.0
        reach = z_before * (1.0 - max(abs(1.0 - f), 2.0 * tol))
        for j in (k - 1, k + 1):
            if (0 <= j < n_a and ok[j] and j not in laddered and sets[j] != choice.harmonics
                    and zeta[j] >= reach):
                r = solve_level(j, choice.harmonics, current(j))
                if r is not None:
                    keep(j, r, choice.error)
    union = Harmonics.of(sorted(set().union(*(H.orders for H in sets))), n_time)
    X_all = np.array([map_harmonics(X, H, union) for X, H in zip(Xs, sets, strict=True)])
    c1, s1 = union.index(1)
    return Backbone(
        method="epmc", mode=mode, amplitude=scan.amplitude, omega=omega, zeta=zeta,
        dissipation=D, converged=ok, stuck_omega=scan.stuck_omega,
        shapes=np.hypot(X_all[:, c1], X_all[:, s1]), harmonics=union, X=X_all,
        level_harmonics=tuple(H.orders for H in sets), zeta_error=err,
    )


def choose_frf_harmonics(frf: Callable[[Harmonics], object], dof: int, M: np.ndarray,
                         h_start: int = H_START, tol: float = TOLERANCE, h_max: int = H_MAX,
                         n_time: int | None = None) -> tuple[HarmonicChoice, object]:
    """Raise a forced response's harmonics until its peak amplitude at ``dof`` settles.

    v = max over the branch of the first-harmonic amplitude |X_1| of coordinate
    ``dof``; the ladder is that of :func:`choose_harmonics`, each rung a whole
    branch traced by ``frf`` (odd harmonics only above ``h_start`` when the even
    ones of the peak point are negligible, :func:`even_ratio`).

    Parameters
    ----------
    frf : callable
        ``frf(H)`` traces the branch at the harmonic set ``H`` and returns it
        (a :class:`~slipdamp.nonlinear.hbm.Branch`: ``omega``, ``X``,
        ``harmonics``, ``amplitude(dof)``), e.g.
        ``lambda H: hbm_frf(system, force, band, harmonics=H)``; it may raise
        RuntimeError, which stops the ladder at the last branch traced.
    dof : int
        The coordinate whose peak amplitude is converged (the load point).
    M : ndarray (n, n)
        Mass matrix (the norm of :func:`even_ratio`).
    h_start, tol, h_max, n_time
        As :func:`choose_harmonics`; the first set is 0..h_start.

    Returns
    -------
    (HarmonicChoice, Branch)
        The choice (value: the peak amplitude (m); error: its last relative
        change) and the branch at the chosen set.
    """

    def rung(br) -> Rung:
        amp = br.amplitude(dof)
        k = int(np.argmax(amp))
        return Rung(br.harmonics, float(amp[k]), br, even_ratio(br.harmonics, br.X[k], M))

    def solve(H, prev):
        try:
            return rung(frf(H))
        except RuntimeError:
            return None

    first = rung(frf(Harmonics.of(h_start, n_time)))
    choice = choose_harmonics(solve, first, tol, h_max, n_time)
    return choice, choice.rungs[-1].state
