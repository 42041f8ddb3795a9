"""Figures of the damping that means what it says: per-mode damping of a sweep beside
the paper's eta_n, and a free decay's frequency and damping ratio against amplitude.

Plain arrays in (SI, ratios as fractions); percent and mm on the axes.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator

from .labels import separate_labels
from .style import MODE_COLORS, SMALL, WIDTH_IN, save_figure, style

#: what a negative per-mode damping ratio means (drawn in the figures that show one)
NEGATIVE_NOTE = (
    "ζ < 0 (open markers, shaded band): in its crossing cycle the mode gained more energy "
    "than the load gave it, D = W_load - ΔU < 0. The contact passed energy into it from "
    "other modes (above all between close modes, such as B3 and T1) faster than it lost "
    "energy: "
    "the estimate measures that transfer, not a negative dissipation, and the mode's own "
    "loss is smaller than the transfer."
)
#: tick labels of a log axis as plain numbers (200, 300, 500, 1000)
PLAIN = FuncFormatter(lambda v, _: f"{v:g}")
#: width of a note's lines (characters) in a full-width figure (WIDTH_IN)
NOTE_WIDTH = 110


def note_width(fig_width_in: float) -> int:
    """Characters per note line that fit ``fig_width_in`` inches (NOTE_WIDTH at WIDTH_IN)."""
    return int(NOTE_WIDTH * fig_width_in / WIDTH_IN)


def left_out_lines(left_out: dict[str, str], shown: Sequence[str]) -> list[str]:
    """One line per mode of ``shown`` that ``left_out`` (label -> reason) holds, then one
    line naming the other left-out labels; empty when nothing was left out."""
    lines = [f"{lab} left out: {left_out[lab]}" for lab in shown if lab in left_out]
    others = [lab for lab in left_out if lab not in shown]
    if others:
        lines.append(f"also left out: {', '.join(others)} (reasons in analysis.json "
                     "modal_damping_left_out)")
    return lines


def add_note(fig: Figure, cell, lines: Sequence[str], width: int = NOTE_WIDTH) -> Axes:
    """Write ``lines`` (wrapped at ``width`` characters) into an axes without frame in
    the gridspec cell ``cell``; returns that axes (gid "note")."""
    ax = fig.add_subplot(cell)
    ax.set_axis_off()
    text = "\n".join(textwrap.fill(line, width, subsequent_indent="  ") for line in lines)
    ax.text(0.0, 1.0, text, va="top", ha="left", fontsize=SMALL, transform=ax.transAxes,
            gid="note")
    ax.set_gid("note")
    return ax


def note_height_in(lines: Sequence[str], width: int = NOTE_WIDTH) -> float:
    """The height (inches) the wrapped ``lines`` take at the note's font size."""
    n = sum(len(textwrap.wrap(line, width)) or 1 for line in lines)
    return 0.05 + n * SMALL * 1.35 / 72.0


def mark_negative(ax: Axes, x, z_pct, color) -> int:
    """Redraw the points of ``z_pct`` below zero as open markers (gid "negative") and shade
    the negative half of the axes (gid "negative-band"); returns how many there are."""
    x, z = np.asarray(x, float), np.asarray(z_pct, float)
    neg = np.isfinite(z) & (z < 0)
    if neg.any():
        ax.plot(x[neg], z[neg], "o", ms=7, mfc="white", mec=color, mew=1.4, zorder=5,
                gid="negative")
    return int(neg.sum())


def shade_negative(ax: Axes) -> None:
    """Shade y < 0 of ``ax`` (gid "negative-band") and keep the limits as they were."""
    lo, hi = ax.get_ylim()
    if lo < 0:
        ax.axhspan(lo, 0.0, color="C3", alpha=0.08, lw=0, gid="negative-band")
        ax.set_ylim(lo, hi)


def plot_modal_damping(labels: Sequence[str], frequency_hz, damping_ratio, amplitude_mm,
                       eta_n, path, left_out: dict[str, str] | None = None,
                       shown: Sequence[str] = ("B1", "B2", "B3", "T1")) -> list[Path]:
    """Per-mode damping ratio at each sweep crossing beside the paper's eta_n; writes
    :func:`modal_damping_figure` to ``path``."""
    fig = modal_damping_figure(labels, frequency_hz, damping_ratio, amplitude_mm, eta_n,
                               left_out, shown)
    return save_figure(fig, path)


def modal_damping_figure(labels: Sequence[str], frequency_hz, damping_ratio, amplitude_mm,
                         eta_n, left_out: dict[str, str] | None = None,
                         shown: Sequence[str] = ("B1", "B2", "B3", "T1")) -> Figure:
    """Per-mode damping ratio at each sweep crossing (left) beside the paper's eta_n (right).

    Parameters
    ----------
    labels, frequency_hz, damping_ratio, amplitude_mm : sequences
        Per crossed mode: label, frequency at the crossing (Hz), damping ratio
        zeta = D / (4 pi U) (fraction), the mode's amplitude at the output dof (mm).
    eta_n : sequence
        The paper's eta_n, n = 1.. (-).
    left_out : dict, optional
        Label -> why the analysis left that mode out; the modes of ``shown`` among them
        are named with their reason under the panels, the others in one line.
    shown : sequence of str
        The modes the figure is about.

    Returns
    -------
    Figure
        Negative ratios are drawn as open markers over a shaded band and explained in
        a note (:data:`NEGATIVE_NOTE`).
    """
    f = np.asarray(frequency_hz, float)
    z = 100 * np.asarray(damping_ratio, float)
    notes = left_out_lines(dict(left_out or {}), shown)
    if np.any(z < 0):
        notes = [NEGATIVE_NOTE, *notes]
    with style():
        h_note = note_height_in(notes) if notes else 0.0
        fig = Figure(figsize=(WIDTH_IN, 3.6 + h_note), layout="constrained")
        gs = fig.add_gridspec(2 if notes else 1, 2, width_ratios=[3, 2],
                              height_ratios=[3.6, h_note] if notes else [1])
        ax, ax2 = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])
        rows = zip(labels, f, z, amplitude_mm, strict=True)
        texts = []
        for lab, fi, zi, ai in rows:
            c = MODE_COLORS.get(lab, "C0")
            ax.plot(fi, zi, "o", color=c)
            mark_negative(ax, [fi], [zi], c)
            texts.append(ax.annotate(f"{lab} {ai:.3g} mm", (fi, zi), textcoords="offset points",
                                     xytext=(6, 2), fontsize=7, gid="mode-label"))
        if f.size:
            ax.set_xscale("log")
            ax.xaxis.set_major_formatter(PLAIN)
            ax.xaxis.set_minor_locator(LogLocator(subs=(2.0, 3.0, 5.0)))
            ax.xaxis.set_minor_formatter(PLAIN)
        ax.margins(x=0.12, y=0.12)
        ax.axhline(0.0, color="k", lw=0.5, ls=":")
        shade_negative(ax)
        ax.set_xlabel("frequency at the crossing (Hz)")
        ax.set_ylabel("damping ratio ζ = D / (4π U) (%)")
        ax.set_title("Per-mode damping (modal energy balance)")
        eta = np.asarray(eta_n, float)
        ax2.bar(np.arange(1, eta.size + 1), eta, color="C7")
        ax2.set_xticks(np.arange(1, eta.size + 1))
        ax2.set_xlabel("harmonic band n")
        ax2.set_ylabel("ηₙ (paper Eq. 24) (-)")
        ax2.set_title("The paper's ηₙ")
        if notes:
            add_note(fig, gs[1, :], notes)
        # labels right of the middle go to the left of their markers (inside the axes);
        # neighbours (B3 and T1) then step apart instead of printing over each other
        for a in texts:
            fx = ax.transAxes.inverted().transform(ax.transData.transform(a.xy))[0]
            if fx > 0.55:
                a.set_horizontalalignment("right")
                a.xyann = (-6, a.xyann[1])
        separate_labels(texts)
        return fig


def plot_ring_down(mode: str, amplitude_mm, frequency_hz, damping_ratio, path,
                   backbones: Sequence[dict] = ()) -> list[Path]:
    """A free decay's frequency and damping ratio against amplitude; each of ``backbones``
    (keys amplitude_mm, frequency_hz, damping_ratio, label) overlays a nonlinear mode."""
    with style():
        fig = Figure(figsize=(WIDTH_IN, 3.4), layout="constrained")
        ax, ax2 = fig.subplots(1, 2)
        a = np.asarray(amplitude_mm, float)
        ax.plot(a, frequency_hz, ".-", color="C3", ms=3, label="ring-down (Hilbert)")
        ax2.plot(a, 100 * np.asarray(damping_ratio, float), ".-", color="C3", ms=3,
                 label="ring-down (Hilbert)")
        for bb, ls in zip(backbones, ("k--", "b:", "g-."), strict=False):
            lab = bb.get("label", "backbone")
            ax.plot(bb["amplitude_mm"], bb["frequency_hz"], ls, lw=1, label=lab)
            ax2.plot(bb["amplitude_mm"], 100 * np.asarray(bb["damping_ratio"]), ls, lw=1,
                     label=lab)
        for axis in (ax, ax2):
            axis.set_xscale("log")
            axis.set_xlabel("amplitude at the load point (mm)")
            axis.legend(fontsize=7)
        ax.set_ylabel("frequency (Hz)")
        ax2.set_ylabel("damping ratio ζ (%)")
        fig.suptitle(f"Free decay of {mode}")
        return save_figure(fig, path)
