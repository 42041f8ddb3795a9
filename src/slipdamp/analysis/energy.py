"""Strain-energy measures: band RMS (Eq. 25), pseudo-modal damping index (Eq. 24), NSE (Eq. 26).

* SE_RMS^(1) = (1 / sqrt 2) sqrt( integral_{(1-h) f1}^{(1+h) f1} PSD_SE(f) df )   (Eq. 25), J,
  PSD_SE the one-sided PSD (J^2/Hz) of the total strain-energy history, h = 0.1.
  The mean of SE is removed and a Hann window applied by default: SE >= 0 has
  a large mean whose leakage through a rectangular window would otherwise
  reach the band around f1.
* eta_n = S_hysteresis,n / SE_RMS^(1)   (Eq. 24), dimensionless.
* NSE = integral_0^T SE_damaged dt / integral_0^T SE_pristine dt   (Eq. 26).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .spectra import psd


def se_rms_band(
    se: np.ndarray,
    fs: float,
    f1: float,
    half_width: float = 0.1,
    window="hann",
    detrend: bool = True,
) -> float:
    """Band-limited RMS strain energy around f1 (Eq. 25), J.

    Parameters
    ----------
    se : (n,) array
        Strain-energy history (J), sampled at ``fs`` (Hz).
    f1 : float
        The first bending frequency (Hz); the band is (1 -/+ half_width) f1.
    window, detrend :
        Of the PSD (module docstring: Hann, mean removed).

    Examples
    --------
    A strain energy oscillating at f1 with amplitude a holds a^2 / 2 in the band:

    >>> fs, f1 = 1000.0, 50.0
    >>> t = np.arange(20000) / fs
    >>> round(se_rms_band(1.0 + 0.2 * np.sin(2 * np.pi * f1 * t), fs, f1), 3)
    0.1
    """
    if not (np.isfinite(f1) and f1 > 0):
        raise InputError("f1", f"must be a positive frequency, got {f1}")
    se = np.asarray(se, float)
    if se.ndim != 1:
        raise InputError("se", "need a 1-D strain-energy history")
    if (1 + half_width) * f1 >= fs / 2:
        raise InputError(
            "f1", f"band around {f1:.4g} Hz exceeds the Nyquist frequency {fs / 2:.4g} Hz"
        )
    f, P = psd(se, fs, window=window, detrend=detrend)
    band = (f >= (1 - half_width) * f1) & (f <= (1 + half_width) * f1)
    if not band.any():
        raise InputError("se", "record too short to resolve the band around f1")
    df = f[1] - f[0]
    return float(np.sqrt(np.sum(P[band]) * df) / np.sqrt(2.0))


def eta_n(areas: np.ndarray, se_rms_1: float) -> np.ndarray:
    """Pseudo-modal damping index eta_n = S_n / SE_RMS^(1) (Eq. 24), dimensionless.

    >>> eta_n([2e-3, 1e-4], 1e-3).tolist()
    [2.0, 0.1]
    """
    if not (np.isfinite(se_rms_1) and se_rms_1 > 0):
        raise InputError("se_rms_1", f"must be a positive energy, got {se_rms_1}")
    return np.asarray(areas, float) / se_rms_1


def nse(se_damaged: np.ndarray, se_pristine: np.ndarray, fs: float) -> float:
    """Normalised strain energy (Eq. 26): ratio of the time integrals over the same duration.

    >>> nse(np.full(11, 2.0), np.full(11, 4.0), 10.0)
    0.5
    """
    a = np.asarray(se_damaged, float)
    b = np.asarray(se_pristine, float)
    if a.ndim != 1 or b.ndim != 1 or a.size < 2:
        raise InputError("se_damaged, se_pristine", "need 1-D histories of at least two samples")
    if a.size != b.size:
        raise InputError(
            "se_pristine",
            f"{b.size} samples, the damaged record has {a.size}: "
            "the two runs need the same duration and sample rate",
        )
    den = np.trapezoid(b, dx=1.0 / fs)
    if not den > 0:
        raise InputError("se_pristine", "zero strain energy")
    return float(np.trapezoid(a, dx=1.0 / fs) / den)
