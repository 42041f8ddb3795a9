"""Per-mode damping of a sweep from the modal coordinates: eta = D / (2 pi U).

The solvers record the modal coordinates q_j = phi_j^T M u of the linear
limits' modes (modes/projection.py).  For each mode j the sweep crosses:

1. q_j is band-passed around its limit frequency f_j (zero-phase Butterworth
   of order :data:`BAND_ORDER`, edges f_j / r and f_j r, r = ``band_ratio``,
   default :data:`BAND_RATIO`: wide enough for the shift between the limits
   and the softening of a slipping debond, narrow enough to leave out the
   neighbouring modes of the same shape family), giving x_j(t); its analytic
   signal (scipy.signal.hilbert) gives the envelope A_j(t) and the phase.
2. The crossing is the envelope's peak t_c; the cycle around it is
   [t_c - T/2, t_c + T/2], T = 1 / f_c, f_c the mean instantaneous frequency
   over it (Hz): the frequency the beam actually rings at.
3. The mode's peak energy (J) is U = 1/2 omega_c^2 A_c^2, omega_c = 2 pi f_c.
4. The energy it loses in that cycle is its modal energy balance (J)::

       D = integral_cycle F(t) b_j x_j'(t) dt  -  [1/2 omega_c^2 A_j^2]_cycle

   b_j = d . phi_j at the load point (``modal/load_participation``): the work
   the load does on the mode, less the change of the mode's energy (which
   vanishes to second order at the peak).  This is the dissipation of mode j
   alone, by every mechanism (friction, viscous or material damping, and the
   energy the contact passes to other modes), where the record's own
   dissipation over the same cycle (``record_dissipation_j``: FDE + viscous +
   stick loss, all modes) also holds what the modes left ringing from earlier
   crossings dissipate.
5. eta = D / (2 pi U), zeta = eta / 2: for light viscous damping at
   resonance, eta = 2 zeta_j exactly (the equivalent damping ratio).
6. D split by mechanism: the material damping c_jj = phi_j^T C phi_j of the
   mode (``modal/damping``, solver/damping.py) takes (J)::

       D_mat = integral_cycle c_jj x_j'(t)^2 dt

   its viscous work on the mode's own motion (the coupling c_ij of C to
   other modes is left out: :func:`slipdamp.solver.damping.modal_coupling`
   measures it), and the rest, D_fr = D - D_mat, is the friction's (with
   what the contact passes to other modes).  The shares are D_mat / D and
   D_fr / D, and zeta_mat = D_mat / (4 pi U), zeta_fr = D_fr / (4 pi U)
   split zeta the same way.

The modal amplitude is A_c (kg^0.5 m); ``amplitude_mm`` is the mode's share
of the output dof's displacement, |phi_j(out)| A_c.  Each label is reported
once, from the limit (stuck or open) whose coordinate carries more energy at
its crossing: the shape the mode has there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.signal as sig
from scipy.ndimage import uniform_filter1d

from ..errors import InputError

#: band-pass edges f_j / BAND_RATIO .. f_j BAND_RATIO around each mode's limit frequency
BAND_RATIO = 1.25
#: order of the zero-phase Butterworth band-pass (applied forward and backward)
BAND_ORDER = 2
#: periods of the mode at either end of the record where the filter and the Hilbert
#: transform are not trusted (their edge transients last a few periods)
EDGE_PERIODS = 5
#: modes whose peak energy is below this fraction of the most energetic crossing's are
#: barely excited by the load (a lateral mode under a vertical force; on transverse-20
#: an axial mode at 3e-7 and a local open-limit mode at 6e-5 of B1's) and are left out
ENERGY_FLOOR = 1e-4
#: interpolation factor of the cycle integrals (_refined) and the samples kept either
#: side of a crossing, half of them cut as the interpolation filter's edge
REFINE = 16
REFINE_MARGIN = 40
#: highest mode frequency analysed, as a fraction of the sample rate (below the
#: anti-alias corner 0.35 fs)
MAX_FREQUENCY_FRACTION = 0.3


@dataclass(frozen=True)
class ModalDamping:
    """Damping of one mode at its resonance crossing (analysis.json ``modal_damping``)."""

    label: str
    limit: str  #: "stuck" or "open": the limit whose shape was used
    frequency_hz: float  #: f_c, the frequency the mode rings at in the crossing's cycle
    damping_ratio: float  #: zeta = eta / 2
    loss_factor: float  #: eta = D / (2 pi U)
    modal_amplitude: float  #: A_c, envelope of q_j at the crossing (kg^0.5 m)
    amplitude_mm: float  #: |phi_j(out)| A_c, the mode's share at the output dof (mm)
    time_s: float  #: t_c, the crossing (envelope peak)
    energy_j: float  #: U, the mode's peak energy
    dissipation_j: float  #: D, the mode's loss in the cycle (modal energy balance)
    record_dissipation_j: float  #: FDE + viscous + stick loss of the record in that cycle
    material_dissipation_j: float  #: D_mat = integral c_jj x_j'^2 dt over the cycle
    friction_dissipation_j: float  #: D_fr = D - D_mat: friction (and the contact's coupling)
    material_share: float | None  #: D_mat / D (None when D <= 0)
    friction_share: float | None  #: D_fr / D (None when D <= 0)


@dataclass(frozen=True)
class ModalSeries:
    """The record's modal coordinates and what the analysis needs beside them (SI)."""

    time: np.ndarray  #: (n,) s
    coordinate: np.ndarray  #: (n, k) q_j
    labels: tuple[str, ...]
    limits: tuple[str, ...]
    frequencies_hz: np.ndarray  #: (k,) limit eigen-frequencies
    load_participation: np.ndarray  #: (k,) b_j = d . phi_j at the load point
    output_participation: np.ndarray  #: (k,) phi_j at the output dof
    force: np.ndarray  #: (n,) the load F(t), N
    dissipated: np.ndarray  #: (n,) cumulative FDE + viscous + stick loss, J
    #: (k,) c_jj = phi_j^T C phi_j (1/s), the material damping of each mode; None: none
    damping: np.ndarray | None = None


def band_passed(x: np.ndarray, f_hz: float, fs: float, band_ratio: float = BAND_RATIO):
    """x filtered zero-phase in [f / r, f r]; (filtered, its time derivative), the
    derivative spectral (exact for the band-limited signal)."""
    sos = sig.butter(BAND_ORDER, [f_hz / band_ratio, f_hz * band_ratio], btype="band", fs=fs,
                     output="sos")
    y = sig.sosfiltfilt(sos, x)
    n = y.size
    w = 2 * np.pi * scipy.fft.rfftfreq(n, 1.0 / fs)
    dy = scipy.fft.irfft(1j * w * scipy.fft.rfft(y), n)
    return y, dy


def _refined(t: np.ndarray, k: int, n_period: int, signals: tuple[np.ndarray, ...]):
    """The band-limited ``signals`` around sample k, interpolated REFINE times finer
    (polyphase FIR, scipy.signal.resample_poly): the cycle integrals then stay exact to
    well below 0.1 % up to 0.3 fs, where a cycle has only 3 samples.  Returns (time,
    signals) over +/- max(4 periods, REFINE_MARGIN samples), the filter's edges cut."""
    m = max(4 * n_period, REFINE_MARGIN)
    lo, hi = max(0, k - m), min(t.size, k + m + 1)
    dt = t[1] - t[0]
    out = [sig.resample_poly(y[lo:hi], REFINE, 1) for y in signals]
    tf = t[lo] + dt / REFINE * np.arange(out[0].size)
    cut = REFINE_MARGIN // 2 * REFINE
    keep = slice(cut if lo > 0 else 0, -cut if hi < t.size else None)
    return tf[keep], [y[keep] for y in out]


def _local_derivative(y: np.ndarray, dy: np.ndarray, k: int, n_period: int,
                      fs: float) -> np.ndarray:
    """``dy`` with the part :func:`_refined` uses around sample k replaced by the
    spectral derivative of a tapered segment of y around k (Tukey window, flat over
    the middle half, which is that part): exact there for the band-limited y, and
    free of the ringing (Gibbs) that the jumps at the record's ends put into a
    spectral derivative of the whole record.  Near the end of a sweep that ringing
    was 7.6e-3 % of T1's damping ratio on an undamped beam; with the taper, 2e-5 %
    (benchmarks/dissipation_convergence.py, the pristine floor)."""
    m = max(4 * n_period, REFINE_MARGIN)
    lo, hi = max(0, k - 2 * m), min(y.size, k + 2 * m + 1)
    seg = y[lo:hi] * sig.windows.tukey(hi - lo, 0.5)
    w = 2 * np.pi * scipy.fft.rfftfreq(hi - lo, 1.0 / fs)
    local = scipy.fft.irfft(1j * w * scipy.fft.rfft(seg), hi - lo)
    inner = slice(max(lo, k - m), min(hi, k + m + 1))
    out = dy.copy()
    out[inner] = local[inner.start - lo:inner.stop - lo]
    return out


def _interp(t: np.ndarray, y: np.ndarray, at: float) -> float:
    return float(np.interp(at, t, y))


def _cycle_integral(t: np.ndarray, y: np.ndarray, a: float, b: float) -> float:
    """integral_a^b y dt by the trapezoid rule, the end pieces interpolated."""
    inside = (t > a) & (t < b)
    tt = np.concatenate([[a], t[inside], [b]])
    yy = np.concatenate([[_interp(t, y, a)], y[inside], [_interp(t, y, b)]])
    return float(np.trapezoid(yy, tt))


def mode_crossing(s: ModalSeries, j: int, fs: float, valid: tuple[float, float],
                  band_ratio: float = BAND_RATIO) -> ModalDamping | None:
    """The damping of column ``j`` in the cycle of its largest energy within ``valid``
    (s), or None when that cycle lies on the edge of the window (no crossing in it)."""
    t = s.time
    f_j = float(s.frequencies_hz[j])
    w_j = 2 * np.pi * f_j
    x, dx = band_passed(s.coordinate[:, j], f_j, fs, band_ratio)
    energy = 0.5 * dx**2 + 0.5 * w_j**2 * x**2
    n_period = max(1, int(round(fs / f_j)))
    mean_energy = uniform_filter1d(energy, n_period, mode="nearest")
    edge = EDGE_PERIODS / f_j
    lo, hi = max(valid[0], t[0] + edge), min(valid[1], t[-1] - edge)
    inside = np.flatnonzero((t >= lo) & (t <= hi))
    if inside.size < 3:
        return None
    k = int(inside[np.argmax(mean_energy[inside])])
    if k in (inside[0], inside[-1]) or mean_energy[k] == 0.0:
        return None
    tc = float(t[k])
    phase = np.unwrap(np.angle(sig.hilbert(x)))
    half = 0.5 / f_j
    f_c = (_interp(t, phase, tc + half) - _interp(t, phase, tc - half)) / (2 * np.pi * 2 * half)
    if not f_c > 0:
        return None
    a, b = tc - 0.5 / f_c, tc + 0.5 / f_c
    f_bp, _ = band_passed(s.force, f_j, fs, band_ratio)
    dx = _local_derivative(x, dx, k, n_period, fs)
    tf, (xf, dxf, ff) = _refined(t, k, n_period, (x, dx, f_bp))
    ef = 0.5 * dxf**2 + 0.5 * w_j**2 * xf**2
    U = _cycle_integral(tf, ef, a, b) * f_c
    w_in = _cycle_integral(tf, ff * s.load_participation[j] * dxf, a, b)
    D = w_in - (_interp(tf, ef, b) - _interp(tf, ef, a))
    eta = D / (2 * np.pi * U)
    amplitude = float(np.sqrt(2 * U) / (2 * np.pi * f_c))
    c_jj = 0.0 if s.damping is None else float(s.damping[j])
    D_mat = c_jj * _cycle_integral(tf, dxf**2, a, b)
    share = D_mat / D if D > 0 else None
    return ModalDamping(
        label=s.labels[j],
        limit=s.limits[j],
        frequency_hz=float(f_c),
        damping_ratio=float(eta / 2),
        loss_factor=float(eta),
        modal_amplitude=amplitude,
        amplitude_mm=float(1e3 * abs(s.output_participation[j]) * amplitude),
        time_s=tc,
        energy_j=float(U),
        dissipation_j=float(D),
        record_dissipation_j=_interp(t, s.dissipated, b) - _interp(t, s.dissipated, a),
        material_dissipation_j=float(D_mat),
        friction_dissipation_j=float(D - D_mat),
        material_share=None if share is None else float(share),
        friction_share=None if share is None else float(1.0 - share),
    )


def sweep_window(time: np.ndarray, excitation_hz: np.ndarray, f_hz: float,
                 band_ratio: float = BAND_RATIO) -> tuple[float, float] | None:
    """The part of a sweep in which mode f_hz can peak: from the moment the excitation
    enters its band (f / r) to the record's end; None if the sweep never reaches f."""
    fr = np.asarray(excitation_hz, float)
    if fr.size < 2 or not np.all(np.isfinite(fr)) or not np.all(np.diff(fr) >= 0):
        return None
    if not fr[0] <= f_hz <= fr[-1]:
        return None
    return float(np.interp(f_hz / band_ratio, fr, time)), float(time[-1])


def sweep_modal_damping(s: ModalSeries, fs: float, excitation_hz: np.ndarray,
                        band_ratio: float = BAND_RATIO) -> list[ModalDamping]:
    """One :class:`ModalDamping` per label the sweep crosses, in frequency order.

    Parameters
    ----------
    s : ModalSeries
        The record's modal coordinates, load and dissipation.
    fs : float
        Sample rate (Hz).
    excitation_hz : (n,) array
        The sweep's instantaneous frequency (Hz), non-decreasing.
    band_ratio : float
        r of the band-pass [f_j / r, f_j r] (> 1).

    Returns
    -------
    list of ModalDamping
        Per label, from the limit whose coordinate carries more energy; modes above
        MAX_FREQUENCY_FRACTION x fs, outside the sweep or not excited (ENERGY_FLOOR)
        are left out (:func:`sweep_modal_damping_left_out` says why).
    """
    return sweep_modal_damping_left_out(s, fs, excitation_hz, band_ratio)[0]


def sweep_modal_damping_left_out(
    s: ModalSeries, fs: float, excitation_hz: np.ndarray, band_ratio: float = BAND_RATIO
) -> tuple[list[ModalDamping], dict[str, str]]:
    """:func:`sweep_modal_damping` and, for each label it leaves out, the reason.

    Returns
    -------
    (list of ModalDamping, dict)
        The kept crossings, and label -> reason for every label of ``s`` none of
        whose limits gave a kept crossing.  The reason is the one of the limit that
        came furthest, in this order: above MAX_FREQUENCY_FRACTION x fs; outside the
        sweep; no energy peak at least EDGE_PERIODS periods from the record's ends
        (:func:`mode_crossing` returned None: the record is too short around the
        crossing, or the mode's energy still rises at its end); its peak energy U
        below ENERGY_FLOOR of the most energetic crossing's.
    """
    if not band_ratio > 1:
        raise InputError("band_ratio", f"must exceed 1, got {band_ratio}")
    q = np.asarray(s.coordinate, float)
    if q.ndim != 2 or q.shape[0] != s.time.size:
        raise InputError("modal/coordinate", f"shape {q.shape} for {s.time.size} samples")
    if not np.all(np.isfinite(q)):
        raise InputError("modal/coordinate", "contains NaN or infinite values")
    best: dict[str, ModalDamping] = {}
    # (stage reached, reason) per label: a later stage's reason replaces an earlier one's
    why: dict[str, tuple[int, str]] = {}

    def note(label: str, stage: int, reason: str) -> None:
        if label not in why or stage > why[label][0]:
            why[label] = (stage, reason)

    for j in range(q.shape[1]):
        f_j = float(s.frequencies_hz[j])
        lab = s.labels[j]
        if not 0 < f_j <= MAX_FREQUENCY_FRACTION * fs:
            note(lab, 0, f"{f_j:.4g} Hz is above {MAX_FREQUENCY_FRACTION:g} x the sample "
                         f"rate {fs:.4g} Hz (the anti-alias band)")
            continue
        window = sweep_window(s.time, excitation_hz, f_j, band_ratio)
        if window is None:
            note(lab, 1, f"{f_j:.4g} Hz is outside the sweep")
            continue
        m = mode_crossing(s, j, fs, window, band_ratio)
        if m is None:
            note(lab, 2, f"no energy peak at least {EDGE_PERIODS} periods "
                         f"({EDGE_PERIODS / f_j:.3g} s) from the record's ends")
            continue
        if m.label not in best or m.energy_j > best[m.label].energy_j:
            best[m.label] = m
    top = max((m.energy_j for m in best.values()), default=0.0)
    kept = [m for m in best.values() if m.energy_j > ENERGY_FLOOR * top]
    for m in best.values():
        if m not in kept:
            note(m.label, 3, f"barely excited: its energy at the crossing is "
                             f"{m.energy_j / top:.2g} of the largest crossing's "
                             f"(floor {ENERGY_FLOOR:g})")
    kept_labels = {m.label for m in kept}
    left_out = {lab: r for lab, (_, r) in why.items() if lab not in kept_labels}
    return sorted(kept, key=lambda m: m.frequency_hz), left_out
