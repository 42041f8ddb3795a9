"""The work of a quasi-static load step, element by element (for QSMA, qsma.py).

Along QSMA's virgin load path the load factor alpha does the work

    W(q) = int_0^q alpha dq' = int (K x + f_nl(x) - f_static) . dx,

since alpha M phi = K x + f_nl - f_static at every equilibrium and
dq = phi^T M dx.  Between two converged equilibria x_a, x_b of one load step
the path is taken straight, x = x_a + s (x_b - x_a), s in [0, 1], and the work
is split into

* the linear part, exactly: (x_b - x_a)^T K x_a + (x_b - x_a)^T K (x_b - x_a) / 2
  - f_static . (x_b - x_a);
* each element's work int f_e . du_e along its local segment u_a -> u_b,
  marched from the step's starting history:

  - :class:`~.elements.Jenkins`, in closed form: the spring's energy change
    plus the slider's work, kt (e_b^2 - e_a^2) / 2 + fs |w_b - w_a| with
    e = u - w (exact whenever u moves one way in the step, as on a virgin path);
  - :class:`~.elements.UnilateralSpring`, in closed form:
    k [max(u_b - g, 0)^2 - max(u_a - g, 0)^2] / 2;
  - any other element (the contact pairs, whose stick stiffness follows the
    normal pressure, and the smooth normal laws of contact/normal.py): the
    trapezoidal rule on N sub-steps of the element's own law along the
    segment, each change of regime (stick, slip, open) located inside its
    sub-step by bisection, N doubled from :data:`N_START` until the estimate
    |T_2N - T_N| is at most :data:`WORK_RTOL` of the step's work scale
    sum |f| |du| (or N reaches :data:`N_MAX`); that estimate is returned as the
    step's error.  (Not a third of it: the return mapping of a slip whose
    direction turns is first order in the sub-step.)

An instance *slips* in a step when its history changes while it carries a
force conjugate to it (the Jenkins force, the contact pair's tangential
traction); an open or frictionless pair that only resets its history does
not.  Masing's dissipation of a level is zero until some instance has slipped
on the way to it (qsma.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .elements import ContactPairs, Element, Jenkins, UnilateralSpring
from .system import System

#: sub-steps of the first trapezoidal estimate of an element's work in a step
N_START = 8
#: most sub-steps per step and element (the estimate's error is then returned as it is)
N_MAX = 256
#: halvings that locate a change of regime inside a sub-step (to 2^-30 of it)
BISECTIONS = 30
#: the first increment, as a fraction of a sub-step, whose regime is the segment's start's
START_FRACTION = 1e-6
#: relative tolerance of an element's work in a step, of sum |f| |du| over its instances
WORK_RTOL = 1e-6


class StepWork(NamedTuple):
    """The load's work over one quasi-static step."""

    work: float  #: J, int alpha dq over the step
    error: float  #: J, the estimated error of ``work`` (0 where every part is exact)
    slipped: bool  #: some instance slipped in the step (see the module docstring)


def linear_work(system: System, x_a: np.ndarray, x_b: np.ndarray) -> float:
    """int_{x_a}^{x_b} (K x - f_static) . dx along the straight segment (J).

    dx^T K x_a + dx^T K dx / 2 - f_static . dx with dx = x_b - x_a (exact).
    """
    dx = x_b - x_a
    Kdx = system.K @ dx
    return float(dx @ (system.K @ x_a) + 0.5 * dx @ Kdx - system.static_force @ dx)


def _local(e: Element, x: np.ndarray) -> np.ndarray:
    return (e.Q @ x).reshape(e.count, e.width)


def _conjugate_force(e: Element, f: np.ndarray) -> np.ndarray:
    """The force components that work on the history (count, k)."""
    if isinstance(e, ContactPairs):
        return f[:, 1:3]
    return f


def _slipped(e: Element, state_a: np.ndarray, state_b: np.ndarray, f_b: np.ndarray) -> bool:
    if state_a.shape[1] == 0:
        return False
    moved = np.any(state_b != state_a, axis=1)
    loaded = np.any(_conjugate_force(e, f_b) != 0.0, axis=1)
    return bool(np.any(moved & loaded))


def _regime(e: Element, step, state) -> np.ndarray:
    """(count, 2) per instance: history moved in the increment, force non-zero."""
    return np.column_stack([np.any(step.state != state, axis=1), np.any(step.f != 0.0, axis=1)])


def _trapezoid(e: Element, u_a, u_b, state_a, n: int):
    """Per instance: the trapezoidal work of ``e`` on n sub-steps of u_a -> u_b (J)
    with the first change of regime inside each instance's sub-step located, and
    sum |f| |du| (J).

    The regime of an increment is (history moved, force non-zero): stick, slip,
    open.  Where it changes between sub-steps k - 1 and k, the point s* of the
    change is bisected (:data:`BISECTIONS` halvings, from the history before
    sub-step k) and that sub-step's trapezoid split there, so that a kink of the
    force along the segment does not lie inside a trapezoid.
    """
    du = (u_b - u_a) / n
    st = state_a
    step0 = e.step(u_a, state_a)
    f_prev = step0.f
    work = np.zeros(e.count)
    scale = np.zeros(e.count)
    # the regime at the segment's start: that of a first increment 1e-6 of a sub-step long
    regime_prev = _regime(e, e.step(u_a + START_FRACTION * du, state_a), state_a)
    open_kink = np.ones(e.count, dtype=bool)
    for k in range(1, n + 1):
        step = e.step(u_a + k * du, st)
        trap = np.sum(0.5 * (f_prev + step.f) * du, axis=1)
        regime = _regime(e, step, st)
        kink = open_kink & np.any(regime != regime_prev, axis=1)
        if np.any(kink):
            lo, hi = np.full(e.count, k - 1.0), np.full(e.count, float(k))
            for _ in range(BISECTIONS):
                mid = 0.5 * (lo + hi)
                trial = e.step(u_a + mid[:, None] * du, st)
                same = np.all(_regime(e, trial, st) == regime_prev, axis=1)
                lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
            s_k = 0.5 * (lo + hi)
            f_k = e.step(u_a + s_k[:, None] * du, st).f
            left = np.sum(0.5 * (f_prev + f_k) * du, axis=1) * (s_k - (k - 1))
            right = np.sum(0.5 * (f_k + step.f) * du, axis=1) * (k - s_k)
            trap = np.where(kink, left + right, trap)
            open_kink &= ~kink
        work += trap
        scale += np.sum(np.abs(step.f * du), axis=1)
        f_prev, st, regime_prev = step.f, step.state, regime
    return work, scale


def element_work(e: Element, u_a: np.ndarray, u_b: np.ndarray, state_a: np.ndarray):
    """int f_e . du along u_a -> u_b (count, width) from history ``state_a``.

    Returns (work J, estimated error J): closed forms for Jenkins and
    unilateral springs (error 0), the adaptive trapezoidal rule otherwise
    (module docstring).
    """
    if isinstance(e, Jenkins):
        w_a = state_a[:, 0]
        w_b = e.step(u_b, state_a).state[:, 0]
        e_a, e_b = u_a[:, 0] - w_a, u_b[:, 0] - w_b
        return float(np.sum(0.5 * e.kt * (e_b**2 - e_a**2) + e.fs * np.abs(w_b - w_a))), 0.0
    if isinstance(e, UnilateralSpring):
        d_a = np.maximum(u_a[:, 0] - e.gap, 0.0)
        d_b = np.maximum(u_b[:, 0] - e.gap, 0.0)
        return float(np.sum(0.5 * e.k * (d_b**2 - d_a**2))), 0.0
    n = N_START
    t_n, _ = _trapezoid(e, u_a, u_b, state_a, n)
    while True:
        t_2n, scale = _trapezoid(e, u_a, u_b, state_a, 2 * n)
        n *= 2
        # |T_2N - T_N|, not a third of it: the return mapping of a slip whose
        # direction turns is first order in the sub-step
        err = float(np.sum(np.abs(t_2n - t_n)))
        if err <= WORK_RTOL * float(scale.sum()) or n >= N_MAX:
            return float(t_2n.sum()), err
        t_n = t_2n


def step_work(system: System, x_a: np.ndarray, x_b: np.ndarray, states_a, states_b) -> StepWork:
    """The load's work int alpha dq from equilibrium x_a to x_b (module docstring).

    ``states_a`` are the element histories at x_a (the step's start),
    ``states_b`` those the step's solve converged to at x_b.
    """
    work = linear_work(system, x_a, x_b)
    error = 0.0
    slipped = False
    for e, s_a, s_b in zip(system.elements, states_a, states_b, strict=True):
        u_a, u_b = _local(e, x_a), _local(e, x_b)
        w, err = element_work(e, u_a, u_b, s_a)
        work += w
        error += err
        slipped = slipped or _slipped(e, s_a, s_b, e.step(u_b, s_a).f)
    return StepWork(work, error, slipped)
