"""The forced response by harmonic balance: load-point amplitude against frequency.

One curve per force amplitude F (one colour each) of the first-harmonic
amplitude of the load-point displacement (mm, logarithmic axis) along the
branch, in the branch's order: stable parts solid, unstable parts dashed, the
points next to a fold marked.  A swept-sine run's FRF |H(f)| scaled by each F
may be overlaid as thin grey lines ("sweep FRF x F"), the linear-scaling
reference of the transient solver.  Plain arrays in, PNG out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .style import SMALL, WIDTH_IN, save_figure, style

#: the overlaid sweep FRF
SWEEP_STYLE = {"color": "0.55", "lw": 0.7}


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


def plot_forced_response(
    force_n,
    frequency_hz,
    amplitude_mm,
    stable,
    folds,
    path,
    sweep: tuple[np.ndarray, np.ndarray] | None = None,
    band_hz: tuple[float, float] | None = None,
    title: str = "",
) -> list[Path]:
    """Write the forced-response figure to ``path`` (PNG); returns the paths.

    Parameters
    ----------
    force_n : sequence of float
        The force amplitudes (N), one curve each.
    frequency_hz, amplitude_mm, stable : sequences of arrays
        Per force, the branch's frequencies (Hz), amplitudes (mm) and stability.
    folds : sequence of int arrays
        Per force, the indices of the points next to a fold.
    sweep : (frequency_hz, |H| in m/N), optional
        A sweep FRF, drawn as |H| x F (mm) for each force over the band.
    band_hz : (float, float), optional
        The frequency axis' limits (the branches' last points may lie a step
        beyond); default the branches' range.
    """
    forces = [float(F) for F in force_n]
    with style():
        fig = Figure(figsize=(WIDTH_IN, 4.5), layout="constrained")
        ax = fig.subplots()
        f_all = np.concatenate([np.asarray(f, dtype=float) for f in frequency_hz] or [[]])
        for k, F in enumerate(forces):
            color = f"C{k % 10}"
            f = np.asarray(frequency_hz[k], dtype=float)
            a = np.asarray(amplitude_mm[k], dtype=float)
            for i, (a0, a1, ok) in enumerate(stability_segments(stable[k])):
                ax.plot(f[a0:a1], a[a0:a1], color=color, lw=1.4, ls="-" if ok else "--",
                        label=f"F = {F:g} N" if i == 0 else None)
            idx = np.asarray(folds[k], dtype=int)
            if idx.size:
                ax.plot(f[idx], a[idx], "o", ms=5, mfc="white", mec=color, mew=1.2)
        if band_hz is not None:
            lo, hi = min(band_hz), max(band_hz)
        else:
            lo, hi = (f_all.min(), f_all.max()) if f_all.size else (None, None)
        if sweep is not None and lo is not None:
            fs, hs = (np.asarray(v, dtype=float) for v in sweep)
            band = (fs >= lo) & (fs <= hi)
            for k, F in enumerate(forces):
                ax.plot(fs[band], 1e3 * hs[band] * F, **SWEEP_STYLE, zorder=1,
                        label="sweep FRF x F" if k == 0 else None)
        handles, labels = ax.get_legend_handles_labels()
        if any(not np.all(s) for s in stable):
            handles += [Line2D([], [], color="k", lw=1.4, ls="-"),
                        Line2D([], [], color="k", lw=1.4, ls="--")]
            labels += ["stable", "unstable (Hill)"]
        if any(np.size(i) for i in folds):
            handles.append(Line2D([], [], ls="", marker="o", ms=5, mfc="white", mec="k"))
            labels.append("fold")
        ax.set_yscale("log")
        if lo is not None and hi > lo:
            ax.set_xlim(lo, hi)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("tip amplitude, 1st harmonic (mm)")
        ax.grid(True, which="major", lw=0.4, alpha=0.5)
        ax.legend(handles, labels, fontsize=SMALL, loc="best")
        if title:
            ax.set_title(title)
        return save_figure(fig, path, formats=("png",))
