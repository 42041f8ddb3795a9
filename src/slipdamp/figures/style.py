"""Shared figure style and atomic saving.

Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot,
no global backend switch, nothing left in pyplot's figure registry).  The
font sizes in :data:`RC` are chosen for figures printed at about their
nominal width (:data:`WIDTH_IN`, a full text width): 10 pt text, 9 pt ticks
and annotations, nothing below 8 pt.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

import matplotlib as mpl
from matplotlib.figure import Figure

from ..io import atomic_path

#: nominal figure width in inches (a full text width in print)
WIDTH_IN = 8.0
#: one colour per labelled mode, in every figure
MODE_COLORS = {"B1": "C3", "B2": "C1", "B3": "C2", "T1": "C4"}
#: resolution of the PNG output
DPI = 200
#: font size of annotations (dimensions, notes)
SMALL = 8.5

RC: dict[str, object] = {
    "font.family": "DejaVu Sans",
    "font.size": 10,
    "axes.titlesize": 10,
    "axes.labelsize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 9,
    "figure.titlesize": 11,
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.2,
    "hatch.linewidth": 0.6,
    "mathtext.default": "regular",
    "savefig.dpi": DPI,
    "savefig.facecolor": "white",
    # reproducible SVG output: fixed ids, no timestamp
    "svg.hashsalt": "slipdamp",
}

#: energy units of the figures: (name, J per unit), largest first
ENERGY_UNITS = (("mJ", 1e-3), ("µJ", 1e-6), ("nJ", 1e-9))


def energy_unit(top_j: float) -> tuple[str, float]:
    """The largest unit of ENERGY_UNITS in which ``top_j`` (J) is at least 1 (nJ below)."""
    for name, scale in ENERGY_UNITS:
        if abs(top_j) >= scale:
            return name, scale
    return ENERGY_UNITS[-1]


_KNOWN_SUFFIXES = {".png", ".svg", ".pdf"}


@contextlib.contextmanager
def style() -> Iterator[None]:
    """Context in which figures are created (and saved) with the shared style."""
    with mpl.rc_context(RC):
        yield


def _base(path: str | os.PathLike) -> Path:
    p = Path(path)
    return p.with_suffix("") if p.suffix.lower() in _KNOWN_SUFFIXES else p


def save_figure(
    fig: Figure, path: str | os.PathLike, formats: tuple[str, ...] = ("png", "svg")
) -> list[Path]:
    """Save ``fig`` as ``<stem>.png`` and ``<stem>.svg`` next to ``path``, atomically.

    ``path`` may carry a ``.png``/``.svg``/``.pdf`` suffix or none; the stem is
    the same either way.  Each file is written atomically
    (:func:`slipdamp.io.atomic_path`), so a reader never sees a half-written
    figure.  The figure's layout engine runs once,
    for the first format (the others reuse its axes positions, which halves
    the time of a constrained-layout figure), so ``fig`` keeps no layout
    engine afterwards.  Returns the written paths.
    """
    base = _base(path)
    base.parent.mkdir(parents=True, exist_ok=True)
    written = []
    with style():
        for fmt in formats:
            target = base.with_name(f"{base.name}.{fmt}")
            with atomic_path(target) as tmp:
                metadata = {"Date": None} if fmt in ("svg", "pdf") else None
                fig.savefig(tmp, format=fmt, dpi=DPI, metadata=metadata)
            written.append(target)
            # the layout engine placed the axes while drawing the first format;
            # the others reuse those positions instead of solving it again
            fig.set_layout_engine("none")
    return written
