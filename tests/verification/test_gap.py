"""Interfaces as they are: initial gaps per debond, normal laws from surface physics,
Mindlin's stick stiffness (docs/contact.md, "Initial gaps", "Normal laws").

* gaps: every form of ``[[debond]] gap_mm`` / ``gap_table`` gives the pairs the
  value of its closed form at their positions;
* normal laws: ABAQUS's exponential form written out independently; the rough
  law against a quadrature of the Greenwood-Williamson integral and against
  their closed form (the ratio is the regularised incomplete gamma function);
  each law's energy integrates its pressure; the normal work of a closed normal
  cycle through the compiled law is zero to round-off;
* Mindlin: the ratio from the contact compliances of Johnson's Contact
  Mechanics; the stick stiffness and elastic slip it gives;
* tangents: pair_tangent against central differences of pair_law, every law;
* transients: a gap larger than the motion is the open limit (no contact work
  at all, FRF peaks at the open-limit frequencies); a gap closed by a clamping
  pressure, or by the motion, does work.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import DEBOND, SHORT, frf_peaks, limits, sweep
from scipy.integrate import quad
from scipy.special import gammainc

from slipdamp.config import case_config, config_hash, to_toml
from slipdamp.contact.law import (
    FDE,
    N_WORK,
    NORMAL_WORK,
    FrictionLaw,
    Interface,
    PairConstants,
    book_work,
    contact_step,
    pair_history,
    pair_law,
    pair_tangent,
    pair_values,
    penalty_energy,
    tangent_basis,
)
from slipdamp.contact.normal import (
    EXPONENTIAL,
    LINEAR_LAW,
    SUMMIT_TOP_SIGMAS,
    exponential_law,
    greenwood_williamson_pressure,
    normal_energy,
    normal_response,
    opening_overclosure,
    rough_law,
    tangent_at_pressure,
)
from slipdamp.contact.parameters import contact_parameters, mindlin_ratio
from slipdamp.contact.states import OPEN, SLIP, STICK
from slipdamp.jobs.run import run
from slipdamp.model import build_model
from slipdamp.modes import solve_modes
from slipdamp.nonlinear.fe import fe_system
from slipdamp.record import results, schema
from slipdamp.solver import get_solver, reduced
from slipdamp.solver.explicit.stability import contact_springs

E, H_ELEM = 69e9, 2e-3  # the default beam's modulus and element height at the interface
K_MAX = 0.1 * E / H_ELEM
EXP = exponential_law(1.0e4, 1.0e-6, K_MAX)  # p0 = 0.01 MPa at zero clearance, c0 = 1 um
E_STAR = E / (2 * (1 - 0.3**2))
ROUGH_ARGS = (1.0e-6, 1.0e9, 40e-6, E_STAR)  # sigma 1 um, 1000 / mm^2, R 40 um
RGH = rough_law(*ROUGH_ARGS, K_MAX)
EPS_N = 0.001 * E / H_ELEM
#: every normal law, with an overclosure range that spans its onset, body and cap (m)
LAWS = {
    "linear": (LINEAR_LAW, -0.2e-6, 1.0e-6),
    "exponential": (EXP, -1.2e-6, 4.5e-6),
    "rough": (RGH, -0.1e-6, 0.5e-6),
}
#: the config keys of the two physical laws (the same laws as EXP and RGH)
EXP_KEYS = ['contact.normal_law="exponential"', "contact.clearance_um=1",
            "contact.pressure_at_contact_mpa=0.01"]
ROUGH_KEYS = ['contact.normal_law="rough"', "contact.rms_roughness_um=1",
              "contact.asperity_density_per_mm2=1000", "contact.asperity_radius_um=40"]


# ------------------------------------------------------------------- 1. gap forms

def _pair_xy(model):
    return model.mesh.nodes[model.pairs.lower, :2] * 1e3


def test_no_gap_is_zero_and_leaves_the_config_as_it_was():
    cfg = case_config("transverse-20")
    assert np.all(build_model(cfg).pairs.gap == 0.0)
    assert "gap" not in to_toml(cfg) and "normal_law" not in to_toml(cfg)
    assert "tangential_stiffness" not in to_toml(cfg)
    # the same hash as a config that never had these keys (the contract of docs/config.md)
    explicit = case_config("transverse-20", ['contact.normal_law="linear"',
                                             'contact.tangential_stiffness="elastic_slip"'])
    assert config_hash(explicit) == config_hash(cfg)


@pytest.mark.parametrize("form", ["uniform", "linear", "bilinear", "table"])
def test_gap_forms_at_the_pairs(form):
    """Each form's closed form at the pair positions (mm in, m out)."""
    x0, x1, y0, y1 = 120.0, 180.0, 0.0, 30.0
    spec = {
        "uniform": "gap_mm=0.02",
        "linear": "gap_mm=[0.01, 0.04]",
        "bilinear": "gap_mm=[[0.0, 0.01], [0.02, 0.05]]",
        "table": "gap_table=[[120, 0, 0.0], [180, 0, 0.03], [120, 30, 0.01], [180, 30, 0.06]]",
    }[form]
    cfg = case_config("transverse-20", [f"debond.0.{spec.split('=')[0]}={spec.split('=', 1)[1]}"])
    model = build_model(cfg)
    x, y = _pair_xy(model).T
    s, t = (x - x0) / (x1 - x0), (y - y0) / (y1 - y0)
    expected = {
        "uniform": np.full(x.size, 0.02),
        "linear": 0.01 + 0.03 * s,
        "bilinear": 0.01 * (1 - s) * t + 0.02 * s * (1 - t) + 0.05 * s * t,
        # a plane through the first three corners on one Delaunay triangle, a plane through
        # the other three on the other: the table's four points are g = 0.03 s + 0.01 t +
        # 0.02 s t at the corners, and on each triangle the interpolant is linear
        "table": None,
    }[form]
    gap = model.pairs.gap * 1e3
    assert np.all(gap >= 0.0)
    if form != "table":
        np.testing.assert_allclose(gap, expected, rtol=1e-12, atol=1e-15)
        return
    # linear on each triangle: on the corners exact, and between the nearest bilinear
    # value and the plane of either triangle
    corners = {(120.0, 0.0): 0.0, (180.0, 0.0): 0.03, (120.0, 30.0): 0.01, (180.0, 30.0): 0.06}
    for (cx, cy), g in corners.items():
        at = (np.abs(x - cx) < 1e-9) & (np.abs(y - cy) < 1e-9)
        np.testing.assert_allclose(gap[at], g, atol=1e-15)
    planes = np.stack([0.03 * s + 0.01 * t, 0.03 * s + 0.01 * t + 0.02 * (s + t - 1),
                       0.03 * s + 0.01 * t + 0.02 * s, 0.03 * s + 0.01 * t + 0.02 * t])
    assert np.all(np.min(np.abs(planes - gap), axis=0) < 1e-12)


def test_abutting_debonds_keep_their_own_gaps():
    """Two rectangles on one interface: each pair takes its own rectangle's gap, the
    shared edge the first entry's."""
    cfg = case_config("pristine", [
        "debond=[{interface=1, x_mm=[100,150], y_mm=[0,30], gap_mm=0.01},"
        " {interface=1, x_mm=[150,200], y_mm=[0,30], gap_mm=0.03}]"])
    model = build_model(cfg)
    x = _pair_xy(model)[:, 0]
    gap = model.pairs.gap * 1e3
    np.testing.assert_allclose(gap[x <= 150.0 + 1e-9], 0.01, rtol=1e-12)
    np.testing.assert_allclose(gap[x > 150.0 + 1e-9], 0.03, rtol=1e-12)
    assert np.any(np.isclose(x, 150.0))  # the shared edge is debonded on both sides


# ------------------------------------------------------------- 2. the normal laws

def _abaqus_exponential(h, p0, c0):
    """ABAQUS's exponential pressure-overclosure, written out: 0 for h <= -c0."""
    x = h / c0 + 1.0
    return np.where(x > 0, p0 / (math.e - 1.0) * x * (np.exp(x) - 1.0), 0.0)


def test_exponential_law_is_abaqus_form_with_its_linear_continuation():
    p0, c0 = 1.0e4, 1.0e-6
    h = np.linspace(-1.5 * c0, 0.95 * EXP.h_max, 400)
    p = np.array([normal_response(v, EPS_N, EXP)[1] for v in h])
    np.testing.assert_allclose(p, _abaqus_exponential(h, p0, c0), rtol=1e-13, atol=1e-300)
    assert normal_response(-c0, EPS_N, EXP)[0] is False  # open at the clearance c0
    assert normal_response(0.0, EPS_N, EXP)[1] == pytest.approx(p0, rel=1e-15)
    # tangent at h = 0: p0 (2e - 1) / ((e - 1) c0)
    assert normal_response(0.0, EPS_N, EXP)[2] == pytest.approx(
        p0 * (2 * math.e - 1) / ((math.e - 1) * c0), rel=1e-14)
    # continuous, and C1, at h_max; linear with slope k_max beyond
    below = normal_response(EXP.h_max * (1 - 1e-12), EPS_N, EXP)
    above = normal_response(EXP.h_max * (1 + 1e-12), EPS_N, EXP)
    assert above[1] == pytest.approx(below[1], rel=1e-9)
    assert below[2] == pytest.approx(K_MAX, rel=1e-9) and above[2] == K_MAX
    far = normal_response(2 * EXP.h_max, EPS_N, EXP)
    assert far[1] == pytest.approx(EXP.p_max + K_MAX * EXP.h_max, rel=1e-14)


def _gw_quadrature(h, sigma, eta, radius, modulus):
    """Nominal pressure of the summits below z_top = 3 sigma at approach h past the top:
    sum of Hertz loads (4/3) E* R^1/2 w^3/2 over the exponential height density."""
    z_top = SUMMIT_TOP_SIGMAS * sigma
    d = z_top - h

    def load(z):
        return (eta / sigma) * math.exp(-z / sigma) * (4 / 3) * modulus * math.sqrt(
            radius) * (z - d) ** 1.5

    return quad(load, d, z_top, epsabs=0.0, epsrel=1e-12, limit=200)[0]


def test_rough_law_against_greenwood_williamson():
    sigma, eta, radius, modulus = ROUGH_ARGS
    law = rough_law(sigma, eta, radius, modulus, 1e30)  # no linear continuation in range
    for x in (1e-4, 0.01, 0.3, 1.0, 1.9, 2.1, 5.0, 12.0):
        h = x * sigma
        p = normal_response(h, EPS_N, law)[1]
        # the Greenwood-Williamson integral over the truncated summits, by quadrature
        assert p == pytest.approx(_gw_quadrature(h, *ROUGH_ARGS), rel=1e-9), x
        # and their closed form for all summits, times the regularised gamma P(5/2, x)
        d = SUMMIT_TOP_SIGMAS * sigma - h
        gw = greenwood_williamson_pressure(d, *ROUGH_ARGS)
        assert p == pytest.approx(gw * gammainc(2.5, x), rel=1e-12), x
    # far past first contact the law is GW's (the summits left out above z_top carry
    # 1.2e-11 of it at x = 30), and its stiffness p / sigma
    h = 30 * sigma
    _, p, k, _ = normal_response(h, EPS_N, law)
    assert p / greenwood_williamson_pressure(SUMMIT_TOP_SIGMAS * sigma - h, *ROUGH_ARGS) == (
        pytest.approx(1.0, rel=2e-11))
    assert k * sigma / p == pytest.approx(1.0, rel=1e-10)
    # near first contact: (2 / 5) C x^5/2, a few Hertz summits
    x = 1e-6
    assert normal_response(x * sigma, EPS_N, law)[1] == pytest.approx(
        0.4 * law.pressure * x**2.5, rel=1e-6)


@pytest.mark.parametrize("name", LAWS)
def test_energy_integrates_the_pressure_and_tangents_differentiate_it(name):
    law, lo, hi = LAWS[name]
    h = np.linspace(lo, hi, 37)
    for a, b in zip(h[:-1], h[1:], strict=True):
        ref = quad(lambda v: normal_response(v, EPS_N, law)[1], a, b, epsabs=0.0,
                   epsrel=1e-12)[0]
        de = normal_energy(b, EPS_N, law) - normal_energy(a, EPS_N, law)
        assert de == pytest.approx(ref, rel=1e-9, abs=1e-12 * normal_energy(hi, EPS_N, law))
    for v in h[1::3]:
        step = 1e-7 * (hi - lo)
        up, dn = normal_response(v + step, EPS_N, law), normal_response(v - step, EPS_N, law)
        closed, _, k, c = normal_response(v, EPS_N, law)
        if not (up[0] and dn[0]):
            continue
        assert k == pytest.approx((up[1] - dn[1]) / (2 * step), rel=1e-6)
        assert c == pytest.approx((up[2] - dn[2]) / (2 * step), rel=1e-5, abs=1e-6 * k / hi)


def _one_pair(normal_law, gap=0.0, mu=0.0, stick_ratio=0.0, eps_t_max=1e30):
    normal = np.array([[0.0, 0.0, 1.0]])
    t1, t2 = tangent_basis(normal)
    return Interface(
        lower=np.array([0], dtype=np.int64), upper=np.array([1], dtype=np.int64),
        area=np.array([2.5e-5]), normal=normal, t1=t1, t2=t2, eps_n=np.array([EPS_N]),
        eps_t_max=np.array([eps_t_max]),
        law=FrictionLaw(1e-8, mu, mu, 0.0, stick_ratio), gap=np.array([gap]),
        normal_law=normal_law,
    )


def _normal_cycle(iface, path):
    """Drive the pair's normal displacement along ``path`` (m); return the booked normal
    work (J), and the penalty energy at the start and the end (J)."""
    u, v, f = np.zeros(6), np.zeros(6), np.zeros(6)
    hist, now, speed = pair_history(1), pair_values(1), np.zeros(1)
    work, fde = np.zeros(N_WORK), np.zeros(1)
    energies = []
    for g in path:
        u[5] = g
        contact_step(u, v, iface, hist, f, now, speed)
        if not energies:  # the start: commit without booking
            hist.g_n[0], hist.f_n[0] = now.g_n[0], iface.area[0] * now.p_n[0]
        book_work(now, iface.area, hist, work, fde)
        energies.append(penalty_energy(now, iface))
    return work[NORMAL_WORK], energies[0], energies[-1], max(energies), work[FDE]


@pytest.mark.parametrize("name", LAWS)
def test_normal_work_of_a_closed_cycle_is_zero(name):
    """No friction: the compiled law's booked normal work over a closed path of g_N (out
    through the onset, the body and, for the nonlinear laws, the linear continuation,
    and back) is zero to round-off, and the stored energy returns to its start value."""
    law, lo, hi = LAWS[name]
    gap = 0.1e-6
    rng = np.random.default_rng(3)
    out = np.sort(rng.uniform(lo, hi, 500))
    path = np.concatenate([out, out[::-1]])
    w, e0, e1, e_max, fde = _normal_cycle(_one_pair(law, gap=gap), -(path) - gap)
    assert e_max > 0
    assert abs(w) <= 1e-13 * e_max
    assert e1 == pytest.approx(e0, abs=1e-14 * e_max)
    assert fde == 0.0
    if name == "linear":  # its kink at the onset makes the trapezoid error erratic
        return
    # a cycle that does not retrace its points: the trapezoid sum's error falls as dh^2
    errs = []
    for n in (200, 400):
        up = np.linspace(lo, hi, n)
        down = np.linspace(hi, lo, n + 1)[1:] + 0.5 * (hi - lo) / n * np.sin(np.arange(n))
        cyc = np.concatenate([up, np.clip(down, lo, hi), [lo]])
        errs.append(abs(_normal_cycle(_one_pair(law, gap=gap), -cyc - gap)[0]) / e_max)
    assert errs[1] < 0.5 * errs[0] or errs[1] < 1e-12


# ---------------------------------------------------------------- 3. Mindlin

@pytest.mark.parametrize("nu", [0.0, 0.25, 0.3, 0.45])
def test_mindlin_ratio_from_the_contact_compliances(nu):
    """k_N = 2 a E*, k_T = 8 a G* (Johnson, Contact Mechanics, Eqs 4.23, 7.43) for two
    bodies of modulus E, nu: 1/E* = 2 (1 - nu^2) / E, 1/G* = 2 (2 - nu) / G."""
    E_, a = 70e9, 1e-4
    G = E_ / (2 * (1 + nu))
    k_n = 2 * a * E_ / (2 * (1 - nu**2))
    k_t = 8 * a * G / (2 * (2 - nu))
    assert mindlin_ratio(nu) == pytest.approx(k_t / k_n, rel=1e-14)


@pytest.mark.parametrize("name", LAWS)
def test_mindlin_stick_stiffness_and_elastic_slip(name):
    law, lo, hi = LAWS[name]
    r, mu = mindlin_ratio(0.3), 0.5
    h = lo + 0.6 * (hi - lo)
    _, p, k, _ = normal_response(h, EPS_N, law)
    c = PairConstants(EPS_N, 1e30, 0.0)
    fl = FrictionLaw(1e-8, mu, mu, 0.0, r)
    # stick: tau = r k_N e, whatever the pressure
    e = 1e-3 * mu * p / (r * k)
    pn, t1, _, ge1, _, state, _, _ = pair_law(-h, e, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, c, fl, law)
    assert state == STICK and pn == p and t1 == pytest.approx(r * k * e, rel=1e-14)
    # slip: the elastic slip is mu p_N / (r k_N)
    pn, t1, _, ge1, _, state, _, _ = pair_law(-h, 10 * e / 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                              c, fl, law)
    assert state == SLIP and t1 == pytest.approx(mu * p, rel=1e-14)
    assert ge1 == pytest.approx(mu * p / (r * k), rel=1e-14)


def test_mindlin_from_the_config():
    cfg = case_config("transverse-20", ['contact.tangential_stiffness="mindlin"'])
    cp = contact_parameters(cfg, build_model(cfg))
    assert cp.law().stick_ratio == pytest.approx(1.4 / 1.7, rel=1e-15)
    plain = case_config("transverse-20")
    assert contact_parameters(plain, build_model(plain)).law().stick_ratio == 0.0


# --------------------------------------------------------------- 4. the tangents

@pytest.mark.parametrize("stick", ["elastic_slip", "mindlin"])
@pytest.mark.parametrize("name", LAWS)
def test_pair_tangent_matches_finite_differences(name, stick):
    """d(p_N, tau) / d(g_N, g_T) of pair_tangent against central differences of
    pair_law, in stick, slip and capped stick, with a gap."""
    law = LAWS[name][0]
    lo, hi = LAWS[name][1:]
    rng = np.random.default_rng(5)
    gap = 0.05e-6
    mu, gamma = 0.6, 5e-8
    ratio = mindlin_ratio(0.3) if stick == "mindlin" else 0.0
    seen = set()
    out = np.zeros((1, 3, 3))
    for trial in range(60):
        h = rng.uniform(lo + 0.35 * (hi - lo), lo + 0.95 * (hi - lo))
        _, p, k, _ = normal_response(h, EPS_N, law)
        kt = ratio * k if ratio else mu * p / gamma
        cap = kt * rng.choice([0.5, 2.0])  # below: capped; above: the free stiffness
        radius = mu * p / min(kt, cap)
        e = radius * rng.uniform(0.2, 3.0) * np.array([math.cos(trial), math.sin(trial)])
        x0 = np.array([-h - gap, rng.normal() * 1e-6 + e[0], rng.normal() * 1e-6 + e[1]])
        ge = rng.normal(size=2) * 1e-8
        gtp = x0[1:] - e + ge  # so that the trial elastic slip is e
        c = PairConstants(EPS_N, cap, gap)
        fl = FrictionLaw(gamma, mu, mu, 0.0, ratio)

        def f(x, c=c, fl=fl, ge=ge, gtp=gtp):
            r = pair_law(x[0], x[1], x[2], ge[0], ge[1], gtp[0], gtp[1], 0.0, c, fl, law)
            return np.array(r[:3]), r[5], r[6]

        f0, state, capped = f(x0)
        pair_tangent(x0[0], x0[1], x0[2], ge[0], ge[1], gtp[0], gtp[1], 0.0, c, fl, law,
                     out, 0)
        scale = np.array([1e-4 * (hi - lo), 1e-4 * radius, 1e-4 * radius])
        J = np.zeros((3, 3))
        ok = True
        for j in range(3):
            dx = np.zeros(3)
            dx[j] = scale[j]
            (fp, sp, cpd), (fm, sm, cm) = f(x0 + dx), f(x0 - dx)
            ok &= sp == sm == state and cpd == cm == capped
            J[:, j] = (fp - fm) / (2 * scale[j])
        if not ok:  # a switch within the step: not a point of differentiability
            continue
        seen.add((int(state), int(capped)))
        ref = np.abs(J).max(axis=1, keepdims=True)
        assert np.all(np.abs(out[0] - J) <= 1e-5 * ref + 1e-300), (state, capped, out[0], J)
    assert {(STICK, 0), (SLIP, 0), (STICK, 1)} <= seen


def test_stable_step_springs_use_the_largest_normal_stiffness():
    """The explicit stable step's normal springs: eps_N A (linear), k_max A otherwise."""
    base = case_config("pristine", SHORT + [DEBOND])
    exp_cfg = case_config("pristine", SHORT + [DEBOND, 'contact.normal_law="exponential"',
                                               "contact.clearance_um=1",
                                               "contact.pressure_at_contact_mpa=0.01"])
    for cfg in (base, exp_cfg):
        model = build_model(cfg)
        cp = contact_parameters(cfg, model)
        Kc = contact_springs(model, cp)
        z = 3 * model.pairs.lower + 2
        expected = cp.eps_n if cfg is base else np.full(z.size, cp.normal_law.k_max)
        np.testing.assert_allclose(Kc.diagonal()[z], expected * model.pairs.area, rtol=1e-15)
    assert cp.normal_law.kind == EXPONENTIAL
    # and every state's tangent lies below that bound
    h = np.linspace(-1e-6, 10 * cp.normal_law.h_max, 2000)
    k = [normal_response(v, 0.0, cp.normal_law)[2] for v in h]
    assert max(k) <= cp.normal_law.k_max * (1 + 1e-12)


@pytest.mark.parametrize("name", LAWS)
def test_tangent_at_pressure_inverts_the_law(name):
    """tangent_at_pressure(p(h)) = k(h) at every closed overclosure of the law's range
    (1e-9: h is solved to 1e-15 of the law's length, and h >= 1e-3 length keeps k's
    relative sensitivity to h below 1e3), k_max at the cap, 0 (linear: eps_N) at p = 0."""
    law, lo, hi = LAWS[name]
    h = np.linspace(lo, hi, 301)
    resp = np.array([normal_response(v, EPS_N, law) for v in h])
    closed, p, k = resp[:, 0].astype(bool), resp[:, 1], resp[:, 2]
    if law.length:  # away from the onset, where k -> 0
        closed &= h > opening_overclosure(law) + 1e-3 * law.length
    eps = np.full(p.size, EPS_N)
    np.testing.assert_allclose(tangent_at_pressure(law, eps, p)[closed], k[closed], rtol=1e-9)
    zero = tangent_at_pressure(law, eps[:2], np.array([0.0, 2.0 * (law.p_max or 1.0)]))
    expected = [EPS_N, EPS_N] if law is LINEAR_LAW else [0.0, law.k_max]
    np.testing.assert_array_equal(zero, expected)


@pytest.mark.slow
@pytest.mark.parametrize("laws", [("linear", []), ("exponential", EXP_KEYS),
                                  ("rough", ROUGH_KEYS)], ids=lambda v: v[0])
def test_summary_reports_the_normal_stiffness_of_its_law(tmp_path, laws):
    """summary.json of a clamped run (0.05 MPa, reduced solver): ``normal_law``, the
    largest tangent (eps_N of the linear law, the cap k_max of the others) and the range
    of the pairs' tangents at t = 0, against k(h) of the law at the overclosures of the
    solver's own initial state (1e-6: the recorded pressures are float32)."""
    name, keys = laws
    cfg = case_config("pristine", SHORT + [DEBOND, *keys, "contact.clamping_pressure_mpa=0.05",
                                           'solver.kind="reduced"', *sweep(0.001, 300, 3000)])
    s = run(cfg, tmp_path / "r", progress=False).summary
    model = build_model(cfg)
    cp = contact_parameters(cfg, model)
    assert s["normal_law"] == name
    k_max = cp.eps_n.max() if name == "linear" else cp.normal_law.k_max
    assert s["penalty_normal_pa_per_m"] == k_max
    problem = reduced.prepare(cfg, model)
    y = reduced.initial_state(model, problem).arrays.y
    h = -(y[: 3 * model.pairs.n_pairs: 3] + model.pairs.gap)
    k = np.array([normal_response(v, e, cp.normal_law)[2] for v, e in zip(h, cp.eps_n,
                                                                        strict=True)])
    assert np.all(h > 0)  # every pair closed by the clamping
    if name != "linear":  # the pairs' pressures, so their tangents, differ
        assert np.ptp(k) > 0.1 * k.max()
    np.testing.assert_allclose(s["normal_tangent_initial_pa_per_m"], [k.min(), k.max()],
                               rtol=1e-6)


# ------------------------------------------------- 5. gaps in the transient solvers

def _run_pairs(cfg):
    """The whole run of ``cfg`` in memory: its record and its problem."""
    model = build_model(cfg)
    solver = get_solver(cfg.solver.kind)
    problem = solver.prepare(cfg, model)
    state = solver.initial_state(model, problem)
    return solver.advance(problem, state, problem.grid.n_samples).buffers, problem


@pytest.mark.parametrize("kind", ["explicit", "reduced"])
def test_gap_larger_than_the_motion_does_no_contact_work(kind):
    """A 0.2-mm gap (the 1-N sweep moves the twins by microns) under gravity: every pair
    open at every step, and not one joule of contact work, exactly."""
    cfg = case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=0.2",
                                           "excitation.gravity_m_s2=9.81",
                                           f"solver.kind={kind}", *sweep(0.004, 300, 3000)])
    rec, _ = _run_pairs(cfg)
    assert np.all(rec.state == OPEN)
    for col in (schema.FRICTION, schema.PENALTY, schema.NORMAL_WORK, schema.STICK_LOSS):
        assert np.all(rec.energy[:, col] == 0.0)
    assert np.all(rec.counts[:, 1:] == 0)


@pytest.mark.slow
def test_gap_larger_than_the_motion_peaks_at_the_open_limit(tmp_path):
    """The whole sweep of a debond held open by its gap: FDE and normal work exactly 0,
    the FRF peaks at the open limit's B1 and B2 (1 %), not the stuck limit's."""
    cfg = case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=0.2", "solver.kind=reduced",
                                           *sweep(0.15, 200, 4000)])
    s = run(cfg, tmp_path / "open", progress=False, figures=False).summary
    assert s["fde_j"] == 0.0
    d = results.read(tmp_path / "open" / "results.h5",
                     ["energy/contact_normal_work", "energy/friction", "contact/state"])
    assert np.all(d["energy/contact_normal_work"] == 0.0)
    assert np.all(d["energy/friction"] == 0.0) and np.all(d["contact/state"] == OPEN)
    lim = limits(cfg)
    # the stuck limit of the same debond without its gap (with it the limits coincide)
    shut = limits(case_config("pristine", SHORT + [DEBOND]))
    peaks = frf_peaks(tmp_path / "open" / "results.h5", [lim["open"][k] for k in ("B1", "B2")])
    for lab, fp in zip(("B1", "B2"), peaks, strict=True):
        assert abs(fp / lim["open"][lab] - 1) < 0.01, (lab, fp, lim["open"][lab])
        assert abs(fp / shut["stuck"][lab] - 1) > 0.02, (lab, fp, shut["stuck"][lab])


def test_a_gapped_debond_is_open_in_every_linear_limit():
    """Pairs with an initial gap are not tied by the stuck or sliding limit: a debond held
    open by its gap has the open limit's modes in all three (the same beam without the gap
    is 4.8 % stiffer in B1 when stuck)."""
    gapped = build_model(case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=0.01"]))
    shut = build_model(case_config("pristine", SHORT + [DEBOND]))
    open_ = solve_modes(gapped, 6, "open").frequencies_hz
    for lim in ("stuck", "sliding"):
        np.testing.assert_allclose(solve_modes(gapped, 6, lim).frequencies_hz, open_, rtol=1e-9)
    b1_shut = solve_modes(shut, 6, "stuck").by_label()["B1"]
    b1_open = solve_modes(gapped, 6, "open").by_label()["B1"]
    assert b1_shut > 1.02 * b1_open


@pytest.mark.parametrize("kind", ["explicit", "reduced"])
def test_gap_closed_by_a_clamping_pressure_does_work(kind):
    """A 1-um gap pressed shut by 0.01 MPa: the static state closes it (pairs with a
    pressure at t = 0, each with g_N + g_0 < 0), and the sweep does contact work."""
    cfg = case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=0.001",
                                           "contact.clamping_pressure_mpa=0.01",
                                           f"solver.kind={kind}", *sweep(0.004, 300, 3000)])
    rec, problem = _run_pairs(cfg)
    closed0 = rec.state[0] != OPEN
    assert closed0.sum() >= 3
    assert np.all(problem.iface.gap == 1e-6)
    assert rec.energy[-1, schema.NORMAL_WORK] != 0.0
    assert np.any(rec.counts[:, 1:] > 0)


def test_both_solvers_close_the_same_pairs_statically():
    """The explicit solver's unilateral static equilibrium and the reduced solver's law
    solve agree on which pairs the clamping pressure closes through their gap (15 of 27),
    and on their total normal force to 5 %: the explicit static state holds closed pairs
    stuck by eps_T,max, the reduced one by the friction law (measured 3.3 % apart; 0.9 %
    without the gap, where every pair is closed)."""
    out = {}
    for kind in ("explicit", "reduced"):
        cfg = case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=0.001",
                                               "contact.clamping_pressure_mpa=0.01",
                                               f"solver.kind={kind}", *sweep(0.004, 300, 3000)])
        model = build_model(cfg)
        solver = get_solver(kind)
        problem = solver.prepare(cfg, model)
        state = solver.initial_state(model, problem)
        out[kind] = np.asarray(state.arrays.hist.f_n)
    closed = {k: v > 0 for k, v in out.items()}
    assert np.array_equal(closed["explicit"], closed["reduced"])
    assert 3 <= closed["explicit"].sum() < closed["explicit"].size
    assert out["explicit"].sum() == pytest.approx(out["reduced"].sum(), rel=0.05)


@pytest.mark.parametrize("kind", ["explicit", "reduced"])
def test_gap_closed_by_the_motion_does_work(kind):
    """A 20-nm gap, no preload: the pairs are open at rest, the motion closes them, and
    they do normal work."""
    cfg = case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=2e-5",
                                           f"solver.kind={kind}", "excitation.amplitude_n=20",
                                           *sweep(0.004, 300, 3000)])
    rec, _ = _run_pairs(cfg)
    assert np.all(rec.state[0] == OPEN)  # open at rest
    assert np.any(rec.state != OPEN)
    assert rec.energy[-1, schema.NORMAL_WORK] != 0.0


def test_frequency_domain_pairs_held_open_are_the_open_limit():
    """The FE reduction with a gap larger than any static motion: the System's stuck
    modes are the open-interface modes (no pair closes at the static state)."""
    cfg = case_config("pristine", SHORT + [DEBOND, "debond.0.gap_mm=0.2"])
    fe = fe_system(cfg, references=False, cutoff_hz=3000.0)
    modes = fe.system.stuck_modes()
    f = modes.omega / (2 * np.pi)
    f_open = fe.open_frequencies_hz
    np.testing.assert_allclose(f[: f_open.size], f_open, rtol=1e-7)




@pytest.mark.parametrize("kind", ["explicit", "reduced"])
@pytest.mark.parametrize("laws", [
    ("exponential, touching at rest", EXP_KEYS + ["debond.0.gap_mm=0.001"]),
    ("exponential, p0 at rest", EXP_KEYS),
    ("rough, Mindlin", ROUGH_KEYS + ['contact.tangential_stiffness="mindlin"']),
], ids=lambda v: v[0])
def test_normal_laws_in_the_transient_solvers_balance_energy(kind, laws):
    """Both solvers with the physical laws: the pairs close and slip, and
    W_ext = KE + SE + penalty + FDE + stick loss + E_visc from the state at t = 0
    holds to 0.5 % of the work put in."""
    cfg = case_config("pristine", SHORT + [DEBOND, *laws[1], f"solver.kind={kind}",
                                           "excitation.amplitude_n=20",
                                           *sweep(0.004, 300, 3000)])
    rec, _ = _run_pairs(cfg)
    E = rec.energy
    stored = E[:, schema.KINETIC] + E[:, schema.STRAIN] + E[:, schema.PENALTY]
    lost = E[:, schema.FRICTION] + E[:, schema.STICK_LOSS] + E[:, schema.VISCOUS]
    w_ext = E[:, schema.EXTERNAL_WORK]
    residual = stored + lost - w_ext - (stored[0] + lost[0] - w_ext[0])
    assert np.any(rec.state == SLIP) and E[-1, schema.FRICTION] > 0
    assert np.abs(residual).max() < 0.005 * np.abs(w_ext).max()
