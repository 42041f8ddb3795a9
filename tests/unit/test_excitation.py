"""Excitation signals (paper Eqs 21-22)."""

import math

import numpy as np
import pytest

from slipdamp.config import case_config
from slipdamp.excitation import excitation_from_config, force, instantaneous_frequency


def _signal(exc, t):
    p = exc
    return np.array([force(float(x), p) for x in t])


def test_log_sweep_phase_derivative_is_the_instantaneous_frequency():
    exc = excitation_from_config(case_config("pristine"))
    assert exc.rate == pytest.approx(math.log2(1000.0) / 2.0)  # 4.98 oct/s, 299 oct/min
    t = np.linspace(0.0, 2.0, 2001)
    R = exc.rate
    phase = exc.f_start * (2.0 ** (R * t) - 1.0) / (R * math.log(2.0))
    # d phase / dt = f(t) = f_i 2^(R t), from f_start to f_end
    dphi = np.gradient(phase, t, edge_order=2)
    f = instantaneous_frequency(t, exc)
    np.testing.assert_allclose(dphi[1:-1], f[1:-1], rtol=2e-3)
    assert f[0] == pytest.approx(5.0) and f[-1] == pytest.approx(5000.0)
    np.testing.assert_allclose(_signal(exc, t), np.sin(2 * np.pi * phase), atol=1e-9)


def test_sweep_crosses_b1_when_design_says():
    exc = excitation_from_config(case_config("pristine"))
    t_b1 = math.log2(54.14 / exc.f_start) / exc.rate
    assert 0.65 < t_b1 < 0.75  # B1 (54 Hz) is crossed at t ~ 0.7 s


def test_harmonic_and_impulse():
    h = excitation_from_config(case_config(
        "pristine", ['excitation.kind="harmonic"', "excitation.frequency_hz=120",
                     "excitation.amplitude_n=2"]))
    t = np.linspace(0, 0.05, 501)
    np.testing.assert_allclose(_signal(h, t), 2 * np.sin(2 * np.pi * 120 * t), atol=1e-12)
    imp = excitation_from_config(case_config(
        "pristine", ['excitation.kind="impulse"', "excitation.pulse_duration_s=1e-3"]))
    s = _signal(imp, np.array([0.0, 0.5e-3, 1e-3, 1.5e-3]))
    np.testing.assert_allclose(s, [0.0, 1.0, 0.0, 0.0], atol=1e-12)
    # the half-sine's impulse is 2 A tau / pi
    tt = np.linspace(0, 2e-3, 20001)
    assert np.trapezoid(_signal(imp, tt), tt) == pytest.approx(2e-3 / np.pi, rel=1e-6)
