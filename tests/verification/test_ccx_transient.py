"""The full-model CalculiX deck (interop/inp.py) against slipdamp, through ccx.

* deck content: surfaces, contact parameters, ties, force table, step (no ccx);
* frequency step of the transverse-20 deck, open and bonded limits, against
  :func:`slipdamp.modes.solve_modes` (open / stuck);
* a short sweep through B1 of the pristine beam: ccx's load-point displacement
  against our explicit run of the same config;
* the same sweep with the debonded interface in ccx's frictional contact:
  it runs to the end, keeps the layers from interpenetrating as the open
  limit does not, and its load point agrees with ours.

The transient cases use the 100-mm beam of tests/test_run.py (coarse mesh, B1
~ 492 Hz) so that ccx's implicit steps stay affordable: a 5-ms sweep 300 ->
800 Hz crosses B1 at 2.5 ms.  Our record is low-pass filtered (8th-order
Butterworth at 0.35 x the sample rate, run at every explicit step); the ccx
history is passed through the same filter before it is compared.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
import scipy.signal as sig
from helpers import DEBOND, SHORT
from test_ccx import TOL, TORSION_RESIDUAL, deck_blocks, match_modes, torsion_mass_factor

from slipdamp.cli import main
from slipdamp.config import case_config
from slipdamp.contact.parameters import contact_parameters
from slipdamp.errors import InputError
from slipdamp.excitation.signals import excitation_from_config, force
from slipdamp.interop.ccx import read_frequencies, read_node_print, run_ccx
from slipdamp.interop.inp import (
    POINTS_PER_CYCLE,
    amplitude_table,
    inp_text,
    interface_faces,
    write_inp,
)
from slipdamp.jobs.run import run
from slipdamp.model import build_model
from slipdamp.modes import solve_modes
from slipdamp.record import results
from slipdamp.solver.explicit import prepare

requires_ccx = pytest.mark.skipif(shutil.which("ccx") is None, reason="CalculiX 'ccx' not on PATH")

SWEEP = [
    "excitation.f_start_hz=300",
    "excitation.f_end_hz=800",
    "excitation.duration_s=0.005",
    "output.sample_rate_hz=100000",  # anti-alias filter at 35 kHz
]
CCX_DT = 2e-5  # s: 100 increments per period of B1
N_FREQ = 16


def _nrms(a: np.ndarray, ref: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - ref) ** 2) / np.mean(ref**2)))


def _as_recorded(cfg, model, t_ccx: np.ndarray, u_ccx: np.ndarray, t_rec: np.ndarray):
    """ccx's history (from rest at t = 0) through our record's anti-alias filter.

    Interpolated linearly onto the explicit step, filtered with the run's own
    second-order sections, sampled at the record times.
    """
    g = prepare(cfg, model).grid
    tf = np.arange(0.0, t_rec[-1] + g.dt / 2, g.dt)
    uf = sig.sosfilt(g.sos, np.interp(tf, np.r_[0.0, t_ccx], np.r_[0.0, u_ccx]))
    return np.interp(t_rec, tf, uf)


# -- the deck, without ccx --------------------------------------------------------------


def test_transient_deck_content():
    cfg = case_config("transverse-20")
    model = build_model(cfg)
    text = inp_text(cfg, model, step="transient", interface="contact", duration_s=0.01)
    lines = text.splitlines()
    assert all(len(ln) < 80 for ln in lines)
    assert all(len(ln.rstrip(",").split(",")) <= 16 for ln in lines if not ln.startswith("*"))
    b = deck_blocks(text)
    # the model part is the modal deck's
    modal = deck_blocks(inp_text(cfg, model))
    for key in ("*NODE,NSET=NALL", "*NSET,NSET=CLAMP", "*NSET,NSET=LOAD", "*ELASTIC", "*DENSITY"):
        assert b[key] == modal[key]
    master = [int(ln.split(",")[0]) - 1 for ln in b["*SURFACE,NAME=IFACE1_MASTER,TYPE=ELEMENT"]]
    slave = [int(ln.split(",")[0]) - 1 for ln in b["*SURFACE,NAME=IFACE1_SLAVE,TYPE=ELEMENT"]]
    assert all(ln.endswith("S2") for ln in b["*SURFACE,NAME=IFACE1_MASTER,TYPE=ELEMENT"])
    assert all(ln.endswith("S1") for ln in b["*SURFACE,NAME=IFACE1_SLAVE,TYPE=ELEMENT"])
    # 72 debonded faces (12 x 6); 60 of them (10 x 6) clear of the crack front:
    # 1,500 mm^2 of slave faces against 1,650 mm^2 of pair tributary area
    assert len(master) == 72 and len(slave) == 60
    el, xyz = model.mesh.elements, model.mesh.nodes
    assert np.allclose(xyz[el[master][:, 4:], 2], 2e-3)
    assert np.allclose(xyz[el[slave][:, :4], 2], 2e-3)
    assert set(el[slave][:, :4].ravel()) <= set(model.pairs.upper.tolist())
    centres = xyz[el[master][:, 4:], 0].mean(axis=1)
    assert np.all((centres > 0.12) & (centres < 0.18))
    cp = contact_parameters(cfg, model)
    assert float(b["*SURFACEBEHAVIOR,PRESSURE-OVERCLOSURE=LINEAR"][0]) == cp.eps_n[0]
    mu, lam = (float(v) for v in b["*FRICTION"][0].split(","))
    assert (mu, lam) == (1.1, cp.eps_t_max[0])
    assert b["*CONTACTPAIR,INTERACTION=IFACE1,TYPE=SURFACETOSURFACE"] == [
        "IFACE1_SLAVE, IFACE1_MASTER"
    ]
    # force table: the solver's own force at every point, 40 points per cycle
    amp = np.array(
        [float(v) for ln in b["*AMPLITUDE,NAME=FORCE"] for v in ln.split(",") if v.strip()]
    ).reshape(-1, 2)
    exc = excitation_from_config(cfg)
    s = np.array([force(t, exc) for t in amp[:, 0]])
    np.testing.assert_allclose(amp[:, 1], s, atol=1e-6)
    assert amp[0, 0] == 0.0 and amp[-1, 0] == pytest.approx(0.01)
    assert b["*DYNAMIC,ALPHA=-0.05"] == ["1e-05, 0.01, 1e-08, 1e-05"]  # 1 / (20 f_end)
    assert b["*CLOAD,AMPLITUDE=FORCE"] == ["LOAD, 3, 1"]
    assert b["*NODEPRINT,NSET=LOAD"] == ["U"]
    assert b["*BOUNDARY"] == ["CLAMP, 1, 3"]

    bonded = deck_blocks(inp_text(cfg, model, step="frequency", interface="bonded"))
    eq = bonded["*EQUATION"]
    assert len(eq) == 2 * 3 * model.pairs.n_pairs and eq[0] == "2"
    first = eq[1].split(",")
    assert int(first[0]) == model.pairs.upper[0] + 1 and int(first[3]) == model.pairs.lower[0] + 1
    assert bonded["*FREQUENCY"] == [str(cfg.modes.count)] and "*AMPLITUDE,NAME=FORCE" not in bonded
    assert "*CONTACTPAIR,INTERACTION=IFACE1,TYPE=SURFACETOSURFACE" not in bonded

    damped = case_config(
        "pristine", ["solver.rayleigh_alpha_per_s=3", "solver.rayleigh_beta_s=1e-7"]
    )
    b = deck_blocks(inp_text(damped, build_model(damped), step="transient", duration_s=0.001))
    assert "*DAMPING,ALPHA=3,BETA=1E-07" in b


ROUGH = ['contact.normal_law="rough"', "contact.rms_roughness_um=1",
         "contact.asperity_density_per_mm2=1000", "contact.asperity_radius_um=40"]
EXPONENTIAL = ['contact.normal_law="exponential"', "contact.clearance_um=1",
               "contact.pressure_at_contact_mpa=0.01"]


def test_deck_exports_gaps_the_exponential_law_and_layer_damping():
    """A uniform gap becomes *CLEARANCE (the value in m), the exponential law ccx's and
    ABAQUS's PRESSURE-OVERCLOSURE=EXPONENTIAL (c0, p0), equal per-layer Rayleigh
    coefficients plus the global ones one model-wide *DAMPING; the bonded deck ties only
    the pairs without a gap (slipdamp's limits).  What ccx cannot express is refused,
    naming the key: a gap that varies over the interface (a profile, a table, or two
    entries with different gaps), the rough law, layers with different coefficients
    (a frequency step, which has no damping, gets a comment instead)."""
    base = [*SHORT, DEBOND, *EXPONENTIAL, "debond.0.gap_mm=0.05",
            "solver.rayleigh_alpha_per_s=2", "material.rayleigh_alpha_per_s=[10.0,10.0]",
            "material.rayleigh_beta_s=[1e-7,1e-7]"]
    cfg = case_config("pristine", base)
    model = build_model(cfg)
    b = deck_blocks(inp_text(cfg, model, step="transient", interface="contact",
                             duration_s=1e-3))
    assert b["*SURFACEBEHAVIOR,PRESSURE-OVERCLOSURE=EXPONENTIAL"] == ["1e-06, 10000"]
    assert "*SURFACEBEHAVIOR,PRESSURE-OVERCLOSURE=LINEAR" not in b
    assert "*CLEARANCE,MASTER=IFACE1_MASTER,SLAVE=IFACE1_SLAVE,VALUE=5E-05" in b
    assert "*DAMPING,ALPHA=12,BETA=1E-07" in b
    # the bonded deck: two entries on interface 1, the second (x 80-100 mm) without a gap
    two = [*SHORT, "debond=[{interface=1, x_mm=[30,80], y_mm=[0,30], gap_mm=0.05}, "
                   "{interface=1, x_mm=[80,100], y_mm=[0,30]}]"]
    cfg2 = case_config("pristine", two)
    model2 = build_model(cfg2)
    closed = int(np.sum(model2.pairs.gap == 0))
    assert 0 < closed < model2.pairs.n_pairs
    eq = deck_blocks(inp_text(cfg2, model2, step="frequency", interface="bonded"))["*EQUATION"]
    assert len(eq) == 2 * 3 * closed
    tied = {int(ln.split(",")[0]) - 1 for ln in eq[1::2]}
    assert tied == set(model2.pairs.upper[model2.pairs.gap == 0].tolist())
    refused = (
        (two, "debond.1.gap_mm"),
        ([*SHORT, DEBOND, "debond.0.gap_mm=[0.01,0.02]"], "debond.0.gap_mm"),
        ([*SHORT, DEBOND, "debond.0.gap_table=[[30,0,0.01],[80,0,0.02],[30,30,0.01]]"],
         "debond.0.gap_table"),
        ([*SHORT, DEBOND, *ROUGH], "contact.normal_law"),
        ([*SHORT, DEBOND, "material.rayleigh_beta_s=[1e-7,2e-7]"], "material.rayleigh_beta_s"),
    )
    for keys, where in refused:
        c = case_config("pristine", keys)
        with pytest.raises(InputError, match=rf"^{where}: "):
            inp_text(c, build_model(c), step="transient", interface="contact", duration_s=1e-3)
    layered = case_config("pristine", [*SHORT, "material.rayleigh_alpha_per_s=[10.0,30.0]"])
    text = inp_text(layered, build_model(layered))
    assert "\n*DAMPING" not in text and "per-layer Rayleigh damping left out" in text


@pytest.mark.slow
@pytest.mark.ccx
@requires_ccx
def test_ccx_reads_the_clearance_and_the_exponential_law(tmp_path):
    """ccx runs the contact deck with the exponential law and a 0.2-mm *CLEARANCE, and
    gives the open deck's load-point history to the last digit: the clearance keeps
    the surfaces apart under a 2-kN load that presses them together without it (then
    ccx's contact does not converge on this coarse mesh: no such run here)."""
    keys = ["geometry.length_mm=100", "mesh.nx=10", "mesh.ny=2",
            "excitation.point_mm=[100,30,6]", DEBOND, "contact.penalty_scale=0.1",
            "excitation.amplitude_n=2000", *SWEEP, *EXPONENTIAL, "debond.0.gap_mm=0.2"]
    cfg = case_config("pristine", keys)
    model = build_model(cfg)
    u = {}
    for interface in ("open", "contact"):
        deck = write_inp(cfg, model, tmp_path / f"{interface}.inp", step="transient",
                         interface=interface, duration_s=4e-4, dt_s=CCX_DT)
        if interface == "contact":
            assert "*CLEARANCE" in deck.read_text() and "EXPONENTIAL" in deck.read_text()
        _, _, v = read_node_print(run_ccx(deck, threads=1), nset="LOAD")
        u[interface] = v[:, 0, 2]
    assert u["open"].size == 20 and np.abs(u["open"]).max() > 1e-3
    np.testing.assert_array_equal(u["contact"], u["open"])


def test_interface_faces_of_every_named_debond():
    for case, faces in (("transverse-20", 72), ("longitudinal-20", 120), ("size-20", 144)):
        model = build_model(case_config(case))
        (f,) = interface_faces(model)
        assert f.lower.size == f.upper.size == faces, case
        assert f.inner.size < faces


def test_amplitude_table_sampling_rule():
    cfg = case_config("pristine")  # 5 Hz -> 5 kHz in 2 s
    exc = excitation_from_config(cfg)
    t, s = amplitude_table(exc, 2.0)
    # 40 points per cycle of the instantaneous frequency: 1,446 cycles in all
    cycles = exc.f_start * (2 ** (exc.rate * 2.0) - 1) / (exc.rate * math.log(2))
    assert t.size == math.ceil(cycles * POINTS_PER_CYCLE) + 1
    assert np.all(np.diff(t) > 0) and t[-1] == 2.0
    phase = exc.f_start * (2 ** (exc.rate * t[:-1]) - 1) / (exc.rate * math.log(2))
    np.testing.assert_allclose(np.diff(phase), 1 / POINTS_PER_CYCLE, rtol=1e-8)
    # linear interpolation of the table follows the force within 1 - cos(pi / 40)
    tt = np.linspace(1.9, 2.0, 200_001)
    exact = np.array([force(x, exc) for x in tt])
    assert np.abs(np.interp(tt, t, s) - exact).max() < 1 - math.cos(math.pi / 40) + 1e-6


def test_export_inp_cli(tmp_path, capsys):
    old = tmp_path / "modal.inp"
    assert main(["export-inp", "--case", "transverse-20", "--out", str(old)]) == 0
    cfg = case_config("transverse-20")
    model = build_model(cfg)
    # the default: the frequency step with the debonded surfaces free
    assert old.read_text().splitlines()[3:] == inp_text(cfg, model).splitlines()[3:]
    assert "*FREQUENCY" in old.read_text() and "*CONTACT PAIR" not in old.read_text()
    deck = tmp_path / "t20.inp"
    assert (
        main(["export-inp", "--case", "transverse-20", "--step", "transient", "--out", str(deck)])
        == 0
    )
    assert "interface contact" in capsys.readouterr().out
    assert "*CONTACT PAIR, INTERACTION=IFACE1, TYPE=SURFACE TO SURFACE" in deck.read_text()
    # the default full 2-s sweep: 57,850 table points, about 1.3 MB
    assert 1.0e6 < deck.stat().st_size < 2.0e6
    for args, where in (
        (["--step", "frequency", "--interface", "contact"], "--interface"),
        (["--duration-s", "0"], "--duration-s"),
        (["--step", "transient", "--duration-s", "3"], "--duration-s"),
        (["--dt-s=-1e-5"], "--dt-s"),
        (["--step", "frequency", "--dt-s", "1e-5"], "--dt-s"),
        (
            ["--step", "transient", "--set", "contact.clamping_pressure_mpa=0.1"],
            "contact.clamping_pressure_mpa",
        ),
        (
            ["--step", "transient", "--set", "excitation.gravity_m_s2=9.81"],
            "excitation.gravity_m_s2",
        ),
        (
            [
                "--step",
                "transient",
                "--set",
                "contact.mu_static=1.5",
                "--set",
                "contact.decay_s_per_m=2",
            ],
            "contact.mu_static",
        ),
        (["--step", "transient", *(a for k in ROUGH for a in ("--set", k))],
         "contact.normal_law"),
        (["--step", "transient", "--set", "debond.0.gap_mm=[0.01,0.02]"], "debond.0.gap_mm"),
        (["--step", "transient", "--set", "material.rayleigh_alpha_per_s=[10.0,30.0]"],
         "material.rayleigh_alpha_per_s"),
    ):
        bad = tmp_path / "bad.inp"
        assert main(["export-inp", "--case", "transverse-20", *args, "--out", str(bad)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: {where}:"), err
        assert not bad.exists()
    with pytest.raises(InputError, match="--step"):
        inp_text(case_config("pristine"), model, step="static")


def test_read_node_print_parses_sets_and_the_repeated_last_block(tmp_path):
    dat = tmp_path / "job.dat"

    def block(name, t, rows):
        body = "".join(f"{n:10d} {' '.join(f'{v: .6E}' for v in r)}\n" for n, r in rows)
        return f"\n displacements (vx,vy,vz) for set {name} and time  {t:.7E}\n\n{body}"

    dat.write_text(
        block("LOAD", 1e-5, [(7, (1.0, 2.0, 3.0))])
        + block("IFACE_UPPER", 1e-5, [(8, (0.0, 0.0, 1.0)), (9, (0.0, 0.0, 2.0))])
        + block("LOAD", 2e-5, [(7, (4.0, 5.0, 6.0))])
        + block("LOAD", 2e-5, [(7, (4.0, 5.0, 7.0))])
    )
    t, nodes, u = read_node_print(dat)
    np.testing.assert_allclose(t, [1e-5, 2e-5])
    assert nodes.tolist() == [7] and u.shape == (2, 1, 3) and u[-1, 0, 2] == 7.0
    t, nodes, u = read_node_print(dat, "IFACE_UPPER")
    assert nodes.tolist() == [8, 9] and u[0, :, 2].tolist() == [1.0, 2.0]


# -- ccx ---------------------------------------------------------------------------------


@pytest.mark.ccx
@requires_ccx
@pytest.mark.parametrize("interface, limit", [("open", "open"), ("bonded", "stuck")])
def test_ccx_frequency_step_of_the_full_deck(tmp_path, interface, limit):
    cfg = case_config("transverse-20", [f"modes.count={N_FREQ}"])
    model = build_model(cfg)
    deck = write_inp(
        cfg, model, tmp_path / f"t20_{interface}.inp", step="frequency", interface=interface
    )
    f_ccx = read_frequencies(run_ccx(deck, threads=1))
    ours = solve_modes(model, N_FREQ, limit=limit)
    factor = torsion_mass_factor(model)
    j = match_modes(ours, f_ccx, factor)
    for i in range(8):
        ratio = f_ccx[j[i]] / ours.frequencies_hz[i]
        if ours.kinds[i] == "torsion":
            assert abs(ratio / factor - 1) < TORSION_RESIDUAL, (ours.labels[i], ratio, factor)
        else:
            assert abs(ratio - 1) < TOL, (ours.labels[i], ratio)
    if interface == "bonded":  # the tied interface is the pristine beam (stuck = pristine)
        pristine = solve_modes(build_model(case_config("pristine")), 8, limit="stuck")
        np.testing.assert_allclose(ours.frequencies_hz[:8], pristine.frequencies_hz, rtol=1e-8)


def _transient_pair(tmp_path, cfg, interface: str, extra_print: bool = False):
    """(our record, ccx's load point as recorded, ccx .dat) of one config."""
    model = build_model(cfg)
    text = inp_text(cfg, model, step="transient", interface=interface, dt_s=CCX_DT)
    if extra_print:
        prints = "*NODE PRINT, NSET=IFACE_LOWER\nU\n*NODE PRINT, NSET=IFACE_UPPER\nU\n"
        text = text.replace("*END STEP", prints + "*END STEP")
    deck = tmp_path / f"{interface}.inp"
    deck.write_text(text)
    dat = run_ccx(deck, threads=1)  # one thread: faster on this small model (ccx.py)
    t, nodes, u = read_node_print(dat)
    assert nodes.tolist() == [model.load_node + 1]
    assert t[-1] == pytest.approx(cfg.excitation.duration_s, rel=1e-6)
    run(cfg, tmp_path / "ours", progress=False, analyze=False)
    rec = results.read(tmp_path / "ours" / "results.h5", ["time", "response/displacement"])
    return rec, _as_recorded(cfg, model, t, u[:, 0, 2], rec["time"]), dat


@pytest.mark.slow
@pytest.mark.ccx
@requires_ccx
def test_ccx_transient_pristine_sweep_through_b1(tmp_path):
    """Load-point displacement, ccx implicit (HHT, consistent mass) vs our explicit (lumped).

    Measured: normalised rms difference 0.45 % (7.7 % without passing ccx's
    history through our record's filter), peak 0.3 % lower in ccx.  What is
    left is mostly ccx's consistent mass: its B1 is 0.08 % higher on this mesh
    (492.37 against 491.99 Hz), a phase drift in the ringing after the crossing.
    """
    cfg = case_config("pristine", SHORT + SWEEP)
    rec, u_ccx, _ = _transient_pair(tmp_path, cfg, "contact")  # no pairs: a plain beam
    ours = rec["response/displacement"]
    assert np.abs(ours).max() > 3e-5  # through B1 (the peak is 4.8e-5 m)
    assert _nrms(u_ccx, ours) < 0.02
    assert np.abs(u_ccx).max() / np.abs(ours).max() == pytest.approx(1.0, abs=0.01)


@pytest.mark.slow
@pytest.mark.ccx
@requires_ccx
def test_ccx_contact_follows_the_debonded_sweep(tmp_path):
    """ccx's frictional face-to-face contact (mu 1.1) on the debonded beam.

    At the element-scale normal penalty 0.1 (the stick cap's default): with the
    default soft normal penalty 0.001, with or without the stick cap softened
    to it, ccx's implicit contact stops with "too many cutbacks" (docs/interop.md).
    Measured: it runs the whole sweep; load point 0.58 % rms from ours; 13.5 %
    of the pair samples closed (ours 9.9 %); largest overlap 15 nm (our
    penalty penetration at the largest pressure, 15 kPa: 4.4 nm).  ccx's open
    limit overlaps by 252 nm with 45 % of the samples closed, and fails both
    checks.  At 1 N the load point hardly feels the contact: the open limit is
    0.32 % from our contact run.
    """
    cfg = case_config("pristine", SHORT + [DEBOND] + SWEEP + ["contact.penalty_scale=0.1"])
    rec, u_ccx, dat = _transient_pair(tmp_path, cfg, "contact", extra_print=True)
    ours = rec["response/displacement"]
    assert _nrms(u_ccx, ours) < 0.02
    _, lower, ul = read_node_print(dat, "IFACE_LOWER")
    _, upper, uu = read_node_print(dat, "IFACE_UPPER")
    model = build_model(cfg)
    assert lower.tolist() == (model.pairs.lower + 1).tolist()
    assert upper.tolist() == (model.pairs.upper + 1).tolist()
    gap = uu[:, :, 2] - ul[:, :, 2]
    state = results.read(tmp_path / "ours" / "results.h5", ["contact/state"])["contact/state"]
    closed_ours, closed_ccx = float((state > 0).mean()), float((gap < 0).mean())
    assert 0.03 < closed_ours < 0.3 and 0.5 < closed_ccx / closed_ours < 2.0
    assert -5e-8 < gap.min() < 0.0  # nm of penetration, not the open limit's 0.25 um
