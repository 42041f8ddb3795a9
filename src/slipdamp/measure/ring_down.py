"""Backbone of a measured free decay: frequency and damping ratio against amplitude.

The signal processing is analysis/ring_down.py's (one implementation for a
simulated and a measured decay): a zero-phase Butterworth band-pass around the
mode, the analytic signal A exp(i theta), and straight-line fits of theta and
ln A over windows, omega = d theta / dt and zeta = -(d ln A_x / dt) / omega.
What a measurement adds, each choice taken from the data:

* **Band.** Given, or [f / r, f r] (r = analysis.modal_damping.BAND_RATIO)
  around the dominant peak of the record's spectrum (no window: a decay is
  its own; the peak refined by a parabola through the log magnitudes).
* **Start and end.** The decay starts at the band-passed envelope's maximum (an
  impact, a release, a shaker cut-off); the first and last samples over which
  the band-pass filter's impulse response exceeds 1e-3 of its peak
  (:func:`filter_settling_samples`) are left out at each end, as filter transients.
* **Smoothing.** Each window spans the time in which the envelope falls by
  :data:`WINDOW_DROP`, at least :data:`MIN_PERIODS` periods
  (:func:`adaptive_windows`); windows overlap by half.  Long where the decay is
  slow (more noise averaged), short where it is fast, and within each the
  amplitude changes by the same small fraction.
* **Displacement amplitude.** A velocity or acceleration channel's envelope is
  divided by omega or omega^2 (the first harmonic), and its decay rate
  corrected by k d ln omega / dt (k = 1, 2; the derivative taken across the
  windows' frequencies), so that every channel gives the displacement backbone.
* **What is left out.** The in-band noise level is the median of the record's
  Welch PSD next to the band (most lines there hold no mode; a velocity's or
  acceleration's noise rises with frequency, so the whole spectrum's median
  would not do) times the band-pass's noise bandwidth, and at least
  :data:`RESOLUTION` of the envelope's peak.  Windows whose envelope falls
  anywhere below :data:`SNR_MIN` times the noise envelope, or whose frequency
  leaves the band, are left out as noise; windows whose damping ratio has a
  standard deviation above :data:`MAX_RELATIVE_SD` of its value (a
  neighbouring mode's beat, an excitation still acting) are left out too.
  Both are reported as amplitude ranges in the backbone's notes, never as points.
* **Uncertainty.** Per window, the standard deviation of the log envelope's slope
  has two parts added in quadrature: the fit's residuals (Newey-West's long-run
  variance over a lag of 4 / B, B the band's width in Hz: band-limited residuals
  stay correlated over about 1 / B), and the noise's share, 12 sigma_l^2 / (B T^3)
  for a window of T seconds with the log envelope scattering by
  sigma_l = noise / (sqrt 2 A) per independent sample; the phase's slope likewise.
"""

from __future__ import annotations

import numpy as np
import scipy.signal as sig
from scipy.ndimage import uniform_filter1d

from ..analysis.modal_damping import BAND_ORDER, BAND_RATIO
from ..analysis.ring_down import analytic, check_uniform_time, window_fits
from ..errors import InputError
from .types import DERIVATIVE_ORDER, Backbone, TimeSeries

#: a fit window spans the periods over which the envelope falls by this fraction
WINDOW_DROP = 0.4
#: ... but at least this many periods (the phase fit needs a few)
MIN_PERIODS = 4
#: windows with an envelope below this times the in-band noise envelope are left out
SNR_MIN = 10.0
#: windows whose damping ratio's standard deviation exceeds this fraction are left out
MAX_RELATIVE_SD = 0.02
#: the envelope must fall at least this fraction over the analysed record to be a decay
MIN_DECAY = 0.2
#: the noise is measured on either side of the band, out to this factor beyond its edges
NOISE_SPAN = 4.0
#: the smallest envelope analysed, relative to its peak: a 24-bit acquisition resolves
#: about 1e-7 of its full scale, so a record's own noise lies above this
RESOLUTION = 1e-6
#: fraction of the filter's peak impulse response that counts as settled
SETTLED = 1e-3


def dominant_frequency(x: np.ndarray, fs: float, f_min_hz: float = 0.0) -> float:
    """Frequency (Hz) of the largest peak of |rfft(x)| above ``f_min_hz``, refined by a
    parabola through the log magnitudes of the peak line and its neighbours.  No window:
    a free decay is its own (a Hann window would weigh its start, where the mode is, by
    almost nothing in a record that goes on into the noise)."""
    n = x.size
    X = np.abs(np.fft.rfft(x - x.mean()))
    f = np.fft.rfftfreq(n, 1.0 / fs)
    lo = max(2, int(np.searchsorted(f, f_min_hz)))
    if lo >= X.size - 1:
        raise InputError("time", "the record is too short for a spectrum")
    k = lo + int(np.argmax(X[lo:-1]))
    a, b, c = np.log(X[k - 1:k + 2] + 1e-300)
    shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) < 0 else 0.0
    return float((k + shift) * fs / n)


def filter_settling_samples(f_hz: float, band_ratio: float, fs: float) -> int:
    """Samples until the band-pass's impulse response stays below SETTLED of its peak."""
    sos = sig.butter(BAND_ORDER, [f_hz / band_ratio, f_hz * band_ratio], btype="band", fs=fs,
                     output="sos")
    n = int(np.ceil(200 * fs / (f_hz * (band_ratio - 1 / band_ratio))))
    imp = np.zeros(n)
    imp[0] = 1.0
    h = np.abs(sig.sosfilt(sos, imp))
    return int(np.flatnonzero(h >= SETTLED * h.max())[-1]) + 1


def _noise_envelope(x: np.ndarray, fs: float, f_hz: float, band_ratio: float) -> float:
    """RMS envelope (units of x) of the record's noise inside the band: the median of the
    Welch PSD (one-sided) on either side of the band, up to NOISE_SPAN times beyond its
    edges (the whole spectrum if that holds fewer than 8 lines), times the filter's
    equivalent noise bandwidth, times sqrt 2."""
    f, p = sig.welch(x - x.mean(), fs=fs, nperseg=min(x.size, 4096))
    lo, hi = f_hz / band_ratio, f_hz * band_ratio
    near = ((f >= lo / NOISE_SPAN) & (f < lo)) | ((f > hi) & (f <= hi * NOISE_SPAN))
    if near.sum() >= 8:  # the noise next to the band: coloured noise (a derivative's) too
        p = p[near]
    sos = sig.butter(BAND_ORDER, [f_hz / band_ratio, f_hz * band_ratio], btype="band", fs=fs,
                     output="sos")
    _, h = sig.sosfreqz(sos, worN=8192, fs=fs)
    enbw = np.sum(np.abs(h) ** 4) * (fs / 2) / h.size  # filtfilt: |H|^2 applied twice
    return float(np.sqrt(2 * np.median(p) * enbw))


def noise_floor(x: np.ndarray, env: np.ndarray, fs: float, f_hz: float,
                band_ratio: float) -> float:
    """The in-band noise envelope (units of x), and never below RESOLUTION of the
    envelope's peak (a noise-free record's floor is its arithmetic's, not a noise's)."""
    return max(_noise_envelope(x, fs, f_hz, band_ratio), RESOLUTION * float(env.max()))


def adaptive_windows(env: np.ndarray, first: int, last: int,
                     n_period: float) -> tuple[np.ndarray, np.ndarray]:
    """Fit windows over samples [first, last): each spans the time in which the envelope
    (smoothed over one period, made non-increasing) falls by WINDOW_DROP, at least
    MIN_PERIODS periods and at most half the span; each starts half a window after the
    previous one."""
    m = max(1, int(round(n_period)))
    smooth = uniform_filter1d(env[first:last], m, mode="nearest")
    neg = -np.minimum.accumulate(smooth)  # non-decreasing
    min_width = int(np.ceil(MIN_PERIODS * n_period))
    max_width = max(min_width, neg.size // 2)  # two windows at least in a short record
    starts, widths = [], []
    s = 0
    while True:
        end = int(np.searchsorted(neg, -(1 - WINDOW_DROP) * -neg[s]))
        width = min(max(end - s, min_width), max_width)
        if s + width > neg.size:
            break
        starts.append(first + s)
        widths.append(width)
        s += max(1, width // 2)
    return np.asarray(starts, int), np.asarray(widths, int)


def _ranges(mask: np.ndarray, amplitude_mm: np.ndarray) -> str:
    a = amplitude_mm[mask]
    return f"{a.min():.3g} to {a.max():.3g} mm"


def identify_ring_down(series: TimeSeries, band_hz: tuple[float, float] | None = None,
                       mode: str | None = None,
                       sensor_mm: tuple[float, float, float] | None = None,
                       direction: tuple[float, float, float] | None = None) -> Backbone:
    """Frequency and damping ratio against displacement amplitude of a measured free decay.

    Parameters
    ----------
    series : TimeSeries
        A displacement (m), velocity (m/s) or acceleration (m/s^2) channel, uniformly
        sampled.
    band_hz : (lo, hi) or None
        The band-pass (Hz); None finds it around the spectrum's dominant peak.
    mode : str or None
        The mode's label, written to the backbone.
    sensor_mm, direction : tuples or None
        Where the channel measures (default: what the file says, if anything).

    Returns
    -------
    Backbone
        ``method`` "ring-down", one point per kept window, in time order (amplitude
        falling), with standard deviations; ``notes`` say what was left out.

    Raises
    ------
    InputError
        Naming the argument: ``series`` (a force channel, NaN/inf samples, too short a
        decay, no decay), ``time`` (unsorted or uneven samples), ``band_hz`` (not
        0 < lo < hi, or above the Nyquist frequency).
    """
    if series.quantity not in DERIVATIVE_ORDER:
        raise InputError("series", f"{series.name!r} is a {series.quantity} channel; a ring-down "
                         "needs displacement, velocity or acceleration")
    t = np.asarray(series.time_s, float)
    x = np.asarray(series.values, float)
    if x.shape != t.shape:
        raise InputError("series", f"{x.size} samples against {t.size} times")
    if not np.all(np.isfinite(x)):
        raise InputError("series", f"{series.name!r} holds NaN or infinite samples")
    fs = check_uniform_time(t)
    nyquist = 0.5 * fs
    if band_hz is None:
        f0 = dominant_frequency(x, fs, f_min_hz=4 * fs / x.size)
        ratio = BAND_RATIO
        if f0 * ratio >= nyquist:
            raise InputError("band_hz", f"the dominant peak {f0:.4g} Hz lies too close to the "
                             f"Nyquist frequency {nyquist:.4g} Hz for a band around it")
    else:
        lo, hi = (float(v) for v in band_hz)
        if not 0 < lo < hi:
            raise InputError("band_hz", f"needs 0 < lo < hi, got {lo:g}:{hi:g}")
        if hi >= nyquist:
            raise InputError("band_hz", f"{hi:g} Hz is not below the Nyquist frequency "
                             f"{nyquist:.4g} Hz")
        f0, ratio = float(np.sqrt(lo * hi)), float(np.sqrt(hi / lo))
    n_period = fs / f0
    settle = filter_settling_samples(f0, ratio, fs)
    env, theta = analytic(x, fs, f0, ratio)
    start = int(np.argmax(env[: max(1, env.size - settle)]))
    first = max(start, settle)
    last = x.size - settle
    if last - first < 2 * MIN_PERIODS * n_period:
        raise InputError("series", f"{series.name!r}: after the filter's {settle / fs:.3g} s "
                         f"settling at each end, too few periods of {f0:.4g} Hz remain for one "
                         f"band (needs {2 * MIN_PERIODS}, has {(last - first) / n_period:.1f})")
    noise = noise_floor(x, env, fs, f0, ratio)
    span = slice(first, last)
    loud = np.flatnonzero(env[span] >= SNR_MIN * noise)
    top = first + (int(loud[-1]) + 1 if loud.size else 0)
    drop = 1 - env[top - 1] / env[first] if top > first else 0.0
    if top - first < 2 * MIN_PERIODS * n_period or drop < MIN_DECAY:
        raise InputError("series", f"{series.name!r}: no decay above the noise "
                         f"(the envelope falls {100 * drop:.0f} % over the analysed record, "
                         f"{SNR_MIN:g} x above the noise, needs {100 * MIN_DECAY:.0f} %)")
    # the windows cover the decay above the noise and a little beyond (what is left out
    # there is reported), not a long tail of noise
    end = min(x.size - settle, top + (top - first) // 10 + int(2 * MIN_PERIODS * n_period))
    starts, widths = adaptive_windows(env, first, end, n_period)
    # residuals of band-limited signals stay correlated over about 1 / B; four times that
    # is the Newey-West lag
    lag = int(np.ceil(4 * fs / (f0 * (ratio - 1 / ratio))))
    w = window_fits(t, env, theta, starts, widths, correlation_lag=lag)
    k = DERIVATIVE_ORDER[series.quantity]
    # d ln omega / dt across the windows (each omega from a whole window: smoother than a
    # quadratic term within one)
    omega_rate = np.gradient(w.omega, w.time_s) if w.omega.size > 1 else np.zeros(1)
    rate_x = w.log_rate - k * omega_rate / w.omega
    zeta = -rate_x / w.omega
    # the noise's share, from the in-band noise level: the log envelope scatters by
    # sigma_l = noise / (sqrt 2 A) per independent sample, 1 / B apart, and a slope over a
    # window of T has a variance 12 sigma_l^2 / (B T^3); the phase likewise
    bw = f0 * (ratio - 1 / ratio)
    T = widths / fs
    sigma_l = noise / (np.sqrt(2) * w.envelope)
    rate_sd = np.sqrt(12 * sigma_l**2 / (bw * T**3))
    zeta_sd = np.hypot(rate_sd, w.log_rate_se) / np.abs(w.omega)
    f_sd = np.hypot(rate_sd, w.omega_se) / (2 * np.pi)
    amp_mm = 1e3 * w.envelope / w.omega**k
    # a window counts as noise if any of it does (its smallest envelope is the test)
    lowest = np.array([env[a:a + m].min() for a, m in zip(starts, widths, strict=True)])
    in_band = (w.omega > 2 * np.pi * f0 / ratio) & (w.omega < 2 * np.pi * f0 * ratio)
    noisy = (lowest < SNR_MIN * noise) | ~in_band
    scattered = ~noisy & ~(zeta_sd <= MAX_RELATIVE_SD * np.abs(zeta))
    keep = ~noisy & ~scattered
    notes = []
    if noisy.any():
        notes.append(f"left out {int(noisy.sum())} windows at {_ranges(noisy, amp_mm)}: "
                     f"envelope below {SNR_MIN:g} x the in-band noise")
    if scattered.any():
        notes.append(f"left out {int(scattered.sum())} windows at {_ranges(scattered, amp_mm)}: "
                     f"damping scatter above {100 * MAX_RELATIVE_SD:g} % (a neighbouring mode "
                     "or the excitation)")
    if not keep.any():
        raise InputError("series", f"{series.name!r}: no window above the noise with a "
                         "damping estimate of less than "
                         f"{100 * MAX_RELATIVE_SD:g} % scatter")
    return Backbone(
        method="ring-down",
        amplitude_mm=amp_mm[keep],
        frequency_hz=w.omega[keep] / (2 * np.pi),
        damping_ratio=zeta[keep],
        frequency_sd_hz=f_sd[keep],
        damping_ratio_sd=zeta_sd[keep],
        mode=mode,
        sensor_mm=sensor_mm if sensor_mm is not None else series.sensor_mm,
        direction=direction if direction is not None else series.direction,
        source=(series.source,) if series.source else (),
        notes=tuple(notes),
        extra={"channel": series.name, "quantity": series.quantity,
               "band_hz": [f0 / ratio, f0 * ratio],
               "window_periods": (widths[keep] / n_period).tolist(),
               "time_s": w.time_s[keep].tolist(),
               "noise_envelope": noise, "sample_rate_hz": fs},
    )
