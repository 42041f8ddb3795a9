"""Cross-check of the modal model against CalculiX (ccx) through the exported deck.

ccx's C3D8I has the same stiffness as slipdamp's element (Taylor-Beresford-
Wilson bubbles, 2 x 2 x 2 Gauss) but a consistent mass matrix (including the
inertia of the bubble modes), where slipdamp lumps the mass by row sums.
Bending, lateral and axial modes hardly feel the difference (< 1 %); torsion
does, because corner-lumped mass overstates the polar inertia of the section
by rho A (hy^2 + hz^2) / 6 (hy, hz: element sizes across the width and
thickness).  For a rigid twist of the section the ratio f_ccx / f_ours is
sqrt(J_lumped / J_consistent) (about 1.0305 for the default 5 x 2 mm
elements of a 30 x 6 mm section), which the torsion check predicts from the
mesh and then holds to 0.5 %.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from slipdamp.config import case_config
from slipdamp.errors import RunError
from slipdamp.interop import inp_text, read_frequencies, read_mode_shapes, run_ccx, write_inp
from slipdamp.model import build_model
from slipdamp.model.hex8i import GAUSS, shape_functions
from slipdamp.modes import solve_modes
from slipdamp.modes.labels import label_modes

requires_ccx = pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX 'ccx' not on PATH")

N_COMPARE = 8  # modes of ours that are checked
N_CCX = 16  # modes ccx computes (headroom for order swaps)
TOL = 0.01  # bending, lateral, axial, other: |f_ccx / f_ours - 1|
TORSION_TOL = 0.035  # torsion, raw: lumped mass lowers it by ~3.05 % (see module doc)
TORSION_RESIDUAL = 0.005  # torsion, after the predicted lumped-mass factor
MIN_MAC = 0.95


def torsion_mass_factor(model) -> float:
    """sqrt(J_lumped / J_consistent): predicted f_ccx / f_ours for a rigid twist about x.

    J is the polar mass moment sum m ((y - y_c)^2 + (z - z_c)^2) about the
    centroid, with the lumped nodal masses of the model versus the exact
    integral over the elements (what a consistent mass gives for the linear
    field of a rigid rotation).
    """
    xyz, m = model.mesh.nodes, model.mass[0::3]
    c = (m[:, None] * xyz).sum(axis=0) / m.sum()
    j_lumped = float(np.sum(m * ((xyz[:, 1] - c[1]) ** 2 + (xyz[:, 2] - c[2]) ** 2)))
    X = xyz[model.mesh.elements]
    N, dN = shape_functions(GAUSS)
    det_j = np.linalg.det(np.einsum("gai,eaj->egij", dN, X))
    pts = np.einsum("ga,eaj->egj", N, X)  # Gauss points (2-point rule is exact here)
    r2 = (pts[..., 1] - c[1]) ** 2 + (pts[..., 2] - c[2]) ** 2
    j_exact = model.material.rho * float(np.sum(det_j * r2))
    return float(np.sqrt(j_lumped / j_exact))


def match_modes(ours, f_ccx: np.ndarray, factor: float) -> np.ndarray:
    """Index of the ccx mode nearest (in ratio) to each of our first N_COMPARE modes.

    Our torsion frequencies are first scaled by the predicted lumped-mass
    factor, so that close pairs that swap order (B3/T1) are matched right.
    """
    f_ours = ours.frequencies_hz[:N_COMPARE]
    expected = f_ours * np.where(np.asarray(ours.kinds[:N_COMPARE]) == "torsion", factor, 1.0)
    return np.abs(np.log(f_ccx[None, :] / expected[:, None])).argmin(axis=1)


def _compare(case: str, limit: str, tmp_path_factory) -> dict:
    cfg = case_config(case, [f"modes.count={N_CCX}"])
    model = build_model(cfg)
    ours = solve_modes(model, N_CCX, limit=limit)
    work = tmp_path_factory.mktemp(case)
    deck = write_inp(
        cfg, model, work / f"{case}.inp", title=f"{case} ({limit} limit)", mode_shapes=True
    )
    dat = run_ccx(deck)
    f_ccx = read_frequencies(dat)
    psi = read_mode_shapes(dat.with_suffix(".frd"), model.mesh.n_nodes)
    ccx_labels, _ = label_modes(model, psi)
    factor = torsion_mass_factor(model)
    j = match_modes(ours, f_ccx, factor)
    phi = ours.shapes[:, :N_COMPARE]
    m = model.mass
    mac = np.einsum("ni,n,nj->ij", phi, m, psi) ** 2 / np.outer(
        np.einsum("ni,n,ni->i", phi, m, phi), np.einsum("nj,n,nj->j", psi, m, psi)
    )
    return dict(
        model=model, ours=ours, f_ccx=f_ccx, ccx_labels=ccx_labels, factor=factor, match=j, mac=mac
    )


def deck_blocks(text: str) -> dict[str, list[str]]:
    """Data lines of a deck under each keyword line (upper case, no spaces), comments dropped."""
    blocks: dict[str, list[str]] = {}
    key = None
    for ln in text.splitlines():
        if ln.startswith("**"):
            continue
        if ln.startswith("*"):
            key = ln.upper().replace(" ", "")
            blocks.setdefault(key, [])
        else:
            blocks[key].append(ln)
    return blocks


@pytest.fixture(
    scope="module",
    params=[("pristine", "stuck"), ("transverse-20", "open")],
    ids=["pristine-stuck", "transverse-20-open"],
)
def comparison(request, tmp_path_factory):
    return _compare(*request.param, tmp_path_factory)


@pytest.mark.parametrize("case", ["pristine", "transverse-20"])
def test_deck_round_trip(case):
    cfg = case_config(case, ["modes.count=12"])
    model = build_model(cfg)
    text = inp_text(cfg, model, title="round trip")
    lines = text.splitlines()
    assert all(len(ln) < 80 for ln in lines)
    assert all(len(ln.rstrip(",").split(",")) <= 16 for ln in lines if not ln.startswith("*"))

    blocks = deck_blocks(text)

    node_rows = np.array([[float(v) for v in ln.split(",")] for ln in blocks["*NODE,NSET=NALL"]])
    assert node_rows.shape == (model.mesh.n_nodes, 4)
    np.testing.assert_array_equal(node_rows[:, 0], np.arange(1, model.mesh.n_nodes + 1))
    np.testing.assert_allclose(node_rows[:, 1:], model.mesh.nodes, rtol=1e-14, atol=1e-18)

    n_layers = int(model.mesh.element_layer.max()) + 1
    conn = np.zeros_like(model.mesh.elements)
    seen = 0
    for il in range(n_layers):
        rows = np.array(
            [
                [int(v) for v in ln.split(",")]
                for ln in blocks[f"*ELEMENT,TYPE=C3D8I,ELSET=LAYER{il + 1}"]
            ]
        )
        assert np.all(model.mesh.element_layer[rows[:, 0] - 1] == il)
        conn[rows[:, 0] - 1] = rows[:, 1:] - 1
        seen += len(rows)
        assert f"*SOLIDSECTION,ELSET=LAYER{il + 1},MATERIAL=BEAM" in blocks
    assert seen == len(model.mesh.elements)
    np.testing.assert_array_equal(conn, model.mesh.elements)

    def nset(name):
        return (
            np.array(
                [int(v) for ln in blocks[f"*NSET,NSET={name}"] for v in ln.split(",") if v.strip()]
            )
            - 1
        )

    clamp = nset("CLAMP")
    np.testing.assert_array_equal(np.sort(clamp), np.unique(model.fixed_dofs // 3))
    assert np.allclose(model.mesh.nodes[clamp, 0], 0.0)
    assert nset("LOAD").tolist() == [model.load_node]
    if model.pairs.n_pairs:
        np.testing.assert_array_equal(nset("IFACE_LOWER"), model.pairs.lower)
        np.testing.assert_array_equal(nset("IFACE_UPPER"), model.pairs.upper)
    else:
        assert "*NSET,NSET=IFACE_LOWER" not in blocks
    e, nu = (float(v) for v in blocks["*ELASTIC"][0].split(","))
    assert (e, nu) == (model.material.E, model.material.nu)
    assert float(blocks["*DENSITY"][0]) == model.material.rho
    assert blocks["*BOUNDARY"] == ["CLAMP, 1, 3"]
    assert blocks["*FREQUENCY"] == ["12"]
    assert "*NODEFILE" not in blocks and "*ENDSTEP" in blocks


def test_write_inp_is_atomic_and_complete(tmp_path):
    cfg = case_config("pristine", ["modes.count=4"])
    model = build_model(cfg)
    path = write_inp(cfg, model, tmp_path / "beam.inp", title="t")
    assert path.read_text() == inp_text(cfg, model, title="t")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["beam.inp"]  # no temp file left


def test_read_frequencies_parses_table(tmp_path):
    dat = tmp_path / "job.dat"
    dat.write_text(
        "\n     E I G E N V A L U E   O U T P U T\n\n"
        " MODE NO    EIGENVALUE                       FREQUENCY\n"
        "                                     REAL PART            IMAGINARY PART\n"
        "                           (RAD/TIME)      (CYCLES/TIME     (RAD/TIME)\n\n"
        "      1   0.1157514E+06   0.3402225E+03   0.5414810E+02   0.0000000E+00\n"
        "      2   0.2829983E+07   0.1682255E+04   0.2677392E+03   0.0000000E+00\n\n"
        "     P A R T I C I P A T I O N   F A C T O R S\n\n"
        "      1  -0.5549750E-14  -0.4088068E-11   0.9064516E+00   0.1359677E-01\n"
    )
    np.testing.assert_allclose(read_frequencies(dat), [54.14810, 267.7392])
    dat.write_text("nothing here\n")
    with pytest.raises(RunError, match="E I G E N V A L U E"):
        read_frequencies(dat)


def test_run_ccx_without_ccx(tmp_path, monkeypatch):
    deck = tmp_path / "job.inp"
    deck.write_text("*HEADING\nx\n")
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(RunError, match="not found on PATH"):
        run_ccx(deck)


@pytest.mark.ccx
@requires_ccx
def test_run_ccx_reports_deck_errors(tmp_path):
    deck = tmp_path / "bad.inp"
    deck.write_text(
        "*HEADING\nbad\n*NODE\n1, 0, 0, 0\n*BOUNDARY\nNOSUCHSET, 1, 3\n"
        "*STEP\n*FREQUENCY\n4\n*END STEP\n"
    )
    with pytest.raises(RunError, match=r"(?s)failed.*\*ERROR.*NOSUCHSET"):
        run_ccx(deck)


@pytest.mark.ccx
@requires_ccx
def test_ccx_modes_match_labels_and_shapes(comparison):
    ours, j, mac = comparison["ours"], comparison["match"], comparison["mac"]
    assert len(set(j.tolist())) == N_COMPARE, f"two modes matched one ccx mode: {j}"
    for i in range(N_COMPARE):
        assert comparison["ccx_labels"][j[i]] == ours.labels[i], (i, j[i], comparison["ccx_labels"])
        assert mac[i, j[i]] > MIN_MAC, (ours.labels[i], mac[i, j[i]])


@pytest.mark.ccx
@requires_ccx
def test_ccx_frequencies_match(comparison):
    ours, f_ccx, j = comparison["ours"], comparison["f_ccx"], comparison["match"]
    factor = comparison["factor"]
    assert 1.02 < factor < 1.04  # 30 x 6 mm section, 5 x 2 mm elements: 1.0305
    for i in range(N_COMPARE):
        label, kind, f = ours.labels[i], ours.kinds[i], ours.frequencies_hz[i]
        ratio = f_ccx[j[i]] / f
        if kind == "torsion":
            assert abs(ratio - 1) < TORSION_TOL, (label, f, f_ccx[j[i]])
            assert abs(ratio / factor - 1) < TORSION_RESIDUAL, (label, ratio, factor)
        else:
            assert abs(ratio - 1) < TOL, (label, f, f_ccx[j[i]])
