"""The forced response by harmonic balance: load-point receptance against frequency.

One curve per force amplitude F (one colour each) of the receptance |X_1| / F
(mm/N, logarithmic axis), X_1 the first harmonic of the load-point
displacement along the load direction, in the branch's order: stable parts
solid, unstable parts dashed, the points next to a fold marked with open
circles, each located peak with a triangle (open when unstable) and its
frequency and receptance in the curve's legend entry.  The
receptance of a linear system does not depend on F, so the curves coincide
where the interface sticks and part where friction acts.  The linear
references of the same reduced system with the interface stuck and open
(thin black lines, dashed and dotted) bound them: a friction curve leaves
the stuck one as the pairs start to slip.  A swept-sine run's FRF |H(f)|
(mm/N) may be overlaid as a thin grey line ("sweep FRF"), the transient
solver's response at its own amplitude.  Plain arrays in, PNG out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter

from .style import SMALL, WIDTH_IN, save_figure, style

#: the overlaid sweep FRF
SWEEP_STYLE = {"color": "0.55", "lw": 0.7}
#: the linear references, by their order in ``references`` (repeated past the third)
REFERENCE_STYLES = ({"color": "k", "lw": 0.8, "ls": (0, (5, 3))},
                    {"color": "k", "lw": 0.8, "ls": (0, (1, 2))},
                    {"color": "0.4", "lw": 0.8, "ls": "-."})


def stability_segments(stable) -> list[tuple[int, int, bool]]:
    """Runs of equal stability as (start, stop, stable), stop exclusive; each run
    but the last takes the first point of the next, so the drawn line is unbroken."""
    s = np.asarray(stable, dtype=bool)
    if not s.size:
        return []
    edges = np.flatnonzero(np.diff(s.astype(int))) + 1
    starts = np.r_[0, edges]
    stops = np.r_[edges, s.size]
    return [(int(a), int(min(b + 1, s.size)), bool(s[a])) for a, b in zip(starts, stops,
                                                                            strict=True)]


def _few_decades(ax) -> bool:
    """Whether the log axis spans at most two decades (minor ticks 2, 3, 5 labelled)."""
    lo, hi = ax.get_ylim()
    return lo > 0 and hi / lo <= 100.0


def plot_forced_response(
    force_n,
    frequency_hz,
    receptance_mm_per_n,
    stable,
    folds,
    path,
    peaks=None,
    references: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    sweep: tuple[np.ndarray, np.ndarray] | None = None,
    band_hz: tuple[float, float] | None = None,
    title: str = "",
) -> list[Path]:
    """Write the forced-response figure to ``path`` (PNG); returns the paths.

    Parameters
    ----------
    force_n : sequence of float
        The force amplitudes (N), one curve each.
    frequency_hz, receptance_mm_per_n, stable : sequences of arrays
        Per force, the branch's frequencies (Hz), receptances |X_1| / F (mm/N) and
        stability.
    folds : sequence of int arrays
        Per force, the indices of the points next to a fold.
    peaks : sequence of lists of (frequency_hz, receptance_mm_per_n, stable), optional
        Per force, the located peaks, annotated with their frequency.
    references : {label: (frequency_hz, receptance_mm_per_n)}, optional
        Linear references (such as the stuck and open interface), drawn thin
        and black in the order given.
    sweep : (frequency_hz, |H| in mm/N), optional
        A sweep FRF over the band.
    band_hz : (float, float), optional
        The frequency axis' limits (the branches' last points may lie a step
        beyond); default the branches' range.
    """
    forces = [float(F) for F in force_n]
    peaks = peaks if peaks is not None else [[] for _ in forces]
    with style():
        fig = Figure(figsize=(WIDTH_IN, 4.8), layout="constrained")
        ax = fig.subplots()
        f_all = np.concatenate([np.asarray(f, dtype=float) for f in frequency_hz] or [[]])
        if band_hz is not None:
            lo, hi = min(band_hz), max(band_hz)
        else:
            lo, hi = (f_all.min(), f_all.max()) if f_all.size else (None, None)
        for k, F in enumerate(forces):
            color = f"C{k % 10}"
            f = np.asarray(frequency_hz[k], dtype=float)
            r = np.asarray(receptance_mm_per_n[k], dtype=float)
            label = f"F = {F:g} N" + "".join(
                f"; peak {fp:.3f} Hz, {rp:.4g} mm/N" + ("" if ok else " (unstable)")
                for fp, rp, ok in peaks[k])
            for i, (a0, a1, ok) in enumerate(stability_segments(stable[k])):
                ax.plot(f[a0:a1], r[a0:a1], color=color, lw=1.4, ls="-" if ok else "--",
                        label=label if i == 0 else None, zorder=3)
            idx = np.asarray(folds[k], dtype=int)
            if idx.size:
                ax.plot(f[idx], r[idx], "o", ms=5, mfc="white", mec=color, mew=1.2, zorder=4)
            for fp, rp, ok in peaks[k]:
                ax.plot([fp], [rp], "^", ms=6, color=color, mfc=color if ok else "white",
                        zorder=5)
        for i, (label, (fr, rr)) in enumerate((references or {}).items()):
            st = REFERENCE_STYLES[i % len(REFERENCE_STYLES)]
            fr, rr = np.asarray(fr, dtype=float), np.asarray(rr, dtype=float)
            m = (fr >= lo) & (fr <= hi) if lo is not None else slice(None)
            ax.plot(fr[m], rr[m], **st, zorder=4, label=label)
        if sweep is not None and lo is not None:
            fs, hs = (np.asarray(v, dtype=float) for v in sweep)
            band = (fs >= lo) & (fs <= hi)
            ax.plot(fs[band], hs[band], **SWEEP_STYLE, zorder=1, label="sweep FRF")
        handles, labels = ax.get_legend_handles_labels()
        if any(not np.all(s) for s in stable):
            handles += [Line2D([], [], color="k", lw=1.4, ls="-"),
                        Line2D([], [], color="k", lw=1.4, ls="--")]
            labels += ["stable", "unstable (Hill)"]
        if any(np.size(i) for i in folds):
            handles.append(Line2D([], [], ls="", marker="o", ms=5, mfc="white", mec="k"))
            labels.append("fold")
        if any(len(p) for p in peaks):
            handles.append(Line2D([], [], ls="", marker="^", ms=6, color="k"))
            labels.append("peak (located)")
        ax.set_yscale("log")
        plain = FuncFormatter(lambda v, _: f"{v:g}")
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(FuncFormatter(
            lambda v, _: f"{v:g}" if _few_decades(ax) and f"{v:.0e}"[0] in "235" else ""))
        if lo is not None and hi > lo:
            ax.set_xlim(lo, hi)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("receptance |X$_1$| / F at the load point (mm/N)")
        ax.grid(True, which="major", lw=0.4, alpha=0.5)
        ax.legend(handles, labels, fontsize=SMALL, loc="best")
        if title:
            ax.set_title(title)
        return save_figure(fig, path, formats=("png",))
