"""Slip damping of a two-layer cantilever against Goodman & Klumpp's closed form.

Reduced version of benchmarks/goodman_klumpp.py (derivation: docs/goodman_klumpp.md).
Two identical layers h = 2 mm, b = 10 mm, L = 100 mm, bonded only at the
clamp, pressed together by a uniform pressure p, friction mu = 0.5, tip force
P0 sin(2 pi f t) with P0 = 10 N split P/2 + P/2 onto the two layers.  Beam
theory gives the loss per cycle

    D(p) = P_cr (P0 - P_cr) L^3 / (2 E I1),   P_cr = 4 mu p b h / 3,   I1 = b h^3 / 12,

largest at p_opt = 3 P0 / (8 mu b h) (P_cr = P0 / 2).  Coarse, fast set-up:
25 x 2 x [1, 1] elements, f = 10 Hz (B1 = 161 Hz slipping), alpha = 800 / s,
friction work over the steady cycle [T/2, 3T/2].  The full benchmark agrees to
< 0.5 %; this one is within ~0.5 % too, the tolerance is 10 %.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from slipdamp.config import case_config
from slipdamp.model import build_model
from slipdamp.record import schema
from slipdamp.solver.explicit import advance, initial_state, prepare

pytestmark = pytest.mark.slow

L, B, H = 0.100, 0.010, 0.002  # m; H is one layer
E, MU, P0 = 69e9, 0.5, 10.0
FREQ = 10.0
P_OPT = 3.0 * P0 / (8.0 * MU * B * H)  # 0.375 MPa


def closed_form_loss(p: float) -> float:
    """Goodman-Klumpp energy loss per cycle (J) at clamping pressure p (Pa)."""
    pc = 4.0 * MU * p * B * H / 3.0
    return max(pc * (P0 - pc), 0.0) * L**3 / (2.0 * E * B * H**3 / 12.0)


def fe_loss(p: float) -> float:
    """slipdamp's friction work over one steady cycle (J) at clamping pressure p (Pa)."""
    ov = [
        "geometry.length_mm=100.0",
        "geometry.width_mm=10.0",
        "geometry.layers_mm=[2.0, 2.0]",
        "material.poisson_ratio=0.0",
        "mesh.nx=25",
        "mesh.ny=2",
        "mesh.nz_per_layer=[1, 1]",
        "debond=[{interface = 1, x_mm = [0.0, 100.0], y_mm = [0.0, 10.0]}]",
        f"contact.mu={MU}",
        "contact.elastic_slip_mm=1e-4",
        f"contact.clamping_pressure_mpa={p / 1e6!r}",
        "excitation.kind='harmonic'",
        f"excitation.frequency_hz={FREQ}",
        f"excitation.amplitude_n={P0}",
        "excitation.f_end_hz=500.0",
        f"excitation.duration_s={1.5 / FREQ}",
        "excitation.point_mm=[100.0, 5.0, 4.0]",
        "output.sample_rate_hz=2000.0",
        "solver.rayleigh_alpha_per_s=800.0",
    ]
    cfg = case_config("pristine", ov)
    model = build_model(cfg)
    problem = prepare(cfg, model)
    # the tip force goes P/2 to each layer: z dofs of both twins of the tip pair at (L, W/2)
    X = model.mesh.nodes[model.pairs.lower]
    k = np.flatnonzero(np.isclose(X[:, 0], L) & np.isclose(X[:, 1], B / 2))[0]
    lo, up = model.pairs.lower[k], model.pairs.upper[k]
    load = problem.load._replace(
        dofs=np.array([3 * lo + 2, 3 * up + 2, 3 * up + 2]),
        direction=np.array([0.5, 0.5, 0.0]),
    )
    problem = dataclasses.replace(problem, load=load)
    state = initial_state(model, problem)
    rec = advance(problem, state, problem.grid.n_samples).buffers
    fs = problem.grid.sample_rate
    i0, i1 = round(0.5 / FREQ * fs), round(1.5 / FREQ * fs)
    fde = rec.energy[:, schema.FRICTION]
    return float(fde[i1] - fde[i0])


@pytest.fixture(scope="module")
def losses() -> dict[float, float]:
    return {k: fe_loss(k * P_OPT) for k in (1.0, 1.6)}


def test_closed_form_optimum():
    d = np.array([closed_form_loss(k * P_OPT) for k in (0.0, 0.5, 0.99, 1.0, 1.01, 1.5, 2.0)])
    # no friction force at p = 0, no slip at p >= 2 p_opt (P_cr >= P0)
    assert d[0] == 0.0 and d[-1] == pytest.approx(0.0, abs=1e-12)
    assert d[3] == pytest.approx(3.0 * P0**2 * L**3 / (2.0 * E * B * H**3))
    assert d[3] >= d.max() - 1e-15
    assert d[1] == pytest.approx(d[5])  # parabola symmetric about p_opt


@pytest.mark.parametrize("k", [1.0, 1.6])
def test_fe_loss_matches_closed_form(losses, k):
    assert losses[k] == pytest.approx(closed_form_loss(k * P_OPT), rel=0.10)


def test_loss_lower_above_optimum(losses):
    # closed form: D(1.6 p_opt) = 0.64 D_max
    assert losses[1.6] < 0.8 * losses[1.0]
