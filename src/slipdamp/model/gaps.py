"""Initial normal gaps of the contact pairs, from the gaps of their [[debond]] entries.

A pair's initial gap g_0 >= 0 (m, an opening is positive) is that of the
[[debond]] entry it belongs to, evaluated at the pair's in-plane position
(x, y) (config/schema.py ``DebondSection``):

* no ``gap_mm`` and no ``gap_table``: 0;
* ``gap_mm = g``: g;
* ``gap_mm = [g_x0, g_x1]``: g_x0 + (g_x1 - g_x0) s, s = (x - x0) / (x1 - x0);
* ``gap_mm = [[g_00, g_01], [g_10, g_11]]``: bilinear in s and
  t = (y - y0) / (y1 - y0), g_ij at (x_i, y_j);
* ``gap_table``: linear on the Delaunay triangles of the points
  (scipy ``LinearNDInterpolator``), the nearest point's gap outside their
  convex hull.

s and t are clipped to [0, 1], so the linear forms never extrapolate beyond
their rectangle's corner values.  A pair belongs to the entry of its
interface whose rectangle is nearest to it (distance 0 inside or on the
edge); where rectangles of one interface abut or overlap, the first entry in
the file wins.  Every form is a convex combination of non-negative values
(checked by config/schema.py), so every gap is >= 0.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator

from ..config.schema import DebondSection
from .debond import InterfacePairs

M_PER_MM = 1e-3


def _rectangle_distance(x: np.ndarray, y: np.ndarray, d: DebondSection) -> np.ndarray:
    """Distance (mm) of points (x, y) (mm) from the rectangle of ``d``; 0 inside."""
    dx = np.maximum(0.0, np.maximum(d.x_mm[0] - x, x - d.x_mm[1]))
    dy = np.maximum(0.0, np.maximum(d.y_mm[0] - y, y - d.y_mm[1]))
    return np.hypot(dx, dy)


def entry_gap(d: DebondSection, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The gap (m) of [[debond]] entry ``d`` at points (x, y) given in mm."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if d.gap_table is not None:
        pts = np.asarray(d.gap_table, dtype=float)
        xy, g = pts[:, :2], pts[:, 2]
        inside = LinearNDInterpolator(xy, g)(x, y)
        nearest = NearestNDInterpolator(xy, g)(x, y)
        return np.where(np.isnan(inside), nearest, inside) * M_PER_MM
    if d.gap_mm is None:
        return np.zeros(x.shape)
    if not isinstance(d.gap_mm, list):
        return np.full(x.shape, float(d.gap_mm) * M_PER_MM)
    s = np.clip((x - d.x_mm[0]) / (d.x_mm[1] - d.x_mm[0]), 0.0, 1.0)
    if not isinstance(d.gap_mm[0], list):
        g0, g1 = d.gap_mm
        return (g0 + (g1 - g0) * s) * M_PER_MM
    t = np.clip((y - d.y_mm[0]) / (d.y_mm[1] - d.y_mm[0]), 0.0, 1.0)
    (g00, g01), (g10, g11) = d.gap_mm
    g = (1 - s) * (1 - t) * g00 + (1 - s) * t * g01 + s * (1 - t) * g10 + s * t * g11
    return g * M_PER_MM


def pair_gaps(
    nodes: np.ndarray, pairs: InterfacePairs, entries: Sequence[DebondSection]
) -> np.ndarray:
    """(n_pairs,) initial gap g_0 of every pair (m); ``nodes`` (n, 3) in m (module docstring)."""
    gap = np.zeros(pairs.n_pairs)
    if not pairs.n_pairs or all(d.gap_mm is None and d.gap_table is None for d in entries):
        return gap
    x, y = nodes[pairs.lower, 0] / M_PER_MM, nodes[pairs.lower, 1] / M_PER_MM
    for iface in np.unique(pairs.interface):
        own = [d for d in entries if d.interface == iface]
        sel = np.flatnonzero(pairs.interface == iface)
        dist = np.stack([_rectangle_distance(x[sel], y[sel], d) for d in own])
        owner = np.argmin(dist, axis=0)  # the first entry on ties
        for k, d in enumerate(own):
            mine = sel[owner == k]
            gap[mine] = entry_gap(d, x[mine], y[mine])
    return gap
