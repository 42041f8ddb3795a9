"""Property tests of the layered mesh and the debond rule (hypothesis).

Random beams (1-4 layers, random thicknesses and mesh) with random debond
rectangles on random interfaces are checked against an independent,
loop-based statement of the rule of slipdamp.model.debond:

* a face is debonded when its centroid lies in a rectangle of its interface;
* a node is split when every existing adjacent face is debonded and x > 0;
* the copy goes to the elements above, the original stays below;
* the pair area is a quarter of each adjacent face.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from slipdamp.config import validate
from slipdamp.model import build_model
from slipdamp.model.assembly import assemble
from slipdamp.model.debond import debond
from slipdamp.model.hex8i import hex8_volume
from slipdamp.model.mesh import structured_mesh
from slipdamp.modes import constraint_basis, solve_modes

MM = 1e-3
TOL = 1e-9  # the relative tolerance of the "inside" test of slipdamp.model.debond

SETTINGS = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


def _coordinate(draw, top, n):
    """A coordinate in [0, top]: random, on a grid line or on a face centroid."""
    kind = draw(st.sampled_from(["free", "line", "centre"]))
    if kind == "free":
        return draw(st.floats(0.0, top, allow_nan=False))
    if kind == "line":
        return top * draw(st.integers(0, n)) / n
    return top * (draw(st.integers(0, n - 1)) + 0.5) / n


def _interval(draw, top, n):
    a = _coordinate(draw, top, n)
    b = _coordinate(draw, top, n)
    if a == b:
        a, b = (max(a - top / (2 * n), 0.0), a) if a > 0 else (0.0, top / n)
    return (min(a, b), max(a, b))


@st.composite
def beams(draw, max_cells=600):
    n_layers = draw(st.integers(1, 4))
    layers = [draw(st.floats(0.5, 5.0)) for _ in range(n_layers)]
    nz = [draw(st.integers(1, 3)) for _ in range(n_layers)]
    nx = draw(st.integers(1, 16))
    ny = draw(st.integers(1, max(1, min(6, max_cells // (nx * sum(nz))))))
    length = draw(st.floats(20.0, 400.0))
    width = draw(st.floats(5.0, 40.0))
    rects = []
    if n_layers > 1:
        for _ in range(draw(st.integers(0, 4))):
            iface = draw(st.integers(1, n_layers - 1))
            rects.append((iface, _interval(draw, length, nx), _interval(draw, width, ny)))
    return {
        "length": length, "width": width, "layers": layers, "nx": nx, "ny": ny, "nz": nz,
        "rects": rects,
    }


def _build(b):
    mesh = structured_mesh(
        b["length"] * MM, b["width"] * MM, [t * MM for t in b["layers"]], b["nx"], b["ny"], b["nz"]
    )
    rects = [(i, (x0 * MM, x1 * MM), (y0 * MM, y1 * MM)) for i, (x0, x1), (y0, y1) in b["rects"]]
    return mesh, rects, *debond(mesh, rects)


def _expected_split(mesh, rects):
    """Independent statement of the rule: face masks and split-node sets per interface."""
    nx, ny, _ = mesh.shape
    L, W = mesh.x[-1], mesh.y[-1]
    faces, split = {}, {}
    for iface in range(1, len(mesh.interface_k) + 1):
        mask = np.zeros((nx, ny), dtype=bool)
        for i in range(nx):
            xc = 0.5 * (mesh.x[i] + mesh.x[i + 1])
            for j in range(ny):
                yc = 0.5 * (mesh.y[j] + mesh.y[j + 1])
                for r, (x0, x1), (y0, y1) in rects:
                    if r == iface and x0 - TOL * L <= xc <= x1 + TOL * L and (
                        y0 - TOL * W <= yc <= y1 + TOL * W
                    ):
                        mask[i, j] = True
        nodes = set()
        for i in range(1, nx + 1):  # i = 0 is the clamp
            for j in range(ny + 1):
                adj = [(a, c) for a in (i - 1, i) for c in (j - 1, j)
                       if 0 <= a < nx and 0 <= c < ny]
                if all(mask[a, c] for a, c in adj):
                    nodes.add((i, j))
        faces[iface], split[iface] = mask, nodes
    return faces, split


@SETTINGS
@given(beams())
def test_debond_rule(b):
    mesh0, rects, mesh, pairs, reports = _build(b)
    nx, ny, nz = mesh0.shape
    n_grid = (nx + 1) * (ny + 1) * (nz + 1)
    faces, split = _expected_split(mesh0, rects)
    face_area = np.outer(np.diff(mesh0.x), np.diff(mesh0.y))

    # node count = grid nodes + pairs; grid nodes untouched, copies appended
    assert mesh.n_nodes == n_grid + pairs.n_pairs
    np.testing.assert_array_equal(mesh.nodes[:n_grid], mesh0.nodes)
    assert pairs.n_pairs == sum(len(s) for s in split.values())
    np.testing.assert_array_equal(np.sort(pairs.upper), n_grid + np.arange(pairs.n_pairs))

    # twins coincide; lower twins are the grid nodes of the split set on their interface
    np.testing.assert_array_equal(mesh.nodes[pairs.lower], mesh.nodes[pairs.upper])
    for iface, s in split.items():
        sel = pairs.interface == iface
        k = mesh0.interface_k[iface - 1]
        want = sorted(int(mesh0.grid_node(i, j, k)) for i, j in s)
        assert sorted(pairs.lower[sel].tolist()) == want
    np.testing.assert_allclose(np.linalg.norm(pairs.normal, axis=1), 1.0)

    # no clamped node duplicated
    assert np.all(mesh.nodes[pairs.lower, 0] > 0)
    assert np.count_nonzero(mesh.nodes[:, 0] == 0.0) == (ny + 1) * (nz + 1)

    # connectivity: bottom faces of the layer above an interface take the copies
    upper_of = dict(zip(pairs.lower.tolist(), pairs.upper.tolist(), strict=True))
    want = mesh0.elements.copy()
    for e in range(len(want)):
        lay = mesh0.element_layer[e]
        if lay >= 1:
            for a in range(4):
                want[e, a] = upper_of.get(int(want[e, a]), want[e, a])
    np.testing.assert_array_equal(mesh.elements, want)
    np.testing.assert_array_equal(mesh.element_layer, mesh0.element_layer)
    # ... so lower twins are used only below, upper twins only above their interface
    for lo, up, iface in zip(pairs.lower, pairs.upper, pairs.interface, strict=True):
        assert np.all(mesh.element_layer[(mesh.elements == lo).any(axis=1)] == iface - 1)
        assert np.all(mesh.element_layer[(mesh.elements == up).any(axis=1)] == iface)

    # every element keeps its shape and a positive volume
    vol = hex8_volume(mesh.nodes[mesh.elements])
    assert np.all(vol > 0)
    np.testing.assert_allclose(vol, hex8_volume(mesh0.nodes[mesh0.elements]), rtol=1e-12)

    # pair areas: a quarter of each adjacent face, summing to at most the debonded faces
    for iface, s in split.items():
        sel = pairs.interface == iface
        mask = faces[iface]
        k = mesh0.interface_k[iface - 1]
        trib = {}
        for i, j in s:
            trib[int(mesh0.grid_node(i, j, k))] = sum(
                face_area[a, c] / 4
                for a in (i - 1, i) for c in (j - 1, j) if 0 <= a < nx and 0 <= c < ny
            )
        got = dict(zip(pairs.lower[sel].tolist(), pairs.area[sel].tolist(), strict=True))
        assert got.keys() == trib.keys()
        for n, area in trib.items():
            assert abs(got[n] - area) <= 1e-12 * face_area.max()
        assert pairs.area[sel].sum() <= face_area[mask].sum() * (1 + 1e-12)

    # one report per rectangle, realised = faces with centroid inside, within a cell of it
    assert len(reports) == len(rects)
    dx, dy = np.diff(mesh0.x)[0], np.diff(mesh0.y)[0]
    for rep, (iface, (x0, x1), (y0, y1)) in zip(reports, rects, strict=True):
        assert rep.interface == iface
        np.testing.assert_allclose(rep.requested_area, (x1 - x0) * (y1 - y0), rtol=1e-12)
        xc = 0.5 * (mesh0.x[:-1] + mesh0.x[1:])
        yc = 0.5 * (mesh0.y[:-1] + mesh0.y[1:])
        nfx = np.count_nonzero((xc >= x0 - TOL * mesh0.x[-1]) & (xc <= x1 + TOL * mesh0.x[-1]))
        nfy = np.count_nonzero((yc >= y0 - TOL * mesh0.y[-1]) & (yc <= y1 + TOL * mesh0.y[-1]))
        assert rep.n_faces == nfx * nfy
        np.testing.assert_allclose(rep.realised_area, nfx * dx * nfy * dy, rtol=1e-12)
        assert (x1 - x0) - dx * (1 + 1e-9) <= nfx * dx <= (x1 - x0) + dx * (1 + 1e-9)
        assert (y1 - y0) - dy * (1 + 1e-9) <= nfy * dy <= (y1 - y0) + dy * (1 + 1e-9)
        # per-rectangle pair attribution is only well defined for a rectangle alone on its
        # interface (see test_model.py::test_report_* for the overlapping / edge cases)
        if sum(r[0] == iface for r in rects) == 1:
            assert rep.pair_area <= rep.realised_area * (1 + 1e-12)
            assert rep.n_pairs <= np.count_nonzero(pairs.interface == iface)


@SETTINGS
@given(beams(), st.floats(500.0, 9000.0))
def test_mass_and_rigid_motions(b, rho):
    _, _, mesh, pairs, _ = _build(b)
    K, m = assemble(mesh.nodes, mesh.elements, 69e9, 0.3, rho)
    volume = b["length"] * b["width"] * sum(b["layers"]) * MM**3
    np.testing.assert_allclose(m[0::3].sum(), rho * volume, rtol=1e-12)
    assert np.all(m > 0)
    # symmetric, and rigid motions of the whole (split) structure carry no force
    assert abs(K - K.T).max() <= 1e-13 * abs(K).max()
    c = mesh.nodes - mesh.nodes.mean(axis=0)
    for v in [*np.eye(3), *(np.cross(a, c) for a in np.eye(3))]:
        u = np.broadcast_to(v, mesh.nodes.shape).ravel()
        assert np.abs(K @ u).max() <= 1e-11 * abs(K).max() * max(np.abs(u).max(), 1e-30)


def _config(b, debonds):
    return validate({
        "geometry": {"length_mm": b["length"], "width_mm": b["width"], "layers_mm": b["layers"]},
        "mesh": {"nx": b["nx"], "ny": b["ny"], "nz_per_layer": b["nz"]},
        "debond": [
            {"interface": i, "x_mm": list(x), "y_mm": list(y)} for i, x, y in debonds
        ],
    })


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(beams(max_cells=300).filter(lambda b: b["rects"] and b["nx"] >= 3))
def test_stuck_limit_is_pristine(b):
    model = build_model(_config(b, b["rects"]))
    assume(model.pairs.n_pairs > 0)
    ref = build_model(_config(b, []))
    # the reduced matrices are those of the pristine beam (to summation round-off)
    T, Tp = constraint_basis(model, "stuck"), constraint_basis(ref, "stuck")
    Ks, Kp = T.T @ model.K @ T, Tp.T @ ref.K @ Tp
    assert Ks.shape == Kp.shape
    assert abs(Ks - Kp).max() <= 1e-14 * abs(Kp).max()
    np.testing.assert_allclose(T.T @ model.mass, Tp.T @ ref.mass, rtol=1e-13)
    n = 4
    fs = solve_modes(model, n, "stuck").frequencies_hz
    fp = solve_modes(ref, n, "stuck").frequencies_hz
    # frequencies only to the eigensolver's noise: random elements reach aspect ratios of
    # 100+ (cond(K) ~ 1e12), where ulp-level differences of K move f by up to ~1e-8
    np.testing.assert_allclose(fs, fp, rtol=1e-6)
    # opening the interface can only lower the sorted spectrum
    fo = solve_modes(model, n, "open").frequencies_hz
    assert np.all(fo <= fp * (1 + 1e-6))
