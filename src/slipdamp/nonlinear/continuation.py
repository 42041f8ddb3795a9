"""Step control of a pseudo-arc-length continuation, and the roots of a function
along the traced branch (peaks, phase resonance).

The branch z(s) (s its arc length in the scaled unknowns of the caller) is
traced by a tangent predictor z_p = z_0 + ds t_0 and a corrector onto R = 0
and t_0 . (z - z_p) = 0.  Each corrected step is solved once more at its
middle (on the hyperplane t_0 . (z - z_0) = ds / 2, from the cubic Hermite
midpoint (z_0 + z_1) / 2 + ds (t_0 - t_1) / 8) and judged by four errors:

* the predictor-corrector distance d = ||z_c - z_p|| ~ kappa ds^2 / 2 against
  d_0 = :attr:`StepControl.pc_distance`;
* the turning of the tangent, alpha = angle(t_0, t_1) ~ kappa ds, against
  alpha_0 = :attr:`StepControl.angle`;
* the chord error of the traced output A (the amplitude of the tracked
  coordinate; u = omega): the deviation of the computed midpoint (u_m, A_m)
  from the straight segment between the step's ends at the same frequency,

      e = | A_m - A_0 - (A_1 - A_0) (u_m - u_0) / (u_1 - u_0) | / min(A_0, A_m, A_1)

  ~ ds^2 |A''| / (8 A), against e_b = :data:`SMOOTH_BOUND` e_0 = 3.6 e_0
  (e_0 = :attr:`StepControl.chord_tolerance`): the polyline through the three
  points then lies within e / 4 < e_0 of a smooth curve.  Where the midpoint
  departs from its Hermite prediction by more than max(e, e_0) / 4 the curve
  is not smooth within the step (a corner, such as a slider starting to
  slip), and e_b = :data:`CORNER_BOUND` e_0 = e_0 / 2, which keeps the
  polyline within e_0 of a corner anywhere in the step;
* the chord error of each half, estimated from its end tangents T = (du/ds,
  dA/ds) by the offset of its Hermite midpoint from its chord,
  e_h = |d_A - (Delta A / Delta u) d_u| / min(A), (d_u, d_A) = (ds / 2)
  (T_a - T_b) / 8, against e_0: this sees a corner whose two sides happen to
  put the step's midpoint on the step's chord.

The step is divided by f = max(sqrt(d / d_0), alpha / alpha_0, sqrt(e / e_b),
sqrt(e_h / e_0)) (Allgower and Georg's step adaptation with the chord errors
added): a step with f > :data:`REJECT`, or with a chord error above its
bound, is refused and retried with ds / f (at most :data:`CUT` times
shorter); an accepted one adds its midpoint and its end to the branch, and
the next step is :data:`SAFETY` ds / f, at most :data:`GROWTH` times as long
and at most :attr:`StepControl.max_step`.  So every accepted step meets the
chord bounds, and the other two within a factor REJECT (they keep the
corrector on its branch).  Where the branch has a corner (the tangent turns
by the same angle however short the step: a contact or a slider switching
state at an AFT sample), the turning is left out once a retry at most 0.6
times as long has turned at least 0.8 times as much.  The chord criteria are
left out of a step (or half) whose midpoint does not lie between its ends in
frequency (a fold inside; the other two still apply).

Points per peak.  Near a resonance peak A = A_0 / sqrt(1 + (omega -
omega_0)^2 / gamma^2) (half-power band 2 gamma), A'' / A = -1 / gamma^2 at
the top, so e_0 = 1 / (2 N^2) puts the points at most 2 gamma / N apart
there: at least N points across the half-power band, and a polyline within
e_0 (relative) of the curve everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

#: default largest step, in the caller's scaled arc length (for hbm_frf the band
#: and the largest linear response have unit length)
DEFAULT_MAX_STEP = 0.1
#: default points across the half-power band of a resonance peak (chord error
#: 1 / (2 N^2) = 0.35 % of the amplitude)
DEFAULT_POINTS_PER_PEAK = 12
#: nominal predictor-corrector distance (scaled units) and tangent turning (rad)
PC_DISTANCE = 0.05
ANGLE = 0.35
#: bounds on the chord error, in units of e_0, of a smooth step (the polyline
#: through its three points within e / 4, with a margin for the higher-order
#: terms) and of a step with a corner inside
SMOOTH_BOUND = 3.6
CORNER_BOUND = 0.5
#: a corrected step whose error factor exceeds REJECT (or whose chord error
#: exceeds the tolerance) is retried with ds / f (at most CUT shorter); an accepted
#: one lets the next be SAFETY ds / f, at most GROWTH ds
REJECT = 2.0
CUT = 4.0
GROWTH = 2.0
SAFETY = 0.9
#: a retry at most CORNER_STEP times the refused step that still turns CORNER_TURN
#: times as much is at a corner of the branch (:func:`corner_turn`)
CORNER_STEP = 0.6
CORNER_TURN = 0.8
#: growth of the fixed rule (StepControl.fixed) after an easy corrector
FIXED_GROWTH = 1.5
#: steps this short (relative to max_step) are accepted whatever their errors:
#: the kinks of a sampled hysteresis are not resolved below it
FLOOR = 1e-4


@dataclass(frozen=True)
class StepControl:
    """The step control's settings (module docstring).

    Parameters
    ----------
    max_step : float
        Largest arc-length step (scaled units), > 0.
    points_per_peak : float
        N, the points across the half-power band of a resonance peak, >= 2;
        sets the chord tolerance 1 / (2 N^2).
    initial_step : float, optional
        First step; default max_step / 10.
    pc_distance, angle : float
        The nominal predictor-corrector distance d_0 and turning alpha_0 (rad).
    adaptive : bool
        False: the fixed rule of :meth:`fixed` (every converged step accepted,
        grown by FIXED_GROWTH after an easy corrector, capped at max_step),
        kept to measure what the control gains (benchmarks/hbm_peak.py).
    """

    max_step: float = DEFAULT_MAX_STEP
    points_per_peak: float = DEFAULT_POINTS_PER_PEAK
    initial_step: float | None = None
    pc_distance: float = PC_DISTANCE
    angle: float = ANGLE
    adaptive: bool = True

    @classmethod
    def fixed(cls, initial_step: float = 0.02, max_step: float = 0.1) -> StepControl:
        """The fixed rule: no error control, growth FIXED_GROWTH up to ``max_step``."""
        return cls(max_step=max_step, initial_step=initial_step, adaptive=False)

    def __post_init__(self):
        if not (math.isfinite(self.max_step) and self.max_step > 0):
            raise ValueError(f"max_step: must be positive, got {self.max_step!r}")
        if not (math.isfinite(self.points_per_peak) and self.points_per_peak >= 2):
            raise ValueError(f"points_per_peak: must be >= 2, got {self.points_per_peak!r}")

    @property
    def chord_tolerance(self) -> float:
        """e_0 = 1 / (2 N^2), the relative chord error allowed."""
        return 0.5 / self.points_per_peak**2

    @property
    def first_step(self) -> float:
        return self.max_step / 10 if self.initial_step is None else min(self.initial_step,
                                                                         self.max_step)

    @property
    def floor(self) -> float:
        """Steps at or below this are accepted whatever their errors."""
        return FLOOR * self.max_step


def chord_error(p0, pm, p1) -> float:
    """Relative deviation e of the midpoint from the chord at its frequency.

    Parameters
    ----------
    p0, pm, p1 : (u, A)
        The start, middle and end of a step (u = omega in any unit, A > 0).

    Returns
    -------
    float
        |A_m - A_0 - (A_1 - A_0) (u_m - u_0) / (u_1 - u_0)| / min(A_0, A_m, A_1)
        (module docstring); 0 when u_m is not strictly between u_0 and u_1 (a
        fold inside).
    """
    (u0, a0), (um, am), (u1, a1) = p0, pm, p1
    if not (u0 < um < u1 or u1 < um < u0):
        return 0.0
    chord = a0 + (a1 - a0) * (um - u0) / (u1 - u0)
    return float(abs(am - chord) / min(a0, am, a1))


def hermite_chord_error(p0, p1, T0, T1, ds: float) -> float:
    """Relative deviation of the curve from the chord of two points, from their
    tangents (the half-step estimate of the module docstring).

    Parameters
    ----------
    p0, p1 : (u, A)
        The two points (u = omega in any unit, A > 0).
    T0, T1 : (du/ds, dA/ds)
        Their tangents per unit of arc length s.
    ds : float
        The arc length between them.

    Returns
    -------
    float
        |d_A - (Delta A / Delta u) d_u| / min(A_0, A_1), (d_u, d_A) = ds (T0 - T1) / 8
        (the cubic Hermite midpoint's offset from the chord's); 0 where a fold
        lies between (T0_u T1_u <= 0, or the chord runs against the tangents).
    """
    du = p1[0] - p0[0]
    if T0[0] * T1[0] <= 0 or du * T0[0] <= 0:
        return 0.0
    d_u = ds * (T0[0] - T1[0]) / 8.0
    d_a = ds * (T0[1] - T1[1]) / 8.0
    return float(abs(d_a - (p1[1] - p0[1]) / du * d_u) / min(p0[1], p1[1]))


def chord_bound(control: StepControl, e: float, p_hermite, pm, p0, p1) -> float:
    """The bound on the chord error e of a step: 3.6 e_0 where the computed midpoint
    ``pm`` lies within max(e, e_0) / 4 of the Hermite prediction ``p_hermite`` (both
    (u, A), compared at the same frequency along the chord p0-p1, relative to
    min(A)), else e_0 / 2 (a corner inside; module docstring)."""
    (u0, a0), (u1, a1) = p0, p1
    slope = (a1 - a0) / (u1 - u0) if u1 != u0 else 0.0
    gap = (pm[1] - p_hermite[1]) - slope * (pm[0] - p_hermite[0])
    smooth = abs(gap) / min(a0, pm[1], a1) <= max(e, control.chord_tolerance) / 4
    return (SMOOTH_BOUND if smooth else CORNER_BOUND) * control.chord_tolerance


def step_factor(control: StepControl, pc_distance: float, angle: float,
                chord: float, bound: float, half: float = 0.0) -> float:
    """f = max(sqrt(d / d_0), alpha / alpha_0, sqrt(e / bound), sqrt(e_half / e_0))
    (module docstring)."""
    return max(
        math.sqrt(max(pc_distance, 0.0) / control.pc_distance),
        angle / control.angle,
        math.sqrt(max(chord, 0.0) / bound),
        math.sqrt(max(half, 0.0) / control.chord_tolerance),
    )


def accepted(control: StepControl, factor: float, chord: float, bound: float,
             ds: float, half: float = 0.0) -> bool:
    """Whether a corrected step of length ``ds`` stands: f <= REJECT, the chord
    error within its bound and the halves' within e_0, or a step at the floor
    (always, for the fixed rule)."""
    if not control.adaptive:
        return True
    return (factor <= REJECT and chord <= bound and half <= control.chord_tolerance) or (
        ds <= control.floor)


def corner_turn(angle: float, angle_before: float | None, ds: float,
                ds_before: float | None) -> bool:
    """Whether the tangent's turning ``angle`` over a step ``ds`` is a corner's: a
    retry at most CORNER_STEP times the refused step ``ds_before`` turned at least
    CORNER_TURN times as much (a smooth curve turns in proportion to the step; the
    kink of a contact switching state turns by the same angle however short the
    step, and the angle criterion is then left out)."""
    if angle_before is None or ds_before is None or ds > CORNER_STEP * ds_before:
        return False
    return angle >= CORNER_TURN * angle_before


def tangent_angle(t0: np.ndarray, t1: np.ndarray) -> float:
    """The angle (rad) between two unit tangents."""
    return float(np.arccos(np.clip(np.dot(t0, t1), -1.0, 1.0)))


def next_step(control: StepControl, ds: float, factor: float, easy: bool = True) -> float:
    """The step after an accepted one of length ``ds`` with error ``factor``, whose
    corrector was ``easy`` (no growth otherwise)."""
    if not control.adaptive:
        return min(ds * FIXED_GROWTH, control.max_step) if easy else ds
    if not easy:
        factor = max(factor, 1.0)
    return min(SAFETY * ds / max(factor, SAFETY / GROWTH), control.max_step)


def sign_changes(g: np.ndarray) -> np.ndarray:
    """Indices j with g_j and g_{j+1} of strictly opposite signs, or g_{j+1} = 0 after
    a nonzero g_j (a root in (j, j+1])."""
    g = np.asarray(g, dtype=float)
    a, b = g[:-1], g[1:]
    return np.flatnonzero((a * b < 0) | ((b == 0) & (a != 0)))


def turning_points(u: np.ndarray) -> np.ndarray:
    """Indices i of the points where u turns back, (u_i - u_{i-1}) (u_{i+1} - u_i) < 0:
    the points next to the folds of a branch traced in u."""
    d = np.diff(np.asarray(u, dtype=float))
    return np.flatnonzero(d[:-1] * d[1:] < 0) + 1


def root_on_interval(g: Callable[[float], float], hi: float, xtol: float,
                     g0: float | None = None, g1: float | None = None) -> float:
    """The root sigma in [0, hi] of g, bracketed by g(0) and g(hi) of opposite signs,
    to ``xtol`` (Brent's method)."""
    a = g(0.0) if g0 is None else g0
    b = g(hi) if g1 is None else g1
    if a == 0:
        return 0.0
    if b == 0:
        return hi
    if a * b > 0:
        raise ValueError("root_on_interval: g(0) and g(hi) must differ in sign")
    cache = {0.0: a, hi: b}

    def f(s):
        return cache[s] if s in cache else g(s)

    return float(brentq(f, 0.0, hi, xtol=xtol))
