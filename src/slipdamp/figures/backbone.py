"""The backbone of a nonlinear mode: frequency and damping ratio against amplitude.

Two panels over a logarithmic amplitude axis (the tip, i.e. load-point,
displacement amplitude in mm, with the modal amplitude a of nonlinear/epmc.py,
kg^0.5 m, on a secondary axis on top; a alone when no tip amplitude is given):
the frequency (Hz) with the linear limits of the
mode drawn as horizontal lines (stuck: the interface stuck at its static
state; open: the debonded surfaces free; bonded: slipdamp's tied interface),
and the damping ratio (%).  Levels where the solver did not converge are
drawn hollow.  Plain arrays in, PNG out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .style import MODE_COLORS, SMALL, WIDTH_IN, save_figure, style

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
    tip_amplitude_mm=None,
) -> list[Path]:
    """Write :func:`backbone_figure` to ``path`` (PNG); returns the paths."""
    fig = backbone_figure(amplitude, frequency_hz, damping_ratio, converged, limits_hz,
                          title, tip_amplitude_mm)
    return save_figure(fig, path, formats=("png",))


def amplitude_maps(tip_mm, amplitude):
    """(forward, inverse): tip amplitude (mm) -> modal amplitude a (kg^0.5 m) and back.

    Interpolated linearly in log-log between the backbone's levels where the tip
    amplitude rises strictly with a (it does while the mode keeps its shape); else,
    and beyond the end levels, the proportional map a = tip / r, r the median of
    tip / a.  Both maps are monotone, as a secondary axis needs.
    """
    t = np.asarray(tip_mm, float)
    a = np.asarray(amplitude, float)
    ok = np.isfinite(t) & np.isfinite(a) & (t > 0) & (a > 0)
    t, a = t[ok], a[ok]
    r = float(np.median(t / a)) if t.size else 1.0
    o = np.argsort(a)
    lt, la = np.log(t[o]), np.log(a[o])
    if t.size >= 2 and np.all(np.diff(lt) > 0):
        lr_lo, lr_hi = lt[0] - la[0], lt[-1] - la[-1]

        def forward(x):
            lx = np.log(np.clip(np.asarray(x, float), 1e-300, None))
            y = np.interp(lx, lt, la)
            y = np.where(lx < lt[0], lx - lr_lo, y)
            return np.exp(np.where(lx > lt[-1], lx - lr_hi, y))

        def inverse(y):
            ly = np.log(np.clip(np.asarray(y, float), 1e-300, None))
            x = np.interp(ly, la, lt)
            x = np.where(ly < la[0], ly + lr_lo, x)
            return np.exp(np.where(ly > la[-1], ly + lr_hi, x))

        return forward, inverse
    return (lambda x: np.asarray(x, float) / r), (lambda y: np.asarray(y, float) * r)


def backbone_figure(
    amplitude,
    frequency_hz,
    damping_ratio,
    converged,
    limits_hz: dict[str, float | None],
    title: str = "",
    tip_amplitude_mm=None,
) -> Figure:
    """The two-panel backbone: frequency (Hz) and damping ratio (%) against amplitude.

    Parameters
    ----------
    amplitude : (n,)
        Modal amplitude a of each level (kg^0.5 m).
    frequency_hz, damping_ratio : (n,)
        The backbone's frequency (Hz) and damping ratio (fraction).
    converged : (n,) bool
        Levels where the solver converged (others drawn hollow).
    limits_hz : dict
        "stuck", "open", "bonded" -> linear frequency (Hz) drawn as a horizontal line;
        None or missing ones are left out.
    title : str
        The figure's title.
    tip_amplitude_mm : (n,), optional
        The load point's (tip's) displacement amplitude of each level (mm).  Given, it is
        the x axis and the modal amplitude a is a secondary axis on top
        (:func:`amplitude_maps`); else a is the x axis.
    """
    a = np.asarray(amplitude, dtype=float)
    f = np.asarray(frequency_hz, dtype=float)
    z = 100.0 * np.asarray(damping_ratio, dtype=float)
    ok = np.asarray(converged, dtype=bool)
    tip = None if tip_amplitude_mm is None else np.asarray(tip_amplitude_mm, dtype=float)
    x = a if tip is None else tip
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.8), layout="constrained")
        ax_f, ax_z = fig.subplots(1, 2, sharex=True)
        _markers(ax_f, x, f, ok, "k")
        for name, (color, dash) in LIMITS.items():
            v = limits_hz.get(name)
            if v is not None:
                ax_f.axhline(v, color=color, ls=dash, lw=1.0, label=f"{name} {v:.2f} Hz")
        ax_f.set_ylabel("frequency (Hz)")
        ax_f.legend(fontsize=SMALL, loc="best")
        _markers(ax_z, x, z, ok, "C2")
        ax_z.set_ylabel("damping ratio ζ (%)")
        ax_z.set_ylim(bottom=min(0.0, float(np.nanmin(z)) if z.size else 0.0))
        maps = amplitude_maps(tip, a) if tip is not None else None
        for ax in (ax_f, ax_z):
            ax.set_xscale("log")
            ax.grid(True, which="major", lw=0.4, alpha=0.5)
            if maps is None:
                ax.set_xlabel("modal amplitude a (kg$^{1/2}$ m)")
            else:
                ax.set_xlabel("tip (load-point) displacement amplitude (mm)")
                top = ax.secondary_xaxis("top", functions=maps)
                top.set_xlabel("modal amplitude a (kg$^{1/2}$ m)", fontsize=SMALL)
                top.tick_params(labelsize=SMALL - 0.5)
        if title:
            fig.suptitle(title)
        return fig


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
        colors = {m: MODE_COLORS.get(m, f"C{i + 5}") for i, m in enumerate(dict.fromkeys(modes))}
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
