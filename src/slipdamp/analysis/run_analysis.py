"""The dissipation analysis of one run's record: FRF, peaks, FDE/AFDP, harmonics, eta_n.

Pure functions of a record (record/results.py Record) and the eigen-frequencies
of the model's two linear limits; the stages are named functions, their
results typed (docs/analysis.md):

* :func:`frf_stage`: H1 of the load-point displacement over the load, the
  record decimated by 2 into 2 averaged datasets (Fig. 4), Hann window over
  each whole dataset, zero-padded 8x for the peak positions;
* :func:`peak_stage`: the FRF peaks labelled between the two limits; f1 is
  the peak labelled B1 (the frequency the nonlinear beam actually shows), the
  stuck-limit eigen-frequency if no peak is found;
* :func:`harmonic_stage`: bands n f1 -/+ 0.1 f1, n = 1..6, ideal zero-phase
  band-pass, over all pairs, over the loop pair (the most dissipative by
  default) and over the region (area-weighted mean slip, total force, along x);
* SE_RMS^(1) (Hann-windowed PSD of the mean-removed strain energy), eta_n, NSE;
* :func:`modal_damping_stage`: per-mode damping of a sweep from the recorded
  modal coordinates (modal_damping.py), eta = D / (2 pi U) at each crossing;
* :func:`ring_down_stage`: a free decay's frequency and damping ratio against
  amplitude (ring_down.py).  A free decay has no FRF: its FRF stage is empty;
* :func:`order_stage`: a sweep's friction work in bands that follow the
  excitation's orders n f_exc(t) (order_tracking.py), beside the fixed bands;
* the modal identification of the FRF an experimentalist would run (ema.py
  ``identify_record``: sdypy-ema's LSCF poles and LSFD residues at the
  labelled peaks, on an exponentially windowed FRF whose window damping is
  added back to the poles; a Hann window's bias has no such correction).

:class:`AnalysisSummary` is what analysis.json holds; :class:`AnalysisResult`
adds the arrays the figures and analysis.h5 need.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..contact.states import SLIP
from ..errors import InputError
from ..excitation import excitation_from_config, force_history
from ..record.results import Record
from .dissipation import afdp
from .ema import EMA_WINDOW, identify_record, window_decay_rate
from .energy import eta_n, nse, se_rms_band
from .frf import frf
from .harmonics import HarmonicDissipation, harmonic_dissipation
from .modal_damping import ModalDamping, ModalSeries, sweep_modal_damping_left_out
from .order_tracking import OrderWork, excitation_phase, order_work
from .peaks import frf_peaks, label_peaks_between
from .ring_down import RingDown, ring_down

#: modes whose FRF peaks are reported
PEAK_LABELS = ("B1", "B2", "B3", "T1")

#: upper end of the FRF band searched for peaks and drawn, as a fraction of the
#: analysis sample rate: below the decimation filter's corner (0.9 x Nyquist = 0.45 fs)
FRF_BAND_FRACTION = 0.45


@dataclass(frozen=True)
class AnalysisOptions:
    """Parameters of the analysis stage, with their defaults (docs/analysis.md)."""

    estimator: str = "H1"
    window: str = "hann"
    decimation: int = 2
    n_datasets: int = 2
    nfft_factor: int = 8
    peak_rel_tol: float = 0.1
    n_harmonics: int = 6
    half_width: float = 0.1
    se_window: str = "hann"
    pair: int | None = None
    #: split a sweep's friction work into tracked orders (order_tracking.py) too
    order_tracking: bool = True


@dataclass(frozen=True)
class LimitModes:
    """Eigen-frequencies (label -> Hz) of the model's stuck and open interface limits."""

    stuck: dict[str, float]
    open: dict[str, float]


@dataclass(frozen=True)
class FrfInfo:
    """How the FRF was estimated."""

    estimator: str
    window: str
    sample_rate_hz: float
    n_datasets: int
    resolution_hz: float | None
    band_hz: tuple[float, float]  #: the band searched for peaks (and drawn)


@dataclass(frozen=True)
class PairInfo:
    """The loop pair: where it is and what it dissipated."""

    index: int
    position_mm: list[float]
    dissipation_j: float
    s_hyst_j: list[float]
    eta_n: list[float]


@dataclass(frozen=True)
class HarmonicsInfo:
    """The friction work split into the harmonic bands (J)."""

    record_work_j: float  #: integral F dg of the band-limited record
    solver_work_j: float  #: the solver's tangential work, FDE + stick-branch work
    record_work_fraction: float | None
    harmonic_bands_hz: list[list[float]]
    s_hyst_j: list[float]
    s_residual_j: float
    s_total_j: float
    eta_n: list[float]
    pair: PairInfo


@dataclass(frozen=True)
class OrderTrackingInfo:
    """The friction work in bands that follow the excitation's orders (J)."""

    orders: list[int]
    half_width: float  #: h: order n's band is n -/+ h orders
    cycles_per_window: int
    work_j: list[float]  #: per order, where its band lies below the record's cut-off
    masked_j: list[float]  #: per order, the windows where its band is above the cut-off
    residual_j: float  #: work at no order (modes ringing after the sweep passed them)
    unwindowed_j: float  #: work at the record's ends that no whole window covers
    record_j: float  #: the record's integral F dg (its band)
    out_of_band_j: float | None  #: solver's tangential work - record_j: above the cut-off


@dataclass(frozen=True)
class AnalysisSummary:
    """The figures of one analysed run: the content of analysis.json."""

    f1_hz: float
    f1_source: str  #: "frf" (the B1 peak) or "modes" (the stuck B1)
    modes_stuck_hz: dict[str, float]
    modes_open_hz: dict[str, float]
    frf_peaks_hz: dict[str, float]
    limit_fraction: float
    frf: FrfInfo
    duration_s: float
    fde_j: float
    afdp_w: float
    stick_loss_j: float
    slip_onset_s: float | None
    options: AnalysisOptions
    se_rms_1: float
    eta_n: list[float]
    s_hyst_j: list[float]
    harmonics: HarmonicsInfo | None = None
    nse: float | None = None
    #: per-mode damping of a sweep, one entry per crossed mode (ModalDamping fields)
    modal_damping: list[dict[str, Any]] = field(default_factory=list)
    #: label -> why the per-mode damping left that mode out (modal_damping.py)
    modal_damping_left_out: dict[str, str] = field(default_factory=dict)
    #: a free decay's identification (RingDown.to_json), None for a forced run
    ring_down: dict[str, Any] | None = None
    order_tracking: OrderTrackingInfo | None = None
    #: modes identified from the FRF (ema.py IdentifiedMode.as_dict), at the labelled peaks
    ema: list[dict[str, Any]] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    analysis_wall_time_s: float | None = None

    def to_json(self) -> dict[str, Any]:
        """analysis.json: the keys of docs/analysis.md, in their order."""
        out: dict[str, Any] = {
            "f1_hz": self.f1_hz,
            "f1_source": self.f1_source,
            "modes_stuck_hz": self.modes_stuck_hz,
            "modes_open_hz": self.modes_open_hz,
            "frf_peaks_hz": self.frf_peaks_hz,
            "limit_fraction": self.limit_fraction,
            "frf": asdict(self.frf),
            "duration_s": self.duration_s,
            "fde_j": self.fde_j,
            "afdp_w": self.afdp_w,
            "stick_loss_j": self.stick_loss_j,
            "slip_onset_s": self.slip_onset_s,
            "options": asdict(self.options),
            "se_rms_1": self.se_rms_1,
        }
        if self.harmonics is not None:
            h = asdict(self.harmonics)
            pair = h.pop("pair")
            out.update(h)
            out["pair"] = pair
        else:
            out.update({"eta_n": self.eta_n, "s_hyst_j": self.s_hyst_j})
        if self.nse is not None:
            out["nse"] = self.nse
        out["modal_damping"] = self.modal_damping
        if self.modal_damping_left_out:
            out["modal_damping_left_out"] = self.modal_damping_left_out
        if self.ring_down is not None:
            out["ring_down"] = self.ring_down
        if self.order_tracking is not None:
            out["order_tracking"] = asdict(self.order_tracking)
        out["ema"] = self.ema
        if self.figures:
            out["figures"] = self.figures
        if self.analysis_wall_time_s is not None:
            out["analysis_wall_time_s"] = self.analysis_wall_time_s
        return out

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> AnalysisSummary:
        """Read analysis.json back (the inverse of :meth:`to_json`)."""
        frf_d = dict(d["frf"])
        frf_d["band_hz"] = tuple(frf_d["band_hz"])
        harmonics = None
        if "harmonic_bands_hz" in d:
            harmonics = HarmonicsInfo(
                **{k: d[k] for k in HarmonicsInfo.__dataclass_fields__ if k != "pair"},
                pair=PairInfo(**d["pair"]),
            )
        return cls(
            f1_hz=d["f1_hz"],
            f1_source=d["f1_source"],
            modes_stuck_hz=d["modes_stuck_hz"],
            modes_open_hz=d["modes_open_hz"],
            frf_peaks_hz=d["frf_peaks_hz"],
            limit_fraction=d["limit_fraction"],
            frf=FrfInfo(**frf_d),
            duration_s=d["duration_s"],
            fde_j=d["fde_j"],
            afdp_w=d["afdp_w"],
            stick_loss_j=d["stick_loss_j"],
            slip_onset_s=d["slip_onset_s"],
            options=AnalysisOptions(**d["options"]),
            se_rms_1=d["se_rms_1"],
            eta_n=d["eta_n"],
            s_hyst_j=d["s_hyst_j"],
            harmonics=harmonics,
            nse=d.get("nse"),
            modal_damping=d.get("modal_damping", []),
            modal_damping_left_out=d.get("modal_damping_left_out", {}),
            ring_down=d.get("ring_down"),
            order_tracking=OrderTrackingInfo(**d["order_tracking"])
            if "order_tracking" in d else None,
            ema=d.get("ema", []),
            figures=d.get("figures", []),
            analysis_wall_time_s=d.get("analysis_wall_time_s"),
        )


@dataclass(frozen=True)
class AnalysisResult:
    """:class:`AnalysisSummary` and the arrays behind it (figures, analysis.h5)."""

    summary: AnalysisSummary
    frf_frequency: np.ndarray  #: Hz
    frf: np.ndarray  #: complex H (m/N)
    harmonics_all: HarmonicDissipation | None  #: every pair, no loops
    harmonics_pair: HarmonicDissipation | None  #: the loop pair, with loops
    harmonics_region: HarmonicDissipation | None  #: the region, with loops
    modal_damping: list[ModalDamping] = field(default_factory=list)
    ring_down: RingDown | None = None
    orders: OrderWork | None = None
    #: label -> why the per-mode damping left that mode out
    modal_damping_left_out: dict[str, str] = field(default_factory=dict)

    def arrays(self) -> dict[str, np.ndarray]:
        """The datasets of analysis.h5 (record/schema.py ANALYSIS)."""
        out = {"frf/frequency": self.frf_frequency, "frf/H": self.frf}
        if self.harmonics_all is not None:
            out["work_spectrum/frequency"] = self.harmonics_all.freq
            out["work_spectrum/work"] = self.harmonics_all.work_spectrum
        if self.orders is not None:
            out["order_work/frequency"] = self.orders.window_frequency_hz
            out["order_work/work"] = self.orders.window_work_j
        return out


def slip_onset(rec: Record) -> float | None:
    """First sample time at which any pair slipped (from contact/state_counts), s."""
    idx = np.flatnonzero(rec.state_counts[:, SLIP] > 0)
    return float(rec.time[idx[0]]) if idx.size else None


def crossing_times(rec: Record, freqs: list[float]) -> list[float]:
    """Times at which the excitation's instantaneous frequency passes each of ``freqs``."""
    fr = rec.frequency
    if fr.size > 1 and np.all(np.diff(fr) > 0):
        return [float(np.interp(f, fr, rec.time)) for f in freqs if fr[0] <= f <= fr[-1]]
    return []


def frf_stage(rec: Record, o: AnalysisOptions) -> tuple[np.ndarray, np.ndarray, FrfInfo]:
    """The point FRF of the record: (frequency Hz, H m/N, how it was estimated); empty
    for a free decay, which has no load."""
    fs_out = rec.sample_rate / o.decimation
    if rec.cfg.excitation.kind == "free_decay":
        return np.zeros(0), np.zeros(0, complex), FrfInfo(o.estimator, o.window, fs_out, 0,
                                                          None, (0.0, 0.0))
    n_ds = min(o.n_datasets, o.decimation)
    n_out = len(range(0, rec.time.size, o.decimation)) - (1 if n_ds > 1 else 0)
    freq, H = frf(
        rec.displacement,
        rec.force,
        rec.sample_rate,
        estimator=o.estimator,
        window=o.window,
        nfft=o.nfft_factor * n_out,
        fs_out=fs_out if o.decimation > 1 else None,
        n_datasets=n_ds,
    )
    exc = rec.cfg.excitation
    T = float(rec.time[-1])
    info = FrfInfo(
        estimator=o.estimator,
        window=o.window,
        sample_rate_hz=fs_out,
        n_datasets=n_ds,
        resolution_hz=1.0 / T if T > 0 else None,
        band_hz=(exc.f_start_hz, min(exc.f_end_hz, FRF_BAND_FRACTION * fs_out)),
    )
    return freq, H, info


def peak_stage(
    freq: np.ndarray, H: np.ndarray, band: tuple[float, float], modes: LimitModes,
    o: AnalysisOptions,
) -> tuple[dict[str, float], float, float, str]:
    """Labelled FRF peaks, the limit fraction that labels them best, f1 and its source."""
    f_lo, f_hi = band
    sel = (freq >= f_lo) & (freq <= f_hi)
    peaks = frf_peaks(freq[sel], H[sel], f_lo, f_hi) if np.any(sel) else []
    targets = {k: modes.stuck[k] for k in PEAK_LABELS if k in modes.stuck}
    labelled, limit_fraction = label_peaks_between(
        peaks, {k: modes.open[k] for k in targets if k in modes.open}, targets, o.peak_rel_tol
    )
    if "B1" in labelled:
        f1, source = labelled["B1"], "frf"
    else:
        f1, source = modes.stuck.get("B1"), "modes"
    if f1 is None:
        raise InputError("analysis", "the model has no first bending mode B1 to define f1")
    return labelled, limit_fraction, f1, source


def harmonic_stage(
    rec: Record, f1: float, se1: float, o: AnalysisOptions
) -> tuple[HarmonicsInfo, HarmonicDissipation, HarmonicDissipation, HarmonicDissipation]:
    """Per-harmonic friction work over all pairs, the loop pair and the region."""
    fs, n_pairs = rec.sample_rate, rec.n_pairs
    hd = harmonic_dissipation(
        rec.slip, rec.friction_force, fs, f1, o.n_harmonics, o.half_width, loops=False
    )
    per_pair = hd.areas_per_channel.sum(axis=2)  # (n, pairs)
    pair = int(np.argmax(rec.dissipation[-1])) if o.pair is None else int(o.pair)
    if not 0 <= pair < n_pairs:
        raise InputError("pair", f"index {pair} outside 0..{n_pairs - 1}")
    hp = harmonic_dissipation(
        rec.slip[:, pair], rec.friction_force[:, pair], fs, f1, o.n_harmonics, o.half_width
    )
    # the region's loop: area-weighted mean slip and total force along x
    wts = rec.area / rec.area.sum()
    hr = harmonic_dissipation(
        rec.slip[:, :, 0] @ wts,
        rec.friction_force[:, :, 0].sum(axis=1),
        fs,
        f1,
        o.n_harmonics,
        o.half_width,
    )
    # the record's integral F dg (exact for the band-limited record) against the
    # solver's tangential work: the share of the friction work below the record's cut-off
    solver_work = float(rec.friction[-1] + rec.stick_loss[-1])
    info = HarmonicsInfo(
        record_work_j=hd.total,
        solver_work_j=solver_work,
        record_work_fraction=hd.total / solver_work if solver_work != 0 else None,
        harmonic_bands_hz=hd.bands_hz.tolist(),
        s_hyst_j=hd.areas.tolist(),
        s_residual_j=hd.residual,
        s_total_j=hd.total,
        eta_n=eta_n(hd.areas, se1).tolist(),
        pair=PairInfo(
            index=pair,
            position_mm=(1e3 * rec.position[pair]).tolist(),
            dissipation_j=float(rec.dissipation[-1, pair]),
            s_hyst_j=per_pair[:, pair].tolist(),
            eta_n=eta_n(per_pair[:, pair], se1).tolist(),
        ),
    )
    return info, hd, hp, hr


def modal_series(rec: Record) -> ModalSeries:
    """The record's modal coordinates with the exact load (the anti-alias filter's delay
    of ``excitation/force`` would bias the load's work on a mode) and the dissipation."""
    load = force_history(rec.time, excitation_from_config(rec.cfg))
    return ModalSeries(
        time=rec.time,
        coordinate=rec.modal,
        labels=rec.modal_label,
        limits=rec.modal_limit,
        frequencies_hz=rec.modal_frequency,
        load_participation=rec.modal_load,
        output_participation=rec.modal_output,
        force=load,
        dissipated=rec.friction + rec.viscous + rec.stick_loss,
        damping=rec.modal_damping_per_s,
    )


def modal_damping_stage(rec: Record) -> tuple[list[ModalDamping], dict[str, str]]:
    """Per-mode damping of a sweep at each crossing, and label -> reason for each mode
    left out; both empty for other loads or a record without modal coordinates."""
    if rec.cfg.excitation.kind != "log_sweep" or rec.modal.shape[1] == 0:
        return [], {}
    return sweep_modal_damping_left_out(modal_series(rec), rec.sample_rate, rec.frequency)


def ring_down_stage(rec: Record) -> RingDown | None:
    """A free decay's frequency and damping ratio against amplitude; None otherwise.

    The signal is the started mode's share of the load point's displacement,
    phi_j(out) q_j (its stuck-limit coordinate, sampled without the anti-alias
    filter): the band-passed mode at the load point, released exactly at a turning
    point at t = 0, which the filtered ``response/displacement`` is not (its filter
    delays it by ~2 samples and starts settled on a constant; ring_down.py).
    """
    e = rec.cfg.excitation
    if e.kind != "free_decay":
        return None
    cols = [j for j, (lab, lim) in enumerate(zip(rec.modal_label, rec.modal_limit, strict=True))
            if lab == e.mode and lim == "stuck"]
    if not cols:
        raise InputError("excitation.mode", f"{e.mode!r} is not among the record's modes")
    j = cols[0]
    share = rec.modal[:, j] * rec.modal_output[j]
    try:
        return ring_down(rec.time, share, e.mode, float(rec.modal_frequency[j]), skip_periods=1)
    except InputError as exc:  # the record is too short: its duration is the key to change
        raise InputError("excitation.duration_s", exc.reason) from None


def order_stage(rec: Record, o: AnalysisOptions) -> tuple[OrderTrackingInfo, OrderWork] | None:
    """A sweep's friction work in tracked orders n f_exc(t), n = 1..o.n_harmonics, bands
    n -/+ o.half_width orders; None for other loads or without pairs."""
    if not (o.order_tracking and rec.n_pairs and rec.cfg.excitation.kind == "log_sweep"):
        return None
    ph = excitation_phase(rec.time, excitation_from_config(rec.cfg))
    solver_work = float(rec.friction[-1] + rec.stick_loss[-1])
    ow = order_work(rec.time, ph.phase_cycles, rec.slip, rec.friction_force,
                    cutoff_hz=rec.cfg.antialias_hz, frequency_hz=ph.frequency_hz,
                    orders=o.n_harmonics, half_width=o.half_width, total_j=solver_work)
    info = OrderTrackingInfo(
        orders=ow.orders.tolist(),
        half_width=ow.half_width,
        cycles_per_window=ow.cycles_per_window,
        work_j=ow.work_j.tolist(),
        masked_j=ow.masked_j.tolist(),
        residual_j=ow.residual_j,
        unwindowed_j=ow.unwindowed_j,
        record_j=ow.record_j,
        out_of_band_j=ow.out_of_band_j,
    )
    return info, ow


def analyze_record(
    rec: Record,
    modes: LimitModes,
    options: AnalysisOptions = AnalysisOptions(),
    pristine: Record | None = None,
) -> AnalysisResult:
    """All analysis figures of one record.

    Parameters
    ----------
    rec : Record
        The run's record (:func:`slipdamp.record.results.load`).
    modes : LimitModes
        Eigen-frequencies of the model's stuck and open limits (the peak labels).
    options : AnalysisOptions
    pristine : Record, optional
        The pristine record of the same sweep, for NSE.

    Returns
    -------
    AnalysisResult
        The summary (analysis.json) and the arrays behind it.
    """
    o = options
    freq, H, frf_info = frf_stage(rec, o)
    labelled, limit_fraction, f1, f1_source = peak_stage(freq, H, frf_info.band_hz, modes, o)
    T = float(rec.time[-1])
    se1 = se_rms_band(rec.strain, rec.sample_rate, f1, o.half_width, window=o.se_window)
    harmonics = hd = hp = hr = None
    if rec.n_pairs:
        harmonics, hd, hp, hr = harmonic_stage(rec, f1, se1, o)
    nse_value = None
    if pristine is not None:
        if abs(pristine.sample_rate - rec.sample_rate) > 1e-9 * rec.sample_rate:
            raise InputError(
                "--pristine",
                f"sample rate {pristine.sample_rate} Hz differs from the run's "
                f"{rec.sample_rate} Hz",
            )
        nse_value = nse(rec.strain, pristine.strain, rec.sample_rate)
    targets = [k for k in PEAK_LABELS if k in modes.stuck]
    damping, left_out = modal_damping_stage(rec)
    decay = ring_down_stage(rec)
    tracked = order_stage(rec, o)
    identified = []
    if freq.size and labelled:
        identified = [m.as_dict() for m in identify_record(
            rec.displacement, rec.force, rec.sample_rate, labelled, frf_info.band_hz,
            o.estimator, o.decimation, o.n_datasets, o.nfft_factor,
            o.window if window_decay_rate(o.window, 1.0) is not None else EMA_WINDOW)]
    summary = AnalysisSummary(
        f1_hz=f1,
        f1_source=f1_source,
        modes_stuck_hz={k: modes.stuck[k] for k in targets},
        modes_open_hz={k: modes.open[k] for k in targets if k in modes.open},
        frf_peaks_hz=labelled,
        limit_fraction=limit_fraction,
        frf=frf_info,
        duration_s=T,
        fde_j=float(rec.friction[-1]),
        afdp_w=afdp(rec.friction, T),
        stick_loss_j=float(rec.stick_loss[-1]),
        slip_onset_s=slip_onset(rec),
        options=o,
        se_rms_1=se1,
        eta_n=harmonics.eta_n if harmonics else [0.0] * o.n_harmonics,
        s_hyst_j=harmonics.s_hyst_j if harmonics else [0.0] * o.n_harmonics,
        harmonics=harmonics,
        nse=nse_value,
        modal_damping=[asdict(m) for m in damping],
        modal_damping_left_out=left_out,
        ring_down=decay.to_json() if decay is not None else None,
        order_tracking=tracked[0] if tracked else None,
        ema=identified,
    )
    return AnalysisResult(summary, freq, H, hd, hp, hr, damping, decay,
                          tracked[1] if tracked else None, left_out)
