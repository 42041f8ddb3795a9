"""The backbone of a nonlinear mode: frequency and damping ratio against amplitude.

Two panels over a logarithmic amplitude axis (the modal amplitude a of
nonlinear/epmc.py, kg^0.5 m): the frequency (Hz) with the linear limits of the
mode drawn as horizontal lines (stuck: the interface stuck at its static
state; open: the debonded surfaces free; bonded: slipdamp's tied interface),
and the damping ratio (%).  Levels where the solver did not converge are
drawn hollow.  Plain arrays in, PNG out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .style import SMALL, WIDTH_IN, save_figure, style

#: line styles of the linear limits: label -> (colour, dash)
LIMITS = {"stuck": ("C3", "--"), "bonded": ("0.45", ":"), "open": ("C0", "-.")}


def _markers(ax, a, v, ok, color):
    ax.plot(a, v, color=color, lw=1.2)
    ax.plot(a[ok], v[ok], "o", ms=3.5, color=color)
    if np.any(~ok):
        ax.plot(a[~ok], v[~ok], "o", ms=4.5, mfc="white", mec=color, label="not converged")


def plot_backbone(
    amplitude,
    frequency_hz,
    damping_ratio,
    converged,
    limits_hz: dict[str, float | None],
    path,
    title: str = "",
) -> list[Path]:
    """Write the two-panel backbone figure to ``path`` (PNG); returns the paths.

    ``limits_hz`` maps "stuck", "open" and "bonded" to the linear frequencies
    (Hz) drawn as horizontal lines; None or missing ones are left out.
    """
    a = np.asarray(amplitude, dtype=float)
    f = np.asarray(frequency_hz, dtype=float)
    z = 100.0 * np.asarray(damping_ratio, dtype=float)
    ok = np.asarray(converged, dtype=bool)
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.6), layout="constrained")
        ax_f, ax_z = fig.subplots(1, 2, sharex=True)
        _markers(ax_f, a, f, ok, "k")
        for name, (color, dash) in LIMITS.items():
            v = limits_hz.get(name)
            if v is not None:
                ax_f.axhline(v, color=color, ls=dash, lw=1.0, label=f"{name} {v:.2f} Hz")
        ax_f.set_ylabel("frequency (Hz)")
        ax_f.legend(fontsize=SMALL, loc="best")
        _markers(ax_z, a, z, ok, "C2")
        ax_z.set_ylabel("damping ratio ζ (%)")
        ax_z.set_ylim(bottom=min(0.0, float(np.nanmin(z)) if z.size else 0.0))
        for ax in (ax_f, ax_z):
            ax.set_xscale("log")
            ax.set_xlabel("modal amplitude a (kg$^{1/2}$ m)")
            ax.grid(True, which="major", lw=0.4, alpha=0.5)
        if title:
            fig.suptitle(title)
        return save_figure(fig, path, formats=("png",))
