"""Figures of the analysis stage (paper Figs 7, 10a, 11, 12, 14-17).

Each function takes plain arrays (SI units in, mm / um / mJ on the axes) and
writes PNG + SVG through :func:`save_figure`.  :func:`analysis_figures`
draws the whole set for one run directory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from ..analysis.harmonics import LOOP_COHERENCE_MIN, loop_coherence
from ..analysis.run_analysis import PEAK_LABELS, AnalysisResult, crossing_times
from ..record.results import Record
from .damping import plot_modal_damping, plot_ring_down
from .labels import place_top_labels
from .orders import plot_order_work
from .style import MODE_COLORS, SMALL, WIDTH_IN, save_figure, style

#: half width of a zoomed inset of the time history (s): a few cycles at the crossing
INSET_HALF_S = 0.01
#: crossings closer than this (s) share one inset
INSET_MERGE_S = 0.02


def plot_time_history(t, x, inset_times, inset_labels, path, title="") -> list[Path]:
    """Load-point displacement versus time with four zoomed insets (Figs 14, 19, 24)."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 5.2), layout="constrained")
        gs = fig.add_gridspec(2, 4, height_ratios=[1.3, 1])
        ax = fig.add_subplot(gs[0, :])
        ax.plot(t, 1e6 * x, lw=0.5, color="k")
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("load-point displacement (µm)")
        ax.set_title(title or "Load-point response to the sweep")
        for i, (tc, lab) in enumerate(zip(inset_times[:4], inset_labels[:4], strict=False)):
            sub = fig.add_subplot(gs[1, i])
            half = INSET_HALF_S
            sel = (t >= tc - half) & (t <= tc + half)
            sub.plot(t[sel] * 1e3, 1e6 * x[sel], lw=0.8, color="C0")
            sub.set_title(f"{lab}: t = {tc:.3f} s", fontsize=SMALL + 0.5)
            sub.set_xlabel("t (ms)")
            if i == 0:
                sub.set_ylabel("displacement (µm)")
            ax.axvspan(tc - half, tc + half, color="C0", alpha=0.25)
            ax.annotate(
                lab,
                (tc, 0.97),
                xycoords=("data", "axes fraction"),
                ha="center",
                va="top",
                fontsize=SMALL,
                color="C0",
                bbox=dict(fc="white", ec="none", pad=0.5),
            )
        return save_figure(fig, path)


def plot_frf(
    freq, H, peaks: dict[str, float], modes: dict[str, float], path, f_lim=None, label="H1"
) -> list[Path]:
    """Point FRF magnitude (log) with the B1, B2, B3, T1 peaks marked (Figs 7, 15, 20, 25);
    writes :func:`frf_figure` to ``path``."""
    return save_figure(frf_figure(freq, H, peaks, modes, f_lim, label), path)


def frf_figure(
    freq, H, peaks: dict[str, float], modes: dict[str, float], f_lim=None, label="H1"
) -> Figure:
    """The point FRF |X/F| (m/N, log) over frequency (Hz, log); each peak of ``peaks``
    (label -> Hz) marked and labelled along the top (staggered, never overlapping:
    :func:`slipdamp.figures.labels.place_top_labels`), each eigen-frequency of
    ``modes`` (label -> Hz) a dotted line."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 4.2), layout="constrained")
        ax = fig.add_subplot()
        sel = np.isfinite(H) & (freq > 0)
        if f_lim is not None:
            sel &= (freq >= f_lim[0]) & (freq <= f_lim[1])
        ax.semilogy(freq[sel], np.abs(H[sel]), lw=0.8, color="k", label=f"{label}, load point")
        for lab, fp in peaks.items():
            h = np.abs(np.interp(fp, freq, np.abs(H)))
            ax.plot([fp], [h], "v", color=MODE_COLORS.get(lab, "C0"), ms=7)
        for lab, fm in modes.items():
            ax.axvline(fm, color=MODE_COLORS.get(lab, "C0"), lw=0.6, ls=":")
        ax.set_xscale("log")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("|X/F| (m/N)")
        ax.set_title("Point FRF (markers: peaks; dotted: eigen-frequencies, stuck interface)")
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        place_top_labels(ax, list(peaks.values()),
                         [f"{lab} {fp:.1f} Hz" for lab, fp in peaks.items()],
                         [MODE_COLORS.get(lab, "C0") for lab in peaks])
        return fig


def plot_slip_spectrum(freq, amp, f1, n_max, path, title="") -> list[Path]:
    """Amplitude spectrum of the slip with n f1 marked (Fig. 10a)."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.8), layout="constrained")
        ax = fig.add_subplot()
        sel = (freq > 0) & (freq <= (n_max + 1.5) * f1)
        ax.semilogy(freq[sel], 1e9 * amp[sel], lw=0.7, color="k")
        for n in range(1, n_max + 1):
            ax.axvline(n * f1, color="C3", lw=0.7, ls="--")
            ax.annotate(
                f"{n}f₁",
                (n * f1, 1),
                xycoords=("data", "axes fraction"),
                xytext=(2, -12),
                textcoords="offset points",
                fontsize=SMALL,
                color="C3",
            )
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("slip amplitude spectrum (nm)")
        ax.set_title(title or "Slip spectrum")
        return save_figure(fig, path)


def energy_text(e_j: float) -> str:
    """An energy in J as 3 significant digits in mJ, uJ or nJ, whichever keeps it >= 1."""
    for unit, scale in (("mJ", 1e3), ("µJ", 1e6)):
        if abs(e_j) * scale >= 1:
            return f"{e_j * scale:.3g} {unit}"
    return f"{e_j * 1e9:.3g} nJ"


#: the key to the loop notes, under the title of a figure that has one
LOOP_NOTE_KEY = (f"no closed loop: the phase coherence κ of Fₙ with gₙ is below "
                 f"{LOOP_COHERENCE_MIN:g}, the cycles do not retrace one loop")


def loop_note(slip_n, force_n) -> str | None:
    """The note of a loop panel whose band holds no closed loop (its phase coherence below
    LOOP_COHERENCE_MIN, analysis/harmonics.py loop_coherence), else None."""
    k = loop_coherence(np.asarray(slip_n, float), np.asarray(force_n, float))
    if k >= LOOP_COHERENCE_MIN:
        return None
    return f"no closed loop\nκ = {k:.2f} < {LOOP_COHERENCE_MIN:g}"


def plot_hysteresis(
    loops_pair, loops_region, bands, areas_pair, areas_region, path, pair_label="pair",
    pair_where: str = "", region_where: str = "",
) -> list[Path]:
    """F_n versus g_n for n = 1..6, one pair and the whole region (Fig. 11); writes
    :func:`hysteresis_figure` to ``path``."""
    fig = hysteresis_figure(loops_pair, loops_region, bands, areas_pair, areas_region,
                            pair_label, pair_where, region_where)
    return save_figure(fig, path)


def hysteresis_figure(
    loops_pair, loops_region, bands, areas_pair, areas_region, pair_label="pair",
    pair_where: str = "", region_where: str = "",
) -> Figure:
    """F_n versus g_n for n = 1..n_max: the loop pair (top row) and the region (bottom).

    Parameters
    ----------
    loops_pair, loops_region : (g, F)
        Band-passed slip g_n (m) and friction force F_n (N), each (n_max, N).
    bands : (n_max, 2)
        Band edges (Hz).
    areas_pair, areas_region : (n_max,)
        Loop areas S_n (J).
    pair_label : str
        The pair's short name ("pair 16"), in every panel title.
    pair_where, region_where : str
        What the rows are (the pair's position, the region's pairs), in the row labels.

    Returns
    -------
    Figure
        Each panel titled by its row (pair or region) and harmonic n with its area
        S_n; a panel whose band holds no closed loop (:func:`loop_note`) says so and
        draws the cloud faint.
    """
    n_max = len(bands)
    rows = [(loops_pair, areas_pair, pair_label, pair_where),
            (loops_region, areas_region, "region", region_where)]
    with style():
        fig = Figure(figsize=(WIDTH_IN, 2.2 * 2 + 1.0), layout="constrained")
        axes = fig.subplots(2, n_max, squeeze=False)
        any_note = False
        for row, (loops, areas, name, where) in enumerate(rows):
            g, F = loops
            for n in range(n_max):
                ax = axes[row, n]
                note = loop_note(g[n], F[n])
                any_note = any_note or note is not None
                ax.plot(1e9 * g[n], 1e3 * F[n], lw=0.4, color=f"C{n}",
                        alpha=0.35 if note else 1.0)
                if note:
                    ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center", va="center",
                            fontsize=SMALL - 1, gid="loop-note",
                            bbox=dict(fc="white", ec="0.5", lw=0.5, alpha=0.9, pad=2))
                ax.set_title(f"{name}, n = {n + 1}\nS = {energy_text(areas[n])}",
                             fontsize=SMALL)
                ax.tick_params(labelsize=SMALL - 1)
                if row == 1:
                    ax.set_xlabel("gₙ (nm)")
                if n == 0:
                    ax.set_ylabel(f"{where}\nFₙ (mN)" if where else "Fₙ (mN)",
                                  fontsize=SMALL)
        fig.suptitle("Per-harmonic friction hysteresis loops, slip and force along x "
                     "(bands n f₁ ± 0.1 f₁)")
        if any_note:
            fig.supxlabel(LOOP_NOTE_KEY, fontsize=SMALL)
        return fig


def plot_fde(t, fde, onset, path, stick_loss=None) -> list[Path]:
    """Temporal FDE with an inset on the stick-to-slip onset (Figs 16, 21, 26)."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 4.0), layout="constrained")
        ax = fig.add_subplot()
        ax.plot(t, 1e3 * fde, color="k", label="FDE (slip)")
        if stick_loss is not None:
            ax.plot(t, 1e3 * stick_loss, color="C1", lw=0.8, ls="--", label="stick-branch work")
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("energy (mJ)")
        ax.set_title("Frictional dissipated energy")
        ax.legend(loc="upper left")
        if onset is not None and fde[-1] > 0:
            # inset: where FDE first reaches 1 % of its final value
            t1 = float(t[np.argmax(fde >= 0.01 * fde[-1])])
            lo, hi = max(t[0], t1 - 0.1 * t[-1]), min(t[-1], t1 + 0.1 * t[-1])
            sel = (t >= lo) & (t <= hi)
            ins = ax.inset_axes([0.45, 0.45, 0.3, 0.45])
            ins.plot(t[sel], 1e6 * fde[sel], color="k", lw=0.8)
            ins.set_xlabel("t (s)", fontsize=SMALL)
            ins.set_ylabel("FDE (µJ)", fontsize=SMALL)
            ins.tick_params(labelsize=SMALL - 1)
            ins.set_title(f"onset: first slip {onset:.3g} s", fontsize=SMALL)
        return save_figure(fig, path)


def plot_eta(eta: dict[str, np.ndarray], nse: dict[str, float] | None, path) -> list[Path]:
    """eta_n bars (n = 1..6) for one or more runs, and their NSE (Figs 12, 17, 22, 27);
    writes :func:`eta_figure` to ``path``."""
    return save_figure(eta_figure(eta, nse), path)


def eta_figure(eta: dict[str, np.ndarray], nse: dict[str, float] | None) -> Figure:
    """eta_n bars per harmonic n for each run of ``eta`` (label -> eta_n, -), the runs
    along viridis in their order; beside them each run's NSE (-) as a marker, the axis
    around the values and 1 (no change) so differences of a per cent show, one tick per
    run (rotated)."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.8), layout="constrained")
        if nse:
            ax, ax2 = fig.subplots(1, 2, width_ratios=[3, 1.2])
        else:
            ax, ax2 = fig.subplots(1, 1), None
        names = list(eta)
        n = len(next(iter(eta.values())))
        w = 0.8 / len(names)
        cmap = colormaps["viridis"]
        colors = {k: ("C0" if len(names) == 1 else cmap(0.9 * i / (len(names) - 1)))
                  for i, k in enumerate(names)}
        for k, name in enumerate(names):
            ax.bar(np.arange(1, n + 1) + (k - (len(names) - 1) / 2) * w, eta[name], w,
                   label=name, color=colors[name])
        ax.set_xticks(np.arange(1, n + 1))
        ax.set_xlabel("harmonic n (band n f₁ ± 0.1 f₁)")
        ax.set_ylabel("ηₙ = S_hyst,n / SE_RMS⁽¹⁾ (-)")
        ax.set_title("Pseudo-modal damping index")
        if len(names) > 1:
            ax.legend(fontsize=SMALL)
        if ax2 is not None:
            x = np.arange(len(nse))
            for i, (k, v) in enumerate(nse.items()):
                ax2.plot([i], [v], "o", color=colors.get(k, "C2"))
            ax2.axhline(1.0, color="k", lw=0.6, ls=":")
            ax2.set_xticks(x, list(nse), rotation=45, ha="right", fontsize=SMALL - 0.5)
            ax2.set_xlim(-0.5, len(nse) - 0.5)
            ax2.margins(y=0.25)
            ax2.set_xlabel("run")
            ax2.set_ylabel("NSE (-)")
            ax2.set_title("Normalised strain energy")
            ax2.grid(True, axis="y", lw=0.3, alpha=0.5)
        return fig


def plot_dissipation_map(position, dissipation, path) -> list[Path]:
    """Accumulated frictional dissipation of every pair over the debonded area (mm, uJ)."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.4), layout="constrained")
        ax = fig.add_subplot()
        x, y = 1e3 * position[:, 0], 1e3 * position[:, 1]
        sc = ax.scatter(
            x,
            y,
            c=1e6 * dissipation,
            s=90,
            marker="s",
            cmap="inferno",
            edgecolors="0.5",
            linewidths=0.3,
        )
        fig.colorbar(sc, ax=ax, label="dissipation (µJ)")
        ax.set_xlabel("x (mm), from the clamp")
        ax.set_ylabel("y (mm)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(
            "Accumulated frictional dissipation per contact pair "
            f"(total {1e3 * dissipation.sum():.3g} mJ)"
        )
        return save_figure(fig, path)


def _pair_where(position_mm, chosen: bool) -> str:
    """The loop pair's row label: its position (mm) and, when the analysis chose it,
    why (``chosen``: the most dissipative pair; else the one asked for)."""
    x, y = position_mm[0], position_mm[1]
    return f"pair at x {x:.0f}, y {y:.0f} mm\n" + ("(most dissipative)" if chosen
                                                    else "(--pair)")


def _crossing_insets(rec: Record, freqs: dict[str, float]) -> tuple[list[float], list[str]]:
    """Times and labels of the four insets of the time history: the mode crossings.

    Modes crossed within INSET_MERGE_S of each other (B3 and T1) share one inset;
    the last inset then shows the end of the record.  Without crossings (a
    harmonic or impulse load) four evenly spaced times.
    """
    times = crossing_times(rec, list(freqs.values()))
    names = list(freqs)[: len(times)]
    merged_t: list[float] = []
    merged_n: list[str] = []
    for tc, nm in zip(times, names, strict=True):
        if merged_t and tc - merged_t[-1] < INSET_MERGE_S:
            merged_n[-1] += f"/{nm}"
        else:
            merged_t.append(tc)
            merged_n.append(nm)
    times, names = merged_t, merged_n
    if 0 < len(times) < 4:
        times.append(float(rec.time[-1]) - INSET_HALF_S - 0.002)
        names.append("end")
    if len(times) < 4:
        times = list(np.linspace(0.2, 0.8, 4) * rec.time[-1])
        names = [f"t{i + 1}" for i in range(4)]
    return times, names


def analysis_figures(rec: Record, result: AnalysisResult, fig_dir: Path) -> list[Path]:
    """The figure set of one analysed run (PNG + SVG each); returns the written files."""
    fig_dir = Path(fig_dir)
    a = result.summary
    written: list[Path] = []
    modes = a.modes_stuck_hz
    labels = [k for k in PEAK_LABELS if k in modes]
    freqs = {k: a.frf_peaks_hz.get(k, modes[k]) for k in labels}
    times, names = _crossing_insets(rec, freqs)
    written += plot_time_history(rec.time, rec.displacement, times, names, fig_dir / "displacement")
    if result.frf_frequency.size:
        written += plot_frf(
            result.frf_frequency,
            result.frf,
            a.frf_peaks_hz,
            modes,
            fig_dir / "frf",
            f_lim=a.frf.band_hz,
            label=a.frf.estimator,
        )
    if result.modal_damping:
        m = result.modal_damping
        written += plot_modal_damping(
            [x.label for x in m], [x.frequency_hz for x in m], [x.damping_ratio for x in m],
            [x.amplitude_mm for x in m], a.eta_n, fig_dir / "modal_damping",
            left_out=result.modal_damping_left_out, shown=PEAK_LABELS,
        )
    if result.ring_down is not None:
        r = result.ring_down
        written += plot_ring_down(r.mode, r.amplitude_mm, r.frequency_hz, r.damping_ratio,
                                  fig_dir / "ring_down")
    written += plot_fde(
        rec.time, rec.friction, a.slip_onset_s, fig_dir / "fde", stick_loss=rec.stick_loss
    )
    written += plot_eta(
        {"region": np.asarray(a.eta_n)},
        {"run": a.nse} if a.nse is not None else None,
        fig_dir / "eta_nse",
    )
    if a.harmonics is not None:
        p = a.harmonics.pair.index
        g = rec.slip[:, p, 0]
        amp = np.abs(np.fft.rfft(g * np.hanning(g.size))) * 2 / np.hanning(g.size).sum()
        written += plot_slip_spectrum(
            np.fft.rfftfreq(g.size, 1 / rec.sample_rate),
            amp,
            a.f1_hz,
            len(a.harmonics.harmonic_bands_hz),
            fig_dir / "slip_spectrum",
            title=f"Slip spectrum (x), pair {p}",
        )
        hp, hr = result.harmonics_pair, result.harmonics_region
        written += plot_hysteresis(
            (hp.slip_n[:, :, 0], hp.force_n[:, :, 0]),
            (hr.slip_n, hr.force_n),
            a.harmonics.harmonic_bands_hz,
            hp.areas_per_channel[:, 0],
            hr.areas,
            fig_dir / "hysteresis",
            pair_label=f"pair {p}",
            pair_where=_pair_where(a.harmonics.pair.position_mm, a.options.pair is None),
            region_where=f"region: {rec.n_pairs} pairs\n(mean slip, total force)",
        )
        written += plot_dissipation_map(
            rec.position, rec.dissipation[-1], fig_dir / "dissipation_map"
        )
    if result.orders is not None and a.harmonics is not None:
        ot, h = a.order_tracking, a.harmonics
        fixed = {f"{n + 1}": w for n, w in enumerate(h.s_hyst_j)}
        tracked = {f"{n}": w for n, w in zip(ot.orders, ot.work_j, strict=True)}
        above = ot.out_of_band_j or 0.0
        fixed.update({"residual": h.s_residual_j, "above cut-off": above})
        tracked.update({"residual": ot.residual_j + ot.unwindowed_j + sum(ot.masked_j),
                        "above cut-off": above})
        written += plot_order_work(result.orders.window_frequency_hz,
                                   result.orders.window_work_j, fixed, tracked,
                                   fig_dir / "order_work")
    return written
