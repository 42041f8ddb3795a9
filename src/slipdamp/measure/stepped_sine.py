"""SensorBackbone from stepped-sine FRFs at several force levels.

Near an isolated mode the response at the sensor to a force F at frequency
Omega is, in the single-nonlinear-mode picture (the mode's shape does not
change with amplitude, its frequency omega and damping ratio zeta do)::

    X = A F / (omega(a)^2 - Omega^2 + 2 i zeta(a) omega(a) Omega)      (m)

with A = phi_sensor phi_force the modal constant (1/kg) and a = |X|.  At the
phase-resonance point the displacement lags the force by 90 degrees, so
Omega = omega(a) and |X| = A F / (2 zeta omega^2): each force level gives one
backbone point,

    omega = Omega_90,   a = |X(Omega_90)|,   zeta = A F / (2 omega^2 a).

Omega_90 is where Re X changes sign (X lagging), interpolated linearly between
the two frequency lines around it, and |X| interpolated there the same way.
A comes from the lowest level's FRF, taken as linear, by a rational-fraction
fit of one mode (:func:`sdof_fit`, Levy's linearised least squares over the
half-power band widened :data:`FIT_BAND` times).

Beside it, the per-level **equivalent-linear** fit: :func:`sdof_fit` on each
level's own FRF, omega and zeta of the best linear SDOF, a the fitted peak
|X(omega)|.  The two agree for a linear system; where friction makes the
FRF's shape differ from a linear one at that level they do not, and the
figure shows how far apart they are.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import InputError
from .types import FRF, SensorBackbone

#: the rational-fraction fit covers this many half-power bandwidths around the peak
FIT_BAND = 3.0


class SdofFit(NamedTuple):
    """One mode fitted to a receptance near its peak."""

    omega: float  #: natural frequency (rad/s)
    zeta: float  #: damping ratio (-)
    modal_constant: complex  #: A (1/kg): X/F = A / (omega^2 - Omega^2 + 2 i zeta omega Omega)
    peak: float  #: |X/F| of the fitted model at Omega = omega (m/N)


def sdof_fit(frequency_hz: np.ndarray, receptance: np.ndarray) -> SdofFit:
    """Levy's least squares of H (omega^2 + i beta Omega) - A = H Omega^2 over the band
    FIT_BAND half-power widths around |H|'s peak (unknowns omega^2, beta = 2 zeta omega, A)."""
    w = 2 * np.pi * np.asarray(frequency_hz, float)
    H = np.asarray(receptance, complex)
    k = int(np.argmax(np.abs(H)))
    half = np.abs(H[k]) / np.sqrt(2)
    lo = k
    while lo > 0 and np.abs(H[lo]) > half:
        lo -= 1
    hi = k
    while hi < H.size - 1 and np.abs(H[hi]) > half:
        hi += 1
    width = max(w[hi] - w[lo], 3 * (w[min(k + 1, w.size - 1)] - w[max(k - 1, 0)]))
    sel = np.abs(w - w[k]) <= 0.5 * FIT_BAND * width
    if sel.sum() < 4:
        sel = np.zeros(w.size, bool)
        sel[max(0, k - 3):k + 4] = True
    Hs, ws = H[sel], w[sel]
    # columns: omega^2, beta, Re A, Im A  ->  H (omega^2 + i beta Omega) - A = H Omega^2
    cols = np.column_stack([Hs, 1j * ws * Hs, -np.ones_like(Hs), -1j * np.ones_like(Hs)])
    rhs = Hs * ws**2
    sol = np.linalg.lstsq(np.vstack([cols.real, cols.imag]),
                          np.concatenate([rhs.real, rhs.imag]), rcond=None)[0]
    w2, beta, a_re, a_im = sol
    if not w2 > 0:
        raise InputError("frf", "no resonance in the frequency range (the fit finds none)")
    omega = float(np.sqrt(w2))
    A = complex(a_re, a_im)
    return SdofFit(omega, float(beta / (2 * omega)), A, float(abs(A) / abs(beta * omega)))


class ResonancePoint(NamedTuple):
    """Where the response lags the force by 90 degrees."""

    omega: float  #: rad/s
    amplitude: float  #: |X / F| there (m/N)


def phase_resonance(frequency_hz: np.ndarray, receptance: np.ndarray) -> ResonancePoint:
    """The line pair where Re H changes sign with Im H < 0 (displacement lagging), nearest
    the peak of |H|; omega and |H| interpolated linearly between the two lines."""
    f = np.asarray(frequency_hz, float)
    H = np.asarray(receptance, complex)
    re = H.real
    cross = np.flatnonzero((np.sign(re[:-1]) != np.sign(re[1:])) & (H.imag[:-1] < 0)
                           & (H.imag[1:] < 0))
    if cross.size == 0:
        raise InputError("frf", "no resonance in the frequency range (the response never "
                         "lags the force by 90 degrees)")
    k = cross[np.argmin(np.abs(cross - int(np.argmax(np.abs(H)))))]
    s = re[k] / (re[k] - re[k + 1])
    omega = 2 * np.pi * (f[k] + s * (f[k + 1] - f[k]))
    mag = np.abs(H[k]) + s * (np.abs(H[k + 1]) - np.abs(H[k]))
    return ResonancePoint(float(omega), float(mag))


def identify_stepped_sine(frfs: list[FRF], mode: str | None = None,
                          sensor_mm=None, direction=None) -> SensorBackbone:
    """The backbone of stepped-sine FRFs, one per force level (module docstring).

    Parameters
    ----------
    frfs : list of FRF
        Each with its ``force_n`` (N); any response quantity (converted to receptance).
    mode : str or None
        The mode's label.
    sensor_mm, direction : tuples or None
        Where the response was measured (default: what the files say).

    Returns
    -------
    SensorBackbone
        ``method`` "stepped-sine" (phase resonance with the lowest level's modal
        constant), one point per level in rising force; ``extra["equivalent_linear"]``
        holds the per-level SDOF fits (amplitude_mm, frequency_hz, damping_ratio).

    Raises
    ------
    InputError
        ``frfs`` with fewer than two levels, non-finite or unsorted lines, or no
        resonance in an FRF's range (naming its file).
    """
    if len(frfs) < 2:
        raise InputError("frfs", f"needs FRFs at two force levels at least, got {len(frfs)}")
    order = np.argsort([f.force_n for f in frfs])
    frfs = [frfs[i] for i in order]
    rows, eq = [], []
    for frf in frfs:
        f = np.asarray(frf.frequency_hz, float)
        where = frf.source or frf.name or "frf"
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(frf.values))):
            raise InputError(where, "holds NaN or infinite values")
        if not np.all(np.diff(f) > 0):
            raise InputError(where, "frequency lines are not strictly increasing")
        H = frf.receptance()
        try:
            pr = phase_resonance(f, H)
            fit = sdof_fit(f, H)
        except InputError as exc:
            raise InputError(where, exc.reason) from None
        rows.append((float(frf.force_n), pr))
        eq.append(fit)
    A = eq[0].modal_constant.real
    F = np.array([r[0] for r in rows])
    omega = np.array([r[1].omega for r in rows])
    x = F * np.array([r[1].amplitude for r in rows])
    zeta = np.abs(A) * F / (2 * omega**2 * x)
    first = frfs[0]
    return SensorBackbone(
        method="stepped-sine",
        amplitude_mm=1e3 * x,
        frequency_hz=omega / (2 * np.pi),
        damping_ratio=zeta,
        mode=mode,
        sensor_mm=sensor_mm if sensor_mm is not None else first.sensor_mm,
        direction=direction if direction is not None else first.direction,
        source=tuple(dict.fromkeys(f.source for f in frfs if f.source)),
        extra={
            "force_n": F.tolist(),
            "modal_constant_per_kg": float(A),
            "modal_constant_from": "rational-fraction SDOF fit of the lowest level",
            "equivalent_linear": {
                "amplitude_mm": [1e3 * Fi * e.peak for Fi, e in zip(F, eq, strict=True)],
                "frequency_hz": [e.omega / (2 * np.pi) for e in eq],
                "damping_ratio": [e.zeta for e in eq],
            },
        },
    )
