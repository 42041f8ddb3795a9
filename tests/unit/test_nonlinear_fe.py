"""The FE model reduced to a frequency-domain System (nonlinear/fe.py).

On the 100-mm test beam with its 50-mm debond (27 pairs): the reduction is exact
for the open modes below the cut-off, its stuck modes are those of the full FE
model with the linearised pair springs, and they lie within 1 % of slipdamp's
bonded limit for B1 (the finite penalties: 0.6 % below at 0.01 MPa).  Its damping
is the transient solvers' (solver/damping.py): Rayleigh, per layer and global, and
the modal damping ratios.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from helpers import DEBOND, SHORT
from scipy.sparse.linalg import eigsh

from slipdamp.config import case_config
from slipdamp.errors import InputError
from slipdamp.model import build_model
from slipdamp.nonlinear import epmc
from slipdamp.nonlinear.fe import (
    default_amplitudes,
    fe_system,
    mode_index,
    stuck_mode_labels,
)
from slipdamp.solver.damping import damping_matrix, layer_rayleigh, modal_rayleigh, model_layers
from slipdamp.solver.reduced.problem import initial_state, open_modes, prepare

CLAMPED = [*SHORT, DEBOND, "contact.clamping_pressure_mpa=0.01"]


@pytest.fixture(scope="module")
def clamped():
    cfg = case_config("pristine", CLAMPED)
    model = build_model(cfg)
    return cfg, model, fe_system(cfg, model)


def _frequencies(K, M):
    return np.sqrt(np.maximum(sla.eigh(K, M, eigvals_only=True), 0.0)) / (2 * np.pi)


@pytest.mark.parametrize("extra", [[], ["excitation.gravity_m_s2=9.81"]])
def test_the_reduction_is_exact_for_the_open_modes(clamped, extra):
    cfg, model, fe = clamped
    if extra:  # gravity gives f_0 a coordinate of its own
        cfg = case_config("pristine", CLAMPED + extra)
        fe = fe_system(cfg, model, references=False)
        assert fe.static_index == fe.n - 1
    else:  # a clamping pressure alone is a combination of the pair forces
        assert fe.static_index is None
    f = _frequencies(fe.system.K, fe.system.M)
    n_m = fe.n_modes
    assert n_m >= 4
    np.testing.assert_allclose(f[:n_m], fe.open_frequencies_hz, rtol=1e-7)
    assert f[n_m] > fe.cutoff_hz
    # the outputs are exact: P^T T = [0, I] on the pair and load rows
    u = fe.displacement(np.eye(fe.n)[:, fe.load_index])
    assert u[3 * model.load_node: 3 * model.load_node + 3] @ model.load_direction == (
        pytest.approx(1.0, abs=1e-9)
    )


def test_static_equilibrium_is_that_of_the_reduced_solver(clamped):
    cfg, model, fe = clamped
    pc = fe.pair_coordinates()
    assert pc.shape == (fe.n_pairs, 3) == (27, 3)
    assert fe.labels[pc[0, 0]] == "pair0.g_n" and fe.labels[fe.load_index] == "u_load"
    x0, _, _ = fe.system.static_equilibrium()
    g = x0[pc]
    assert np.all(g[:, 0] < 0)  # the clamping pressure closes every pair
    # slipdamp's transient solver starts from the same state (to its Newton tolerance)
    problem = prepare(cfg, model)
    y = initial_state(model, problem).arrays.y
    np.testing.assert_allclose(g, y[: 3 * fe.n_pairs].reshape(-1, 3), rtol=0, atol=3e-11)
    assert x0[fe.load_index] == pytest.approx(y[3 * fe.n_pairs], rel=1e-4)


def test_stuck_modes_are_those_of_the_full_model_with_the_pair_springs(clamped):
    cfg, model, fe = clamped
    system, e = fe.system, fe.system.elements[0]
    x0, states, _ = system.static_equilibrium()
    u0 = (e.Q @ x0).reshape(-1, 3)
    f_u = e.step(u0, e.stick_state(u0, states[0])).f_u
    iface = fe.contact.interface(model)
    rows, cols, vals = [], [], []
    for p in range(fe.n_pairs):
        R = np.vstack([iface.normal[p], iface.t1[p], iface.t2[p]])
        B = np.hstack([-R, R])  # (g_N, g_T1, g_T2) from (u_lower, u_upper)
        dofs = np.r_[3 * iface.lower[p] + np.arange(3), 3 * iface.upper[p] + np.arange(3)]
        k = B.T @ (0.5 * (f_u[p] + f_u[p].T)) @ B
        rows.append(np.repeat(dofs, 6))
        cols.append(np.tile(dofs, 6))
        vals.append(k.ravel())
    n = model.n_dofs
    springs = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                            shape=(n, n))
    free = model.free_dofs
    K = (model.K + springs)[free][:, free].tocsc()
    w2 = eigsh(K, k=4, M=sp.diags(model.mass[free]).tocsc(), sigma=-(2 * np.pi) ** 2,
               which="LM", v0=np.ones(free.size), return_eigenvectors=False)
    full = np.sort(np.sqrt(w2)) / (2 * np.pi)
    reduced = system.stuck_modes().omega[:4] / (2 * np.pi)
    np.testing.assert_allclose(reduced, full, rtol=2e-4)


def test_stuck_b1_within_one_percent_of_the_bonded_limit(clamped):
    cfg, model, fe = clamped
    labels = stuck_mode_labels(fe, model)
    assert labels[0] == "B1" and {"B1", "T1", "L1", "B2"} <= set(labels)
    i = mode_index(fe, model, "B1")
    f_stuck = fe.system.stuck_modes().omega[i] / (2 * np.pi)
    bonded, open_ = fe.bonded_limit_hz["B1"], fe.open_limit_hz["B1"]
    # the finite penalties: 0.6 % below the bonded beam, far above the open one
    assert abs(f_stuck / bonded - 1) < 0.01
    assert f_stuck / bonded - 1 == pytest.approx(-0.0062, abs=0.001)
    assert f_stuck > open_ + 0.8 * (bonded - open_)


def test_mode_index_names_the_labels_there_are(clamped):
    cfg, model, fe = clamped
    with pytest.raises(ValueError, match="'B9'.*there are B1"):
        mode_index(fe, model, "B9")


def test_default_amplitudes_span_stick_to_slip(clamped):
    cfg, model, fe = clamped
    i = mode_index(fe, model, "B1")
    a = default_amplitudes(fe, i, levels=5)
    phi = fe.system.stuck_modes().shapes[:, i]
    pc = fe.pair_coordinates()
    t = np.hypot(phi[pc[:, 1]], phi[pc[:, 2]]).max()
    assert a.size == 5 and np.all(np.diff(a) > 0)
    assert a[0] * t == pytest.approx(0.01 * fe.contact.gamma_crit)
    assert 100 * a[0] <= a[-1] <= 100 * fe.contact.gamma_crit / t * (1 + 1e-12)


def test_pristine_and_open_interface_models():
    cfg = case_config("pristine", SHORT)
    with pytest.raises(ValueError, match="no contact pairs"):
        fe_system(cfg)
    cfg = case_config("pristine", [*SHORT, DEBOND])
    fe = fe_system(cfg, references=False)
    # no clamping: the unloaded pairs are open, the stuck modes are the open ones
    f = fe.system.stuck_modes().omega[: fe.n_modes] / (2 * np.pi)
    np.testing.assert_allclose(f, fe.open_frequencies_hz, rtol=1e-7)
    assert fe.system.C is None


# ------------------------------------------------ the material damping of the run
#: per-layer Rayleigh coefficients of the 2 + 4 mm beam (as tests/verification/
#: test_material_damping.py) and modal damping ratios of the first kept modes
LAYER_ALPHA, LAYER_BETA = [10.0, 30.0], [3.0e-8, 1.0e-7]
RATIOS = [0.001, 0.002, 0.003]


def _damped(system, k):
    """|lambda| (rad/s) and zeta = -Re lambda / |lambda| of the ``k`` lowest complex modes
    of M x'' + C x' + K_T x = 0, K_T the tangent at the static equilibrium."""
    n = system.n
    _, _, KT = system.static_equilibrium()
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-KT, -system.C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), system.M]])
    lam = sla.eigvals(A, B)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))][:k]
    return np.abs(lam), -lam.real / np.abs(lam)


@pytest.mark.slow
def test_rayleigh_and_modal_ratios_give_the_closed_form_damping():
    """Unclamped (the pairs open at rest, the tangent is the open structure's), global
    Rayleigh a, b and modal ratios: every kept mode's complex eigenvalue has
    zeta_i = a / (2 w_i) + b w_i / 2 + zeta_i (given), the reduced solver's c_i / (2 w_i).
    The bound 1e-6 relative: the kept frequencies are those of the FE model to 1e-7."""
    a, b = 20.0, 2.0e-7
    cfg = case_config("pristine", [*SHORT, DEBOND, 'solver.kind="reduced"',
                                   f"solver.rayleigh_alpha_per_s={a}",
                                   f"solver.rayleigh_beta_s={b}",
                                   f"solver.modal_damping_ratio={RATIOS}"])
    model = build_model(cfg)
    fe = fe_system(cfg, model, references=False)
    w0 = 2 * np.pi * fe.open_frequencies_hz
    given = np.r_[RATIOS, np.full(fe.n_modes - len(RATIOS), RATIOS[-1])]
    w, zeta = _damped(fe.system, fe.n_modes)
    np.testing.assert_allclose(w, w0, rtol=1e-6)
    np.testing.assert_allclose(zeta, a / (2 * w0) + b * w0 / 2 + given, rtol=1e-6)
    # equal per-layer coefficients are the global Rayleigh damping bit for bit
    lay = case_config("pristine", [*SHORT, DEBOND, f"material.rayleigh_alpha_per_s={[a, a]}",
                                   f"material.rayleigh_beta_s={[b, b]}"])
    glob = case_config("pristine", [*SHORT, DEBOND, f"solver.rayleigh_alpha_per_s={a}",
                                    f"solver.rayleigh_beta_s={b}"])
    C_lay = fe_system(lay, model, references=False).system.C
    assert np.array_equal(C_lay, fe_system(glob, model, references=False).system.C)
    # a list longer than the kept modes is refused, naming the key and the cut-off
    long = case_config("pristine", [*SHORT, DEBOND, 'solver.kind="reduced"',
                                    f"solver.modal_damping_ratio={[0.01] * 40}"])
    with pytest.raises(InputError, match=r"solver.modal_damping_ratio.*--cutoff-hz"):
        fe_system(long, model, references=False)


def test_per_layer_rayleigh_is_the_transient_solvers_c():
    """Per-layer Rayleigh damping: the kept modes' block of the System's C is
    Phi^T C Phi of the FE damping matrix the explicit solver steps with (1e-10 of its
    largest entry: the reduction's round-off), its diagonal the reduced solver's
    c_i = phi_i^T C phi_i (modal_rayleigh)."""
    cfg = case_config("pristine", [*SHORT, DEBOND, f"material.rayleigh_alpha_per_s={LAYER_ALPHA}",
                                   f"material.rayleigh_beta_s={LAYER_BETA}"])
    model = build_model(cfg)
    fe = fe_system(cfg, model, references=False)
    lr = layer_rayleigh(cfg, model_layers(model))
    w2, phi = open_modes(model, fe.cutoff_hz)
    c_full = phi.T @ np.asarray(damping_matrix(model, lr) @ phi)
    X = fe.system.stuck_modes().shapes[:, : fe.n_modes]  # the open modes (unclamped)
    X = X * np.sign(np.einsum("ij,ij->j", fe.T @ X, phi))
    c_sys = X.T @ fe.system.C @ X
    assert np.abs(c_sys - c_full).max() < 1e-10 * np.abs(c_full).max()
    # the layers differ, so C couples the modes (what a diagonal modal damping leaves out)
    assert np.abs(c_full - np.diag(np.diag(c_full))).max() > 0.01 * np.abs(c_full).max()
    np.testing.assert_allclose(np.diag(c_sys), modal_rayleigh(model, lr, w2, phi), rtol=1e-10)


@pytest.mark.slow
def test_epmc_at_stick_rings_at_the_mass_proportional_damping(clamped):
    """Clamped (the pairs stuck), per-layer alpha = [a, a]: at an amplitude well inside
    the elastic slip, EPMC's B1 damping ratio is a / (2 w_B1), the closed form of
    mass-proportional damping for any mode shape (to 1e-5: the Newton tolerance and
    the friction's dissipation, nil in stick)."""
    a = 20.0
    cfg = case_config("pristine", CLAMPED + [f"material.rayleigh_alpha_per_s={[a, a]}"])
    _, model, _ = clamped
    fe = fe_system(cfg, model, references=False)
    i = mode_index(fe, model, "B1")
    bb = epmc(fe.system, mode=i, amplitudes=default_amplitudes(fe, i, levels=5)[:1],
              harmonics=1)
    assert bb.converged.all()
    assert bb.zeta[0] == pytest.approx(a / (2 * bb.stuck_omega), rel=1e-5)
    assert bb.omega[0] == pytest.approx(bb.stuck_omega, rel=1e-5)
