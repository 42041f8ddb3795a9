"""The reduced-order solver (solver/reduced/): basis, linear limits, energy,
agreement with the explicit solver, determinism and resume."""

import numpy as np
import pytest
import scipy.sparse.linalg as sla
from helpers import DEBOND, SHORT, frf_peaks, limits, sweep

from slipdamp.config import case_config
from slipdamp.jobs.run import run
from slipdamp.model import build_model
from slipdamp.record import checkpoint, results, schema
from slipdamp.solver import reduced

RED = ['solver.kind="reduced"']


def test_modes_plus_residual_flexibility_is_the_static_flexibility():
    """Phi Omega^-2 Phi^T + R = K^-1 on every force/output pair (here the load)."""
    cfg = case_config("pristine", SHORT + [DEBOND] + RED)
    model = build_model(cfg)
    p = reduced.prepare(cfg, model)
    n = p.n_pairs
    ops = p.ops
    d_static = (ops.phi_y / ops.omega2) @ ops.phi_y[: 3 * n + 2].T + ops.r_y
    free = model.free_dofs
    f = np.zeros(model.n_dofs)
    f[3 * model.load_node : 3 * model.load_node + 3] = model.load_direction
    u = np.zeros(model.n_dofs)
    u[free] = sla.spsolve(model.K[free][:, free].tocsc(), f[free])
    out = u[model.output_dof]
    load = f @ u
    np.testing.assert_allclose(d_static[3 * n + 2, 3 * n], out, rtol=1e-9)
    np.testing.assert_allclose(d_static[3 * n, 3 * n], load, rtol=1e-9)
    # the residual carries a real share of the load-point flexibility
    assert 1e-3 < ops.r_y[3 * n, 3 * n] / load < 0.2
    # every kept mode is below the cut-off, the cut-off 0.75 x the sample rate
    assert p.cutoff_hz == pytest.approx(0.75 * cfg.sample_rate_hz)
    assert p.frequencies_hz.max() <= p.cutoff_hz


def test_pristine_run_conserves_energy_exactly(tmp_path):
    """Linear model: the midpoint rule's energy balance holds to round-off."""
    cfg = case_config("pristine", SHORT + ["debond=[]"] + RED + sweep(0.02, 200, 4000))
    s = run(cfg, tmp_path / "p", progress=False, analyze=False).summary
    assert s["solver"] == "reduced"
    assert s["energy_balance_error"] < 1e-9
    assert s["solver_details"]["n_modes"] >= 5


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, extra, bracket, steps",
    [
        ("pristine", ["debond=[]"], ("stuck", "stuck"), 16),
        # frictionless clapping at the default soft normal penalty holds at the default
        # 16 steps per sample (balance 0.16 %)
        ("frictionless", [DEBOND, "contact.mu=0"], ("open", "sliding"), 16),
        # at the element-scale penalty 0.1 its closings last ~2 us: at 16 steps the
        # balance fails (43 %), and the run starts again at 32 (0.6-1.9 % there, moving with
        # round-off: docs/reduced.md; above solver.max_energy_error it would halve again)
        ("frictionless-stiff", [DEBOND, "contact.mu=0", "contact.penalty_scale=0.1"],
         ("open", "sliding"), 32),
        ("stuck", [DEBOND, "contact.mu=5", "contact.clamping_pressure_mpa=1"], ("stuck", "stuck"),
         16),
    ],
)
def test_sweep_frf_peaks_match_linear_limits(tmp_path, name, extra, bracket, steps):
    """As tests/test_run.py for the explicit solver: the peaks of each case at its limits (1 %)."""
    cfg = case_config("pristine", SHORT + extra + RED + sweep(0.15, 200, 4000))
    lim = limits(cfg)
    labels = ["B1", "B2"] + (["T1"] if name == "pristine" else [])
    lo, hi = lim[bracket[0]], lim[bracket[1]]
    s = run(cfg, tmp_path / name, progress=False, analyze=False).summary
    # 32: the balance check halved the step (at least once)
    assert s["steps_per_sample"] in ((steps,) if steps == 16 else (32, 64))
    assert s["solver_details"]["configured_steps_per_sample"] == 16
    # a halved run holds the run's own limit (its unresolved closings are chaotic
    # events: 0.6-1.9 % at 32 steps); the rest < 0.5 %
    limit = cfg.solver.max_energy_error if steps == 32 else 0.005
    assert s["energy_balance_error"] < limit
    peaks = frf_peaks(tmp_path / name / "results.h5", [0.5 * (lo[k] + hi[k]) for k in labels])
    for lab, fp in zip(labels, peaks, strict=True):
        assert lo[lab] * 0.99 < fp < hi[lab] * 1.01, (lab, fp, lo[lab], hi[lab])
        if name != "pristine":
            other = lim["open"] if bracket[0] == "stuck" else lim["stuck"]
            assert abs(fp / other[lab] - 1) > 0.02, (lab, fp, other[lab])


def test_energy_balance_default_transverse_case(tmp_path):
    """Default mesh and debond, short sweep through the first kHz: balance < 0.5 %."""
    cfg = case_config("transverse-20", RED + sweep(0.01, 5, 5000))
    s = run(cfg, tmp_path / "t20", progress=False, analyze=False).summary
    assert s["energy_balance_error"] < 0.005
    assert s["fde_j"] > 0
    assert s["solver_details"]["unconverged_steps"] == 0


@pytest.mark.slow
def test_matches_the_explicit_solver_on_a_short_beam(tmp_path):
    """Short beam, 20 N sweep 300-3000 Hz: explicit and reduced, both with their defaults.

    The local modes of this short debonded sublaminate reach well above the
    default cut-off (0.75 x 12 kHz here), so the reduced model keeps modes to
    40 kHz, with the step that this needs (64 per sample: omega_max dt = 0.33).
    Measured (docs/reduced.md, error sources): FDE 14.17 mJ explicit (balance
    1.5e-6), 14.24 reduced (+0.5 %; +1.7 % at the default cut-off and step),
    load-point displacement rms difference 0.009 % (0.07 %).  With the explicit
    numerical damping (ratio 0.2) the explicit FDE is 14.01 mJ.  At the
    element-scale normal penalty 0.1 the undamped explicit scheme chattered
    (12.27 mJ, against 14.70 reduced): the comparison then needed the damping
    (14.78 mJ, 0.34 %).
    """
    base = SHORT + [DEBOND, "excitation.amplitude_n=20"] + sweep(0.04, 300, 3000)
    e = run(case_config("pristine", base), tmp_path / "explicit", progress=False,
            analyze=False).summary
    fine = ["solver.mode_cutoff_hz=40000", "solver.reduced_steps_per_sample=64"]
    red = base + fine + ['solver.kind="reduced"']
    r = run(case_config("pristine", red), tmp_path / "reduced", progress=False,
            analyze=False).summary
    assert e["fde_j"] > 1e-3
    assert r["fde_j"] == pytest.approx(e["fde_j"], rel=0.03)
    a = results.read(tmp_path / "explicit" / "results.h5", ["response/displacement"])
    b = results.read(tmp_path / "reduced" / "results.h5", ["response/displacement"])
    x, y = a["response/displacement"], b["response/displacement"]
    assert np.sqrt(np.mean((x - y) ** 2)) < 0.001 * np.sqrt(np.mean(x**2))


def test_chunks_checkpoint_and_reruns_are_bit_identical(tmp_path):
    """Two runs agree to the bit; a run split at a checkpoint equals one in a single go."""
    cfg = case_config("pristine", SHORT + [DEBOND, "excitation.amplitude_n=20"] + RED
                      + sweep(0.01, 300, 3000))
    model = build_model(cfg)
    p1, p2 = reduced.prepare(cfg, model), reduced.prepare(cfg, model)
    np.testing.assert_array_equal(p1.ops.d_y, p2.ops.d_y)
    s1 = reduced.initial_state(model, p1)
    whole = reduced.advance(p1, s1, p1.grid.n_samples).buffers
    s2 = reduced.initial_state(model, p2)
    first = reduced.advance(p2, s2, 77).buffers
    checkpoint.save(tmp_path / "ck.npz", s2, "h")
    s3 = checkpoint.load(tmp_path / "ck.npz", "h", reduced.ReducedState)
    rest = reduced.advance(p2, s3, p2.grid.n_samples).buffers
    for name in schema.Buffers._fields:
        joined = np.concatenate([getattr(first, name), getattr(rest, name)])
        np.testing.assert_array_equal(getattr(whole, name), joined, err_msg=name)
    assert whole.energy[-1, schema.FRICTION] > 0  # something slipped


@pytest.mark.parametrize(("slip", "length_m"), [("1e-6", 1e-9), ("0.025", 1e-8)])
def test_newton_tolerance_scales_with_the_elastic_slip_up_to_10_nm(slip, length_m):
    """max |r| < newton_tolerance x min(gamma_crit, 10 nm): a 1-nm elastic slip
    tightens it; the paper's 25 um does not loosen it (the normal rows' scale)."""
    cfg = case_config("pristine", SHORT + [DEBOND] + RED + [f"contact.elastic_slip_mm={slip}"])
    p = reduced.prepare(cfg, build_model(cfg))
    assert p.contact.gamma_crit == pytest.approx(float(slip) * 1e-3)
    assert p.opts.tol == pytest.approx(cfg.solver.newton_tolerance * length_m, rel=1e-12)
