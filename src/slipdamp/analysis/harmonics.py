"""Per-harmonic hysteresis loops and their areas (paper Section 4.1, Fig. 11).

Band n (n = 1..n_max) is [n f1 - h f1, n f1 + h f1] with the same half width
h f1 for every n (default h = 0.1), so bands never overlap.  The band-pass is
zero-phase and ideal: the DFT of the record is masked to the band and
transformed back, which gives the n-th loop (g_n(t), F_n(t)).

Its area S_n = integral F_n dg_n over the record is evaluated exactly in the
frequency domain (discrete Parseval; dt = 1 / f_s, N samples, G and F the
DFTs, c_m the one-sided folding factor)::

    S_n = (dt / N) sum_{m in band n} c_m Re( i omega_m G_m conj(F_m) )   [J]

i.e. the integral of Re(S_F gdot) over the band.  The same sum over the bins
outside every band is the residual, so sum_n S_n + residual is the whole
record's integral F dg (with the spectral derivative of g).  A record that
does not end where it starts adds an end error of order |g(T) - g(0)| |F(T)|,
negligible for a sweep whose response has died away at the resonances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft

from ..errors import InputError
from .spectra import _check, one_sided


def harmonic_bands(f1: float, n_max: int = 6, half_width: float = 0.1) -> np.ndarray:
    """(n_max, 2) band edges in Hz: n f1 -/+ half_width f1."""
    if not (np.isfinite(f1) and f1 > 0):
        raise InputError("f1", f"must be a positive frequency, got {f1}")
    if not 0 < half_width < 0.5:
        raise InputError(
            "half_width", f"must lie in (0, 0.5) so bands do not overlap, got {half_width}"
        )
    if int(n_max) < 1:
        raise InputError("n_max", f"must be >= 1, got {n_max}")
    n = np.arange(1, int(n_max) + 1)
    return np.stack([(n - half_width) * f1, (n + half_width) * f1], axis=1)


@dataclass
class HarmonicDissipation:
    """Result of :func:`harmonic_dissipation` (all works in J)."""

    bands_hz: np.ndarray  #: (n_max, 2) band edges
    areas: np.ndarray  #: (n_max,) S_n summed over every channel
    areas_per_channel: np.ndarray  #: (n_max, *channels) S_n of each trailing-axis channel
    residual: float  #: work outside all bands
    total: float  #: sum of areas + residual (whole-record integral F dg)
    freq: np.ndarray  #: DFT bin frequencies, Hz
    work_spectrum: np.ndarray  #: work per bin summed over channels, J
    slip_n: np.ndarray | None  #: (n_max, N, *channels) band-passed slip g_n(t), m
    force_n: np.ndarray | None  #: (n_max, N, *channels) band-passed force F_n(t), N


def _masks(freq: np.ndarray, bands: np.ndarray) -> np.ndarray:
    return np.stack([(freq >= lo) & (freq <= hi) for lo, hi in bands])


def harmonic_dissipation(
    slip: np.ndarray,
    force: np.ndarray,
    fs: float,
    f1: float,
    n_max: int = 6,
    half_width: float = 0.1,
    loops: bool = True,
) -> HarmonicDissipation:
    """Split the friction work of a record into the bands around n f1 (and a residual).

    ``slip`` (m) and ``force`` (N) have time on axis 0 and equal shapes; any
    trailing axes (components, pairs) are channels, summed into ``areas``.
    ``loops=False`` skips the time-domain band signals (memory: 2 n_max times
    the record).
    """
    g = _check(slip, fs, "slip")
    F = _check(force, fs, "force")
    if g.shape != F.shape:
        raise InputError("slip, force", f"shapes differ ({g.shape} vs {F.shape})")
    bands = harmonic_bands(f1, n_max, half_width)
    if bands[-1, 1] >= fs / 2:
        raise InputError(
            "n_max",
            f"band {n_max} reaches {bands[-1, 1]:.4g} Hz, above the Nyquist "
            f"frequency {fs / 2:.4g} Hz of the record",
        )
    N = g.shape[0]
    G = scipy.fft.rfft(g, axis=0)
    Fk = scipy.fft.rfft(F, axis=0)
    freq = scipy.fft.rfftfreq(N, 1.0 / fs)
    omega = 2 * np.pi * freq
    if N % 2 == 0:
        omega[-1] = 0.0  # the Nyquist bin of a real signal has no odd derivative
    shape = (-1,) + (1,) * (g.ndim - 1)
    c = one_sided(len(freq), N).reshape(shape)
    per_bin = (c / (fs * N)) * np.real(1j * omega.reshape(shape) * G * np.conj(Fk))
    masks = _masks(freq, bands)
    areas_ch = np.stack([per_bin[m].sum(axis=0) for m in masks])
    outside = ~masks.any(axis=0)
    residual = float(per_bin[outside].sum())
    areas = areas_ch.reshape(len(bands), -1).sum(axis=1)
    spectrum = per_bin.reshape(len(freq), -1).sum(axis=1)
    slip_n = force_n = None
    if loops:
        slip_n = np.stack([scipy.fft.irfft(G * m.reshape(shape), n=N, axis=0) for m in masks])
        force_n = np.stack([scipy.fft.irfft(Fk * m.reshape(shape), n=N, axis=0) for m in masks])
    return HarmonicDissipation(
        bands_hz=bands,
        areas=areas,
        areas_per_channel=areas_ch,
        residual=residual,
        total=float(areas.sum() + residual),
        freq=freq,
        work_spectrum=spectrum,
        slip_n=slip_n,
        force_n=force_n,
    )


#: a band's loop is closed when its phase coherence (:func:`loop_coherence`) reaches this
LOOP_COHERENCE_MIN = 0.9


def loop_coherence(slip_n: np.ndarray, force_n: np.ndarray) -> float:
    """How well the band's (g_n, F_n) trace one closed loop: the phase coherence (-)::

        kappa = |sum_t F_a(t) conj(g_a(t))|^2 / (sum_t |F_a(t)|^2 sum_t |g_a(t)|^2)

    g_a, F_a the analytic signals (scipy.signal.hilbert) of the band-passed slip and
    force.  kappa = 1 exactly when F_n(t) = Re(c g_a(t)) with one complex c over the
    record: every cycle traces the same ellipse (scaled by the amplitude), a closed
    loop of the same shape and orientation.  When the phase between F_n and g_n
    drifts (the band holds several responses, such as a harmonic of a lower
    resonance and the sweep's own passage, or noise), the cycles' ellipses turn
    against each other and smear into a cloud; kappa falls towards 0
    (Cauchy-Schwarz bounds it to [0, 1]).  Records without motion or force give 0.
    """
    import scipy.signal as sig

    g = np.asarray(slip_n, dtype=float)
    F = np.asarray(force_n, dtype=float)
    if g.shape != F.shape or g.ndim != 1:
        raise InputError("slip_n, force_n", f"need equal 1-D shapes, got {g.shape}, {F.shape}")
    ga, Fa = sig.hilbert(g), sig.hilbert(F)
    den = float(np.sum(np.abs(Fa) ** 2) * np.sum(np.abs(ga) ** 2))
    if not den > 0:
        return 0.0
    return float(np.abs(np.sum(Fa * np.conj(ga))) ** 2 / den)
