"""Debonded regions: duplicated interface nodes and node-to-node contact pairs.

Rule (docs/model.md):

1. An interface face (the in-plane cell between grid lines i, i+1 and j, j+1
   on interface plane k) is *debonded* when its centroid lies inside (or on
   the edge of) one of the debond rectangles given for that interface.
2. An interface node is *duplicated* when every interface face adjacent to it
   is debonded, and it is not on the clamped face x = 0 (both copies would be
   held by the clamp).  Nodes on the edge of a debonded region stay shared:
   they are the bonded crack front.
3. The original node stays with the elements below the interface, the copy
   goes to the elements above.  Each (lower, upper) pair is a node-to-node
   contact pair with the interface normal +z and the tributary area
   A = sum over adjacent faces of face area / 4.

For a conforming, matching interface in small displacements this is the
closest-point projection of paper Eqs 1-4: the projection of an upper node
is its lower twin, and the normal gap is g_N = (u_upper - u_lower) . n.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .mesh import LayeredMesh

_TOL = 1e-9


@dataclass(frozen=True)
class InterfacePairs:
    """Node-to-node contact pairs (SI units).

    Attributes
    ----------
    lower, upper : (n_pairs,) int, node below / above the interface
    area : (n_pairs,) float, tributary area in m^2
    normal : (n_pairs, 3) float, unit normal pointing from lower to upper body
    interface : (n_pairs,) int, 1-based interface index
    gap : (n_pairs,) float, initial normal gap g_0 >= 0 in m, opening positive
        (model/gaps.py); default zeros
    """

    lower: np.ndarray
    upper: np.ndarray
    area: np.ndarray
    normal: np.ndarray
    interface: np.ndarray
    gap: np.ndarray | None = None

    def __post_init__(self):
        if self.gap is None:
            object.__setattr__(self, "gap", np.zeros(self.lower.size))

    @property
    def n_pairs(self) -> int:
        return int(self.lower.size)

    @staticmethod
    def empty() -> InterfacePairs:
        z = np.zeros(0, dtype=int)
        return InterfacePairs(z, z, np.zeros(0), np.zeros((0, 3)), z)


@dataclass(frozen=True)
class DebondReport:
    """Requested versus realised debond of one [[debond]] entry (areas in m^2)."""

    interface: int
    x_m: tuple[float, float]
    y_m: tuple[float, float]
    requested_area: float
    realised_area: float
    n_faces: int
    n_pairs: int
    pair_area: float = field(default=0.0)


def _inside(v, lo, hi, scale):
    return (v >= lo - _TOL * scale) & (v <= hi + _TOL * scale)


def rectangle_faces(mesh: LayeredMesh, x: tuple[float, float], y: tuple[float, float]):
    """(nx, ny) bool: the interface faces whose centroid lies in the rectangle x by y (m).

    Rule 1 of the module docstring: a face lies in the rectangle when its
    centroid does, or lies on its edge (within 1e-9 of the beam's size).
    """
    x_, y_ = mesh.x, mesh.y
    xc = 0.5 * (x_[:-1] + x_[1:])
    yc = 0.5 * (y_[:-1] + y_[1:])
    return np.outer(_inside(xc, x[0], x[1], x_[-1]), _inside(yc, y[0], y[1], y_[-1]))


def _duplicated(mask: np.ndarray, face_area: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grid nodes (nx + 1, ny + 1) all of whose adjacent faces are debonded (rule 2, the
    clamped face x = 0 excepted), and every node's tributary area (quarter faces, m^2)."""
    nx, ny = mask.shape
    padded = np.ones((nx + 2, ny + 2), dtype=bool)
    padded[1:-1, 1:-1] = mask
    has_face = np.zeros((nx + 2, ny + 2), dtype=bool)
    has_face[1:-1, 1:-1] = True
    padded_area = np.zeros((nx + 2, ny + 2))
    padded_area[1:-1, 1:-1] = face_area
    all_debonded = np.ones((nx + 1, ny + 1), dtype=bool)
    any_face = np.zeros((nx + 1, ny + 1), dtype=bool)
    trib = np.zeros((nx + 1, ny + 1))
    for di in (0, 1):
        for dj in (0, 1):
            sl = (slice(di, di + nx + 1), slice(dj, dj + ny + 1))
            all_debonded &= padded[sl]
            any_face |= has_face[sl]
            trib += 0.25 * padded_area[sl]
    dup = all_debonded & any_face
    dup[0, :] = False  # clamped face: both copies would be fixed
    return dup, trib


def _report(mesh, rect, dup, face_area) -> DebondReport:
    """Requested versus realised area of one rectangle (a pair shared by abutting
    rectangles is counted once in each, with only the quarter-faces that lie in that
    rectangle, so areas add up)."""
    iface, (x0, x1), (y0, y1) = rect
    nx, ny, _ = mesh.shape
    faces = rectangle_faces(mesh, (x0, x1), (y0, y1))
    corners = dup[:-1, :-1].astype(int) + dup[1:, :-1] + dup[:-1, 1:] + dup[1:, 1:]
    touch = np.zeros((nx + 1, ny + 1), dtype=bool)
    for di in (0, 1):
        for dj in (0, 1):
            touch[di : di + nx, dj : dj + ny] |= faces
    return DebondReport(
        interface=iface,
        x_m=(x0, x1),
        y_m=(y0, y1),
        requested_area=(x1 - x0) * (y1 - y0),
        realised_area=float(face_area[faces].sum()),
        n_faces=int(faces.sum()),
        n_pairs=int((touch & dup).sum()),
        pair_area=float((face_area * corners / 4.0)[faces].sum()),
    )


def debond(
    mesh: LayeredMesh, rectangles: list[tuple[int, tuple[float, float], tuple[float, float]]]
) -> tuple[LayeredMesh, InterfacePairs, list[DebondReport]]:
    """Apply debond rectangles ``(interface, (x0, x1), (y0, y1))`` (metres) to a mesh.

    Returns the mesh with duplicated nodes, the contact pairs and one report
    per rectangle.
    """
    nx, ny, _ = mesh.shape
    face_area = np.outer(np.diff(mesh.x), np.diff(mesh.y))  # (nx, ny)
    nodes = [mesh.nodes]
    elements = mesh.elements.copy()
    n_next = mesh.n_nodes
    pairs = {"lower": [], "upper": [], "area": [], "interface": []}
    dup_masks = {}
    for iface in sorted({r[0] for r in rectangles}):
        mask = np.zeros((nx, ny), dtype=bool)
        for r_iface, x, y in rectangles:
            if r_iface == iface:
                mask |= rectangle_faces(mesh, x, y)
        dup, trib = _duplicated(mask, face_area)
        dup_masks[iface] = dup
        ii, jj = np.nonzero(dup)
        lower = mesh.grid_node(ii, jj, mesh.interface_k[iface - 1])
        upper = n_next + np.arange(lower.size)
        n_next += lower.size
        nodes.append(mesh.nodes[lower])
        # rule 3: the bottom-face nodes of the elements in the layer above go to the copies
        remap = np.arange(n_next)
        remap[lower] = upper
        above = mesh.element_layer == iface  # layer index iface (0-based) sits on interface iface
        elements[np.ix_(above, np.arange(4))] = remap[elements[above, :4]]
        pairs["lower"].append(lower)
        pairs["upper"].append(upper)
        pairs["area"].append(trib[ii, jj])
        pairs["interface"].append(np.full(lower.size, iface))

    if pairs["lower"]:
        lower = np.concatenate(pairs["lower"])
        cp = InterfacePairs(
            lower=lower,
            upper=np.concatenate(pairs["upper"]),
            area=np.concatenate(pairs["area"]),
            normal=np.tile([0.0, 0.0, 1.0], (lower.size, 1)),
            interface=np.concatenate(pairs["interface"]),
        )
    else:
        cp = InterfacePairs.empty()
    reports = [_report(mesh, r, dup_masks[r[0]], face_area) for r in rectangles]
    new_mesh = LayeredMesh(
        nodes=np.vstack(nodes),
        elements=elements,
        element_layer=mesh.element_layer,
        x=mesh.x,
        y=mesh.y,
        z=mesh.z,
        interface_k=mesh.interface_k,
    )
    return new_mesh, cp, reports
