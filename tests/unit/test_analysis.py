"""Analysis functions against closed forms and scipy (docs/verification.md section 9)."""

import numpy as np
import pytest
import scipy.signal as ss
from scipy.signal import lsim

from slipdamp.analysis import (
    csd,
    downsampled_datasets,
    eta_n,
    frf,
    frf_peaks,
    harmonic_dissipation,
    hysteresis_area,
    label_peaks,
    nse,
    psd,
    se_rms_band,
)
from slipdamp.errors import InputError
from slipdamp.excitation.signals import Excitation, force


def chain(n_dof, k=4.0e5, m=1.0, zeta=0.02):
    """Fixed-free spring-mass chain (m, k), modal damping zeta: M, K, C."""
    M = np.eye(n_dof) * m
    K = np.zeros((n_dof, n_dof))
    for i in range(n_dof):
        K[i, i] += k
        if i + 1 < n_dof:
            K[i, i] += k
            K[i, i + 1] = K[i + 1, i] = -k
    w2, phi = np.linalg.eigh(K / m)
    w = np.sqrt(w2)
    phi = phi / np.sqrt(m)
    C = M @ phi @ np.diag(2 * zeta * w) @ phi.T @ M
    return M, K, C, w / (2 * np.pi)


def analytic_frf(M, K, C, f, out=-1, inp=-1):
    H = np.empty(f.size, complex)
    for i, fi in enumerate(f):
        w = 2 * np.pi * fi
        H[i] = np.linalg.solve(K - w * w * M + 1j * w * C, np.eye(len(M))[inp])[out]
    return H


def simulate(M, K, C, F, fs, out=-1, inp=-1):
    """Exact response of the linear system to the piecewise-linear input F (lsim, FOH)."""
    n = len(M)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    B = np.concatenate([np.zeros(n), Mi[:, inp]])[:, None]
    Cm = np.zeros((1, 2 * n))
    Cm[0, np.arange(n)[out]] = 1.0  # displacement of dof `out`
    t = np.arange(F.size) / fs
    _, y, _ = lsim((A, B, Cm, np.zeros((1, 1))), F, t, interp=True)
    return y


def sweep_force(f0, f1, T, tail, fs):
    exc = Excitation(0, 1.0, f0, f1, T, 0.0)
    t = np.arange(int(round((T + tail) * fs)) + 1) / fs
    return np.array([force(ti, exc) if ti <= T else 0.0 for ti in t])


@pytest.mark.parametrize("n_dof", [1, 3])
@pytest.mark.parametrize("estimator", ["H1", "H2"])
def test_sweep_frf_equals_analytic(n_dof, estimator):
    """A log sweep (the solver's own formula) through linear SDOF / 3-DOF systems:
    H1 and H2 within 1 % and 1 degree of the analytic FRF in every resonance band,
    with the Fig. 4 averaged downsampled datasets (decimation 4, 4 datasets)."""
    fs = 8000.0
    M, K, C, fn = chain(n_dof)
    F = sweep_force(5.0, 400.0, 4.0, 2.0, fs)
    x = simulate(M, K, C, F, fs)
    freq, H = frf(x, F, fs, estimator=estimator, window="boxcar", fs_out=2000.0, n_datasets=4)
    Ha = analytic_frf(M, K, C, freq)
    zeta = 0.02
    for f_r in fn:
        band = np.abs(freq / f_r - 1) < 2 * zeta  # the half-power band, twice over
        mag = np.abs(H[band] / Ha[band])
        ph = np.degrees(np.angle(H[band] / Ha[band]))
        assert np.all(np.abs(mag - 1) < 0.01), (f_r, mag.min(), mag.max())
        assert np.all(np.abs(ph) < 1.0), (f_r, ph.min(), ph.max())
    # and the peaks found on |H| are those of the analytic |H| (within 0.05 %)
    peaks = frf_peaks(freq, H, 5.0, 400.0, min_prominence_db=6)
    lab = label_peaks(peaks, {f"M{i}": f for i, f in enumerate(fn)})
    assert len(lab) == n_dof
    for i, f in enumerate(fn):
        fine = np.linspace(0.9 * f, 1.1 * f, 20001)
        f_peak = fine[np.argmax(np.abs(analytic_frf(M, K, C, fine)))]
        assert abs(lab[f"M{i}"] / f_peak - 1) < 5e-4, (lab, f_peak)


def _random_test(noise_on, seed=1):
    """SDOF under band-limited random force, noise added on input or output."""
    rng = np.random.default_rng(seed)
    fs, n = 1000.0, 2**18
    M, K, C, fn = chain(1, k=3.95e4, zeta=0.03)  # fn ~ 31.6 Hz
    sos = ss.butter(4, 200.0, fs=fs, output="sos")
    F = ss.sosfilt(sos, rng.standard_normal(n))
    x = simulate(M, K, C, F, fs)
    Fm, xm = F.copy(), x.copy()
    if noise_on == "output":
        xm = x + 0.3 * np.std(x) * rng.standard_normal(n)
    else:
        Fm = F + 0.5 * np.std(F) * rng.standard_normal(n)
    res = {}
    for est in ("H1", "H2"):
        freq, H = frf(xm, Fm, fs, estimator=est, window="hann", nperseg=4096)
        Ha = analytic_frf(M, K, C, freq)
        band = (freq > 0.5 * fn[0]) & (freq < 3 * fn[0])
        res[est] = np.median(np.abs(H[band] / Ha[band]))
    return res


def test_h1_unbiased_h2_biased_with_output_noise():
    r = _random_test("output")
    assert abs(r["H1"] - 1) < 0.03, r
    assert r["H2"] > 1.1, r


def test_h2_unbiased_h1_biased_with_input_noise():
    r = _random_test("input")
    assert abs(r["H2"] - 1) < 0.03, r
    # |H1| = |H| / (1 + S_nn / S_ff): white noise of 0.5 std over a 200-Hz force band
    assert r["H1"] < 0.9, r


@pytest.mark.parametrize("window", ["hann", "boxcar", ("tukey", 0.25), "exponential:3"])
@pytest.mark.parametrize("nperseg, detrend", [(None, False), (1000, False), (512, True)])
@pytest.mark.parametrize("n", [4096, 4001])
def test_psd_csd_match_scipy(window, nperseg, detrend, n):
    rng = np.random.default_rng(n)
    x = rng.standard_normal(n) + 0.3
    y = np.convolve(x, [0.5, 0.2, -0.1], "same") + 0.1 * rng.standard_normal(n)
    from slipdamp.analysis import window_array

    seg = nperseg or n
    w = window_array(window, seg)
    kw = dict(
        fs=250.0,
        window=w,
        nperseg=seg,
        noverlap=seg // 2 if nperseg else 0,
        detrend="constant" if detrend else False,
    )
    f, S = csd(x, y, 250.0, window=window, nperseg=nperseg, detrend=detrend)
    f2, S2 = ss.csd(y, x, **kw)  # scipy forms conj(first) * second
    np.testing.assert_allclose(f, f2)
    np.testing.assert_allclose(S, S2, rtol=1e-10, atol=1e-12 * np.abs(S2).max())
    _, P = psd(x, 250.0, window=window, nperseg=nperseg, detrend=detrend)
    _, P2 = ss.welch(x, **kw)
    np.testing.assert_allclose(P, P2, rtol=1e-10, atol=1e-12 * P2.max())


def test_psd_integral_is_variance():
    """Parseval for the density: integral of the one-sided PSD = mean square (boxcar)."""
    rng = np.random.default_rng(3)
    x = rng.standard_normal(10000)
    f, P = psd(x, 100.0, window="boxcar")
    assert np.sum(P) * (f[1] - f[0]) == pytest.approx(np.mean(x**2), rel=1e-12)


def jenkins_force(g, k, slip_force):
    """Jenkins element (spring k in series with a Coulomb slider at +-slip_force) driven by g(t)."""
    F = np.empty_like(g)
    z = 0.0  # slider position
    for i, gi in enumerate(g):
        f = k * (gi - z)
        if abs(f) > slip_force:
            f = np.sign(f) * slip_force
            z = gi - f / k
        F[i] = f
    return F


def _periodic_jenkins(amps, phases, f0=10.0, fs=20000.0, cycles=8, k=1e6, fsl=0.5):
    t = np.arange(int(round((cycles + 1) * fs / f0))) / fs
    g = sum(
        a * np.sin(2 * np.pi * (i + 1) * f0 * t + p)
        for i, (a, p) in enumerate(zip(amps, phases, strict=True))
    )
    F = jenkins_force(g, k, fsl)
    keep = t >= 1.0 / f0  # drop the first cycle: the steady loop is periodic
    n = int(round(cycles * fs / f0))
    return g[keep][:n], F[keep][:n], fs, f0


def test_single_tone_jenkins_loop_area_closed_form():
    """S_1 = cycles * 4 mu N (x_a - mu N / k), other bands empty; nothing below x_a = mu N / k."""
    k, fsl, xa = 1e6, 0.5, 2e-6
    g, F, fs, f0 = _periodic_jenkins([xa], [0.0], k=k, fsl=fsl)
    h = harmonic_dissipation(g, F, fs, f0, n_max=6)
    exact = 8 * 4 * fsl * (xa - fsl / k)
    assert h.areas[0] == pytest.approx(exact, rel=2e-3)
    assert np.all(np.abs(h.areas[1:]) < 1e-6 * exact)
    assert hysteresis_area(g, F) == pytest.approx(exact, rel=2e-3)
    g, F, fs, f0 = _periodic_jenkins([0.9 * fsl / k], [0.0], k=k, fsl=fsl)
    assert abs(harmonic_dissipation(g, F, fs, f0).total) < 1e-12


def test_two_tone_jenkins_areas_match_direct_integral():
    """Two-tone slip: each S_n equals the direct trapezoidal integral of F_n dg_n of the
    band signals, and all bands plus the residual equal the integral of F dg (Parseval)."""
    g, F, fs, f0 = _periodic_jenkins([2e-6, 0.8e-6], [0.0, 0.7])
    h = harmonic_dissipation(g, F, fs, f0, n_max=6)
    direct = [hysteresis_area(h.slip_n[i], h.force_n[i]) for i in range(6)]
    total = hysteresis_area(g, F)
    assert h.areas[0] > 0 and h.areas[1] != 0
    for s, d in zip(h.areas, direct, strict=True):
        assert s == pytest.approx(d, rel=1e-3, abs=1e-4 * total)
    assert h.total == pytest.approx(total, rel=1e-3)
    # with the slip only at f0 and 2 f0 the bands n >= 3 hold no work
    assert np.all(np.abs(h.areas[2:]) < 1e-6 * total)
    assert abs(h.residual) < 1e-6 * total


def test_eta_se_rms_and_nse_closed_forms():
    """SE(t) = E0 + a cos(2 pi f1 t): SE_RMS^(1) = a / 2 (Eq. 25: (1/sqrt2) * rms a/sqrt2)."""
    fs, T, f1, a = 2000.0, 10.0, 50.0, 3e-3
    t = np.arange(int(T * fs)) / fs
    se = 1e-2 + a * np.cos(2 * np.pi * f1 * t)
    assert se_rms_band(se, fs, f1) == pytest.approx(a / 2, rel=1e-3)
    np.testing.assert_allclose(eta_n([1e-3, 2e-3], a / 2), [2e-3 / a, 4e-3 / a])
    assert nse(2 * se, se, fs) == pytest.approx(2.0)
    with pytest.raises(InputError, match="se_pristine"):
        nse(se, se[:-5], fs)


def test_downsampled_datasets_offsets_and_errors():
    x = np.arange(100.0)
    ds, fs = downsampled_datasets(x, 100.0, 25.0, 4, antialias_fraction=0.99)
    assert fs == 25.0 and len(ds) == 4 and {d.size for d in ds} == {25}
    with pytest.raises(InputError, match="n_datasets"):
        downsampled_datasets(x, 100.0, 25.0, 5)
    with pytest.raises(InputError, match="fs_out"):
        downsampled_datasets(x, 100.0, 30.0, 1)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: psd(np.array([1.0]), 10.0), "x"),
        (lambda: psd(np.array([1.0, np.nan, 2.0]), 10.0), "NaN"),
        (lambda: frf(np.ones(10), np.ones(9), 10.0), "x, f"),
        (lambda: frf(np.ones(10), np.ones(10), 10.0, estimator="H3"), "estimator"),
        (lambda: harmonic_dissipation(np.ones(100), np.ones(100), 100.0, 10.0), "Nyquist"),
        (lambda: harmonic_dissipation(np.ones(100), np.ones(100), 100.0, 0.0), "f1"),
        (lambda: hysteresis_area(np.ones(3), np.ones(4)), "shapes"),
        (lambda: psd(np.ones(10), 10.0, window="nowindow"), "window"),
    ],
)
def test_bad_input_raises_package_error(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_loop_coherence_closed_form():
    """kappa of two equal tones whose force-to-slip phases differ by d is cos^2(d / 2)
    (|c1 + c2|^2 / (2 (|c1|^2 + |c2|^2)) with |c1| = |c2|); one tone gives 1."""
    from slipdamp.analysis.harmonics import LOOP_COHERENCE_MIN, loop_coherence

    fs, n = 1000.0, 4000
    t = np.arange(n) / fs
    for d in (0.0, 0.7, 1.6, 2.5, np.pi):
        g = np.sin(2 * np.pi * 50 * t) + np.sin(2 * np.pi * 52 * t)
        F = 3 * (np.sin(2 * np.pi * 50 * t + 0.4) + np.sin(2 * np.pi * 52 * t + 0.4 + d))
        # whole periods of both tones: the Hilbert transform is exact to round-off
        assert loop_coherence(g, F) == pytest.approx(np.cos(d / 2) ** 2, abs=1e-12)
    # one tone under any envelope, any fixed phase: a closed loop
    env = np.exp(-(((t - 2.0) / 0.5) ** 2))
    k = loop_coherence(env * np.sin(2 * np.pi * 50 * t), env * np.cos(2 * np.pi * 50 * t))
    assert k == pytest.approx(1.0, abs=1e-9) and k >= LOOP_COHERENCE_MIN
    assert loop_coherence(np.zeros(n), np.ones(n)) == 0.0
    with pytest.raises(InputError):
        loop_coherence(np.zeros(4), np.zeros(5))


def test_modal_damping_says_why_a_mode_is_left_out():
    """A 0.1-s sweep 5-2000 Hz at 8 kHz: B1 (54 Hz) has no crossing 5 periods from the
    ends, one mode lies above 0.3 fs, one above the sweep, one is barely excited."""
    from slipdamp.analysis.modal_damping import (
        ModalSeries,
        sweep_modal_damping,
        sweep_modal_damping_left_out,
    )

    fs, T = 8000.0, 0.1
    t = np.arange(int(fs * T)) / fs
    exc = 5.0 * 400.0 ** (t / T)
    modes = [("B1", 54.0, 1.0), ("B2", 340.0, 1.0), ("L1", 500.0, 1e-4), ("T2", 2200.0, 1.0),
             ("B1", 2900.0, 1.0)]  # B1's second limit: above 0.3 fs
    q = np.zeros((t.size, len(modes)))
    for j, (_, f, a) in enumerate(modes):
        tc = T * np.log(f / 5.0) / np.log(400.0)
        q[:, j] = a * np.exp(-(((t - tc) / 0.01) ** 2)) * np.sin(2 * np.pi * f * t) / f
    k = len(modes)
    s = ModalSeries(time=t, coordinate=q, labels=tuple(m[0] for m in modes),
                    limits=("stuck",) * 4 + ("open",),
                    frequencies_hz=np.array([m[1] for m in modes]),
                    load_participation=np.ones(k), output_participation=np.ones(k),
                    force=np.zeros_like(t), dissipated=np.zeros_like(t))
    kept, why = sweep_modal_damping_left_out(s, fs, exc)
    assert [m.label for m in kept] == ["B2"] == [m.label for m in sweep_modal_damping(s, fs, exc)]
    assert set(why) == {"B1", "L1", "T2"}
    # B1's stuck limit came further (inside the sweep) than its open one (above 0.3 fs)
    assert why["B1"].startswith("no energy peak at least 5 periods (0.0926 s)")
    assert why["T2"] == "2200 Hz is outside the sweep"
    assert why["L1"].startswith("barely excited") and "floor 0.0001" in why["L1"]
    # energy ratio (1e-4)^2 (equal omega A at both, the amplitudes scaled by 1 / f)
    ratio = float(why["L1"].split("is ")[1].split(" of")[0])
    assert ratio == pytest.approx(1e-8, rel=0.1)
