"""Deformed mode shapes in 3D (paper Fig. 6).

The outer surface of the hexahedral mesh is drawn as a
:class:`~mpl_toolkits.mplot3d.art3d.Poly3DCollection`, displaced by the
scaled mode shape and coloured by the displacement magnitude (normalised per
mode); the undeformed beam is outlined in light grey.

Outer faces are the element faces that belong to one element only *and* lie
on the bounding box of the beam.  The second condition drops the free faces
that the duplicated nodes of a debond create inside the beam (the top face of
the sublaminate below and the bottom face of the one above): they are not
part of the outer surface and would only cost drawing time.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import matplotlib as mpl
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

from ..model import Model
from ..model.mesh import LayeredMesh
from ..modes.eigen import ModalResult
from .style import SMALL, WIDTH_IN, save_figure, style

MM = 1e3
#: largest displacement drawn, as a fraction of the beam length
DEFAULT_FRACTION = 0.18
#: cap on the drawn displacement gradient |u_a - u_b| / |X_a - X_b| along element
#: edges, so that twisting and high modes are not drawn absurdly distorted
MAX_GRADIENT = 0.8
CMAP = "viridis"
#: 3D box zoom, fills the panel (the default leaves a wide empty margin)
ZOOM = 1.15

#: the six faces of a C3D8 hexahedron, outward normal by the right-hand rule
HEX_FACES = np.array(
    [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
)
_HEX_EDGES = np.array(
    [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
)


def boundary_faces(mesh: LayeredMesh) -> np.ndarray:
    """(n_faces, 4) node indices of the outer surface quadrilaterals."""
    faces = mesh.elements[:, HEX_FACES].reshape(-1, 4)
    _, inverse, counts = np.unique(
        np.sort(faces, axis=1), axis=0, return_inverse=True, return_counts=True
    )
    free = faces[counts[inverse.ravel()] == 1]
    X = mesh.nodes[free]  # (n, 4, 3)
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)
    tol = 1e-9 * float((hi - lo).max())
    on_box = (np.abs(X - lo) <= tol).all(axis=1) | (np.abs(X - hi) <= tol).all(axis=1)
    return free[on_box.any(axis=1)]


def mode_title(label: str, frequency_hz: float) -> str:
    """Panel title of one mode, e.g. ``"B1  54.1 Hz"``."""
    return f"{label}  {frequency_hz:.1f} Hz"


def auto_scale(mesh: LayeredMesh, u: np.ndarray) -> float:
    """Scale factor of a mode shape ``u`` (n_nodes, 3) for drawing.

    The largest displacement becomes :data:`DEFAULT_FRACTION` of the beam
    length, unless that makes the displacement gradient along an element
    edge exceed :data:`MAX_GRADIENT` (a twist or a short-wavelength mode),
    in which case the gradient sets the scale.
    """
    umax = float(np.linalg.norm(u, axis=1).max())
    if umax == 0.0:
        return 1.0
    L = float(mesh.nodes[:, 0].max() - mesh.nodes[:, 0].min())
    a, b = mesh.elements[:, _HEX_EDGES[:, 0]], mesh.elements[:, _HEX_EDGES[:, 1]]
    du = np.linalg.norm(u[a] - u[b], axis=-1)
    dx = np.linalg.norm(mesh.nodes[a] - mesh.nodes[b], axis=-1)
    grad = float((du / dx).max())
    scale = DEFAULT_FRACTION * L / umax
    if grad > 0:
        scale = min(scale, MAX_GRADIENT / grad)
    return scale


def _box_edges(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    c = np.array(
        [
            [lo[0], lo[1], lo[2]],
            [hi[0], lo[1], lo[2]],
            [hi[0], hi[1], lo[2]],
            [lo[0], hi[1], lo[2]],
            [lo[0], lo[1], hi[2]],
            [hi[0], lo[1], hi[2]],
            [hi[0], hi[1], hi[2]],
            [lo[0], hi[1], hi[2]],
        ]
    )
    return c[_HEX_EDGES]


def plot_mode_shapes(
    model: Model,
    result: ModalResult,
    labels: Sequence[str] = ("B1", "B2", "B3", "T1"),
    path: str | os.PathLike | None = None,
    scale: float | None = None,
) -> Figure:
    """Grid of deformed 3D mode shapes, one panel per label (paper Fig. 6).

    Parameters
    ----------
    model : the model the modes belong to
    result : modal result with ``labels``, ``frequencies_hz`` and ``shapes``
    labels : the modes to draw, in order; labels missing from ``result`` are
        skipped and named in a note at the bottom of the figure
    path : when given, the figure is saved as ``<stem>.png`` and ``<stem>.svg``
    scale : displacement scale factor applied to every (mass-normalised)
        shape; None chooses one per mode (:func:`auto_scale`)

    Returns
    -------
    The matplotlib Figure; 4 panels are laid out 2 x 2, up to 3 in a row.
    """
    with style():
        fig = _draw(model, result, list(labels), scale)
    if path is not None:
        save_figure(fig, path)
    return fig


def _oriented(u: np.ndarray) -> np.ndarray:
    """The shape with its largest displacement component positive (rounded, so that
    symmetric near-ties do not flip with solver noise)."""
    a = np.abs(u)
    big = np.unravel_index(np.argmax(np.round(a / max(a.max(), 1e-300), 6)), u.shape)
    return -u if u[big] < 0 else u


def _panel(ax, X, u, s, faces, outline, x_ticks, norm, cmap, L) -> None:
    """One deformed mode in a 3D axes: undeformed outline, faces coloured by |u|."""
    lo, hi = X.min(axis=0), X.max(axis=0)
    mag = np.linalg.norm(u, axis=1)
    mag = mag / mag.max() if mag.max() > 0 else mag
    P = X + s * MM * u
    ax.add_collection3d(Line3DCollection(outline, colors="0.72", linewidths=0.9, zorder=1))
    ax.add_collection3d(
        Poly3DCollection(
            P[faces], facecolors=cmap(norm(mag[faces].mean(axis=1))),
            edgecolors=(0, 0, 0, 0.25), linewidths=0.15, zorder=2,
        )
    )
    pts = np.vstack([P, X])
    plo, phi = pts.min(axis=0), pts.max(axis=0)
    centre = 0.5 * (plo + phi)
    # equal data aspect; short ranges are padded so the box is not a sliver
    ranges = np.maximum(phi - plo, [0.0, 0.2 * L, 0.2 * L]) * 1.04
    ax.set_xlim(centre[0] - ranges[0] / 2, centre[0] + ranges[0] / 2)
    ax.set_ylim(centre[1] - ranges[1] / 2, centre[1] + ranges[1] / 2)
    ax.set_zlim(centre[2] - ranges[2] / 2, centre[2] + ranges[2] / 2)
    ax.set_box_aspect(tuple(ranges), zoom=ZOOM)
    ax.view_init(elev=24, azim=-62)
    ax.xaxis.set_major_locator(FixedLocator(x_ticks))
    ax.yaxis.set_major_locator(FixedLocator([lo[1], hi[1]]))
    ax.zaxis.set_major_locator(MaxNLocator(3, steps=[1, 2, 5, 10]))
    for axis, name, pad in ((ax.xaxis, "x", 9), (ax.yaxis, "y", 4), (ax.zaxis, "z", 4)):
        axis.set_label_text(f"{name} (mm)", fontsize=SMALL + 0.5)
        axis.labelpad = pad
    ax.tick_params(labelsize=SMALL - 0.5, pad=0)
    # z on the left edge of the box, away from the y axis on the right
    ax.zaxis.set_ticks_position("lower")
    ax.zaxis.set_label_position("lower")


def _draw(model: Model, result: ModalResult, labels: list[str], scale: float | None) -> Figure:
    mesh = model.mesh
    index = {lab: i for i, lab in enumerate(result.labels)}
    present = [lab for lab in labels if lab in index]
    missing = [lab for lab in labels if lab not in index]

    n = len(present)
    ncols = 2 if n == 4 or n > 3 else max(n, 1)
    nrows = max(math.ceil(n / ncols), 1)
    panel_w = (WIDTH_IN - 0.9) / ncols
    panel_h = panel_w * (0.6 if ncols > 1 else 0.5)
    top, bottom = 0.4, 0.75 + (0.2 if missing else 0.0)
    fig_h = nrows * panel_h + top + bottom
    fig = Figure(figsize=(WIDTH_IN, fig_h))

    faces = boundary_faces(mesh)
    X = mesh.nodes * MM
    lo, hi = X.min(axis=0), X.max(axis=0)
    outline = _box_edges(lo, hi)
    x_ticks = MaxNLocator(3, steps=[1, 2, 2.5, 5, 10]).tick_values(lo[0], hi[0])
    x_ticks = x_ticks[(x_ticks >= lo[0] - 1e-9) & (x_ticks <= hi[0] + 1e-9)]
    norm = Normalize(0.0, 1.0)
    cmap = mpl.colormaps[CMAP]

    for p, lab in enumerate(present):
        m = index[lab]
        u = _oriented(result.shapes[:, m].reshape(-1, 3))
        s = auto_scale(mesh, u) if scale is None else float(scale)
        r, c = divmod(p, ncols)
        rect = (
            0.02 + c * panel_w / WIDTH_IN,
            (bottom + (nrows - 1 - r) * panel_h) / fig_h,
            panel_w / WIDTH_IN,
            panel_h / fig_h,
        )
        ax = fig.add_axes(rect, projection="3d", computed_zorder=False)
        _panel(ax, X, u, s, faces, outline, x_ticks, norm, cmap, float(hi[0] - lo[0]))
        ax.set_title(mode_title(lab, float(result.frequencies_hz[m])), fontsize=11, y=0.9, pad=8)
        umax_mm = s * MM * float(np.linalg.norm(u, axis=1).max())
        ax.text2D(0.5, 0.875, f"max drawn displacement {umax_mm:.0f} mm",
                  transform=ax.transAxes, ha="center", va="top", fontsize=SMALL - 0.5,
                  color="0.3")

    cax = fig.add_axes((0.3, (0.42 + (0.2 if missing else 0.0)) / fig_h, 0.4, 0.1 / fig_h))
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax, orientation="horizontal")
    cb.set_label("|u| / max |u| (per mode)", fontsize=SMALL)
    cb.ax.tick_params(labelsize=SMALL)
    how = "deformation scaled per panel" if scale is None else f"deformation × {scale:.3g}"
    fig.suptitle(f"Mode shapes ({result.limit} interface), {how}", y=1 - 0.12 / fig_h, va="top")
    if missing:
        fig.text(0.02, 0.05 / fig_h, "not in the result, skipped: " + ", ".join(missing),
                 fontsize=SMALL, color="0.3", va="bottom")
    if not present:
        fig.text(0.5, 0.5, "none of the requested modes is in the result", ha="center")
    return fig
