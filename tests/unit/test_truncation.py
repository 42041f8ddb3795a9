"""The harmonics chosen by convergence (nonlinear/truncation.py).

The adaptive backbone is checked on a 2-DOF friction system whose second mode
lies near the 5th harmonic of the first mode in slip (omega_2 = sqrt(31) = 5.57,
the first mode's frequency at the damping peak 1.09 rad/s): its third and fifth
harmonics drive the second mode, so harmonics 0..3 misplace the peak damping by
3.7 %, and the adaptive choice must land within its tolerance of a reference
at harmonics 0..31 (N = 1024).  Measured: 0.03 % off the reference, with an
estimated error of 0.24 % at harmonics up to 7.
"""

from __future__ import annotations

import numpy as np
import pytest

from slipdamp.nonlinear import Harmonics, Jenkins, System, epmc
from slipdamp.nonlinear.continuation import StepControl
from slipdamp.nonlinear.truncation import (
    TOLERANCE,
    Rung,
    adaptive_epmc,
    choose_harmonics,
    even_ratio,
    next_set,
)


def two_dof():
    """Unit masses, k = (1, 31), a Jenkins slider (kt 0.5, fs 0.05) on u = x_1 + 2 x_2."""
    return System(np.eye(2), np.diag([1.0, 31.0])).add(Jenkins([1.0, 2.0], 0.5, 0.05))


AMPLITUDES = np.geomspace(0.02, 2.0, 12)


def test_adaptive_backbone_within_its_tolerance_of_a_high_h_reference():
    s = two_dof()
    b = adaptive_epmc(s, amplitudes=AMPLITUDES)
    fixed = epmc(s, amplitudes=AMPLITUDES, harmonics=3)
    ref = epmc(s, amplitudes=AMPLITUDES, harmonics=31, n_time=1024)
    assert b.converged.all() and fixed.converged.all() and ref.converged.all()
    z_ref = ref.zeta.max()
    # the defect the choice corrects: 0..3 is 3.7 % low at the peak
    assert abs(fixed.zeta.max() / z_ref - 1) > 3 * TOLERANCE
    # the adaptive peak: within the tolerance of the reference, and so is its estimate
    k = int(np.argmax(b.zeta))
    assert k == int(np.argmax(ref.zeta))
    assert abs(b.zeta[k] / z_ref - 1) <= TOLERANCE
    assert 0 <= b.zeta_error[k] <= TOLERANCE
    # a Jenkins loop is symmetric: the levels raised by odd harmonics only, the rest at 0..3
    hs = b.level_harmonics[k]
    assert hs[0] == 0 and hs[-1] > 3 and all(h % 2 for h in hs[1:])
    others = [i for i in range(AMPLITUDES.size) if np.isnan(b.zeta_error[i])]
    assert len(others) >= AMPLITUDES.size - 4
    for i in others:
        assert b.level_harmonics[i] == (0, 1, 2, 3)
        assert b.zeta[i] == fixed.zeta[i] and b.zeta[i] <= b.zeta[k]
    # X of every level is laid onto the union of the sets
    assert b.harmonics.orders == tuple(sorted(set().union(*b.level_harmonics)))
    assert b.X.shape == (AMPLITUDES.size, b.harmonics.n_coeff, 2)


def test_ladder_stops_at_the_first_small_change():
    """v(h) = 1 + (-1)^h / h^2 over odd h: changes 0.11 + 0.04, 0.04 + 0.02, ... ."""
    calls = []

    def value(H):
        h = H.orders[-1]
        return 1.0 + (-1) ** ((h - 1) // 2) / h**2

    def solve(H, prev):
        calls.append(H.orders)
        return Rung(H, value(H), None, 0.0)

    H0 = Harmonics.of([0, 1, 3])
    ch = choose_harmonics(solve, Rung(H0, value(H0), None, 0.0), tol=0.01, h_max=31)
    vs = [r.value for r in ch.rungs]
    changes = [abs(b - a) / max(abs(a), abs(b)) for a, b in zip(vs, vs[1:], strict=False)]
    assert ch.converged and ch.error == changes[-1] <= 0.01
    assert all(c > 0.01 for c in changes[:-1])
    assert ch.harmonics.orders[-1] == 2 * len(calls) + 3
    assert all(h % 2 for h in ch.harmonics.positive)  # even ratio 0: odd sets


def test_ladder_stops_at_h_max_or_a_failed_solve():
    H0 = Harmonics.of(3)

    def alternating(H, prev):
        return Rung(H, 1.0 + 0.5 * (-1) ** ((H.orders[-1] - 1) // 2), None, 1.0)

    ch = choose_harmonics(alternating, Rung(H0, 1.0, None, 1.0), tol=1e-3, h_max=9)
    assert not ch.converged and ch.harmonics.orders == tuple(range(10))  # even ratio 1: full

    ch = choose_harmonics(lambda H, prev: None, Rung(H0, 1.0, None, 1.0))
    assert not ch.converged and np.isnan(ch.error) and len(ch.rungs) == 1


def test_next_set_and_even_ratio():
    H = Harmonics.of(3)
    assert next_set(H, odd=True).orders == (0, 1, 3, 5)
    assert next_set(H, odd=False).orders == (0, 1, 2, 3, 4, 5)
    assert next_set(Harmonics.of([1, 3]), odd=True).orders == (1, 3, 5)
    M = np.diag([1.0, 4.0])
    X = np.zeros((H.n_coeff, 2))
    c2, s2 = H.index(2)
    c3, _ = H.index(3)
    X[c2] = [0.0, 0.5]  # ||X_2||_M = 1
    X[s2] = [0.0, 0.0]
    X[c3] = [4.0, 0.0]  # ||X_3||_M = 4
    assert even_ratio(H, X, M) == pytest.approx(0.25, rel=1e-15)
    assert even_ratio(Harmonics.of([1, 3]), np.ones((4, 2)), M) == 0.0


@pytest.mark.xfail(strict=True, raises=RuntimeError,
                   reason="the adaptive continuation stalls near 1.1431 rad/s at harmonics "
                   "(0, 1, 3, 5, 7): from a point on the Jenkins element's stick-slip kink "
                   "every short step's Newton stagnates at a residual of 3e-5")
def test_adaptive_continuation_passes_the_kink_of_the_two_dof_system():
    from slipdamp.nonlinear import hbm_frf

    s = two_dof()
    s.C = 0.01 * np.eye(2)
    br = hbm_frf(s, np.array([0.02, 0.0]), (0.9, 1.3), harmonics=Harmonics((0, 1, 3, 5, 7), 112),
                 stability=False)
    assert br.omega.max() >= 1.3 - 1e-9


def test_frf_choice_converges_the_peak_amplitude():
    """The 2-DOF system forced at mass 1 over its first resonance, viscously damped: the
    chosen branch's peak amplitude within the tolerance of harmonics 0..15 (N = 512).
    Measured: 0..3 is 3.0 % high; the choice (up to 7) 0.03 %, estimate 0.12 %."""
    from slipdamp.nonlinear import hbm_frf
    from slipdamp.nonlinear.truncation import choose_frf_harmonics

    s = two_dof()
    s.C = 0.01 * np.eye(2)
    force = np.array([0.02, 0.0])
    band = (0.9, 1.3)

    def frf(H):  # the ladder on its own: the fixed-step continuation (see the xfail below)
        return hbm_frf(s, force, band, harmonics=H, stability=False,
                       step_control=StepControl.fixed())

    choice, br = choose_frf_harmonics(frf, 0, s.M, h_max=11)
    ref = hbm_frf(s, force, band, harmonics=Harmonics.of(15, 512), stability=False)
    peak_ref = ref.amplitude(0).max()
    assert abs(choice.rungs[0].value / peak_ref - 1) > 3 * TOLERANCE  # 0..3
    assert choice.converged and choice.error <= TOLERANCE
    assert br.harmonics == choice.harmonics and choice.value == br.amplitude(0).max()
    assert abs(choice.value / peak_ref - 1) <= TOLERANCE
