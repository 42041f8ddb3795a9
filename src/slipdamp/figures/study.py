"""Overlay figures of a study (paper Figs 8b, 11, 12, 14-17, 19-22, 24-27).

Inputs are a study's :class:`~slipdamp.studies.compare.Comparison` and its
cases' :class:`~slipdamp.studies.compare.CaseResult` (their results.h5 and
analysis.h5 are read through record/).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from ..analysis.harmonics import harmonic_dissipation
from ..analysis.run_analysis import PEAK_LABELS
from ..record import analysis_file, results
from ..studies.compare import CaseResult, Comparison, MetricRow
from .analysis import LOOP_NOTE_KEY, energy_text, loop_note, plot_eta
from .damping import (
    NEGATIVE_NOTE,
    add_note,
    mark_negative,
    note_height_in,
    note_width,
    shade_negative,
)
from .labels import place_top_labels
from .style import MODE_COLORS, SMALL, WIDTH_IN, energy_unit, save_figure, style

#: unit of a study parameter from the suffix of its config key (docs/config.md)
KEY_UNITS = {"_mpa": "MPa", "_mm": "mm", "_hz": "Hz", "_n": "N", "_s": "s", "_m": "m",
             "_per_s": "1/s", "_pa": "Pa", "_gpa": "GPa", "_kg_m3": "kg/m³"}


def parameter_label(key: str) -> str:
    """Axis label of a study parameter: its key and unit (the key's suffix, e.g.
    ``contact.clamping_pressure_mpa`` -> MPa; none: dimensionless, "-")."""
    if "(" in key:
        return key
    name = key.rsplit(".", 1)[-1]
    unit = next((u for suf, u in sorted(KEY_UNITS.items(), key=lambda kv: -len(kv[0]))
                 if name.endswith(suf)), "-")
    return f"{key} ({unit})"


def _read(r: CaseResult, names: list[str]) -> dict[str, np.ndarray]:
    return results.read(r.dir / "results.h5", names)


def plot_overlay_time(results: dict, path, title: str) -> list[Path]:
    """Load-point displacement of every case, one panel each, same axes (Figs 14, 19, 24):
    reads each case's record and writes :func:`time_overlay_figure`."""
    curves = {}
    for lab, r in results.items():
        d = _read(r, ["time", "response/displacement"])
        curves[lab] = (d["time"], d["response/displacement"])
    return save_figure(time_overlay_figure(curves, title), path)


def time_overlay_figure(curves: dict[str, tuple[np.ndarray, np.ndarray]], title: str) -> Figure:
    """One panel per case (``curves``: label -> (time (s), load-point displacement (m))),
    shared axes, displacement in um."""
    n = len(curves)
    with style():
        fig = Figure(figsize=(WIDTH_IN, 1.5 + 1.3 * n), layout="constrained")
        axes = fig.subplots(n, 1, sharex=True, sharey=True, squeeze=False)[:, 0]
        for ax, (lab, (t, u)) in zip(axes, curves.items(), strict=True):
            ax.plot(t, 1e6 * u, lw=0.4, color="k")
            ax.set_title(lab, fontsize=SMALL + 0.5, loc="left")
            ax.set_ylabel("u_z (µm)")
        axes[-1].set_xlabel("time t (s)")
        fig.suptitle(f"{title}: load-point displacement")
        return fig


#: half width of a per-mode zoom of a study's FRF beyond the cases' peaks, as a fraction
#: of the frequency: the peaks of every case and a few half-power widths either side
ZOOM_MARGIN = 0.03
#: a case's peak further than this fraction from the zoom's centre is not the same mode
#: (a misidentified peak) and does not widen the zoom
ZOOM_MAX_SHIFT = 0.15
#: a zoom reaches at least this many frequency bins beyond its peaks
ZOOM_MIN_BINS = 2


def plot_overlay_frf(results: dict, path, title: str, f_lim=None,
                     reference: str | None = None, parameter: str | None = None) -> list[Path]:
    """The study's point FRFs as per-mode zooms and level differences (Figs 15, 20, 25):
    reads every case's analysis.h5 and writes :func:`frf_zoom_figure`.  With two or
    more damaged cases the differences are taken against the first of them (what the
    study varies: the friction coefficient, the pattern, ...), else against the
    ``reference`` (the debond's effect)."""
    curves, peaks = {}, {}
    for lab, r in results.items():
        a = analysis_file.read(r.dir / "analysis.h5", ["frf/frequency", "frf/H"])
        fr, H = a["frf/frequency"], a["frf/H"]
        sel = np.isfinite(H) & (fr > 0)
        if f_lim is not None:
            sel &= (fr >= f_lim[0]) & (fr <= f_lim[1])
        curves[lab] = (fr[sel], H[sel])
        peaks[lab] = dict(r.analysis.frf_peaks_hz)
    ref = reference if reference in results else next(iter(results))
    modes = results[ref].analysis.modes_stuck_hz
    centres = {m: peaks[ref].get(m, modes[m]) for m in PEAK_LABELS if m in modes}
    # two or more damaged cases: the differences to the first show what the study varies
    # (the pristine beam's own difference, the debond's, dwarfs it)
    damaged = [lab for lab in results if lab != ref]
    base = damaged[0] if reference in results and len(damaged) > 1 else ref
    fig = frf_zoom_figure(curves, peaks, centres, ref, title, parameter, base=base)
    return save_figure(fig, path)


def zoom_windows(centres_hz: dict[str, float], peaks: dict[str, dict[str, float]],
                 reference: tuple[np.ndarray, np.ndarray] | None = None,
                 margin: float = ZOOM_MARGIN) -> dict[str, tuple[float, float]]:
    """The frequency window (Hz) of each mode's zoom.

    It spans the lowest to the highest peak of that mode over the cases (those within
    ZOOM_MAX_SHIFT of the centre) and, given the ``reference`` curve (frequency (Hz),
    FRF), its half-power points around the centre (|H| = |H(f_c)| / sqrt 2, sought
    no further than ZOOM_MAX_SHIFT); then it is widened either side by
    max(``margin`` f, ZOOM_MIN_BINS frequency bins).
    """
    out = {}
    df = 0.0
    if reference is not None and reference[0].size > 1:
        df = float(np.median(np.diff(reference[0])))
    for m, fc in centres_hz.items():
        f = [fc] + [p[m] for p in peaks.values()
                    if p.get(m) is not None and abs(p[m] / fc - 1) <= ZOOM_MAX_SHIFT]
        if reference is not None and reference[0].size:
            fr, a = reference[0], np.abs(reference[1])
            near = (fr >= fc * (1 - ZOOM_MAX_SHIFT)) & (fr <= fc * (1 + ZOOM_MAX_SHIFT))
            k = int(np.argmin(np.abs(fr - fc)))
            half = a[k] / np.sqrt(2.0)
            lo_k, hi_k = k, k
            while lo_k > 0 and near[lo_k - 1] and a[lo_k] > half:
                lo_k -= 1
            while hi_k < fr.size - 1 and near[hi_k + 1] and a[hi_k] > half:
                hi_k += 1
            f += [float(fr[lo_k]), float(fr[hi_k])]
        lo, hi = min(f), max(f)
        out[m] = (lo - max(margin * lo, ZOOM_MIN_BINS * df),
                  hi + max(margin * hi, ZOOM_MIN_BINS * df))
    return out


def _case_colors(labels: list[str], reference: str) -> dict[str, object]:
    """The reference black, the other cases along viridis in their order (a parameter's
    grid order, low to high)."""
    others = [lab for lab in labels if lab != reference]
    cmap = colormaps["viridis"]
    out: dict[str, object] = {reference: "k"}
    for k, lab in enumerate(others):
        out[lab] = cmap(0.9 * k / max(1, len(others) - 1))
    return out


def frf_zoom_figure(
    curves: dict[str, tuple[np.ndarray, np.ndarray]],
    peaks: dict[str, dict[str, float]],
    centres_hz: dict[str, float],
    reference: str,
    title: str,
    parameter: str | None = None,
    base: str | None = None,
) -> Figure:
    """A study's FRFs drawn so the cases' differences show.

    Parameters
    ----------
    curves : dict
        Case label -> (frequency (Hz), complex FRF X/F (m/N)) over the FRF band.
    peaks : dict
        Case label -> {mode label -> FRF peak (Hz)}.
    centres_hz : dict
        Mode label -> the centre of its zoom (Hz): the reference's peak.
    reference : str
        The case the differences are taken against (drawn black).
    title : str
        The study's title.
    parameter : str, optional
        The study's parameter (the legend's title).
    base : str, optional
        The case the level differences are taken against (default ``reference``).
        When it is another case (a parameter study's first value: the parameter's
        own effect), the reference is left out of the difference panels.

    Returns
    -------
    Figure
        Top: the reference's |X/F| over the band with the zoom windows shaded and
        labelled (staggered, never overlapping).  Middle: one panel per mode, |X/F|
        (um/N, linear) of every case around its peak (linear frequency), peaks marked.  Bottom, same
        windows: the level difference to ``base``,
        Delta L = 20 log10(|H_case(f)| / |H_base(f)|) (dB).
    """
    base = reference if base is None else base
    wins = zoom_windows(centres_hz, peaks, curves[reference])
    modes = list(wins)
    colors = _case_colors(list(curves), reference)
    f_ref, H_ref = curves[reference]
    f_base, H_base = curves[base]
    with style():
        fig = Figure(figsize=(WIDTH_IN, 7.4), layout="constrained")
        ncol = max(1, len(modes))
        gs = fig.add_gridspec(3, ncol, height_ratios=[1.0, 1.35, 1.0])
        top = fig.add_subplot(gs[0, :])
        top.loglog(f_ref, np.abs(H_ref), color="k", lw=0.8)
        for m, (lo, hi) in wins.items():
            top.axvspan(lo, hi, color=MODE_COLORS.get(m, "0.5"), alpha=0.25, lw=0)
        top.set_xlabel("frequency (Hz)")
        top.set_ylabel("|X/F| (m/N)")
        top.set_title(f"{reference}: point FRF over the band (shaded: the zooms below)",
                      fontsize=SMALL + 0.5, loc="left")
        top.grid(True, which="both", lw=0.3, alpha=0.5)
        zoom_axes = []
        for j, m in enumerate(modes):
            lo, hi = wins[m]
            ax = fig.add_subplot(gs[1, j])
            dax = fig.add_subplot(gs[2, j], sharex=ax)
            zoom_axes.append(ax)
            for lab, (fr, H) in curves.items():
                sel = (fr >= lo) & (fr <= hi)
                lw = 1.4 if lab == reference else 0.9
                ax.plot(fr[sel], 1e6 * np.abs(H[sel]), color=colors[lab], lw=lw, label=lab)
                fp = peaks.get(lab, {}).get(m)
                if fp is not None and lo <= fp <= hi:
                    ax.plot([fp], [1e6 * np.interp(fp, fr, np.abs(H))], "v", color=colors[lab],
                            ms=4)
                if f_base.size and lab != base and (lab != reference or base == reference):
                    base_on = np.interp(fr[sel], f_base, np.abs(H_base))
                    with np.errstate(divide="ignore", invalid="ignore"):
                        d = 20 * np.log10(np.abs(H[sel]) / base_on)
                    dax.plot(fr[sel], d, color=colors[lab], lw=0.9)
            dax.axhline(0.0, color=colors[base], lw=1.0)
            ax.set_xlim(lo, hi)
            ax.set_title(f"{m} near {centres_hz[m]:.1f} Hz", fontsize=SMALL + 0.5,
                         color=MODE_COLORS.get(m, "k"))
            ax.tick_params(labelsize=SMALL - 0.5)
            dax.tick_params(labelsize=SMALL - 0.5)
            dax.set_xlabel("frequency (Hz)", fontsize=SMALL)
            ax.grid(True, lw=0.3, alpha=0.5)
            dax.grid(True, lw=0.3, alpha=0.5)
            ax.tick_params(labelbottom=False)
            if j == 0:
                ax.set_ylabel("|X/F| (µm/N)")
                # a long case name stays in the title only
                dax.set_ylabel(f"ΔL to {base} (dB)" if len(base) <= 14 else "ΔL (dB)",
                               fontsize=SMALL)
        handles, labs = (zoom_axes[0].get_legend_handles_labels() if zoom_axes
                         else top.get_legend_handles_labels())
        order = sorted(range(len(labs)), key=lambda i: labs[i] != reference)
        handles, labs = [handles[i] for i in order], [labs[i] for i in order]
        if labs:
            fig.legend(handles, labs, loc="outside lower center", ncol=min(len(labs), 5),
                       fontsize=SMALL, title=parameter, title_fontsize=SMALL)
        fig.suptitle(f"{title}\npoint FRF per mode (▼ peaks) and level difference to {base}")
        place_top_labels(top, [float(np.sqrt(lo * hi)) for lo, hi in wins.values()], modes,
                         [MODE_COLORS.get(m, "k") for m in modes])
        return fig


def plot_overlay_fde(results: dict, path, title: str) -> list[Path]:
    """FDE(t) of every case, inset on the first 20 % of the final value (Figs 16, 21, 26):
    reads each case's record and writes :func:`fde_overlay_figure`."""
    curves = {}
    for lab, r in results.items():
        d = _read(r, ["time", "energy/friction"])
        curves[lab] = (d["time"], d["energy/friction"])
    ref = "pristine" if "pristine" in curves else next(iter(curves))
    return save_figure(fde_overlay_figure(curves, title, ref), path)


def fde_overlay_figure(curves: dict[str, tuple[np.ndarray, np.ndarray]], title: str,
                       reference: str) -> Figure:
    """FDE(t) of every case (``curves``: label -> (time (s), FDE (J))), in the unit that
    keeps the largest final value >= 1 (:func:`energy_unit`), the inset on the onset
    (up to 20 % of the largest final value) in the unit of that; the ``reference`` black,
    the others along viridis in their order."""
    colors = _case_colors(list(curves), reference)
    top = max((float(np.max(e)) for _, e in curves.values()), default=0.0)
    unit, scale = energy_unit(top)
    iunit, iscale = energy_unit(0.2 * top)
    with style():
        fig = Figure(figsize=(WIDTH_IN, 4.0), layout="constrained")
        ax = fig.add_subplot()
        ins = ax.inset_axes([0.08, 0.45, 0.35, 0.45])
        for lab, (t, e) in curves.items():
            ax.plot(t, e / scale, color=colors[lab], label=lab)
            ins.plot(t, e / iscale, color=colors[lab], lw=0.8)
        if top > 0:
            ins.set_ylim(-0.01 * top / iscale, 0.2 * top / iscale)
        ins.set_title(f"onset (FDE in {iunit})", fontsize=SMALL)
        ins.set_xlabel("t (s)", fontsize=SMALL - 0.5)
        ins.tick_params(labelsize=SMALL - 1)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(f"FDE ({unit})")
        ax.set_title(f"{title}: frictional dissipated energy")
        fig.legend(loc="outside right upper", fontsize=SMALL)
        return fig


def plot_study_eta(comparison: Comparison, path) -> list[Path]:
    """eta_n bars per case and NSE (Figs 12, 17, 22, 27)."""
    eta = {m.case: np.asarray(m.eta_n) for m in comparison.damaged()}
    nse = {m.case: m.nse for m in comparison.metrics if m.nse is not None}
    return plot_eta(eta, nse or None, path)


def plot_afdp_vs(x, afdp, xlabel: str, path, title: str) -> list[Path]:
    """AFDP against the study's parameter (Fig. 8b)."""
    with style():
        fig = Figure(figsize=(WIDTH_IN * 0.7, 3.6), layout="constrained")
        ax = fig.add_subplot()
        ax.plot(x, 1e3 * np.asarray(afdp), "o-", color="k")
        ax.set_xlabel(parameter_label(xlabel))
        ax.set_ylabel("AFDP = E_f(T) / T (mW)")
        ax.set_title(title)
        ax.grid(True, lw=0.3, alpha=0.5)
        return save_figure(fig, path)


def plot_study_damping(comparison: Comparison, path) -> list[Path]:
    """The per-mode damping ratio at each crossing (analysis.json modal_damping) of every
    damaged case; writes :func:`study_damping_figure` to ``path``."""
    rows = comparison.damaged()
    numeric = bool(comparison.parameter) and len(rows) > 1
    x = [float(m.case.split("=", 1)[1]) for m in rows] if numeric else None
    fig = study_damping_figure(
        [m.case for m in rows], [m.modal_damping or {} for m in rows],
        [m.modal_damping_left_out or {} for m in rows], comparison.title,
        x=x, parameter=comparison.parameter,
    )
    return save_figure(fig, path)


def study_damping_figure(
    cases: list[str],
    damping: list[dict[str, float]],
    left_out: list[dict[str, str]],
    title: str,
    x: list[float] | None = None,
    parameter: str | None = None,
    shown=PEAK_LABELS,
) -> Figure:
    """Per-mode damping ratio at the sweep crossing of each case of a study.

    Parameters
    ----------
    cases : list of str
        The cases' labels.
    damping : list of dict
        Per case, mode label -> damping ratio zeta = D / (4 pi U) (fraction).
    left_out : list of dict
        Per case, mode label -> why the analysis left that mode out.
    title : str
        The study's title.
    x : list of float, optional
        The study's parameter value of each case (the x axis; logarithmic over a
        decade or more); None: one tick per case.
    parameter : str, optional
        The parameter's name (x label).
    shown : sequence of str
        The modes drawn (those no case has are named in the note, with the reason).

    Returns
    -------
    Figure
        One line per mode, zeta in %; negative ratios drawn as open markers over a
        shaded band and explained in a note (damping.NEGATIVE_NOTE); every mode of
        ``shown`` missing in some case named with its reason.
    """
    labels = [k for k in shown if any(k in d for d in damping)]
    n = len(cases)
    xs = list(x) if x is not None else list(range(n))
    notes: list[str] = []
    z_all = [100 * v for d in damping for k, v in d.items() if k in labels]
    if any(v < 0 for v in z_all):
        notes.append(NEGATIVE_NOTE)
    for k in shown:
        missing = [c for c, d in zip(cases, damping, strict=True) if k not in d]
        if not missing:
            continue
        reasons = list(dict.fromkeys(lo.get(k, "reason not recorded")
                                     for c, d, lo in zip(cases, damping, left_out, strict=True)
                                     if k not in d))
        where = "every case" if len(missing) == n else ", ".join(missing)
        notes.append(f"{k} left out ({where}): {'; '.join(reasons)}")
    with style():
        width = note_width(WIDTH_IN * 0.85)
        h_note = note_height_in(notes, width) if notes else 0.0
        fig = Figure(figsize=(WIDTH_IN * 0.85, 3.6 + h_note), layout="constrained")
        gs = fig.add_gridspec(2 if notes else 1, 1,
                              height_ratios=[3.6, h_note] if notes else [1])
        ax = fig.add_subplot(gs[0, 0])
        for i, k in enumerate(labels):
            c = MODE_COLORS.get(k, "C0")
            z = [100 * d.get(k, np.nan) for d in damping]
            if x is None:
                # separate cases: markers only, each mode a little to the side of the tick
                xk = [v + 0.08 * (i - (len(labels) - 1) / 2) for v in xs]
                ax.plot(xk, z, "o", color=c, label=k)
            else:
                xk = xs
                ax.plot(xk, z, "o-", color=c, label=k)
            mark_negative(ax, xk, z, c)
        for k in shown:
            if k not in labels:
                ax.plot([], [], "o", mfc="none", mec="0.6", ls="none",
                        label=f"{k}: left out (see note)")
        ax.axhline(0.0, color="k", lw=0.6, ls=":")
        if x is not None:
            ax.set_xlabel(parameter_label(parameter) if parameter else "parameter")
            if min(xs) > 0 and max(xs) >= 10 * min(xs):
                ax.set_xscale("log")
        else:
            ax.set_xticks(xs, cases, rotation=20, ha="right")
            ax.set_xlim(-0.5, n - 0.5)
            ax.set_xlabel("case")
        pos = [v for v in z_all if v > 0]
        if pos and len(pos) == len(z_all) and max(pos) >= 100 * min(pos):
            ax.set_yscale("log")
        else:
            shade_negative(ax)
        ax.set_ylabel("damping ratio ζ at the crossing (%)")
        ax.set_title(f"{title}: per-mode damping")
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(fontsize=7)
        if notes:
            add_note(fig, gs[1, 0], notes, width)
        return fig


def plot_loops_by_case(results: dict, labels: list[str], path, title: str) -> list[Path]:
    """Region hysteresis loops F_n vs g_n, n = 1..6, one row per chosen case (Fig. 11):
    reads each case's record and writes :func:`loops_by_case_figure`."""
    rows = [lab for lab in labels if lab in results]
    n_max = next(iter(results.values())).analysis.options.n_harmonics
    loops = {}
    for lab in rows:
        r = results[lab]
        d = _read(r, ["contact/slip", "contact/friction_force", "pairs/area"])
        w = d["pairs/area"] / d["pairs/area"].sum()
        hd = harmonic_dissipation(
            d["contact/slip"][:, :, 0] @ w,
            d["contact/friction_force"][:, :, 0].sum(axis=1),
            r.summary["sample_rate_hz"],
            r.analysis.f1_hz,
            n_max,
        )
        loops[lab] = (hd.slip_n, hd.force_n, hd.areas)
    return save_figure(loops_by_case_figure(loops, title), path)


def loops_by_case_figure(loops: dict[str, tuple], title: str) -> Figure:
    """The region's loops per harmonic, one row per case.

    ``loops``: case label -> (g_n (m), F_n (N), S_n (J)), g_n and F_n (n_max, N) the
    band-passed area-weighted mean slip and total friction force along x, S_n the
    loop areas.  Each row is labelled by its case, each panel titled "region" and n
    with its area; a panel whose band holds no closed loop (figures/analysis.py
    loop_note) says so.
    """
    rows = list(loops)
    n_max = len(next(iter(loops.values()))[0]) if loops else 0
    with style():
        fig = Figure(figsize=(WIDTH_IN, 0.8 + 1.8 * len(rows)), layout="constrained")
        axes = fig.subplots(len(rows), n_max, squeeze=False)
        any_note = False
        for i, lab in enumerate(rows):
            g, F, S = loops[lab]
            for n in range(n_max):
                ax = axes[i, n]
                note = loop_note(g[n], F[n])
                any_note = any_note or note is not None
                ax.plot(1e9 * g[n], 1e3 * F[n], lw=0.3, color=f"C{n}",
                        alpha=0.35 if note else 1.0)
                if note:
                    ax.text(0.5, 0.5, note, transform=ax.transAxes, ha="center",
                            va="center", fontsize=SMALL - 1, gid="loop-note",
                            bbox=dict(fc="white", ec="0.5", lw=0.5, alpha=0.9, pad=1.5))
                ax.set_title(f"region, n = {n + 1}\nS = {energy_text(S[n])}",
                             fontsize=SMALL - 0.5)
                ax.tick_params(labelsize=SMALL - 1.5)
                if i == len(rows) - 1:
                    ax.set_xlabel("gₙ (nm)", fontsize=SMALL)
                if n == 0:
                    ax.set_ylabel(f"{lab}\nFₙ (mN)", fontsize=SMALL)
        fig.suptitle(f"{title}: region loops per harmonic\n(area-weighted mean slip and "
                     "total friction force along x)")
        if any_note:
            fig.supxlabel(LOOP_NOTE_KEY, fontsize=SMALL)
        return fig


def study_figures(
    comparison: Comparison, cases: dict[str, CaseResult], fig_dir: Path
) -> list[Path]:
    """All overlays of one study."""
    fig_dir = Path(fig_dir)
    t, name = comparison.title, comparison.name
    out: list[Path] = []
    out += plot_overlay_time(cases, fig_dir / f"{name}_displacement", t)
    band = next(iter(cases.values())).analysis.frf.band_hz
    out += plot_overlay_frf(cases, fig_dir / f"{name}_frf", t, f_lim=band,
                            reference=comparison.reference, parameter=comparison.parameter)
    out += plot_overlay_fde(cases, fig_dir / f"{name}_fde", t)
    out += plot_study_eta(comparison, fig_dir / f"{name}_eta_nse")
    if any(m.modal_damping for m in comparison.damaged()):
        out += plot_study_damping(comparison, fig_dir / f"{name}_modal_damping")
    damaged: list[MetricRow] = comparison.damaged()
    if comparison.parameter and len(damaged) > 1:
        x = [float(m.case.split("=", 1)[1]) for m in damaged]
        out += plot_afdp_vs(
            x, [m.afdp_w for m in damaged], comparison.parameter, fig_dir / f"{name}_afdp",
            f"{t}: AFDP",
        )
        pick = [damaged[0].case, damaged[len(damaged) // 2].case, damaged[-1].case]
        out += plot_loops_by_case(cases, list(dict.fromkeys(pick)), fig_dir / f"{name}_loops", t)
    return out
