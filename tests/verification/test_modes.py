"""Verification of the modal analysis against beam theory and between interface limits.

Measured on the default 60 x 6 x [1, 2] mesh (L = 300, W = 30, H = 6 mm):

=====  ===========  ===========  =========
mode   closed form  FE (Hz)      FE / ref
=====  ===========  ===========  =========
B1     53.788 (EB)  54.140       1.00655
B2     337.085      338.632      1.00459
B3     943.848      946.222      1.00251
T1     946.49 (SV)  956.15       1.01020
=====  ===========  ===========  =========

EB is Euler-Bernoulli with the beam modulus E.  A wide beam (b/h = 5) sits
between the beam (E) and plate (E / (1 - nu^2)) limits: frequency ratio at
most 1 / sqrt(1 - nu^2) = 1.0483.  The FE ratio falls from B1 to B3 because
shear flexibility and rotary inertia (Timoshenko, L/h = 50: about
-(beta_n r)^2 (1 + E / (k G)) / 2, i.e. -0.02 % at B1, -0.4 % at B3) act
against the plate stiffening (~ +0.5 %).  On the 4x refined mesh
(benchmarks/mesh_convergence.py) the ratios are 1.0053, 1.0033, 1.0009: the
default mesh is 0.12-0.16 % stiff in bending.

SV is Saint-Venant torsion with the series torsion constant; the clamp's
warping restraint stiffens T1: +1.0 % on the default mesh, +2.2 % on the 4x
mesh (967.30 Hz).  T1 converges from *below*: the row-sum lumped mass puts
the section mass on the nodes and overestimates the polar inertia by
2 (dy / W)^2 ~ 6 % with 6 elements across the width (1.5 % at 2x, 0.7 % at 3x).
"""

from __future__ import annotations

import numpy as np
import pytest

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.modes import constraint_basis, frequency_shifts, solve_modes

L, W, H = 0.3, 0.03, 0.006
E, RHO, NU = 69e9, 2766.0, 0.3
BETA_L = {"B1": 1.8751040687, "B2": 4.6940911330, "B3": 7.8547574382}

#: FE / closed form on the default mesh (see the module docstring)
MEASURED = {"B1": 1.006549, "B2": 1.004590, "B3": 1.002514, "T1": 1.010205}


def euler_bernoulli_hz(label, b=W, h=H, length=L):
    I, A = b * h**3 / 12, b * h
    return BETA_L[label] ** 2 / (2 * np.pi * length**2) * np.sqrt(E * I / (RHO * A))


def torsion_constant_factor(aspect, terms=2000):
    """beta(b/h) of J = beta b h^3 for a solid b x h rectangle (b >= h), series solution.

    beta = (1/3) [1 - (192 / pi^5) (h / b) sum_{n odd} tanh(n pi b / (2 h)) / n^5]
    """
    n = np.arange(1, 2 * terms, 2, dtype=float)
    s = np.sum(np.tanh(n * np.pi * aspect / 2) / n**5)
    return (1.0 - 192.0 / np.pi**5 / aspect * s) / 3.0


def saint_venant_hz(b=W, h=H, length=L):
    """First torsion mode of a clamped-free bar: f = (1 / 4L) sqrt(G J / (rho I_p))."""
    G = E / (2 * (1 + NU))
    J = torsion_constant_factor(b / h) * b * h**3
    Ip = b * h * (b**2 + h**2) / 12
    return np.sqrt(G * J / (RHO * Ip)) / (4 * length)


@pytest.fixture(scope="module")
def pristine():
    model = build_model(case_config("pristine"))
    return model, solve_modes(model, 10)


@pytest.fixture(scope="module")
def transverse():
    model = build_model(case_config("transverse-20"))
    return model, solve_modes(model, 10, "stuck"), solve_modes(model, 12, "open")


def test_torsion_constant_series():
    # limits: beta -> 1/3 for a thin strip, beta(1) = 0.1406 (square, 0.140577 exactly)
    assert torsion_constant_factor(1.0) == pytest.approx(0.140577, abs=2e-6)
    assert torsion_constant_factor(1e4) == pytest.approx(1 / 3, rel=1e-3)
    # b/h = 5 -> 0.2913 (thin-strip estimate 1/3 (1 - 0.630 h/b) = 0.2913)
    assert torsion_constant_factor(5.0) == pytest.approx((1 - 0.63025 / 5) / 3, rel=1e-4)


def test_pristine_labels(pristine):
    _, res = pristine
    assert res.labels[:5] == ["B1", "L1", "B2", "B3", "T1"]
    assert np.all(np.diff(res.frequencies_hz) > 0)


@pytest.mark.parametrize("label", ["B1", "B2", "B3"])
def test_bending_against_euler_bernoulli(pristine, label):
    _, res = pristine
    ratio = res.by_label()[label] / euler_bernoulli_hz(label)
    # physical band: stiffer than a beam, softer than a plate strip
    assert 1.0 < ratio < 1.0 / np.sqrt(1 - NU**2)
    # measured band: a change of the element or mass of > 0.05 % is caught
    assert ratio == pytest.approx(MEASURED[label], abs=5e-4)


def test_bending_ratio_decreases_with_mode_number(pristine):
    _, res = pristine
    f = res.by_label()
    r = [f[k] / euler_bernoulli_hz(k) for k in ("B1", "B2", "B3")]
    assert r[0] > r[1] > r[2]


def test_lateral_mode_against_euler_bernoulli(pristine):
    """L1 bends about z (b/h swapped): the plate effect is absent and shear (L/b = 10)
    softens it by ~0.5 %."""
    _, res = pristine
    ratio = res.by_label()["L1"] / euler_bernoulli_hz("B1", b=H, h=W)
    assert 0.99 < ratio < 1.0
    assert ratio == pytest.approx(0.995296, abs=5e-4)


def test_torsion_against_saint_venant(pristine):
    _, res = pristine
    ratio = res.by_label()["T1"] / saint_venant_hz()
    assert 1.0 < ratio < 1.03  # warping restraint at the clamp stiffens (2.2 % converged)
    assert ratio == pytest.approx(MEASURED["T1"], abs=5e-4)


def test_mass_normalised_and_orthogonal(pristine):
    model, res = pristine
    phi = res.shapes
    PMP = phi.T @ (model.mass[:, None] * phi)
    np.testing.assert_allclose(PMP, np.eye(phi.shape[1]), atol=1e-9)
    PKP = phi.T @ (model.K @ phi)
    w2 = (2 * np.pi * res.frequencies_hz) ** 2
    np.testing.assert_allclose(np.diag(PKP), w2, rtol=1e-8)
    off = PKP - np.diag(np.diag(PKP))
    assert np.abs(off).max() < 1e-8 * w2.max()
    # the clamp holds: shapes vanish on the fixed dofs
    assert np.abs(phi[model.fixed_dofs]).max() == 0.0


def test_residual_of_eigenpairs(pristine):
    model, res = pristine
    free = model.free_dofs
    w2 = (2 * np.pi * res.frequencies_hz) ** 2
    phi = res.shapes
    r = (model.K @ phi)[free] - (model.mass[:, None] * phi)[free] * w2
    assert np.linalg.norm(r, axis=0).max() < 1e-8 * np.linalg.norm(
        (model.K @ phi)[free], axis=0
    ).max()


def test_stuck_matrices_equal_pristine(transverse):
    """In the stuck limit the reduced K and M are those of the pristine beam."""
    model, _, _ = transverse
    pm = build_model(case_config("transverse-20", ["debond=[]"]))
    T, Tp = constraint_basis(model, "stuck"), constraint_basis(pm, "stuck")
    assert T.shape == (model.n_dofs, pm.n_dofs - pm.fixed_dofs.size) == (T.shape[0], Tp.shape[1])
    Ks, Kp = T.T @ model.K @ T, Tp.T @ pm.K @ Tp
    assert abs(Ks - Kp).max() <= 1e-14 * abs(Kp).max()
    np.testing.assert_allclose(T.T @ model.mass, Tp.T @ pm.mass, rtol=1e-14)


def test_stuck_frequencies_equal_pristine(transverse, pristine):
    """Equal to round-off.  B1 is the most sensitive (cond(K) ~ 1e9): the ulp-level
    differences of the summed twin entries give ~1.6e-10 on B1, < 2e-11 on the others."""
    model, stuck, _ = transverse
    _, ref = pristine
    np.testing.assert_allclose(stuck.frequencies_hz, ref.frequencies_hz, rtol=1e-9)
    np.testing.assert_allclose(stuck.frequencies_hz[1:], ref.frequencies_hz[1:], rtol=1e-10)
    assert stuck.labels == ref.labels
    # twins move together in the stuck limit
    p = model.pairs
    u = stuck.shapes.reshape(-1, 3, stuck.shapes.shape[1])
    np.testing.assert_array_equal(u[p.lower], u[p.upper])


def test_open_never_stiffer_than_pristine(transverse, pristine):
    model, _, open_ = transverse
    _, ref = pristine
    f0, f1 = ref.by_label(), open_.by_label()
    common = [k for k in f0 if k in f1]
    assert {"B1", "L1", "B2", "B3", "T1"} <= set(common)
    # out-of-plane bending and torsion open the z-interface: never stiffer
    for k in common:
        if k[0] in "BT":
            assert f1[k] <= f0[k] * (1 + 1e-9), k
    # in-plane and axial modes barely open it; label by label they may move either way
    # by mode coupling (A1 +2.9e-7 measured), which no theorem forbids -- the sorted
    # spectrum below is what Rayleigh's principle bounds
    for k in common:
        assert f1[k] <= f0[k] * (1 + 1e-5), k
    assert f1["B3"] < 0.95 * f0["B3"]  # 882.9 vs 946.2 Hz
    assert f1["T1"] < 0.95 * f0["T1"]  # 872.0 vs 956.2 Hz
    # the open interface is a relaxation: sorted eigenvalues interlace (Rayleigh)
    n = len(ref.frequencies_hz)
    assert np.all(open_.frequencies_hz[:n] <= ref.frequencies_hz * (1 + 1e-9))
    # twins separate in the open limit (T1 opens the debond)
    p = model.pairs
    i = open_.labels.index("T1")
    u = open_.shapes[:, i].reshape(-1, 3)
    assert np.abs(u[p.upper] - u[p.lower]).max() > 1e-3 * np.abs(u).max()


def test_frequency_shifts(transverse):
    _, stuck, open_ = transverse
    s = frequency_shifts(stuck, open_)
    assert all(v <= 1e-9 for k, v in s.items() if k[0] in "BT")
    assert all(v <= 1e-5 for v in s.values())
    assert s["T1"] == pytest.approx(871.97 / 956.15 - 1, abs=1e-4)
    assert abs(s["L1"]) < 1e-6  # in-plane bending does not open a z-interface


def test_unknown_limit_refused(transverse):
    model, _, _ = transverse
    with pytest.raises(ValueError, match="limit"):
        solve_modes(model, 2, limit="glued")
