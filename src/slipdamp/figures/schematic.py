"""Schematic of the model: plan view of each debonded interface and a side view.

The drawing follows the paper's model schematics (Figs 5, 8a, 13, 18, 23):

* one plan view (x-y) per debonded interface, with the FE grid, the requested
  debond rectangle (dashed outline) and the *realised* debonded faces
  (hatched): the interface faces whose centroid lies in the rectangle, the
  rule of :mod:`slipdamp.model.debond`;
* a side view (x-z) with the layers (thickness exaggerated by a stated
  factor), the debond on its interface, the clamp at x = 0, the load point
  with its direction and the dimensions in mm.

Everything is drawn from the model's mesh (what is actually computed), the
config only supplies the title.  Patches carry a ``gid`` so that tests and
post-processing can find them: ``"realised-debond-face"`` (one per realised
face and rectangle), ``"requested-debond"``, ``"debond-side"``, ``"clamp"``,
``"layer"``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from ..config.schema import Config
from ..model import DebondReport, Model, build_model
from ..model.debond import rectangle_faces
from ..model.mesh import LayeredMesh
from .style import SMALL, WIDTH_IN, save_figure, style

MM = 1e3

LAYER_COLOURS = ("#c6dbef", "#fdd9b5", "#c7e9c0", "#dadaeb", "#fcc5c0")
DEBOND_COLOUR = "#b2182b"
DEBOND_FILL = "#f7d4d0"
GRID_COLOUR = "#bdbdbd"

# layout, inches
_LEFT, _RIGHT = 0.8, 0.25
_ROW = 0.3  # one row of dimension text
_TITLE, _XLABEL = 0.32, 0.5
_ARROW = 0.38  # length of the load arrow


def realised_faces(mesh: LayeredMesh, report: DebondReport) -> np.ndarray:
    """(nx, ny) bool mask of the interface faces debonded by one rectangle: the rule of
    :func:`slipdamp.model.debond.rectangle_faces`, which the model is built with."""
    return rectangle_faces(mesh, report.x_m, report.y_m)


def _nice_factor(v: float) -> int:
    """Nearest of 1, 2, 5, 10, 20, ... to v (at least 1)."""
    if v <= 1.5:
        return 1
    cands = [m * 10**e for e in range(0, 6) for m in (1, 2, 5)]
    return int(min(cands, key=lambda c: abs(np.log(c / v))))


def _nice_ceil(v: float) -> int:
    """Smallest of 1, 2, 5, 10, 20, ... that is >= v."""
    cands = [m * 10**e for e in range(0, 6) for m in (1, 2, 5)]
    return next((c for c in cands if c >= v * (1 - 1e-9)), cands[-1])


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _dim(ax, p0, p1, text, *, vertical: bool, text_offset_pt=(0, 3), ext=None, rotate=False):
    """Dimension line with arrows between p0 and p1 (data coords) and its text.

    ``ext`` = (from, to) draws extension lines from the feature to the line.
    """
    ax.annotate(
        "",
        xy=p1,
        xytext=p0,
        arrowprops=dict(
            arrowstyle="<|-|>", lw=0.7, color="0.15", mutation_scale=7, shrinkA=0, shrinkB=0
        ),
        annotation_clip=False,
    )
    if ext is not None:
        for p, e in zip((p0, p1), ext, strict=True):
            if e is None:
                continue
            if vertical:
                ax.plot([e, p[0]], [p[1], p[1]], color="0.45", lw=0.5)
            else:
                ax.plot([p[0], p[0]], [e, p[1]], color="0.45", lw=0.5)
    mid = (0.5 * (p0[0] + p1[0]), 0.5 * (p0[1] + p1[1]))
    ha, va = ("left", "center") if vertical else ("center", "bottom")
    if rotate:
        ha, va = "center", "bottom"
    ax.annotate(
        text,
        xy=mid,
        xytext=text_offset_pt,
        textcoords="offset points",
        ha=ha,
        va=va,
        fontsize=SMALL,
        rotation=90 if rotate else 0,
        annotation_clip=False,
    )


def _clamp(ax, lo, hi, width):
    ax.add_patch(
        Rectangle(
            (-width, lo),
            width,
            hi - lo,
            facecolor="white",
            edgecolor="0.2",
            hatch="////",
            lw=0.8,
            gid="clamp",
            zorder=3,
        )
    )
    ax.plot([0, 0], [lo, hi], color="black", lw=1.6, zorder=4)


def _load_arrow(ax, p, d, box, scale_in, out_symbol, label_side="right"):
    """Arrow of the in-plane part ``d`` of the load at ``p`` (data coords).

    The arrow points along the load and is drawn outside the beam ``box`` =
    (xlo, xhi, ylo, yhi): tail at the point when moving along d leaves the
    beam, head at the point otherwise.  ``out_symbol`` marks an out-of-plane
    component: "dot" (towards the viewer), "cross" (away) or None.
    ``scale_in`` = (data per inch in x, data per inch in y).
    """
    xlo, xhi, ylo, yhi = box
    n = float(np.hypot(*d))
    if out_symbol is not None:
        ax.plot(*p, marker="o", ms=9, mfc="white", mec="black", mew=1.1, zorder=6)
        if out_symbol == "dot":
            ax.plot(*p, marker=".", ms=5, color="black", zorder=7)
        else:
            ax.plot(*p, marker="x", ms=5, color="black", mew=1.1, zorder=7)
    else:
        ax.plot(*p, marker="o", ms=4, color="black", zorder=6)
    if n < 1e-3:
        off = (6, 6) if label_side == "right" else (-6, 6)
        ax.annotate(
            "F(t)",
            xy=p,
            xytext=off,
            textcoords="offset points",
            fontsize=10,
            ha="left" if label_side == "right" else "right",
            va="bottom",
            annotation_clip=False,
        )
        return
    u = np.asarray(d) / n
    length = _ARROW * max(n, 0.35)
    delta = np.array([u[0] * length * scale_in[0], u[1] * length * scale_in[1]])
    eps = 1e-6 * np.array([xhi - xlo, yhi - ylo])
    probe = np.asarray(p) + eps * u
    leaves = not (xlo < probe[0] < xhi and ylo < probe[1] < yhi)
    tail, head = (np.asarray(p), np.asarray(p) + delta) if leaves else (p - delta, np.asarray(p))
    ax.annotate(
        "",
        xy=tuple(head),
        xytext=tuple(tail),
        arrowprops=dict(
            arrowstyle="-|>", lw=1.6, color="black", mutation_scale=14, shrinkA=0, shrinkB=0
        ),
        annotation_clip=False,
        zorder=6,
    )
    tip = head if leaves else tail
    ax.annotate(
        "F(t)",
        xy=tuple(tip),
        xytext=(5 * (1 if u[0] >= -0.3 else -1), 2),
        textcoords="offset points",
        fontsize=10,
        ha="left" if u[0] >= -0.3 else "right",
        va="bottom" if u[1] >= 0 else "top",
        annotation_clip=False,
    )


def plot_model(
    cfg: Config,
    model: Model | None = None,
    path: str | os.PathLike | None = None,
    *,
    name: str | None = None,
) -> Figure:
    """Draw the model as the paper's schematics: plan view(s) and side view.

    Parameters
    ----------
    cfg : the validated configuration (title and layer list)
    model : the built model; built from ``cfg`` when None
    path : when given, the figure is saved as ``<stem>.png`` and ``<stem>.svg``
    name : case name for the title (e.g. ``"transverse-20"``)

    Returns
    -------
    The matplotlib Figure.
    """
    if model is None:
        model = build_model(cfg)
    with style():
        fig = _draw(cfg, model, name)
    if path is not None:
        save_figure(fig, path)
    return fig


@dataclass(frozen=True)
class _Geometry:
    """What the views draw, in mm, and the scales of the layout (inches per mm)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    L: float
    W: float
    H: float
    z_layers: np.ndarray
    reports: list
    masks: list
    load_p: np.ndarray
    d: np.ndarray
    s: float  #: inch per mm along x
    xlo: float
    xhi: float
    e_plan: int  #: width exaggeration of the plan views
    e_side: int  #: thickness exaggeration of the side view

    @property
    def n_layers(self) -> int:
        return len(self.z_layers) - 1

    @property
    def per_in(self) -> float:
        """mm per inch along y in a plan view."""
        return 1.0 / (self.s * self.e_plan)

    @property
    def per_in_s(self) -> float:
        """mm per inch along z in the side view."""
        return 1.0 / (self.s * self.e_side)

    @property
    def wall(self) -> float:
        return 0.035 * self.L

    @property
    def below(self) -> float:
        """Room below the side view for a downward load arrow and its label (inches)."""
        return 0.0 if self.d[2] >= 0 else _ARROW + 0.3


def _geometry(model: Model) -> _Geometry:
    mesh = model.mesh
    x, y, z = mesh.x * MM, mesh.y * MM, mesh.z * MM
    L, W, H = float(x[-1]), float(y[-1]), float(z[-1])
    z_layers = np.concatenate([[0.0], z[mesh.interface_k], [H]])
    reports = list(model.debonds)
    ax_w = WIDTH_IN - _LEFT - _RIGHT
    xlo, xhi = -0.065 * L, 1.115 * L
    s = ax_w / (xhi - xlo)
    # plan: true scale unless the width or a debond edge would be too narrow to read
    y_feats = np.unique(np.round([0.0, W] + [v * MM for r in reports for v in r.y_m], 9))
    min_gap = float(np.diff(y_feats).min())
    thinnest = float(np.diff(z_layers).min())
    return _Geometry(
        x=x, y=y, z=z, L=L, W=W, H=H, z_layers=z_layers, reports=reports,
        masks=[realised_faces(mesh, r) for r in reports],
        load_p=model.mesh.nodes[model.load_node] * MM,
        d=np.asarray(model.load_direction, dtype=float),
        s=s, xlo=xlo, xhi=xhi,
        e_plan=max(_nice_factor(0.1 * L / W), _nice_ceil(0.15 / (s * min_gap))),
        e_side=max(_nice_factor(0.15 * L / H), _nice_ceil(0.17 / (s * thinnest))),
    )


def _layout(g: _Geometry):
    """The figure and its axes: one plan view per debonded interface, the side view.

    Fixed figure width, every axes height from its data range.  Returns (fig,
    [(axes, interface, y range)] of the plan views, (axes, z range) of the side view).
    """
    ax_w = WIDTH_IN - _LEFT - _RIGHT
    interfaces = sorted({r.interface for r in g.reports})
    plan_specs = []
    for iface in interfaces if interfaces else [None]:
        n_rects = sum(r.interface == iface for r in g.reports)
        ylo_p = -(max(n_rects, 0) * _ROW + 0.08) * g.per_in
        yhi_p = g.W + 0.25 * g.per_in
        plan_specs.append((iface, ylo_p, yhi_p, (yhi_p - ylo_p) / g.per_in))
    up = g.d[2] >= 0
    ylo_s = -(_ROW + 0.12 + g.below) * g.per_in_s
    yhi_s = g.H + ((_ARROW + 0.3) if up else 0.15) * g.per_in_s
    side_h = (yhi_s - ylo_s) / g.per_in_s
    top = _top(g)
    heights = [top] + [_TITLE + h + _XLABEL for *_, h in plan_specs] + [_TITLE + side_h + _XLABEL]
    fig_h = sum(heights) + _foot(g)
    fig = Figure(figsize=(WIDTH_IN, fig_h))
    cursor = fig_h - top
    plans = []
    for iface, ylo_p, yhi_p, h in plan_specs:
        cursor -= _TITLE + h
        ax = fig.add_axes((_LEFT / WIDTH_IN, cursor / fig_h, ax_w / WIDTH_IN, h / fig_h))
        plans.append((ax, iface, (ylo_p, yhi_p)))
        cursor -= _XLABEL
    cursor -= _TITLE + side_h
    ax_s = fig.add_axes((_LEFT / WIDTH_IN, cursor / fig_h, ax_w / WIDTH_IN, side_h / fig_h))
    return fig, plans, (ax_s, (ylo_s, yhi_s))


def _top(g: _Geometry) -> float:
    """Height of the title and legend band (inches)."""
    return 0.62 + (0.3 if g.reports else 0.0)


def _foot(g: _Geometry) -> float:
    """Height of the notes under the views (inches)."""
    n_foot = 2 * len(g.reports) + 1 if g.reports else 2
    return 0.2 * n_foot + 0.15


def _draw(cfg: Config, model: Model, name: str | None) -> Figure:
    g = _geometry(model)
    fig, plans, (ax_s, (ylo_s, yhi_s)) = _layout(g)
    for ax, iface, (ylo_p, yhi_p) in plans:
        _plan_view(ax, g, iface, ylo_p, yhi_p)
    _side_view(ax_s, g, ylo_s, yhi_s)
    _title_and_notes(fig, g, model, name)
    return fig


def _plan_view(ax, g: _Geometry, iface: int | None, ylo_p: float, yhi_p: float) -> None:
    """Plan view (x-y) of one interface: grid, realised faces, requested rectangles,
    dimensions, the load point."""
    x, y, L, W, per_in, wall = g.x, g.y, g.L, g.W, g.per_in, g.wall
    reports, masks, d, load_p, s = g.reports, g.masks, g.d, g.load_p, g.s
    z_layers, e_plan, xlo, xhi = g.z_layers, g.e_plan, g.xlo, g.xhi
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo_p, yhi_p)
    ax.add_patch(Rectangle((0, 0), L, W, facecolor="#f4f4f4", edgecolor="none", zorder=0))
    segs = [[(xi, 0), (xi, W)] for xi in x[1:-1]] + [[(0, yj), (L, yj)] for yj in y[1:-1]]
    ax.add_collection(LineCollection(segs, colors=GRID_COLOUR, linewidths=0.35, zorder=1))
    ax.add_patch(Rectangle((0, 0), L, W, fill=False, edgecolor="black", lw=1.0, zorder=5))
    _clamp(ax, -0.07 * per_in, W + 0.07 * per_in, wall)

    yticks = {0.0, W}
    row = 0
    for r, mask in zip(reports, masks, strict=True):
        if r.interface != iface:
            continue
        for i, j in zip(*np.nonzero(mask), strict=True):
            ax.add_patch(
                Rectangle(
                    (x[i], y[j]),
                    x[i + 1] - x[i],
                    y[j + 1] - y[j],
                    facecolor=DEBOND_FILL,
                    edgecolor=DEBOND_COLOUR,
                    hatch="////",
                    lw=0.0,
                    zorder=2,
                    gid="realised-debond-face",
                )
            )
        (x0, x1), (y0, y1) = (v * MM for v in r.x_m), (v * MM for v in r.y_m)
        ax.add_patch(
            Rectangle(
                (x0, y0),
                x1 - x0,
                y1 - y0,
                fill=False,
                edgecolor=DEBOND_COLOUR,
                lw=1.5,
                ls=(0, (4, 2)),
                zorder=6,
                gid="requested-debond",
            )
        )
        # debond start / length along x, below the beam
        yd = -(row + 0.55) * _ROW * per_in - 0.02 * per_in
        if x0 > 1e-9 * L:
            _dim(ax, (0, yd), (x0, yd), _fmt(x0), vertical=False, ext=(None, 0.0))
        _dim(
            ax,
            (x0, yd),
            (x1, yd),
            _fmt(x1 - x0),
            vertical=False,
            ext=(0.0 if x0 > 1e-9 * L else None, 0.0),
        )
        if x1 < L * (1 - 1e-9):
            _dim(ax, (x1, yd), (L, yd), _fmt(L - x1), vertical=False, ext=(None, 0.0))
        row += 1
        if y0 > 1e-9 * W or y1 < W * (1 - 1e-9):
            yticks |= {y0, y1}
    # width on the right
    xw = L + 0.03 * L
    _dim(
        ax, (xw, 0), (xw, W), f"W = {_fmt(W)}", vertical=True, ext=(L, L), text_offset_pt=(3, 0)
    )
    # load point seen from +z: z is out of the page
    sym = None if abs(d[2]) < 1e-3 else ("dot" if d[2] > 0 else "cross")
    _load_arrow(
        ax,
        (load_p[0], load_p[1]),
        (d[0], d[1]),
        (0, L, 0, W),
        (1.0 / s, per_in),
        sym,
        label_side="left",
    )
    ax.set_yticks(sorted(yticks))
    ax.set_yticklabels([_fmt(v) for v in sorted(yticks)])
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    if iface is None:
        title = "Plan view (x–y): no debonded interface"
    else:
        zi = z_layers[iface]
        title = (
            f"Plan view (x–y) of interface {iface} (z = {_fmt(zi)} mm, "
            f"between layers {iface} and {iface + 1})"
        )
    if e_plan > 1:
        title += f", width exaggerated ×{e_plan}"
    ax.set_title(title, loc="left")


def _side_view(ax, g: _Geometry, ylo_s: float, yhi_s: float) -> None:
    """Side view (x-z): layers, debonds on their interfaces, clamp, thicknesses, load."""
    x, L, H, wall, per_in_s = g.x, g.L, g.H, g.wall, g.per_in_s
    reports, masks, d, load_p, s = g.reports, g.masks, g.d, g.load_p, g.s
    z_layers, n_layers, e_side, xlo, xhi, below = (g.z_layers, g.n_layers, g.e_side, g.xlo,
                                                    g.xhi, g.below)
    ax.set_xlim(xlo, xhi)
    ax.set_ylim(ylo_s, yhi_s)
    for k in range(n_layers):
        z0, z1 = z_layers[k], z_layers[k + 1]
        colour = LAYER_COLOURS[k % len(LAYER_COLOURS)]
        ax.add_patch(
            Rectangle(
                (0, z0),
                L,
                z1 - z0,
                facecolor=colour,
                edgecolor="black",
                lw=0.9,
                zorder=1,
                gid="layer",
            )
        )
        if (z1 - z0) / per_in_s > 0.14:
            ax.text(
                0.015 * L,
                0.5 * (z0 + z1),
                f"layer {k + 1}",
                ha="left",
                va="center",
                fontsize=SMALL,
                zorder=5,
                bbox=dict(boxstyle="square,pad=0.15", facecolor=colour, edgecolor="none"),
            )
    band = 0.05 * per_in_s  # half height of the hatched band, 0.05 in
    for r, mask in zip(reports, masks, strict=True):
        if not mask.any():
            continue
        cols = np.nonzero(mask.any(axis=1))[0]
        zi = z_layers[r.interface]
        # contiguous runs of debonded columns (a rectangle gives one run)
        runs = np.split(cols, np.nonzero(np.diff(cols) > 1)[0] + 1)
        for run in runs:
            a, b = x[run[0]], x[run[-1] + 1]
            ax.add_patch(
                Rectangle(
                    (a, zi - band),
                    b - a,
                    2 * band,
                    facecolor="white",
                    edgecolor=DEBOND_COLOUR,
                    hatch="////",
                    lw=0.0,
                    zorder=3,
                    gid="debond-side",
                )
            )
            ax.plot([a, b], [zi, zi], color=DEBOND_COLOUR, lw=2.2, zorder=4, solid_capstyle="butt")
    _clamp(ax, -0.1 * per_in_s, H + 0.1 * per_in_s, wall)
    # thickness dimensions on the right, length below
    xt = L + 0.03 * L
    for k in range(n_layers):
        z0, z1 = z_layers[k], z_layers[k + 1]
        _dim(
            ax,
            (xt, z0),
            (xt, z1),
            f"$t_{k + 1}$ = {_fmt(z1 - z0)}",
            vertical=True,
            ext=(L, L),
            text_offset_pt=(3, 0),
        )
    yl = -(0.55 * _ROW + 0.06 + below) * per_in_s
    _dim(ax, (0, yl), (L, yl), f"L = {_fmt(L)}", vertical=False, ext=(0.0, 0.0))
    # viewed from -y: x right, z up, +y into the page
    sym = None if abs(d[1]) < 1e-3 else ("cross" if d[1] > 0 else "dot")
    _load_arrow(ax, (load_p[0], load_p[2]), (d[0], d[2]), (0, L, 0, H), (1.0 / s, per_in_s), sym)
    ax.set_yticks(z_layers)
    ax.set_yticklabels([_fmt(v) for v in z_layers])
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("z (mm)")
    title = "Side view (x–z)"
    if e_side > 1:
        title += f", thickness exaggerated ×{e_side}"
    ax.set_title(title, loc="left")


def _title_and_notes(fig: Figure, g: _Geometry, model: Model, name: str | None) -> None:
    """Title (beam, layers, mesh, load), legend and the debond notes under the views."""
    mesh = model.mesh
    L, W, z_layers, n_layers, d, load_p = g.L, g.W, g.z_layers, g.n_layers, g.d, g.load_p
    reports, masks = g.reports, g.masks
    fig_h = fig.get_figheight()
    nx, ny, nz = mesh.shape
    layers = " + ".join(_fmt(t) for t in np.diff(z_layers))
    head = f"{name}: " if name else ""
    dstr = ", ".join(_fmt(float(v)) for v in np.round(d, 3))
    fig.suptitle(
        f"{head}{n_layers}-layer cantilever {_fmt(L)} × {_fmt(W)} mm, layers {layers} mm\n"
        f"mesh {nx} × {ny} × {nz} hexahedra, clamped at x = 0, "
        f"F(t) at ({', '.join(_fmt(v) for v in load_p)}) mm along ({dstr})",
        x=_LEFT / WIDTH_IN,
        y=1 - 0.08 / fig_h,
        ha="left",
        va="top",
        fontsize=10.5,
        linespacing=1.4,
    )
    if reports:
        handles = [
            Patch(
                facecolor=DEBOND_FILL,
                edgecolor=DEBOND_COLOUR,
                hatch="////",
                lw=0,
                label="realised debonded faces (plan)",
            ),
            Line2D(
                [],
                [],
                color=DEBOND_COLOUR,
                lw=1.5,
                ls=(0, (4, 2)),
                label="requested rectangle (plan)",
            ),
            Line2D([], [], color=DEBOND_COLOUR, lw=2.2, label="debond (side)"),
        ]
        fig.legend(
            handles=handles,
            loc="upper left",
            ncol=3,
            frameon=False,
            bbox_to_anchor=(_LEFT / WIDTH_IN - 0.01, 1 - 0.66 / fig_h),
            borderaxespad=0.0,
            handlelength=2.2,
            columnspacing=1.5,
        )
    lines = []
    for n, (r, mask) in enumerate(zip(reports, masks, strict=True), start=1):
        req, real = r.requested_area * MM**2, r.realised_area * MM**2
        pct = 100.0 * real / req if req > 0 else float("nan")
        (x0, x1), (y0, y1) = (v * MM for v in r.x_m), (v * MM for v in r.y_m)
        lines.append(
            f"Debond {n} on interface {r.interface}: x {_fmt(x0)}–{_fmt(x1)} mm, "
            f"y {_fmt(y0)}–{_fmt(y1)} mm\n"
            f"    area requested {req:.1f} mm², realised {real:.1f} mm² "
            f"({pct:.1f} %, {int(mask.sum())} interface faces)"
        )
    if not reports:
        lines.append("No debonded region (pristine beam).")
    lines.append("Dimensions in mm.")
    fig.text(
        _LEFT / WIDTH_IN,
        0.1 / fig_h,
        "\n".join(lines),
        ha="left",
        va="bottom",
        fontsize=SMALL + 0.5,
        linespacing=1.5,
    )
