"""Modal identification of a point FRF (analysis/ema.py) against closed-form receptances.

The synthetic FRF is the sum of three modes, on slipdamp's FRF grid (0 to 5 kHz by
0.0625 Hz: a 2 s record at 10 kHz, zero-padded 8x):

    H(omega) = sum_n r_n / (omega_n^2 - omega^2 + 2 i zeta_n omega_n omega)     [m/N]

f_n = 54, 338, 950 Hz, zeta_n = 0.5, 1, 2 %, r_n = 26.9, 26.7, 26.6 1/kg (phi_n^2
at the load point of the default beam's B1, B2, B3).  The targets are 1-2 % off,
as linear-limit frequencies are off a debonded beam's.  Measured errors (default
one band; 1 % noise: the largest over seeds 0-11):

    noise-free   f 3.8e-6, zeta 1.6e-4, r 8.0e-5 (relative, worst mode)
    1 % noise    f 2.0e-4, zeta 1.8e-2, r 8.2e-3
"""

import json

import numpy as np
import pytest
from scipy.signal import lsim

from slipdamp.analysis.ema import (
    IDENTIFIED,
    NO_POLE,
    NOT_POSITIVE,
    POLE_TAKEN,
    conditioned_order,
    fit_bands,
    identify_modes,
    identify_record,
    window_decay_rate,
)
from slipdamp.analysis.frf import frf
from slipdamp.errors import InputError

FREQ = np.arange(80001) * 0.0625
FN = np.array([54.0, 338.0, 950.0])
ZETA = np.array([0.005, 0.01, 0.02])
R = np.array([26.9, 26.7, 26.6])
TARGETS = {"B1": 53.0, "B2": 340.0, "B3": 940.0}


def receptance(f, fn=FN, zeta=ZETA, r=R):
    w, wn = 2 * np.pi * np.asarray(f)[:, None], 2 * np.pi * np.asarray(fn)
    return np.sum(r / (wn**2 - w**2 + 2j * zeta * wn * w), axis=1)


def noisy(H, level, seed):
    rng = np.random.default_rng(seed)
    return H * (
        1 + level * (rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size)) / 2**0.5
    )


def errors(modes, fn=FN, zeta=ZETA, r=R):
    """(mode, [f, zeta, r]) relative errors."""
    got = np.array([[m.frequency_hz, m.damping_ratio, m.residue_per_kg] for m in modes])
    return got / np.column_stack([fn, zeta, r])[: len(modes)] - 1


def test_three_modes_noise_free():
    modes = identify_modes(FREQ, receptance(FREQ), TARGETS)
    assert [m.label for m in modes] == list(TARGETS)
    assert all(m.status == IDENTIFIED for m in modes)
    err = np.abs(errors(modes))
    assert np.all(err[:, 0] < 1e-4), err  # measured <= 3.8e-6
    assert np.all(err[:, 1] < 1e-3), err  # measured <= 1.6e-4
    assert np.all(err[:, 2] < 1e-3), err  # measured <= 8.0e-5
    for k, m in enumerate(modes):
        assert m.target_offset == pytest.approx(m.frequency_hz / list(TARGETS.values())[k] - 1)
        assert m.band_hz == pytest.approx((0.8 * 53.0, 1.2 * 940.0), abs=0.07)
        assert m.fit_error < 1e-3  # measured <= 1.1e-4


def test_three_modes_one_percent_noise():
    modes = identify_modes(FREQ, noisy(receptance(FREQ), 0.01, 0), TARGETS)
    err = np.abs(errors(modes))
    assert np.all(err[:, 0] < 1e-3), err  # measured 1.8e-4
    assert np.all(err[:, 1] < 5e-2), err  # measured 1.7e-2
    assert np.all(err[:, 2] < 2e-2), err  # measured 6.3e-3


def test_a_band_around_each_target():
    """one_band=False: measured f 4.5e-5, zeta 3.6e-3, r 2.1e-3 (worse than one band).

    Each +/- 20 % band is fitted at model order 4, the highest whose LSCF basis is
    independent over a third of the grid (conditioned_order); at the default 30 the
    poles followed the round-off of the library's inverse of that basis' Gram matrix.
    """
    bands = fit_bands(FREQ, receptance(FREQ), TARGETS, one_band=False)
    edges = [e for b in bands for e in b.band_hz]
    assert edges == pytest.approx([e * t for t in TARGETS.values() for e in (0.8, 1.2)], abs=0.07)
    err = np.abs(errors([b.modes[0] for b in bands]))
    assert np.all(err[:, 0] < 1e-3), err
    assert np.all(err[:, 1:] < 5e-2), err
    assert all(b.modes[0].model_order <= 8 for b in bands)


def test_identification_does_not_follow_round_off():
    """A relative perturbation of H by 1e-13 (round-off of a different BLAS) moves nothing
    visible: measured <= 1e-4 of zeta (at order 30 in a +/- 20 % band it moved B3's damping
    error between 1.5 % and 46 %)."""
    H = receptance(FREQ)
    for one_band in (True, False):
        ref = errors(identify_modes(FREQ, H, TARGETS, one_band=one_band))
        for seed in (1, 2):
            got = errors(identify_modes(FREQ, noisy(H, 1e-13, seed), TARGETS, one_band=one_band))
            np.testing.assert_allclose(got, ref, atol=1e-3)


def test_conditioned_order_of_narrow_and_wide_bands():
    """The Gram matrix of z^k over a band [lo, hi] of an rfft grid 0..hi: a third of the
    grid (+/- 20 % around one target) allows order 4 (condition 5.4e8; 9e10 at 5); the
    default band from 0.04 of its top keeps order 30 (condition < 100)."""
    df = 0.0625
    assert conditioned_order(int(752 / df), int(1128 / df), 30) == 4
    assert conditioned_order(int(42.4375 / df), int(1128 / df), 30) == 30
    assert conditioned_order(int(752 / df), int(1128 / df), 3) == 3


def test_reconstruction_is_the_stated_modal_model():
    """H_fit = sum_n [A_n/(i w - l_n) + conj] - L/w^2 + U, and it reproduces H."""
    H = receptance(FREQ)
    (band,) = fit_bands(FREQ, H, TARGETS)
    w = 2 * np.pi * band.frequency_hz
    model = sum(
        m.modal_constant / (1j * w - m.pole)
        + np.conj(m.modal_constant) / (1j * w - np.conj(m.pole))
        for m in band.modes
    )
    model = model - band.lower_residual / w**2 + band.upper_residual
    np.testing.assert_allclose(band.H_fit, model, rtol=1e-9, atol=1e-12 * np.abs(H).max())
    np.testing.assert_array_equal(band.H, H[(FREQ >= band.band_hz[0]) & (FREQ <= band.band_hz[1])])
    assert band.fit_error < 1e-3
    for m in band.modes:  # the pole is the one reported
        assert abs(m.pole) / (2 * np.pi) == pytest.approx(m.frequency_hz, rel=1e-12)
        assert -m.pole.real / abs(m.pole) == pytest.approx(m.damping_ratio, rel=1e-12)


def test_target_without_a_mode_is_missing():
    H = receptance(FREQ)
    modes = identify_modes(FREQ, H, {**TARGETS, "X": 600.0})
    x = modes[-1]
    assert x.label == "X" and not x.found and x.status == NO_POLE
    assert np.isnan(x.frequency_hz) and np.isnan(x.damping_ratio) and x.model_order == 0
    assert all(m.found for m in modes[:3])  # the others are unaffected
    assert np.all(np.abs(errors(modes[:3])) < 1e-3)


def test_two_targets_on_one_mode():
    modes = identify_modes(FREQ, receptance(FREQ), {"B2": 338.0, "near": 945.0, "far": 960.0})
    assert modes[1].found and modes[1].frequency_hz == pytest.approx(950.0, rel=1e-3)
    assert modes[2].status == POLE_TAKEN and np.isnan(modes[2].frequency_hz)


def test_negative_residue_needs_a_transfer_frf():
    """A mode with r < 0 cannot be a point FRF's: rejected unless point_frf=False."""
    r = R * np.array([1.0, -1.0, 1.0])
    H = receptance(FREQ, r=r)
    point = identify_modes(FREQ, H, TARGETS)
    assert point[1].status == NOT_POSITIVE and point[0].found and point[2].found
    transfer = identify_modes(FREQ, H, TARGETS, point_frf=False)
    assert np.all(np.abs(errors(transfer, r=r)) < 1e-3)  # measured <= 8.3e-5


def test_quiet_and_json_ready(capsys):
    modes = identify_modes(FREQ, receptance(FREQ), {**TARGETS, "X": 600.0})
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""  # the library's tqdm bar is silenced
    d = [m.as_dict() for m in modes]
    json.dumps(d, allow_nan=False)
    assert d[0]["frequency_hz"] == pytest.approx(54.0, rel=1e-3)
    assert d[-1]["frequency_hz"] is None and d[-1]["status"] == NO_POLE


def test_band_limits_and_values_outside_them():
    """H may be NaN outside the fitted band; band_hz clips the band."""
    H = receptance(FREQ)
    H[FREQ < 40.0] = np.nan
    H[0] = np.inf
    (band,) = fit_bands(FREQ, H, TARGETS, band_hz=(45.0, 1000.0))
    assert band.band_hz == pytest.approx((45.0, 1000.0))
    assert all(m.found for m in band.modes)
    # a grid that starts above 0 Hz (a slice of an rfft grid) gives the same modes
    cut = FREQ >= 30.0
    a = identify_modes(FREQ[cut], H[cut], TARGETS, band_hz=(45.0, 1000.0))
    assert [m.frequency_hz for m in a] == pytest.approx([m.frequency_hz for m in band.modes])


# ---- a sweep record of a linear system through slipdamp's FRF estimator ----


@pytest.fixture(scope="module")
def sweep_record():
    """Log sweep 20 -> 1500 Hz over 2 s at 10 kHz into three modes (zeta 2, 1, 1 %).

    Every mode's response has decayed (> 10 time constants) by the end.
    """
    fs, T, f0, f1 = 10_000.0, 2.0, 20.0, 1500.0
    t = np.arange(int(T * fs)) / fs
    L = T / np.log(f1 / f0)
    F = np.sin(2 * np.pi * f0 * L * (np.exp(t / L) - 1))
    zeta = np.array([0.02, 0.01, 0.01])
    x = np.zeros_like(t)
    for wn, z, r in zip(2 * np.pi * FN, zeta, R, strict=True):
        _, y, _ = lsim(([[0, 1], [-(wn**2), -2 * z * wn]], [[0], [r]], [[1, 0]], [[0]]), F, t)
        x += y
    return x, F, fs, zeta, (f0, f1)


def test_sweep_frf_rectangular_window(sweep_record):
    """The whole transient, unwindowed: X/F = H.  Measured f 2.1e-4, zeta 2.2e-2, r 1.9e-2."""
    x, F, fs, zeta, band = sweep_record
    freq, H = frf(x, F, fs, window="boxcar", nfft=8 * x.size)
    err = np.abs(errors(identify_modes(freq, H, TARGETS, band_hz=band), zeta=zeta))
    assert np.all(err[:, 0] < 5e-4), err
    assert np.all(err[:, 1] < 5e-2), err
    assert np.all(err[:, 2] < 3e-2), err


def test_sweep_frf_hann_window_biases_damping(sweep_record):
    """A Hann window over the record rises while B1 (crossed at 0.46 s) rings down and
    falls while B3 (1.79 s) does: B1's identified damping is lower, B3's higher
    (measured -37 % and +15 %; frequencies still within 0.04 %)."""
    x, F, fs, zeta, band = sweep_record
    freq, H = frf(x, F, fs, window="hann", nfft=8 * x.size)
    modes = identify_modes(freq, H, TARGETS, band_hz=band)
    err = errors(modes, zeta=zeta)
    assert np.all(np.abs(err[:, 0]) < 1e-3), err
    assert err[0, 1] < -0.2 and err[2, 1] > 0.05, err


def test_sweep_frf_exponential_window_corrected(sweep_record):
    """The window e^(-2 t / T) raises every decay rate by 2 / T = 1 /s (+0.29 % of damping
    at 54 Hz), which identify_record adds back.  Measured: f within 2.7e-4, zeta errors
    0.03 %, -0.39 %, 0.33 % (uncorrected +15 %, +4.3 %, +2.0 %)."""
    x, F, fs, zeta, band = sweep_record
    modes = identify_record(x, F, fs, TARGETS, band_hz=band, window="exponential:2")
    assert all(m.window_decay_per_s == pytest.approx(1.0) for m in modes)
    err = errors(modes, zeta=zeta)
    assert np.all(np.abs(err[:, 0]) < 5e-4), err
    assert np.all(np.abs(err[:, 1]) < 5e-3), err
    freq, H = frf(x, F, fs, window="exponential:2", nfft=8 * x.size)
    raw = identify_modes(freq, H, TARGETS, band_hz=band)
    for m, r in zip(modes, raw, strict=True):  # the pole moved by 1/tau, nothing else
        assert m.pole == pytest.approx(r.pole + 1.0, rel=1e-12)
        assert m.modal_constant == r.modal_constant
    with pytest.raises(InputError) as e:
        identify_record(x, F, fs, TARGETS, band_hz=band, window="hann")
    assert e.value.where == "window"


@pytest.mark.parametrize(
    "window, rate", [("exponential:2", 4.0), ("exponential:0.5", 1.0), ("boxcar", 0.0),
                     ("hann", None), (np.ones(4), None)]
)
def test_window_decay_rate(window, rate):
    """1/tau of e^(-R k / n) over a 0.5-s segment is R / 0.5 s; a Hann window has none."""
    assert window_decay_rate(window, 0.5) == rate


# ---- bad input ----


@pytest.mark.parametrize(
    "kwargs, where",
    [
        ({"H": receptance(FREQ)[:-1]}, "frequency_hz, H"),
        ({"frequency_hz": FREQ[None, :], "H": receptance(FREQ)[None, :]}, "frequency_hz, H"),
        ({"frequency_hz": FREQ**1.01}, "frequency_hz"),
        ({"frequency_hz": FREQ + 0.01}, "frequency_hz"),
        ({"H": np.where(FREQ > 300, np.nan, receptance(FREQ))}, "H"),
        ({"targets_hz": {}}, "targets_hz"),
        ({"targets_hz": {"B1": -54.0}}, "targets_hz"),
        ({"targets_hz": {"B1": np.nan}}, "targets_hz"),
        ({"targets_hz": {"B9": 6000.0}}, "targets_hz"),
        ({"targets_hz": {"B1": 54.0}, "band_hz": (100.0, 200.0)}, "targets_hz"),
        ({"band_hz": (6000.0, 7000.0)}, "band_hz"),
        ({"band_hz": (300.0, 200.0)}, "band_hz"),
        ({"targets_hz": {"B1": 54.0}, "band_fraction": 0.01}, "band_hz"),  # empty band
        ({"band_fraction": 0.0}, "band_fraction"),
        ({"band_fraction": 1.0}, "band_fraction"),
        ({"order": 1}, "order"),
        ({"order": 2.5}, "order"),
        ({"rel_tol": 0.0}, "rel_tol"),
    ],
)
def test_bad_input(kwargs, where):
    args = {"frequency_hz": FREQ, "H": receptance(FREQ), "targets_hz": TARGETS, **kwargs}
    with pytest.raises(InputError) as e:
        identify_modes(**args)
    assert e.value.where == where
