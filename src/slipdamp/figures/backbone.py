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


#: marker of each debond case in the damage-indicator view (others get "o")
CASE_MARKERS = {"transverse-20": "o", "longitudinal-20": "s", "symmetric-20": "^",
                "asymmetric-20": "v", "size-5": "<", "size-10": ">", "size-20": "D"}


def plot_damage_indicator(cases, modes, shift_pct, zeta_max, path, title: str = "") -> list[Path]:
    """The damage-indicator view: per mode and debond case, the largest damping
    ratio of the backbone (%, log axis) against the frequency shift between the
    stuck and open limits (% of stuck).  Points without an open limit are left
    out.  Writes ``path`` (PNG); returns the paths."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.8), layout="constrained")
        ax = fig.subplots()
        colors = {m: f"C{i}" for i, m in enumerate(dict.fromkeys(modes))}
        seen_case, seen_mode = set(), set()
        for c, m, x, z in zip(cases, modes, shift_pct, zeta_max, strict=True):
            if x is None or not z > 0:
                continue
            ax.plot(x, 100.0 * z, CASE_MARKERS.get(c, "o"), color=colors[m], ms=6, mfc="none")
            seen_case.add(c)
            seen_mode.add(m)
        for m in colors:
            if m in seen_mode:
                ax.plot([], [], "o", color=colors[m], label=m)
        for c in CASE_MARKERS:
            if c in seen_case:
                ax.plot([], [], CASE_MARKERS[c], color="0.3", mfc="none", label=c)
        ax.set_yscale("log")
        ax.set_xlabel("frequency shift open - stuck (% of stuck)")
        ax.set_ylabel("largest damping ratio ζ (%)")
        ax.grid(True, which="major", lw=0.4, alpha=0.5)
        ax.legend(fontsize=SMALL, ncol=2, loc="best")
        if title:
            ax.set_title(title, fontsize=SMALL + 1)
        return save_figure(fig, path, formats=("png",))
