"""Ring-down identification: frequency and damping ratio against amplitude of a free decay.

A free decay (excitation kind "free_decay") starts the beam from one mode's
shape.  A displacement x(t) (m) of the load point -- the analysis stage takes
the mode's share phi_j(out) q_j of it (run_analysis.ring_down_stage) -- is
band-passed around the mode, zero-phase (modal_damping.band_passed:
Butterworth edges f / r and f r), and its analytic signal
x + i H[x] = A(t) exp(i theta(t)) (scipy.signal.hilbert) gives the envelope
A (m) and the phase theta (rad).  Over windows of :data:`FIT_PERIODS`
periods, one period apart, straight-line fits give::

    omega = d theta / dt                 f = omega / (2 pi)        (Hz)
    zeta  = -(d ln A / dt) / omega                                 (-)

the instantaneous frequency and damping ratio of the decay at the window's
amplitude A (its mean envelope).  For light viscous damping zeta is the modal
damping ratio; for friction, zeta(A) is the equivalent damping ratio at that
amplitude, the quantity an EPMC backbone gives (eta = 2 zeta = D / (2 pi U)).
A decay released at rest continues backward in time as its mirror image
grown at the decay rate, x(-tau) = x(tau) exp(2 a tau) (a from a first pass),
which is put before the record for the filter and the transform, so that
their start-up transients stay out of the record: only the first
``skip_periods`` periods (default :data:`START_PERIODS`, for the anti-alias
filter's own start-up in a filtered record; 1 for an unfiltered one) and the
last :data:`END_PERIODS` periods are left out, and so is the tail below
:data:`FLOOR` times the initial envelope.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.fft
import scipy.signal as sig

from ..errors import InputError
from .modal_damping import BAND_RATIO, band_passed

#: periods per straight-line fit of the phase and the log envelope: long enough to
#: average the envelope's ripple from neighbouring modes, short enough to follow an
#: amplitude-dependent decay (a friction-damped mode loses a few % per period)
FIT_PERIODS = 4
#: periods mirrored before t = 0 (see ring_down) and periods then left out at the start
PAD_PERIODS = 10
#: the record's anti-alias filter starts settled on the initial displacement as if it
#: had been constant before t = 0, and that start-up disturbs zeta by 1-50 % over the
#: first 5 periods (measured on a Rayleigh-damped decay): the first 6 are left out
START_PERIODS = 6
#: periods left out at the end (the filter's and the transform's end transients)
END_PERIODS = 8
#: the tail of the decay below this fraction of the initial envelope is not analysed
#: (the record's numerical noise and the static offset's filter residue)
FLOOR = 1e-3


@dataclass(frozen=True)
class RingDown:
    """The decay of one mode (analysis.json ``ring_down``): arrays over the fit windows."""

    mode: str  #: label of the mode the beam started from
    time_s: np.ndarray  #: centre of each window
    amplitude_mm: np.ndarray  #: mean envelope of the load point's displacement
    frequency_hz: np.ndarray  #: instantaneous frequency
    damping_ratio: np.ndarray  #: instantaneous damping ratio

    def to_json(self) -> dict:
        return {
            "mode": self.mode,
            "time_s": self.time_s.tolist(),
            "amplitude_mm": self.amplitude_mm.tolist(),
            "frequency_hz": self.frequency_hz.tolist(),
            "damping_ratio": self.damping_ratio.tolist(),
        }


def check_uniform_time(time: np.ndarray, name: str = "time") -> float:
    """The sample rate (Hz) of a uniformly sampled, finite, increasing time axis.

    Uniform means every sample lies within 1 % of a step of t_0 + i dt (so that
    times printed with a few digits pass); InputError naming ``name`` otherwise.
    """
    t = np.asarray(time, float)
    if t.ndim != 1 or t.size < 3:
        raise InputError(name, f"needs at least 3 samples, got {t.size}")
    if not np.all(np.isfinite(t)):
        raise InputError(name, "contains NaN or infinite values")
    if not np.all(np.diff(t) > 0):
        raise InputError(name, "is not strictly increasing (unsorted or repeated times)")
    dt = (t[-1] - t[0]) / (t.size - 1)
    jitter = np.abs(t - (t[0] + dt * np.arange(t.size))).max()
    if jitter > 0.01 * dt:
        raise InputError(name, f"is not uniformly sampled (a sample lies {jitter / dt:.3g} "
                         "steps off the uniform grid)")
    return 1.0 / dt


def analytic(x: np.ndarray, fs: float, f_hz: float, band_ratio: float = BAND_RATIO,
             n_pad: int = 0, decay: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Envelope A (units of x) and unwrapped phase theta (rad) of x band-passed in
    [f / r, f r] (zero-phase), x + i H[x] = A exp(i theta).

    With ``n_pad`` > 0 the decay is first continued backward in time,
    x(-tau) = x(tau) exp(2 a tau) (a = ``decay``, 1/s), exact for
    x = e^(-a t) cos(omega t) released at rest, so that the filter's and the
    transform's start-up transients stay before t = 0.
    """
    tau = np.arange(n_pad, 0, -1) / fs
    xe = np.concatenate([x[n_pad:0:-1] * np.exp(2 * decay * tau), x])
    ye, _ = band_passed(xe - x.mean(), f_hz, fs, band_ratio)
    z = sig.hilbert(ye)[n_pad:]
    return np.abs(z), np.unwrap(np.angle(z))


class WindowFits(NamedTuple):
    """Straight-line fits of phase and log envelope over windows (arrays over windows)."""

    time_s: np.ndarray  #: window centre (s)
    envelope: np.ndarray  #: mean envelope (units of the signal)
    omega: np.ndarray  #: d theta / dt (rad/s)
    log_rate: np.ndarray  #: d ln A / dt (1/s)
    omega_se: np.ndarray  #: standard error of omega (rad/s), residuals only
    log_rate_se: np.ndarray  #: standard error of d ln A / dt (1/s), residuals only


def _slope_variance(r: np.ndarray, sxx: float, dof: int, lag: int) -> float:
    """Variance of a least-squares slope from its residuals r: independent residuals
    (lag 0), or Newey-West's long-run variance with Bartlett weights up to ``lag``
    samples, sum_k (1 - k / (lag + 1)) C(k), for residuals correlated over that span."""
    c0 = float(r @ r) / max(dof, 1)
    if lag <= 0:
        return c0 / sxx
    n = r.size
    m = min(lag, n - 1)
    size = scipy.fft.next_fast_len(n + m, real=True)
    acov = scipy.fft.irfft(np.abs(scipy.fft.rfft(r, size)) ** 2, size)[: m + 1] / max(dof, 1)
    weights = 1 - np.arange(1, m + 1) / (m + 1)
    return max(c0 + 2 * float(weights @ acov[1:]), c0) / sxx


def window_fits(t: np.ndarray, env: np.ndarray, theta: np.ndarray,
                starts: np.ndarray, width, correlation_lag: int = 0) -> WindowFits:
    """Fit theta = theta_0 + omega tau and ln A = c + s tau over each window [a, a + width)
    (tau from the window's centre; ``width`` in samples, one for all windows or one per
    window): omega, s and their standard errors from the residuals, as if independent
    (``correlation_lag`` 0) or correlated over ``correlation_lag`` samples (Newey-West)."""
    widths = np.broadcast_to(np.asarray(width, int), np.shape(starts))
    out = np.empty((len(starts), 6))
    for i, (a, m) in enumerate(zip(starts, widths, strict=True)):
        seg = slice(a, a + m)
        tt = t[seg] - t[seg].mean()
        n = tt.size
        sxx = float(tt @ tt)
        w, th0 = np.polyfit(tt, theta[seg], 1)
        lg = np.log(env[seg])
        rate, c0 = np.polyfit(tt, lg, 1)
        r_th = theta[seg] - (th0 + w * tt)
        r_lg = lg - (c0 + rate * tt)
        out[i] = (t[seg].mean(), env[seg].mean(), w, rate,
                  np.sqrt(_slope_variance(r_th, sxx, n - 2, correlation_lag)),
                  np.sqrt(_slope_variance(r_lg, sxx, n - 2, correlation_lag)))
    return WindowFits(*out.T)


def ring_down(time: np.ndarray, displacement: np.ndarray, mode: str, f_hz: float,
              band_ratio: float = BAND_RATIO, fit_periods: int = FIT_PERIODS,
              skip_periods: float = START_PERIODS) -> RingDown:
    """Instantaneous frequency and damping ratio of a free decay against its amplitude.

    Parameters
    ----------
    time, displacement : (n,) arrays
        Sample times (s, uniform) and the load point's displacement (m).
    mode : str
        The label of the decaying mode.
    f_hz : float
        Its approximate frequency (Hz): the centre of the band-pass.
    band_ratio : float
        r of the band [f / r, f r] (> 1).
    fit_periods : int
        Periods per fit window (>= 2).
    skip_periods : float
        Periods left out at the start (an unfiltered signal needs 1 at most).

    Returns
    -------
    RingDown
        One entry per window, in time order.
    """
    t = np.asarray(time, float)
    x = np.asarray(displacement, float)
    if t.shape != x.shape or t.ndim != 1:
        raise InputError("displacement", f"shape {x.shape} differs from time's {t.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError("displacement", "contains NaN or infinite values")
    fs = check_uniform_time(t)
    if not band_ratio > 1:
        raise InputError("band_ratio", f"must exceed 1, got {band_ratio}")
    if int(fit_periods) < 2:
        raise InputError("fit_periods", f"must be at least 2, got {fit_periods}")
    if not 0 < f_hz < 0.5 * fs / band_ratio:
        raise InputError("f_hz", f"{f_hz} Hz is not below the band's limit {0.5 * fs / band_ratio}")
    n_period = fs / f_hz
    n_pad = min(x.size - 1, int(np.ceil(PAD_PERIODS * n_period)))
    first = int(np.ceil(skip_periods * n_period))
    last = t.size - int(np.ceil(END_PERIODS * n_period))
    if last - first < (fit_periods + 2) * n_period:
        raise InputError("displacement",
                         f"the decay lasts too few periods of {f_hz:.4g} Hz to identify")
    decay = 0.0
    for _ in range(2):  # the continuation's growth rate a from a first pass without it
        env, theta = analytic(x, fs, f_hz, band_ratio, n_pad, decay)
        mid = slice(first + (last - first) // 4, last - (last - first) // 4)
        decay = max(0.0, -np.polyfit(t[mid], np.log(env[mid]), 1)[0])
    alive = np.flatnonzero(env[first:last] >= FLOOR * env[first])
    last = first + (int(alive[-1]) + 1 if alive.size else 0)
    width = int(round(fit_periods * n_period))
    starts = np.arange(first, last - width, max(1, int(round(n_period))))
    w = window_fits(t, env, theta, starts, width)
    return RingDown(mode=mode, time_s=w.time_s, amplitude_mm=1e3 * w.envelope,
                    frequency_hz=w.omega / (2 * np.pi), damping_ratio=-w.log_rate / w.omega)
