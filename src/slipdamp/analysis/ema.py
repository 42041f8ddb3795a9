"""Experimental modal analysis of a point FRF: LSCF poles and LSFD residues (sdypy-EMA).

What an experimentalist would identify from the simulated test.  The receptance
H (m/N) is fitted by the modal model::

    H(omega) = sum_n [ A_n / (i omega - lambda_n) + conj(A_n) / (i omega - conj(lambda_n)) ]
               - L / omega^2 + U                                                  [m/N]
    lambda_n = -zeta_n omega_n + i omega_n sqrt(1 - zeta_n^2)                      [rad/s]

* poles lambda_n: the least-squares complex-frequency (LSCF) estimator of
  ``sdypy.EMA.Model.get_poles("lscf")`` at the polynomial orders 2, 4, ...,
  2 p, p = ``order`` or, in a narrow band, the highest order whose polynomial
  basis is numerically independent over the band (:func:`conditioned_order`:
  4 for +/- 20 % around one target; the wide default band keeps 30); the
  pole of each target is the stable pole (frequency within
  ``FREQ_STABILITY`` and damping within ``DAMPING_STABILITY`` of a pole of the
  next lower order, damping > 0) that ``Model.select_closest_poles`` finds
  nearest the target, then nearest that pole (``SELECT_PASSES``);
* modal constants A_n (m/(N s)) and the lower and upper residuals L
  (m/(N s^2)), U (m/N): the least-squares frequency-domain (LSFD) fit of
  ``Model.get_constants("lsfd")`` with the accepted poles fixed.

Reported per target: the undamped natural frequency f_n = |lambda_n| / (2 pi)
(Hz), the damping ratio zeta_n = -Re(lambda_n) / |lambda_n| and the residue
r_n = 2 i Im(lambda_n) A_n (1/kg): for a real mode the mode's term is
r_n / (omega_n^2 - omega^2 + 2 i zeta_n omega_n omega), r_n = phi_n^2 of the
mass-normalised mode shape at the load point, 1 / r_n its modal mass there.

Band (``one_band``, default True): one band [min t (1 - b), max t (1 + b)]
over all targets t (b = ``band_fraction``), clipped to ``band_hz``.  On the
sweep FRFs of slipdamp (analysis.h5 of the default beam, pristine and
debonded) one band gives poles that change little with the model order
(orders 20-80: B1's frequency within 0.014 % and its damping within 4 %,
the damping of B2-T1 within 25 %), whereas a band of +/- 20 % around each
target puts the distorted B1 resonance of the fast sweep alone in its band,
and its frequency then spreads by 0.5-0.7 % and its damping by a factor
1.7-3.9 with the order; on closed-form receptances one band is the more
accurate too (docs/analysis.md, "Modal identification of the FRF").
``one_band=False`` fits a band t (1 -/+ b) around each target instead,
overlapping bands merged (close modes are fitted by one model and never
share a pole).

A target is reported missing (NaN values, ``status`` saying why) rather
than with a pole far away when the chosen pole

* lies farther than ``rel_tol`` from the target, or there is no stable pole;
* was chosen by a nearer target too (the nearer one keeps it);
* does not dominate the FRF at its own frequency: its term's magnitude at
  omega_n is below ``MIN_DOMINANCE`` x |H(omega_n)| (a computational pole
  that only shapes the noise or a skirt);
* has a residue r_n <= 0 while ``point_frf`` (default True: slipdamp's FRF is
  the load point's displacement over the load, whose modes all have
  r_n = phi_n^2 > 0).

Each dropped pole is left out of a new LSFD fit of the rest.

The library draws a tqdm progress bar on stderr in its pole selection;
:func:`fit_bands` silences it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import InputError

#: fit one band over all targets (True) or a band around each target (False); see above
ONE_BAND = True
#: the band reaches this fraction of a target beyond the lowest and the highest target:
#: the resonance and enough of its skirts to fix the residuals (the half-power band of
#: a 2 % mode is 4 % wide)
BAND_FRACTION = 0.2
#: highest LSCF model order (pole pairs): polynomial orders 2, 4, ..., 2 x 30.  The
#: default band of the default beam holds four modes; over-modelling absorbs noise and
#: sweep distortion in computational poles, which the stability criterion separates
#: from the physical ones
MODEL_ORDER = 30
#: largest condition number of the Gram matrix of LSCF's polynomial basis over a band up to
#: which the band's model order goes (see :func:`conditioned_order`): the library inverts
#: that matrix explicitly, and past ~1e10 its poles follow the round-off (a perturbation of
#: H by 1e-13 moved a single mode's damping by 1.5-46 % at order 30 in a +/- 20 % band)
GRAM_COND_MAX = 1e9
#: a pole farther than this from its target (relative) is not reported; the same
#: tolerance as the FRF peak labels (AnalysisOptions.peak_rel_tol)
REL_TOL = 0.1
#: relative change of a pole's frequency between successive orders for it to be
#: stable (the library's default)
FREQ_STABILITY = 1e-3
#: relative change of a pole's damping ratio between successive orders for it to be
#: stable (the library's default)
DAMPING_STABILITY = 0.05
#: ``f_window`` of ``Model.select_closest_poles`` (Hz): the library averages the
#: stable poles within +/- f_window / 2 of the target, then narrows the window down
#: to +/- 2 Hz.  4 Hz starts at that last window, so the stable poles of a
#: neighbouring mode (B3 and T1 of the default beam are 10 Hz apart) do not pull the
#: estimate
SELECT_WINDOW_HZ = 4.0
#: passes of ``select_closest_poles``: the first from the targets, the second from the
#: poles the first chose.  A target a few Hz off its mode (beyond the +/- 2 Hz window)
#: first lands on the stable pole nearest to it, which can be a poor estimate at the edge
#: of the mode's cluster of stable poles; the second pass averages that cluster
SELECT_PASSES = 2
#: a mode whose term at its own natural frequency is smaller than this fraction of
#: |H| there is not a resonance of the FRF (the modes of slipdamp's FRFs: 1.1-1.6)
MIN_DOMINANCE = 0.5
#: half width of the window around each mode over which its fit error is given,
#: as a fraction of its frequency
FIT_WINDOW_FRACTION = 0.05
#: relative tolerance of the check that the frequency grid is uniform
GRID_RTOL = 1e-6

#: the window of the FRF the identification of a record reads (:func:`identify_record`):
#: e^(-R t / T) with R = 2, which the correction below removes exactly; the record's
#: tail then weighs e^-2 = 0.14 of its start, so the response cut off at T leaks little
EMA_WINDOW = "exponential:2"

IDENTIFIED = "identified"
NO_POLE = "no stable pole within rel_tol"
POLE_TAKEN = "pole taken by a nearer target"
NOT_DOMINANT = "pole does not dominate the FRF at its frequency"
NOT_POSITIVE = "residue not positive (a point FRF's modes have r > 0)"


@dataclass(frozen=True)
class IdentifiedMode:
    """One target's identified mode; NaN values (and ``status``) when it was not found."""

    label: str
    target_hz: float
    frequency_hz: float  #: undamped natural frequency |lambda| / (2 pi)
    damping_ratio: float  #: -Re(lambda) / |lambda|
    target_offset: float  #: frequency_hz / target_hz - 1
    pole: complex  #: lambda (rad/s)
    modal_constant: complex  #: A (m/(N s)), the LSFD coefficient of 1 / (i omega - lambda)
    residue_per_kg: float  #: Re(2 i Im(lambda) A): phi^2 at the load point (1/kg)
    model_order: int  #: polynomial order of the LSCF model the pole comes from (0: none)
    dominance: float  #: |the mode's term| / |H| at omega_n
    fit_error: float  #: ||H - H_fit|| / ||H|| over f_n (1 -/+ FIT_WINDOW_FRACTION)
    band_hz: tuple[float, float]  #: the band fitted
    status: str  #: IDENTIFIED, NO_POLE, POLE_TAKEN, NOT_DOMINANT or NOT_POSITIVE
    #: 1/tau (1/s) of the FRF's exponential window, added back to Re(lambda) (0: none)
    window_decay_per_s: float = 0.0

    @property
    def found(self) -> bool:
        return self.status == IDENTIFIED

    def as_dict(self) -> dict:
        """JSON-ready summary (NaN as None, no complex numbers)."""

        def num(x: float) -> float | None:
            return float(x) if math.isfinite(x) else None

        return {
            "label": self.label,
            "target_hz": float(self.target_hz),
            "frequency_hz": num(self.frequency_hz),
            "damping_ratio": num(self.damping_ratio),
            "residue_per_kg": num(self.residue_per_kg),
            "model_order": int(self.model_order),
            "fit_error": num(self.fit_error),
            "band_hz": [float(self.band_hz[0]), float(self.band_hz[1])],
            "status": self.status,
            "window_decay_per_s": float(self.window_decay_per_s),
        }


@dataclass(frozen=True)
class BandFit:
    """One fitted band: its modes and the LSFD reconstruction (for plotting)."""

    band_hz: tuple[float, float]
    frequency_hz: np.ndarray  #: the band's frequency points (Hz)
    H: np.ndarray  #: the FRF on them (m/N)
    H_fit: np.ndarray  #: the modal model on them (m/N); NaN when no mode was found
    lower_residual: complex  #: L (m/(N s^2)); NaN when no mode was found
    upper_residual: complex  #: U (m/N); NaN when no mode was found
    fit_error: float  #: ||H - H_fit|| / ||H|| over the band
    modes: tuple[IdentifiedMode, ...]


def _grid(f: np.ndarray) -> tuple[float, int]:
    """Spacing df and index k0 = f[0] / df of a uniform grid k df (an rfft grid)."""
    if f.size < 3 or not np.all(np.isfinite(f)):
        raise InputError("frequency_hz", "needs at least 3 finite frequencies")
    df = float(f[1] - f[0])
    if not df > 0 or np.max(np.abs(np.diff(f) - df)) > GRID_RTOL * df:
        raise InputError("frequency_hz", "must be a uniform ascending grid")
    k0 = f[0] / df
    if f[0] < 0 or abs(k0 - round(k0)) > GRID_RTOL * max(1.0, k0):
        raise InputError(
            "frequency_hz", f"must be a grid k df (k >= 0 integer); starts at {f[0]}, df {df}"
        )
    return df, int(round(k0))


def _bands(
    targets: dict[str, float], limits: tuple[float, float], band_fraction: float, one_band: bool
) -> list[tuple[float, float, list[str]]]:
    """Each target's band clipped to ``limits``; overlapping bands (or all) merged; ascending."""
    lo_lim, hi_lim = limits
    raw = []
    for lab, t in targets.items():
        if not lo_lim < t < hi_lim:
            raise InputError(
                "targets_hz", f"{lab} = {t} Hz lies outside the FRF band [{lo_lim}, {hi_lim}] Hz"
            )
        lo, hi = max(t * (1 - band_fraction), lo_lim), min(t * (1 + band_fraction), hi_lim)
        raw.append((lo, hi, lab))
    raw.sort()
    merged: list[tuple[float, float, list[str]]] = []
    for lo, hi, lab in raw:
        if merged and (one_band or lo <= merged[-1][1]):
            mlo, mhi, labs = merged[-1]
            merged[-1] = (mlo, max(mhi, hi), [*labs, lab])
        else:
            merged.append((lo, hi, [lab]))
    return merged


def _missing(lab: str, t: float, band: tuple[float, float], status: str) -> IdentifiedMode:
    nan = float("nan")
    cnan = complex(nan, nan)
    return IdentifiedMode(lab, t, nan, nan, nan, cnan, cnan, nan, 0, nan, nan, band, status)


def _chosen_pole(model, k: int) -> tuple[int, int, complex]:
    """(order index, pole index, pole) of the pole behind ``model.nat_freq[k]``, ``nat_xi[k]``.

    sdypy-EMA 0.31's ``select_closest_poles`` takes nat_freq and nat_xi from
    the stability chart's column c, which holds the poles of order index c + 1,
    but stores ``pole_ind`` (what ``get_constants`` uses) with order index c:
    a neighbouring order's pole.  The order (c or c + 1) whose pole reproduces
    nat_freq and nat_xi is taken, so LSFD uses the pole that is reported.
    """
    fn, xi = float(model.nat_freq[k]), float(model.nat_xi[k])
    c = int(model.pole_ind[k][0])
    best = (np.inf, c, int(model.pole_ind[k][1]))
    for o in (c, c + 1):
        if o >= len(model.all_poles):
            continue
        p = np.asarray(model.all_poles[o], dtype=complex)
        mag = np.abs(p)
        with np.errstate(divide="ignore", invalid="ignore"):
            err = np.abs(mag / (2 * np.pi * fn) - 1) + np.abs(-p.real / mag - xi)
        err = np.where(p.imag > 0, err, np.inf)
        j = int(np.argmin(err))
        if err[j] < best[0]:
            best = (float(err[j]), o, j)
    _, o, j = best
    return o, j, complex(model.all_poles[o][j])


def conditioned_order(i_lo: int, i_last: int, order: int) -> int:
    """The highest model order <= ``order`` whose LSCF basis is independent over the band.

    sdypy-EMA's LSCF fits the band's grid points i_lo..i_last + 1 of an rfft grid
    of nf = 2 (i_last + 1) points (the last one its Nyquist point) with the
    polynomial basis z^k, z = exp(i 2 pi m / nf), k = 0..2 p at model order p,
    and inverts its Gram matrix explicitly: the Toeplitz matrix of

        r_k = sum_m c_m cos(2 pi k m / nf),   m = i_lo..nf / 2,   c = 2 (1 at nf / 2).

    A band covering the fraction 1 - i_lo / (i_last + 1) of the grid makes this
    a concentration matrix whose eigenvalues fall off past about that fraction
    of 2 p: at +/- 20 % around one target (a third) its condition number is
    5e8 at p = 4 and 2e16 at p = 8, while a band from 0.04 of its top stays
    below 3 at p = 8.  Returns the largest p <= ``order`` with a condition
    number <= GRAM_COND_MAX (at least 1).
    """
    nf = 2 * (i_last + 1)
    m = np.arange(i_lo, nf // 2 + 1)
    c = np.where(m == nf // 2, 1.0, 2.0)
    k = np.arange(2 * order + 1)
    r = np.cos(2 * np.pi * np.outer(k, m) / nf) @ c
    best = 1
    for p in range(1, order + 1):
        if np.linalg.cond(sla.toeplitz(r[: 2 * p + 1])) > GRAM_COND_MAX:
            break
        best = p
    return best


def _mode_term(a: complex, pole: complex, omega: np.ndarray) -> np.ndarray:
    """A / (i omega - lambda) + conj(A) / (i omega - conj(lambda))  (m/N)."""
    return a / (1j * omega - pole) + np.conj(a) / (1j * omega - np.conj(pole))


def _fit_band(
    freq0: np.ndarray,
    H0: np.ndarray,
    i_lo: int,
    i_last: int,
    targets: dict[str, float],
    order: int,
    rel_tol: float,
    point_frf: bool,
) -> BandFit:
    """LSCF + LSFD on the points i_lo..i_last of a grid that starts at 0 Hz."""
    from sdypy import EMA  # here: the library imports matplotlib.pyplot and tkinter

    band = (float(freq0[i_lo]), float(freq0[i_last]))
    # the library keeps the points below `upper`: it gets one point past the band
    model = EMA.Model(
        frf=H0[: i_last + 2],
        freq=freq0[: i_last + 2],
        lower=freq0[i_lo],
        upper=freq0[i_last + 1],
        pol_order_high=order,
        frf_form="receptance",
    )
    model.get_poles(method="lscf", show_progress=False)
    labels = list(targets)
    approx = [targets[k] for k in labels]
    for _ in range(SELECT_PASSES):
        # its stabilisation's tqdm bar; sys.stderr is swapped process-wide for these ~40 ms
        with contextlib.redirect_stderr(io.StringIO()):
            model.select_closest_poles(
                approx,
                f_window=SELECT_WINDOW_HZ,
                fn_temp=FREQ_STABILITY,
                xi_temp=DAMPING_STABILITY,
            )
        approx = [float(fn) if fn > 0 else t for fn, t in zip(model.nat_freq, approx, strict=True)]

    def offset(lab: str) -> float:
        return abs(abs(chosen[lab][2]) / (2 * np.pi * targets[lab]) - 1)

    chosen: dict[str, tuple[int, int, complex]] = {}
    status = dict.fromkeys(labels, NO_POLE)
    for k, lab in enumerate(labels):
        if model.nat_freq[k] > 0:  # 0: no stable pole at all
            chosen[lab] = _chosen_pole(model, k)
            if offset(lab) > rel_tol:
                del chosen[lab]
    for lab in sorted(chosen, key=offset):  # a shared pole stays with the nearer target
        taken = any(status[o] == IDENTIFIED and chosen[o][:2] == chosen[lab][:2] for o in chosen)
        status[lab] = POLE_TAKEN if taken else IDENTIFIED

    sel = slice(i_lo, i_last + 1)
    f_band, H_band = freq0[sel], H0[sel]
    omega = 2 * np.pi * f_band
    H_fit = A = None
    while True:  # fit; drop the poles that are no resonance of the FRF; fit again
        kept = [lab for lab in labels if status[lab] == IDENTIFIED]
        if not kept:
            H_fit = None
            break
        model.pole_ind = np.array([chosen[lab][:2] for lab in kept], dtype=int)
        H_rec, A = model.get_constants(
            method="lsfd", whose_poles="own", f_lower=band[0], f_upper=band[1]
        )
        H_fit = np.asarray(H_rec)[0, sel]
        dominance, residue = {}, {}
        for j, lab in enumerate(kept):
            pole = chosen[lab][2]
            i = int(np.argmin(np.abs(omega - abs(pole))))
            dominance[lab] = float(abs(_mode_term(A[0, j], pole, omega[i])) / abs(H_band[i]))
            residue[lab] = float((2j * pole.imag * A[0, j]).real)
            if not dominance[lab] >= MIN_DOMINANCE:
                status[lab] = NOT_DOMINANT
            elif point_frf and not residue[lab] > 0:
                status[lab] = NOT_POSITIVE
        if all(status[lab] == IDENTIFIED for lab in kept):
            break

    if H_fit is None:
        nan = complex(np.nan, np.nan)
        modes = tuple(_missing(lab, targets[lab], band, status[lab]) for lab in labels)
        return BandFit(
            band, f_band, H_band, np.full(H_band.shape, nan), nan, nan, float("nan"), modes
        )
    out = []
    for lab in labels:
        if status[lab] != IDENTIFIED:
            out.append(_missing(lab, targets[lab], band, status[lab]))
            continue
        o, _, pole = chosen[lab]
        a = complex(A[0, kept.index(lab)])
        fn = abs(pole) / (2 * np.pi)
        near = np.abs(f_band / fn - 1) <= FIT_WINDOW_FRACTION
        out.append(
            IdentifiedMode(
                label=lab,
                target_hz=targets[lab],
                frequency_hz=fn,
                damping_ratio=-pole.real / abs(pole),
                target_offset=fn / targets[lab] - 1,
                pole=pole,
                modal_constant=a,
                residue_per_kg=residue[lab],
                model_order=2 * (o + 1),
                dominance=dominance[lab],
                fit_error=float(
                    np.linalg.norm(H_band[near] - H_fit[near]) / np.linalg.norm(H_band[near])
                ),
                band_hz=band,
                status=IDENTIFIED,
            )
        )
    return BandFit(
        band,
        f_band,
        H_band,
        H_fit,
        complex(model.LR[0]),
        complex(model.UR[0]),
        float(np.linalg.norm(H_band - H_fit) / np.linalg.norm(H_band)),
        tuple(out),
    )


def fit_bands(
    frequency_hz: np.ndarray,
    H: np.ndarray,
    targets_hz: Mapping[str, float],
    band_hz: tuple[float, float] | None = None,
    band_fraction: float = BAND_FRACTION,
    order: int = MODEL_ORDER,
    rel_tol: float = REL_TOL,
    one_band: bool = ONE_BAND,
    point_frf: bool = True,
) -> list[BandFit]:
    """Modal fits of the receptance ``H`` (m/N) on ``frequency_hz`` (Hz) near the targets.

    ``frequency_hz`` is a uniform grid k df (an rfft grid, such as
    analysis.h5 frf/frequency); ``targets_hz`` maps labels to approximate
    natural frequencies (Hz); ``band_hz`` (default: the whole grid) is the
    usable band, e.g. AnalysisSummary.frf.band_hz.  H must be finite inside
    the fitted bands and may be anything outside.  ``point_frf``: H is a
    driving-point FRF, so a mode with a residue r_n <= 0 is rejected.
    Returns the fitted bands, ascending (the module docstring says how
    bands, poles and residues are chosen).
    """
    f = np.asarray(frequency_hz, dtype=float)
    Hc = np.asarray(H)
    if f.ndim != 1 or Hc.shape != f.shape:
        raise InputError(
            "frequency_hz, H", f"need two 1-D arrays of equal length, got {f.shape}, {Hc.shape}"
        )
    Hc = Hc.astype(complex)
    df, k0 = _grid(f)
    if not isinstance(targets_hz, Mapping) or not targets_hz:
        raise InputError("targets_hz", "needs a non-empty mapping label -> frequency (Hz)")
    targets = {str(k): float(v) for k, v in targets_hz.items()}
    for lab, t in targets.items():
        if not (math.isfinite(t) and t > 0):
            raise InputError("targets_hz", f"{lab} must be a positive frequency, got {t}")
    if not 0 < band_fraction < 1:
        raise InputError("band_fraction", f"must lie in (0, 1), got {band_fraction}")
    if isinstance(order, bool) or not (isinstance(order, int | np.integer) and order >= 2):
        raise InputError("order", f"must be an integer >= 2, got {order}")
    if not rel_tol > 0:
        raise InputError("rel_tol", f"must be positive, got {rel_tol}")
    # the last grid point is left out: the library needs one point past each band
    limits = (float(f[0]), float(f[-2]))
    if band_hz is not None:
        lo, hi = (float(v) for v in band_hz)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError("band_hz", f"must be (low, high) with low < high, got {band_hz}")
        limits = (max(lo, limits[0]), min(hi, limits[1]))
        if not limits[0] < limits[1]:
            raise InputError("band_hz", f"{band_hz} does not overlap the frequency grid")

    # on the grid from 0 Hz, which the library's LSCF assumes; the points below a band
    # are zeroed and those above it not passed (neither is used)
    freq0 = df * np.arange(k0 + f.size)
    out = []
    for lo, hi, labels in _bands(targets, limits, band_fraction, one_band):
        i_lo = k0 + int(np.searchsorted(f, lo - GRID_RTOL * df))
        i_last = k0 + int(np.searchsorted(f, hi + GRID_RTOL * df, side="right")) - 1
        n_band = i_last - i_lo + 1
        if n_band < 2 * order + 2:
            raise InputError(
                "band_hz",
                f"the band [{lo:.6g}, {hi:.6g}] Hz of {', '.join(labels)} holds {max(n_band, 0)}"
                f" frequency points, fewer than 2 order + 2 = {2 * order + 2}: widen the band"
                " or lower the order",
            )
        H0 = np.zeros(i_last + 2, dtype=complex)
        H0[i_lo:] = Hc[i_lo - k0 : i_last + 2 - k0]
        if not np.all(np.isfinite(H0[i_lo : i_last + 1])):
            raise InputError("H", f"non-finite values in the band [{lo:.6g}, {hi:.6g}] Hz")
        H0[~np.isfinite(H0)] = 0.0  # the point past the band, which the library drops
        band_targets = {k: targets[k] for k in labels}
        p = conditioned_order(i_lo, i_last, order)
        out.append(_fit_band(freq0, H0, i_lo, i_last, band_targets, p, rel_tol, point_frf))
    return out


def identify_modes(
    frequency_hz: np.ndarray,
    H: np.ndarray,
    targets_hz: Mapping[str, float],
    band_hz: tuple[float, float] | None = None,
    band_fraction: float = BAND_FRACTION,
    order: int = MODEL_ORDER,
    rel_tol: float = REL_TOL,
    one_band: bool = ONE_BAND,
    point_frf: bool = True,
    window_decay_per_s: float = 0.0,
) -> list[IdentifiedMode]:
    """Natural frequency and damping ratio of each target's mode, in the order of ``targets_hz``.

    The arguments are those of :func:`fit_bands`, and ``window_decay_per_s``
    (1/s): the decay rate 1/tau of an exponential window w(t) = e^(-t / tau)
    that H was estimated with (:func:`window_decay_rate`).  Such a window
    multiplies every mode's impulse response e^(lambda t) by e^(-t / tau), so
    the fitted pole is lambda - 1/tau; the reported pole is the fitted one
    plus 1/tau (f_n, zeta_n and r_n from it; the modal constant is unchanged,
    as w(0) = 1):

        lambda_n = lambda_fit + 1 / tau                          [rad/s]

    A target without an accepted pole is returned with NaN values (``found``
    False, ``status`` saying why).
    """
    rate = float(window_decay_per_s)
    if not (math.isfinite(rate) and rate >= 0):
        raise InputError("window_decay_per_s", f"must be finite and >= 0, got {window_decay_per_s}")
    bands = fit_bands(
        frequency_hz, H, targets_hz, band_hz, band_fraction, order, rel_tol, one_band, point_frf
    )
    modes = {m.label: _without_window(m, rate) for b in bands for m in b.modes}
    return [modes[str(k)] for k in targets_hz]


def _without_window(m: IdentifiedMode, rate: float) -> IdentifiedMode:
    """``m`` with its pole moved by the window's decay rate (identify_modes)."""
    if rate == 0.0 or not m.found:
        return dataclasses.replace(m, window_decay_per_s=rate)
    pole = m.pole + rate
    fn = abs(pole) / (2 * np.pi)
    return dataclasses.replace(
        m,
        frequency_hz=fn,
        damping_ratio=-pole.real / abs(pole),
        target_offset=fn / m.target_hz - 1,
        pole=pole,
        residue_per_kg=float((2j * pole.imag * m.modal_constant).real),
        window_decay_per_s=rate,
    )


def window_decay_rate(window, segment_s: float) -> float | None:
    """1/tau (1/s) of an FRF window over a segment of ``segment_s`` seconds.

    ``"exponential:R"`` (spectra.window_array: e^(-R k / n) over the n samples of
    the segment, so tau = segment_s / R): R / segment_s; a rectangular window
    (``"boxcar"``, ``"rectangular"``, ``"ones"``): 0; any other window: None, its
    effect on a decay is not a constant rate (a Hann window rises over the first
    half of the record and falls over the second, and biases a mode by where
    in the record it rings: docs/analysis.md).
    """
    if not segment_s > 0:
        raise InputError("segment_s", f"must be positive, got {segment_s}")
    if isinstance(window, str):
        if window.startswith("exponential:"):
            ratio = float(window.split(":", 1)[1])
            if not ratio > 0:
                raise InputError("window", f"exponential ratio must be > 0, got {window!r}")
            return ratio / segment_s
        if window in ("boxcar", "rectangular", "ones"):
            return 0.0
    return None


def identify_record(
    x: np.ndarray,
    force: np.ndarray,
    sample_rate: float,
    targets_hz: Mapping[str, float],
    band_hz: tuple[float, float] | None = None,
    estimator: str = "H1",
    decimation: int = 1,
    n_datasets: int = 1,
    nfft_factor: int = 8,
    window=EMA_WINDOW,
) -> list[IdentifiedMode]:
    """The modes of a record's point FRF, without the window's damping.

    ``x`` (m) and ``force`` (N) sampled at ``sample_rate`` (Hz); the FRF is
    estimated as analysis/frf.py ``frf`` does (``estimator``, decimation by
    ``decimation`` into ``n_datasets`` datasets, zero padding by
    ``nfft_factor``) with ``window``, which must have a constant decay rate
    (:func:`window_decay_rate`: exponential or rectangular); that rate is
    added back to the poles (:func:`identify_modes`).  The exponential window
    commutes with the convolution of the force with the impulse response
    (e^(-t/tau) = e^(-(t-s)/tau) e^(-s/tau)), so the windowed X / F is the
    receptance of the same modes with every decay rate raised by 1/tau, exactly.
    """
    from .frf import frf

    fs_out = sample_rate / decimation
    n_ds = min(n_datasets, decimation)
    n_out = len(range(0, len(x), decimation)) - (1 if n_ds > 1 else 0)
    rate = window_decay_rate(window, n_out / fs_out)
    if rate is None:
        raise InputError(
            "window", f"{window!r} has no constant decay rate: use exponential:R or boxcar"
        )
    freq, H = frf(x, force, sample_rate, estimator=estimator, window=window,
                  nfft=nfft_factor * n_out, fs_out=fs_out if decimation > 1 else None,
                  n_datasets=n_ds)
    return identify_modes(freq, H, targets_hz, band_hz=band_hz, window_decay_per_s=rate)
