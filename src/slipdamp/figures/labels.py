"""Labels that never overlap: text at given x positions, staggered into rows.

Close peaks (B3 and T1 lie within a few per cent of each other) would print
their labels on top of each other.  :func:`stagger_rows` is the rule: labels
sorted by their left edge go, one by one, into the lowest row whose last
label ends at least ``gap`` before this one starts (greedy interval
colouring; for intervals of equal width it uses the fewest rows possible).
:func:`place_top_labels` applies it to text drawn along the top edge of an
axes: it measures each label's box after the figure's layout has run, assigns
the rows, moves every label down by its row's height and lifts the axes'
upper limit so no curve runs through the label rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.text import Annotation

from .style import SMALL

#: horizontal clearance between two labels in one row (points)
GAP_PT = 3.0
#: vertical clearance between two rows (points)
ROW_PAD_PT = 1.5


def stagger_rows(intervals: Sequence[tuple[float, float]], gap: float = 0.0) -> list[int]:
    """Row of each interval such that intervals sharing a row are disjoint.

    Parameters
    ----------
    intervals : sequence of (lo, hi)
        Horizontal extents of the labels (any unit, lo <= hi).
    gap : float
        Clearance required between two intervals in one row (same unit), >= 0.

    Returns
    -------
    list of int
        Row index (0 = top row) of each interval, in the order given.  Within a
        row, for any two intervals a before b: a.hi + gap <= b.lo.
    """
    if gap < 0:
        raise ValueError(f"gap: must be >= 0, got {gap}")
    order = sorted(range(len(intervals)), key=lambda i: intervals[i][0])
    row_end: list[float] = []
    rows = [0] * len(intervals)
    for i in order:
        lo, hi = intervals[i]
        if hi < lo:
            raise ValueError(f"intervals: interval {i} has hi < lo ({lo}, {hi})")
        r = next((k for k, end in enumerate(row_end) if end + gap <= lo), len(row_end))
        if r == len(row_end):
            row_end.append(hi)
        else:
            row_end[r] = hi
        rows[i] = r
    return rows


def place_top_labels(
    ax: Axes,
    xs: Sequence[float],
    texts: Sequence[str],
    colors: Sequence[str] | None = None,
    fontsize: float = SMALL,
) -> list[Annotation]:
    """Draw ``texts`` at data x ``xs`` along the top of ``ax``, staggered so none overlap.

    The figure's layout is run first (``Figure.draw_without_rendering``) so the
    measured boxes are final; the labels take no part in the layout
    (``in_layout=False``), so saving the figure does not move the axes again.
    The y limit's top is raised (linear or log axis) so the data stay below the
    label rows.  Returns the annotations (row 0 at the top).
    """
    fig = ax.figure
    colors = list(colors) if colors is not None else ["k"] * len(texts)
    y_lo, y_hi = ax.get_ylim()
    labels = []
    for x, s, c in zip(xs, texts, colors, strict=True):
        a = ax.annotate(s, (x, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -2),
                        textcoords="offset points", ha="left", va="top", fontsize=fontsize,
                        color=c, annotation_clip=False)
        a.set_in_layout(False)
        labels.append(a)
    if not labels:
        return labels
    # twice: raising the top can change the tick labels' widths and so the layout
    for _ in range(2):
        fig.draw_without_rendering()
        right = ax.get_window_extent().x1
        for a in labels:
            a.set_horizontalalignment("left")
            a.xyann = (2, -2)
            # a label that would run past the axes' right edge ends at its x instead
            if a.get_window_extent().x1 > right:
                a.set_horizontalalignment("right")
                a.xyann = (-2, -2)
        boxes = [a.get_window_extent() for a in labels]
        px_per_pt = fig.dpi / 72.0
        rows = stagger_rows([(b.x0, b.x1) for b in boxes], gap=GAP_PT * px_per_pt)
        step_pt = max(b.height for b in boxes) / px_per_pt + ROW_PAD_PT
        for a, r in zip(labels, rows, strict=True):
            a.xyann = (a.xyann[0], -2 - r * step_pt)
        # head room: the label rows take this fraction of the axes' height
        ax_h_pt = ax.get_window_extent().height / px_per_pt
        frac = min(0.6, ((max(rows) + 1) * step_pt + 4.0) / ax_h_pt)
        ax.set_ylim(y_lo, _raised_top(ax, y_lo, y_hi, frac))
    return labels


def _raised_top(ax: Axes, lo: float, hi: float, frac: float) -> float:
    """The top limit that puts ``hi`` at 1 - frac of the axes' height."""
    if ax.get_yscale() == "log" and lo > 0 and hi > 0:
        a, b = np.log10(lo), np.log10(hi)
        return float(10 ** (a + (b - a) / (1 - frac)))
    return lo + (hi - lo) / (1 - frac)


def separate_labels(annotations: Sequence[Annotation], max_moves: int = 12) -> None:
    """Move annotations (text in offset points) down until no two boxes overlap.

    Labels next to data points (the per-mode damping's "B3 0.0108 mm") cannot go into
    rows along the top; taken in order of their left edge, each one that overlaps a label
    already placed steps down by its own height (plus ROW_PAD_PT), at most ``max_moves``
    times.  The layout is run first so the boxes are final; the labels take no part in it.
    """
    if not annotations:
        return
    fig = annotations[0].figure
    for a in annotations:
        a.set_in_layout(False)
    fig.draw_without_rendering()
    px_per_pt = fig.dpi / 72.0
    order = sorted(annotations, key=lambda a: a.get_window_extent().x0)
    placed: list = []
    for a in order:
        for _ in range(max_moves):
            b = a.get_window_extent()
            hit = [p for p in placed if b.x0 < p.x1 and p.x0 < b.x1 and b.y0 < p.y1 and p.y0 < b.y1]
            if not hit:
                break
            dx, dy = a.xyann
            # below the lowest box it hits
            drop = (b.y1 - min(p.y0 for p in hit)) / px_per_pt + ROW_PAD_PT
            a.xyann = (dx, dy - drop)
        placed.append(a.get_window_extent())


def boxes_overlap(annotations: Sequence[Annotation]) -> list[tuple[int, int]]:
    """Pairs (i, j) of ``annotations`` whose drawn boxes overlap (empty when none do)."""
    if not annotations:
        return []
    fig = annotations[0].figure
    fig.draw_without_rendering()
    b = [a.get_window_extent() for a in annotations]
    return [(i, j) for i in range(len(b)) for j in range(i + 1, len(b))
            if b[i].x0 < b[j].x1 and b[j].x0 < b[i].x1
            and b[i].y0 < b[j].y1 and b[j].y0 < b[i].y1]
