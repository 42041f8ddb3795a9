"""The HBM continuation with its default step control resolves the forced response.

A friction-damped oscillator, x'' + c x' + k x + f_J = f cos(omega t) with a
Jenkins element (spring kt in series with a Coulomb slider of slip force fs),
is traced by ``hbm_frf`` over 0.8-2.0 rad/s with the default ``max_step`` and
``points_per_peak``.  The reference is an independent time integration of the
same ODE with the exact hysteretic state (tests/jenkins_steady.py: stick,
f_J' = kt x'; slip, f_J = +-fs until the velocity reverses; each phase by
scipy's DOP853 with event location, brought to its periodic steady state by
Newton's method on the one-period map, the first harmonic by Fourier
projection of the steady period).  The branch, drawn as the polyline through its points,
agrees with it at every frequency checked, the peak included, within 0.5 %,
and the located peak lies within 0.2 % of the reference peak's frequency.

Harmonics 0..7 (n_time 112), because the harmonic count matters for the
peak's frequency: the friction peak is flat (its amplitude changes by 1e-4
over 1 % in frequency), and the truncation of the slider force's harmonics
moves its maximum.  Measured against the same reference: harmonics 0..3
(hbm_frf's default) keep every amplitude within 3.3e-3 but put the peak
0.59 % high in frequency; 0..5 give the flat top two maxima, the first 0.52 %
low; 0..7 give one, 0.084 % high.  The step control is what this test is
about; the harmonic count is chosen elsewhere.
"""

from __future__ import annotations

import jenkins_steady
import numpy as np
import pytest
from jenkins_steady import Oscillator

from slipdamp.nonlinear import Jenkins, System, hbm_frf
from slipdamp.nonlinear.continuation import (
    DEFAULT_POINTS_PER_PEAK,
    StepControl,
    accepted,
    chord_bound,
    chord_error,
    hermite_chord_error,
    next_step,
    sign_changes,
    step_factor,
)

#: the oscillator: m = 1, k = 1, kt = 1, fs = 0.05 N, c = 0.05 N s/m, force 0.04 N: the
#: stuck resonance at sqrt(2) rad/s softens to 1.21 rad/s, the slider slipping between
#: 1.10 and 1.67 rad/s
OSC = Oscillator(k=1.0, kt=1.0, fs=0.05, c=0.05, f=0.04)
F = OSC.f
BAND = (0.8, 2.0)
HARMONICS = 7


def system():
    k, kt, fs, c, _ = OSC
    return System(np.eye(1), k * np.eye(1), C=c * np.eye(1)).add(Jenkins([1.0], kt, fs))


def steady_first_harmonic(omega):
    return jenkins_steady.steady_first_harmonic(OSC, omega)


@pytest.mark.slow
def test_default_continuation_matches_time_integration_and_locates_the_peak():
    br = hbm_frf(system(), np.array([F]), omega_range=BAND, harmonics=HARMONICS)
    a = br.amplitude(0)
    assert br.folds.size == 0 and br.stable.all()
    assert len(br.peaks) == 1 and br.peaks[0].stable
    pk = br.peaks[0]
    # the located peak is a point of the branch and its largest amplitude
    assert br.omega[pk.index] == pk.omega and a[pk.index] == a.max()
    assert pk.amplitude == pytest.approx(a.max(), rel=1e-12)
    # every stage of the response: stuck below, slip onset, the rising flank, the peak,
    # the falling flank, the return to stick and the stuck tail
    omegas = [0.85, 1.0, 1.097, 1.13, 1.17, pk.omega, 1.25, 1.4, 1.6, 1.67, 1.8, 1.95]
    errs = []
    for w in omegas:
        ref, res = steady_first_harmonic(w)
        assert res < 1e-9, (w, res)  # the reference is periodic to 1e-9
        errs.append(np.interp(w, br.omega, a) / ref - 1)
    errs = np.array(errs)
    # measured: largest |error| 2.4e-3 (at 1.0 rad/s, the polyline's chord on the stuck
    # branch), 1.9e-3 at 1.8, 2.8e-4 at the peak; the bound is the 0.5 %
    assert np.abs(errs).max() < 5e-3, dict(zip(omegas, errs, strict=True))
    # the reference peak: a parabola through its amplitudes at the located peak
    # +- 0.5 %; the HB peak lies within 0.2 % of it in frequency
    d = np.array([-0.005, 0.0, 0.005]) * pk.omega
    ws = pk.omega + d
    amps = [steady_first_harmonic(w)[0] for w in ws]
    c2, c1, _ = np.polyfit(d, amps, 2)
    w_ref = pk.omega - c1 / (2 * c2)
    # measured: 8.4e-4 in frequency, 2.8e-4 in amplitude (at harmonics 0..5 the flat top
    # has two maxima, the first 0.5 % low in frequency: the reason for 0..7 here)
    assert c2 < 0 and abs(w_ref - pk.omega) < 2e-3 * w_ref, (w_ref, pk.omega)
    assert pk.amplitude == pytest.approx(max(amps), rel=5e-3)
    # the phase resonance lies just above the amplitude peak (measured 1.2117 rad/s)
    (pr,) = br.phase_resonances
    assert pk.omega < pr.omega < pk.omega * 1.01


def test_phase_resonance_of_a_linear_oscillator():
    """x'' + c x' + x = cos(omega t) lags the force by 90 degrees at omega = 1 exactly,
    with |X| = 1 / c there."""
    c = 0.02
    s = System(np.eye(1), np.eye(1), C=c * np.eye(1))
    br = hbm_frf(s, np.array([1.0]), omega_range=(0.8, 1.3), harmonics=1)
    (pr,) = br.phase_resonances
    assert pr.omega == pytest.approx(1.0, rel=1e-6)
    assert pr.amplitude == pytest.approx(1 / c, rel=1e-6)
    # and downwards in frequency the same point
    down = hbm_frf(s, np.array([1.0]), omega_range=(1.3, 0.8), harmonics=1)
    assert down.phase_resonances[0].omega == pytest.approx(1.0, rel=1e-6)
    assert down.peaks[0].omega == pytest.approx(np.sqrt(1 - c * c / 2), rel=1e-6)


@pytest.mark.parametrize("n", [6, DEFAULT_POINTS_PER_PEAK, 24])
def test_points_per_peak_bounds_the_polyline_error(n):
    """A linear oscillator x'' + 0.01 x' + x = cos(omega t), whose |X| is known in closed
    form: the polyline through the branch's points lies within 1 / (2 N^2) of it at
    every frequency (measured 1.26e-2, 3.27e-3, 8.3e-4 against the bounds 1.39e-2,
    3.47e-3, 8.7e-4), and at least N points fall in the half-power band."""
    c = 0.01
    s = System(np.eye(1), np.eye(1), C=c * np.eye(1))
    br = hbm_frf(s, np.array([1.0]), omega_range=(0.8, 1.2), harmonics=1, points_per_peak=n)
    w = np.linspace(0.8, 1.2, 100001)
    exact = 1 / np.abs(1 - w**2 + 1j * c * w)
    err = np.abs(np.interp(w, br.omega, br.amplitude(0)) / exact - 1).max()
    assert err <= 0.5 / n**2
    assert err >= 0.25 / n**2  # the bound is what sets the steps, not something else
    assert np.sum(np.abs(br.omega - 1) <= c / 2) >= n
    # the located peak: the maximum of 1 / |1 - w^2 + i c w| at sqrt(1 - c^2 / 2)
    assert br.peaks[0].omega == pytest.approx(np.sqrt(1 - c * c / 2), rel=1e-6)
    assert br.peaks[0].amplitude == pytest.approx(1 / (c * np.sqrt(1 - c * c / 4)), rel=1e-9)


def test_max_step_caps_the_steps():
    s = System(np.eye(1), np.eye(1), C=0.01 * np.eye(1))
    br = hbm_frf(s, np.array([1.0]), omega_range=BAND, harmonics=1, max_step=0.01)
    # scaled unknowns: omega / |band|; a step, two points, spans at most max_step x band
    assert np.diff(br.omega[::2]).max() <= 0.01 * (BAND[1] - BAND[0]) * (1 + 1e-9)
    assert br.omega.size >= 2 / 0.01


@pytest.mark.parametrize("band", [(1.1, 1.25), (0.8, 1.2), (1.3, 0.7), (0.9, 1.0 + 1e-9)])
def test_the_branch_ends_once_at_the_end_of_the_band(band):
    """The last point is solved at the band's end, once, whatever the round-off of
    omega / |band| x |band| (a repeated end point once filled max_points)."""
    s = System(np.eye(1), np.eye(1), C=0.05 * np.eye(1))
    br = hbm_frf(s, np.array([1.0]), omega_range=band, harmonics=1, max_points=400)
    assert br.omega[-1] == pytest.approx(band[1], rel=1e-12)
    assert np.sum(np.isclose(br.omega, band[1], rtol=1e-9)) == 1
    assert br.omega.size < 200
    assert np.all(np.diff(br.omega) * np.sign(band[1] - band[0]) > 0)


def test_bad_step_options_are_refused():
    s = system()
    for kw, name in (({"max_step": 0.0}, "max_step"), ({"points_per_peak": 1}, "points_per_peak"),
                     ({"track": 3}, "track"), ({"peak_tolerance": -1.0}, "peak_tolerance")):
        with pytest.raises(ValueError, match=name):
            hbm_frf(s, np.array([F]), omega_range=BAND, harmonics=1, **kw)


# ---------------------------------------------------------------- the step-control rules


def test_chord_errors_of_a_parabola_are_exact():
    """A = 1 - u^2 / 2 from u = -h to h: the chord lies h^2 / 2 below the top.  The
    midpoint's deviation is exact; the Hermite estimate from the end tangents is
    exact to O(h^2) relative (the arc length of the parabola, computed exactly)."""
    for h in (0.1, 0.01):
        u = np.array([-h, h])
        a = 1 - u**2 / 2
        slope = -u
        norm = np.sqrt(1 + slope**2)
        T0, T1 = (1 / norm[0], slope[0] / norm[0]), (1 / norm[1], slope[1] / norm[1])
        s = np.arcsinh(h) + h * np.sqrt(1 + h * h)  # arc length over [-h, h]
        assert chord_error((u[0], a[0]), (0.0, 1.0), (u[1], a[1])) == pytest.approx(
            h * h / 2 / a[0], rel=1e-12)
        e = hermite_chord_error((u[0], a[0]), (u[1], a[1]), T0, T1, s)
        assert e == pytest.approx(h * h / 2 / a[0], rel=2 * h * h)


def test_step_rules():
    c = StepControl(points_per_peak=10)
    assert c.chord_tolerance == pytest.approx(1 / 200)
    # a midpoint outside its ends' frequencies, or tangents of opposite frequency
    # direction: a fold inside, no chord criterion
    assert chord_error((0.0, 1.0), (-0.1, 2.0), (0.1, 1.0)) == 0.0
    assert hermite_chord_error((0.0, 1.0), (0.1, 2.0), (0.3, 0.95), (-0.3, 0.95), 1.0) == 0.0
    # a midpoint where the Hermite cubic puts it: smooth, the bound 3.6 e_0; far from
    # it: a corner, e_0 / 2
    p0, pm, p1 = (0.0, 1.0), (0.5, 1.1), (1.0, 1.0)
    assert chord_bound(c, 0.1, (0.5, 1.1), pm, p0, p1) == pytest.approx(3.6 / 200)
    assert chord_bound(c, 0.1, (0.5, 1.0), pm, p0, p1) == pytest.approx(0.5 / 200)
    # the errors scale as ds^2 (f = sqrt(e / bound)), the turning as ds
    assert step_factor(c, 0.0, 0.0, 4e-2, 1e-2) == pytest.approx(2.0)
    assert step_factor(c, 0.0, 0.0, 0.0, 1.0, 4 * c.chord_tolerance) == pytest.approx(2.0)
    assert step_factor(c, c.pc_distance, 0.0, 0.0, 1.0) == pytest.approx(1.0)
    assert step_factor(c, 0.0, 3 * c.angle, 0.0, 1.0) == pytest.approx(3.0)
    assert not accepted(c, 1.0, 0.0, 1.0, 0.01, half=2 * c.chord_tolerance)
    assert accepted(c, 1.0, 0.0, 1.0, c.floor, half=2 * c.chord_tolerance)  # at the floor
    # growth at most GROWTH, capped at max_step; the fixed rule grows by 1.5 after easy
    # correctors, whatever the errors
    assert next_step(c, 1e-3, 0.0) == pytest.approx(2e-3)
    assert next_step(c, 0.09, 0.1) == c.max_step
    fx = StepControl.fixed()
    assert accepted(fx, 100.0, 1.0, 1e-9, 0.1)
    assert next_step(fx, 0.02, 10.0) == pytest.approx(0.03)
    assert next_step(fx, 0.02, 10.0, easy=False) == 0.02
    assert list(sign_changes(np.array([1.0, 2.0, -1.0, -1.0, 0.0, 3.0]))) == [1, 3]
